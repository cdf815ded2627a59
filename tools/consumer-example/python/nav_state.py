"""The sinsd ``NavState`` message (iceoryx2 type name ``sinsd.NavState.v2``) as ctypes.

Mirrors ``shared-types/src/messages/header.rs`` and ``nav_state.rs`` byte for byte
(``#[repr(C)]``, 264 bytes, alignment 8, no implicit padding). Units are SI, angles
in radians, times in integer nanoseconds; the invalid value of a float is NaN and of
a time ``TIME_NONE_NS``. docs/consumers.md has the table of every field.

Two independent checks guard against a mirror that drifted from the Rust struct:

* ``check_layout()`` compares ``ctypes.sizeof`` and every field offset with a table
  written by hand from the Rust ``message_layout!`` (``EXPECTED_OFFSETS``);
* ``layout_hash()`` rebuilds the Rust ``LAYOUT`` description strings from *this*
  ctypes definition and hashes them with FNV-1a 64 exactly as ``shared-types``
  does; the consumer compares it with the ``sinsd.layout_hash`` attribute the
  service carries.

Only the standard library is needed here (no iceoryx2), so the layout checks run
anywhere: ``python3 nav_state.py`` prints the layout strings and the hash.
"""

import ctypes
import sys

TYPE_NAME = "sinsd.NavState.v2"
"""iceoryx2 payload type name (``NavState::TYPE_NAME``)."""

LAYOUT_HASH_ATTRIBUTE = "sinsd.layout_hash"
"""Service attribute carrying ``NavState::LAYOUT_HASH`` as 16 lower-case hex digits."""

SERVICE = "sinsd/nav_state/v1"
"""Publish-subscribe service of NavState (100 Hz, the integrator's IMU rate)."""

EVENT_SERVICE = "sinsd/nav_state/v1/event"
"""Companion event service, notified after each sample."""

TIME_NONE_NS = -(2**63)
"""Invalid value of an ``i64`` nanosecond time (``i64::MIN``)."""

# header.flags bits (NavState::*_VALID, Header::END_OF_STREAM); ignore unknown bits.
ATTITUDE_VALID = 1 << 0
HEADING_VALID = 1 << 1
VELOCITY_VALID = 1 << 2
POSITION_VALID = 1 << 3
END_OF_STREAM = 1 << 31

NAV_MODES = {0: "Initialising", 1: "Aligning", 2: "Navigating", 3: "Fault"}
"""``NavState.mode`` (Rust ``NavMode``); any other value is invalid."""

AIDING_MODES = {0: "None", 1: "Observation", 2: "Autonomous", 3: "Moored"}
"""``NavState.aiding`` (Rust ``AidingMode``); any other value is invalid."""


class Header(ctypes.Structure):
    """The first 32 bytes of every sinsd message."""

    _fields_ = [
        # [ns] CLOCK_MONOTONIC of the publishing host; latency checks only.
        ("publish_time_ns", ctypes.c_int64),
        # [ns] time of validity of the data (sensor clock).
        ("sensor_time_ns", ctypes.c_int64),
        # [count] +1 per message of one publisher; a jump means lost messages.
        ("sequence", ctypes.c_uint64),
        # [count] +1 when the state jumps (alignment done, correction applied).
        ("reset_counter", ctypes.c_uint32),
        # [bits] validity and status bits (ATTITUDE_VALID, ...).
        ("flags", ctypes.c_uint32),
    ]

    @staticmethod
    def type_name() -> str:
        """iceoryx2 type name of the header (``sinsd.Header.v1``)."""
        return "sinsd.Header.v1"


class NavState(ctypes.Structure):
    """The strapdown integrator's output at ``header.sensor_time_ns``."""

    _fields_ = [
        ("header", Header),
        ("lat", ctypes.c_double),  # [rad] WGS-84 geodetic latitude
        ("lon", ctypes.c_double),  # [rad] WGS-84 longitude, (-pi, pi]
        ("h", ctypes.c_double),  # [m] ellipsoidal height
        ("v_n", ctypes.c_double * 3),  # [m/s] ENU velocity over ground
        ("q_b_n", ctypes.c_double * 4),  # [1] IMU->ENU, Hamilton, scalar first
        ("heading", ctypes.c_double),  # [rad] clockwise from true north, [0, 2pi)
        ("pitch", ctypes.c_double),  # [rad] bow up positive
        ("roll", ctypes.c_double),  # [rad] starboard down positive
        ("w_ib_b", ctypes.c_double * 3),  # [rad/s] compensated gyro rate, IMU axes
        ("f_b", ctypes.c_double * 3),  # [m/s^2] compensated specific force, IMU axes
        ("attitude_rates", ctypes.c_double * 3),  # [rad/s] heading/pitch/roll rates
        ("sigma_heading", ctypes.c_double),  # [rad] 1 sigma heading
        ("sigma_level_n", ctypes.c_double * 2),  # [rad] 1 sigma level errors E, N
        ("sigma_pos_n", ctypes.c_double * 3),  # [m] 1 sigma position E, N, U
        ("mode", ctypes.c_uint8),  # NAV_MODES
        ("aiding", ctypes.c_uint8),  # AIDING_MODES
        ("_pad", ctypes.c_uint8 * 6),  # always zero
    ]

    @classmethod
    def type_name(cls) -> str:
        """iceoryx2 type name; the Python bindings call this to name the payload."""
        return TYPE_NAME


