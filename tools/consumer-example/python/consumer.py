"""Subscribe to the ship's attitude (sinsd ``NavState``) with iceoryx2's Python bindings.

The Python twin of ``consumer-example`` (tools/consumer-example/src/main.rs): same
steps, same output line, same errors. Needs the ``iceoryx2`` package of the *same*
release as the daemons (requirements.txt pins it; shared-memory names embed the
version) and the daemons' user, iceoryx2 config and prefix::

    python3 consumer.py [--prefix P] [--iceoryx2-config FILE] [--count N]
"""

import argparse
import ctypes
import math
import re
import sys
import time

import iceoryx2 as iox2

import nav_state
from nav_state import NavState

BUFFER = 256
"""Queue of our subscriber: the service's maximum (2.56 s at 100 Hz)."""

STALE_AFTER_S = 2
"""Say so when no sample arrived for this long."""

PRINT_EVERY_S = 1.0
"""One printed line per this interval (the samples come at 100 Hz)."""

TRANSIENT_ATTEMPTS = 50
"""Attempts, 10 ms apart, to open a service its last user is removing right now."""


class ConsumerError(Exception):
    """A failure with a message meant for the operator."""


def parse_args(argv):
    p = argparse.ArgumentParser(description="Print the ship's attitude that sinsd publishes, 1 line/s.")
    p.add_argument("--prefix", help="iceoryx2 global prefix (the daemons' [ipc] prefix)")
    p.add_argument(
        "--iceoryx2-config",
        help="iceoryx2 config file (the daemons' [ipc] iceoryx2_config; "
        "/etc/sinsd/iceoryx2.toml under systemd); default: built-in defaults",
    )
    p.add_argument("--count", type=int, help="exit after N samples")
    return p.parse_args(argv)


def iceoryx2_config(args):
    """The daemons' configuration: the file if given, else the built-in defaults (as the
    daemons do; never iceoryx2's working-directory lookup), then the prefix."""
    if args.iceoryx2_config:
        try:
            cfg = iox2.config.from_file(iox2.FilePath.new(args.iceoryx2_config))
        except Exception as e:
            raise ConsumerError(f"cannot load the iceoryx2 config `{args.iceoryx2_config}`: {e!r}") from e
    else:
        cfg = iox2.config.default()
    if args.prefix:
        try:
            cfg.global_cfg.prefix = iox2.FileName.new(args.prefix)
        except Exception as e:
            raise ConsumerError(f"--prefix `{args.prefix}` is not a valid file name: {e!r}") from e
    return cfg


def _text(s) -> str:
    """The text of an iceoryx2 string object (FileName, Path, ...)."""
    m = re.search(r'data: "(.*?)"', str(s))
    return m.group(1) if m else str(s)


def whereabouts(cfg) -> str:
    return f"prefix `{_text(cfg.global_cfg.prefix)}`, root path `{_text(cfg.global_cfg.root_path)}`"


def _error_name(e) -> str:
    """The variant of an iceoryx2 error (its exceptions carry it as the only argument)."""
    return str(e.args[0]) if e.args else repr(e)


def _retry_marked_for_destruction(f):
    for attempt in range(1, TRANSIENT_ATTEMPTS + 1):
        try:
            return f()
        except (iox2.PublishSubscribeOpenError, iox2.EventOpenError) as e:
            if _error_name(e) != "IsMarkedForDestruction" or attempt == TRANSIENT_ATTEMPTS:
                raise
            time.sleep(0.01)
    raise AssertionError("unreachable")


