//! The frame's bytes: layout offsets, CRC, round trip, each header check.
//!
//! Expected values come from the layout table of docs/imu-frame.md (offsets,
//! little-endian) and from the CRC catalogue check value of CRC-32/ISO-HDLC
//! (the IEEE 802.3 CRC): crc("123456789") = 0xCBF43926.

use imu_frame::{
    CRC_OFFSET, ErrorKind, FRAME_LEN, Frame, FrameError, SYNC, Status, TEMPERATURE_ABSENT, decode, encode,
};

fn sample() -> Frame {
    Frame {
        sequence: 0x0403_0201,
        sensor_time_ns: 0x0C0B_0A09_0807_0605,
        status: Status(Status::GYRO_SATURATED | Status::TEMPERATURE_FAULT),
        temperature_cdeg: -1234,
        // Earth rate times 10 ms and gravity times 10 ms: navigation-grade magnitudes.
        delta_angle: [7.292_115e-7, -1.0e-9, 3.0e-12],
        delta_velocity: [1.0e-5, 0.098_1, -2.5e-4],
    }
}

#[test]
fn the_crc_is_crc32_iso_hdlc() {
    assert_eq!(crc32fast::hash(b"123456789"), 0xCBF4_3926);
}

#[test]
fn fields_sit_at_the_documented_offsets() {
    let f = sample();
    let b = encode(&f);
    assert_eq!(b.len(), 76);
    assert_eq!(b[0..2], SYNC);
    assert_eq!((b[2], b[3]), (1, 76));
    assert_eq!(b[4..8], [1, 2, 3, 4], "sequence, little-endian");
    assert_eq!(b[8..16], [5, 6, 7, 8, 9, 10, 11, 12], "sensor time, little-endian");
    assert_eq!(b[16..20], [0x41, 0, 0, 0], "status bits 0 and 6");
    assert_eq!(b[20..22], (-1234_i16).to_le_bytes());
    assert_eq!(b[22..24], [0, 0], "reserved");
    assert_eq!(b[24..32], 7.292_115e-7_f64.to_le_bytes(), "delta angle x");
    assert_eq!(b[64..72], (-2.5e-4_f64).to_le_bytes(), "delta velocity z");
    assert_eq!(b[CRC_OFFSET..], crc32fast::hash(&b[..72]).to_le_bytes());
}

#[test]
fn round_trip_is_bit_exact() -> Result<(), FrameError> {
    let mut f = sample();
    assert_eq!(decode(&encode(&f))?, f);
    // Extremes: the counter and time at their limits, absent temperature, NaN kept as bits.
    f.sequence = u32::MAX;
    f.sensor_time_ns = u64::MAX;
    f.temperature_cdeg = TEMPERATURE_ABSENT;
    f.delta_angle[1] = f64::NAN;
    let g = decode(&encode(&f))?;
    assert_eq!(g.delta_angle[1].to_bits(), f64::NAN.to_bits());
    assert_eq!((g.sequence, g.sensor_time_ns, g.temperature_cdeg), (u32::MAX, u64::MAX, i16::MIN));
    Ok(())
}

#[test]
fn each_check_names_what_it_saw() {
    let good = encode(&sample());
    let mut b = good;
    b[2] = 2;
    assert_eq!(decode(&b), Err(FrameError::UnknownVersion { version: 2 }));
    let mut b = good;
    b[3] = 80;
    assert_eq!(decode(&b), Err(FrameError::BadLength { length: 80 }));
    let mut b = good;
    b[40] ^= 0x10;
    let e = decode(&b).expect_err("flipped bit");
    assert_eq!(e.kind(), ErrorKind::BadCrc);
    assert!(e.to_string().contains("CRC-32 mismatch"), "{e}");
    assert_eq!(decode(&good[..75]), Err(FrameError::Truncated { have: 75 }));
    assert_eq!(decode(&good[1..]).map_err(|e| e.kind()), Err(ErrorKind::Garbage));
    // Every single-bit flip anywhere in the frame is caught (CRC-32 detects all
    // single-bit errors; header flips are caught by the header checks first).
    for bit in 0..FRAME_LEN * 8 {
        let mut b = good;
        b[bit / 8] ^= 1 << (bit % 8);
        assert!(decode(&b).is_err(), "bit {bit} flipped, frame accepted");
    }
}

#[test]
fn unknown_status_bits_are_visible() {
    let s = Status(Status::ACCEL_FAULT | 1 << 2 | 1 << 31);
    assert!(s.has(Status::ACCEL_FAULT) && !s.has(Status::GYRO_FAULT));
    assert_eq!(s.unknown(), 1 << 2 | 1 << 31);
    assert_eq!(Status(Status::KNOWN).unknown(), 0);
}
