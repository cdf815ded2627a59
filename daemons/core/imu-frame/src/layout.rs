//! The frame's bytes (docs/imu-frame.md, "Layout"): fixed, little-endian, 76 bytes.
//!
//! ```text
//! offset size type      field
//!      0    2 u8[2]     sync 0xA5 0x5A
//!      2    1 u8        version (1)
//!      3    1 u8        length of the whole frame in bytes (76)
//!      4    4 u32       sequence counter (+1 per frame, wraps 2^32 - 1 -> 0)
//!      8    8 u64       sensor time of the end of the interval [ns, IMU clock]
//!     16    4 u32       status bits (Status)
//!     20    2 i16       temperature [0.01 degC] (i16::MIN: not measured)
//!     22    2 u16       reserved, 0
//!     24   24 f64[3]    angle increment    (x, y, z) [rad, IMU axes]
//!     48   24 f64[3]    velocity increment (x, y, z) [m/s, IMU axes]
//!     72    4 u32       CRC-32 (IEEE 802.3) of bytes 0..72
//! ```
//!
//! Increments as f64 rather than scaled integers: the recording and the
//! `ImuSample` message hold f64, so a frame carries a recorded sample unchanged
//! (the serial path is bit-identical to the CSV replay), there is no scale factor
//! to agree on, and the resolution (2^-52 of the value) is far below the 1e-9 rad a
//! navigation-grade FOG needs. The price, 24 bytes per frame more than i32 counts,
//! is 76 B per sample: 100 Hz fits 115 200 Bd (7.6 of 11.5 kB/s).

/// The two sync bytes: 0xA5 0x5A (alternating bits, not ASCII, so neither NMEA
/// text nor idle lines (0x00 / 0xFF) look like a frame start).
pub const SYNC: [u8; 2] = [0xA5, 0x5A];
/// The version this crate writes and reads.
pub const VERSION: u8 = 1;
/// Bytes of a version-1 frame, CRC included.
pub const FRAME_LEN: usize = 76;
/// Sync, version and length: what must be seen before the length is known.
pub const HEADER_LEN: usize = 4;
/// Where the CRC-32 sits (it covers every byte before it).
pub const CRC_OFFSET: usize = 72;
/// `temperature_cdeg` when the IMU does not report a temperature.
pub const TEMPERATURE_ABSENT: i16 = i16::MIN;

/// Status bits. Bits 0, 1, 3, 4 and 5 are those of `ImuSample::header.flags`
/// (shared-types), so the ingest daemon copies them through; bit 2 is reserved
/// (the receiver's "gap bridged"), bit 6 has no message flag and is reported only.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Status(pub u32);

impl Status {
    /// A gyro channel saturated during the interval.
    pub const GYRO_SATURATED: u32 = 1 << 0;
    /// An accelerometer channel saturated during the interval.
    pub const ACCEL_SATURATED: u32 = 1 << 1;
    /// The IMU's gyro built-in test failed: the angle increment is unusable.
    pub const GYRO_FAULT: u32 = 1 << 3;
    /// The IMU's accelerometer built-in test failed: the velocity increment is unusable.
    pub const ACCEL_FAULT: u32 = 1 << 4;
    /// The frame comes from a simulator, not from hardware.
    pub const SIMULATED: u32 = 1 << 5;
    /// A sensor temperature is outside its calibrated range (the increments are
    /// delivered; their scale factor and bias may be off the calibration).
    pub const TEMPERATURE_FAULT: u32 = 1 << 6;
    /// Every bit version 1 defines; the others must be 0.
    pub const KNOWN: u32 = Self::GYRO_SATURATED
        | Self::ACCEL_SATURATED
        | Self::GYRO_FAULT
        | Self::ACCEL_FAULT
        | Self::SIMULATED
        | Self::TEMPERATURE_FAULT;

    /// Is `bit` set?
    #[must_use]
    pub const fn has(self, bit: u32) -> bool {
        self.0 & bit != 0
    }