def open_nav_state(node, cfg):
    """Open the NavState service with the layout-hash attribute required."""
    name = iox2.ServiceName.new(nav_state.SERVICE)
    key = iox2.AttributeKey.new(nav_state.LAYOUT_HASH_ATTRIBUTE)
    expected = nav_state.layout_hash_text()
    verifier = iox2.AttributeVerifier.new().require(key, iox2.AttributeValue.new(expected))

    def builder():
        # Opening treats these as minimum requirements; safe overflow must match.
        return (
            node.service_builder(name)
            .publish_subscribe(NavState)
            .enable_safe_overflow(True)
            .subscriber_max_buffer_size(BUFFER)
        )

    try:
        factory = _retry_marked_for_destruction(lambda: builder().open_with_attributes(verifier))
    except iox2.PublishSubscribeOpenError as e:
        why = _error_name(e)
        if why == "DoesNotExist":
            raise ConsumerError(
                f"service `{nav_state.SERVICE}` does not exist ({whereabouts(cfg)}): is sinsd running? "
                "with the same prefix and iceoryx2 config (--prefix, --iceoryx2-config)? "
                "with the same iceoryx2 release (0.10.x, requirements.txt)?"
            ) from e
        if why == "IncompatibleAttributes":
            # Open without the requirement only to read the hash the service carries.
            try:
                values = builder().open().attributes.key_values(key)
                found = ", ".join(v.to_string() for v in values) or "none"
            except iox2.PublishSubscribeOpenError:
                found = "unreadable"
            raise ConsumerError(
                f"layout mismatch on `{nav_state.SERVICE}`: this consumer expects {nav_state.TYPE_NAME} "
                f"with layout hash {expected}, the service carries {nav_state.LAYOUT_HASH_ATTRIBUTE} = "
                f"{found}: the publisher was built from another message definition; update nav_state.py"
            ) from e
        if why == "IncompatibleTypes":
            raise ConsumerError(
                f"type mismatch on `{nav_state.SERVICE}`: this consumer expects `{nav_state.TYPE_NAME}` "
                f"({ctypes.sizeof(NavState)} bytes, alignment {ctypes.alignment(NavState)}), "
                "the service carries another payload type"
            ) from e
        if why == "InsufficientPermissions":
            raise ConsumerError(
                f"no permission to open `{nav_state.SERVICE}` ({whereabouts(cfg)}): "
                "run as the same user as the sinsd daemons"
            ) from e
        if why == "IncompatibleOverflowBehavior":
            raise ConsumerError(
                f"`{nav_state.SERVICE}` exists without safe overflow (a lockstep replay?): refusing"
            ) from e
        raise ConsumerError(f"cannot open `{nav_state.SERVICE}` ({whereabouts(cfg)}): {why}") from e

    # iceoryx2 compared type name, size and alignment when opening; check the name
    # explicitly too (the 0.10 bindings expose it only in the TypeDetail's text).
    payload = str(factory.static_config.message_type_details.payload)
    m = re.search(r'type_name: StaticString<\d+> \{ len: \d+, data: "(.*?)" \}', payload)
    if m is None or m.group(1) != nav_state.TYPE_NAME:
        raise ConsumerError(
            f"type mismatch on `{nav_state.SERVICE}`: expected `{nav_state.TYPE_NAME}`, "
            f"the service declares {payload}"
        )
    return factory


def open_event(node, cfg):
    name = iox2.ServiceName.new(nav_state.EVENT_SERVICE)
    try:
        return _retry_marked_for_destruction(lambda: node.service_builder(name).event().open())
    except iox2.EventOpenError as e:
        if _error_name(e) == "DoesNotExist":
            raise ConsumerError(
                f"event service `{nav_state.EVENT_SERVICE}` does not exist ({whereabouts(cfg)}): "
                "is sinsd running, with the same prefix?"
            ) from e
        raise ConsumerError(f"cannot open `{nav_state.EVENT_SERVICE}`: {_error_name(e)}") from e


def _deg(rad: float, decimals: int, signed: bool = False) -> str:
    """Degrees with `decimals`, or ``---`` for the invalid value NaN."""
    if not math.isfinite(rad):
        return "---"
    return f"{math.degrees(rad):{'+' if signed else ''}.{decimals}f}"


def format_line(nav: NavState) -> str:
    """One output line, the same format as the Rust consumer."""
    h = nav.header
    t = "---" if h.sensor_time_ns == nav_state.TIME_NONE_NS else f"{h.sensor_time_ns * 1e-9:.3f}"
    mode = nav_state.NAV_MODES.get(nav.mode, f"invalid({nav.mode})")
    aiding = nav_state.AIDING_MODES.get(nav.aiding, f"invalid({nav.aiding})")
    return (
        f"t={t}s seq={h.sequence} heading={_deg(nav.heading, 2)}deg pitch={_deg(nav.pitch, 2)}deg "
        f"roll={_deg(nav.roll, 2)}deg heading_rate={_deg(nav.attitude_rates[0], 3, True)}deg/s "
        f"sigma_heading={_deg(nav.sigma_heading, 3)}deg mode={mode} aiding={aiding} "
        f"valid={nav_state.validity(h.flags)}"
    )