# (field, offset) written by hand from `message_layout!` in header.rs and nav_state.rs.
EXPECTED_SIZES = {"Header": 32, "NavState": 264}
EXPECTED_OFFSETS = {
    "Header": [
        ("publish_time_ns", 0),
        ("sensor_time_ns", 8),
        ("sequence", 16),
        ("reset_counter", 24),
        ("flags", 28),
    ],
    "NavState": [
        ("header", 0),
        ("lat", 32),
        ("lon", 40),
        ("h", 48),
        ("v_n", 56),
        ("q_b_n", 80),
        ("heading", 112),
        ("pitch", 120),
        ("roll", 128),
        ("w_ib_b", 136),
        ("f_b", 160),
        ("attitude_rates", 184),
        ("sigma_heading", 208),
        ("sigma_level_n", 216),
        ("sigma_pos_n", 232),
        ("mode", 256),
        ("aiding", 257),
        ("_pad", 258),
    ],
}


class LayoutError(Exception):
    """The ctypes mirror does not match the Rust layout."""


def check_layout() -> None:
    """Raise `LayoutError` unless sizes, alignment and offsets match the Rust layout."""
    for struct in (Header, NavState):
        name = struct.__name__
        if ctypes.sizeof(struct) != EXPECTED_SIZES[name]:
            raise LayoutError(
                f"ctypes.sizeof({name}) = {ctypes.sizeof(struct)}, Rust has {EXPECTED_SIZES[name]}"
            )
        if ctypes.alignment(struct) != 8:
            raise LayoutError(f"ctypes.alignment({name}) = {ctypes.alignment(struct)}, Rust has 8")
        actual = [(f[0], getattr(struct, f[0]).offset) for f in struct._fields_]
        if actual != EXPECTED_OFFSETS[name]:
            raise LayoutError(f"{name} fields/offsets {actual} differ from Rust's {EXPECTED_OFFSETS[name]}")


_SCALAR_CODES = {
    ctypes.c_double: "f64",
    ctypes.c_int64: "i64",
    ctypes.c_uint64: "u64",
    ctypes.c_uint32: "u32",
    ctypes.c_uint8: "u8",
}


def _type_code(t) -> str:
    """The Rust layout's type code of a ctypes field type: f64, u8[6], Header."""
    if t in _SCALAR_CODES:
        return _SCALAR_CODES[t]
    if issubclass(t, ctypes.Array):
        return f"{_type_code(t._type_)}[{t._length_}]"
    if issubclass(t, ctypes.Structure):
        return t.__name__
    raise LayoutError(f"no layout type code for {t!r}")


def layout_string(struct) -> str:
    """The Rust ``LAYOUT`` string of `struct`, built from its ctypes definition:
    ``Name{field:code@offset;...}size`` (see shared-types messages/layout.rs)."""
    fields = "".join(f"{n}:{_type_code(t)}@{getattr(struct, n).offset};" for n, t in struct._fields_)
    return f"{struct.__name__}{{{fields}}}{ctypes.sizeof(struct)}"


FNV_OFFSET_BASIS = 0xCBF29CE484222325
FNV_PRIME = 0x100000001B3


def fnv1a_64(data: bytes, h: int = FNV_OFFSET_BASIS) -> int:
    """FNV-1a 64-bit hash of `data`, continuing from `h`."""
    for b in data:
        h = ((h ^ b) * FNV_PRIME) & 0xFFFFFFFFFFFFFFFF
    return h


def layout_hash() -> int:
    """``NavState::LAYOUT_HASH``: FNV-1a 64 over ``Header::LAYOUT`` then ``NavState::LAYOUT``
    (``chain = Header`` in nav_state.rs), computed from the ctypes definitions."""
    return fnv1a_64(layout_string(NavState).encode(), fnv1a_64(layout_string(Header).encode()))


def layout_hash_text() -> str:
    """The value of the ``sinsd.layout_hash`` attribute: 16 lower-case hex digits."""
    return f"{layout_hash():016x}"


def validity(flags: int) -> str:
    """The known bits of ``header.flags`` by name, like the Rust consumer."""
    names = [
        (ATTITUDE_VALID, "ATT"),
        (HEADING_VALID, "HDG"),
        (VELOCITY_VALID, "VEL"),
        (POSITION_VALID, "POS"),
        (END_OF_STREAM, "EOS"),
    ]
    set_bits = [n for bit, n in names if flags & bit]
    return "|".join(set_bits) if set_bits else "none"


if __name__ == "__main__":
    try:
        check_layout()
    except LayoutError as e:
        print(f"nav_state.py: {e}", file=sys.stderr)
        sys.exit(1)
    print(layout_string(Header))
    print(layout_string(NavState))
    print(f"{LAYOUT_HASH_ATTRIBUTE} = {layout_hash_text()}")