    /// Bits set that version 1 does not define.
    #[must_use]
    pub const fn unknown(self) -> u32 {
        self.0 & !Self::KNOWN
    }
}

/// One decoded frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Sequence counter.
    pub sequence: u32,
    /// Sensor time of the end of the interval, on the IMU's clock. `[ns]`
    pub sensor_time_ns: u64,
    /// Status bits.
    pub status: Status,
    /// Temperature, `TEMPERATURE_ABSENT` if not measured. `[0.01 °C]`
    pub temperature_cdeg: i16,
    /// Angle increment over the interval. `[rad]` `[@frame IMU axes]`
    pub delta_angle: [f64; 3],
    /// Velocity increment over the interval. `[m/s]` `[@frame IMU axes]`
    pub delta_velocity: [f64; 3],
}

/// The frame's 76 bytes.
#[must_use]
pub fn encode(f: &Frame) -> [u8; FRAME_LEN] {
    let mut b = [0_u8; FRAME_LEN];
    b[0..2].copy_from_slice(&SYNC);
    b[2] = VERSION;
    b[3] = FRAME_LEN as u8;
    b[4..8].copy_from_slice(&f.sequence.to_le_bytes());
    b[8..16].copy_from_slice(&f.sensor_time_ns.to_le_bytes());
    b[16..20].copy_from_slice(&f.status.0.to_le_bytes());
    b[20..22].copy_from_slice(&f.temperature_cdeg.to_le_bytes());
    for (k, v) in f.delta_angle.iter().chain(&f.delta_velocity).enumerate() {
        b[24 + 8 * k..32 + 8 * k].copy_from_slice(&v.to_le_bytes());
    }
    let crc = crc32fast::hash(&b[..CRC_OFFSET]);
    b[CRC_OFFSET..].copy_from_slice(&crc.to_le_bytes());
    b
}

/// Append the frame's bytes to `out`.
pub fn encode_into(f: &Frame, out: &mut Vec<u8>) {
    out.extend_from_slice(&encode(f));
}

fn u32_at(b: &[u8; FRAME_LEN], i: usize) -> u32 {
    u32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]])
}

fn u64_at(b: &[u8; FRAME_LEN], i: usize) -> u64 {
    let mut a = [0_u8; 8];
    a.copy_from_slice(&b[i..i + 8]);
    u64::from_le_bytes(a)
}

/// Decode exactly one frame (sync, version, length and CRC checked).
///
/// # Errors
/// The first check that fails: too short, no sync at the start, unknown version,
/// wrong length, CRC mismatch.
pub fn decode(bytes: &[u8]) -> Result<Frame, crate::FrameError> {
    use crate::FrameError;
    if bytes.len() >= 2 && bytes[..2] != SYNC {
        return Err(FrameError::Garbage { skipped: 1 });
    }
    if bytes.len() >= 3 && bytes[2] != VERSION {
        return Err(FrameError::UnknownVersion { version: bytes[2] });
    }
    if bytes.len() >= HEADER_LEN && usize::from(bytes[3]) != FRAME_LEN {
        return Err(FrameError::BadLength { length: bytes[3] });
    }
    let Ok(b) = <&[u8; FRAME_LEN]>::try_from(bytes.get(..FRAME_LEN).unwrap_or(bytes)) else {
        return Err(FrameError::Truncated { have: bytes.len() });
    };
    let stated = u32_at(b, CRC_OFFSET);
    let computed = crc32fast::hash(&b[..CRC_OFFSET]);
    if stated != computed {
        return Err(FrameError::BadCrc { stated, computed });
    }
    let f64_at = |k: usize| f64::from_bits(u64_at(b, 24 + 8 * k));
    Ok(Frame {
        sequence: u32_at(b, 4),
        sensor_time_ns: u64_at(b, 8),
        status: Status(u32_at(b, 16)),
        temperature_cdeg: i16::from_le_bytes([b[20], b[21]]),
        delta_angle: [f64_at(0), f64_at(1), f64_at(2)],
        delta_velocity: [f64_at(3), f64_at(4), f64_at(5)],
    })
}