class Counter:
    """Received samples and sequence gaps (samples lost to safe overflow)."""

    def __init__(self):
        self.received = 0
        self.lost = 0
        self.last = None

    def count(self, sequence: int):
        self.received += 1
        if self.last is not None:
            d = (sequence - self.last) & 0xFFFFFFFFFFFFFFFF
            # Serial-number comparison (Header::is_after): a restarted publisher
            # starting again at 0 restarts the tracking instead of counting a gap.
            if 0 < d < 2**63:
                self.lost += d - 1
        self.last = sequence


def run(args) -> None:
    try:
        nav_state.check_layout()
    except nav_state.LayoutError as e:
        raise ConsumerError(f"nav_state.py does not mirror the Rust NavState: {e}") from e
    iox2.set_log_level_from_env_or(iox2.LogLevel.Error)
    cfg = iceoryx2_config(args)
    # Default signal handling: iceoryx2 catches SIGINT/SIGTERM and the WaitSet returns
    # TerminationRequest (after an Interrupt, any signal's EINTR), so the ports and
    # the node are removed on a stop.
    node = (
        iox2.NodeBuilder.new()
        .name(iox2.NodeName.new("consumer-example-py"))
        .config(cfg)
        .create(iox2.ServiceType.Ipc)
    )
    factory = open_nav_state(node, cfg)
    event = open_event(node, cfg)
    # Listener first, subscriber second: a sample sent between the two would
    # otherwise be queued without a wake-up. The first drain picks up the rest.
    listener = event.listener_builder().create()
    subscriber = factory.subscriber_builder().buffer_size(BUFFER).create()
    waitset = iox2.WaitSetBuilder.new().create(iox2.ServiceType.Ipc)
    # Wakes on a notification, and when none came for STALE_AFTER_S.
    guard = waitset.attach_deadline(listener, iox2.Duration.from_secs(STALE_AFTER_S))
    print(
        f"consumer.py: subscribed to `{nav_state.SERVICE}` ({whereabouts(cfg)}, layout hash "
        f"{nav_state.layout_hash_text()}, {factory.dynamic_config.number_of_publishers} publisher(s))",
        file=sys.stderr,
    )

    counter = Counter()
    last_print = None
    stale_reported = False
    size = ctypes.sizeof(NavState)
    while True:
        done = False
        while True:
            sample = subscriber.receive()
            if sample is None:
                break
            # Copy out of shared memory and release the sample at once.
            nav = NavState.from_buffer_copy(ctypes.string_at(sample.payload_ptr, size))
            sample.delete()
            counter.count(nav.header.sequence)
            stale_reported = False
            now = time.monotonic()
            if last_print is None or now - last_print >= PRINT_EVERY_S:
                print(format_line(nav), flush=True)
                last_print = now
            if args.count is not None and counter.received >= args.count:
                done = True
                break
        if done:
            break
        attachments, result = waitset.wait_and_process()
        if result == iox2.WaitSetRunResult.TerminationRequest:
            # SIGINT or SIGTERM: iceoryx2's handler set the flag, this call saw it.
            break
        if result == iox2.WaitSetRunResult.Interrupt:
            # The wait was cut short by a signal (EINTR): SIGCONT after Ctrl-Z or a
            # debugger, or a SIGINT/SIGTERM that the next call reports as
            # TerminationRequest. Not a stop: wait again.
            continue
        notified = any(a.has_event_from(guard) for a in attachments)
        missed = any(a.has_missed_deadline(guard) for a in attachments)
        if notified:
            # Consume the notifications, or the WaitSet wakes again at once and spins.
            listener.try_wait()
        if missed and not notified and not stale_reported:
            print(
                f"consumer.py: no NavState for {STALE_AFTER_S} s "
                f"({factory.dynamic_config.number_of_publishers} publisher(s) on `{nav_state.SERVICE}`)",
                file=sys.stderr,
            )
            stale_reported = True
    print(f"received {counter.received} samples, lost {counter.lost} (sequence gaps)", flush=True)
    # Release the ports before the node (explicit: Python's collection order is not).
    for port in (subscriber, listener):
        port.delete()


def main(argv=None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        run(args)
    except ConsumerError as e:
        print(f"consumer.py: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
