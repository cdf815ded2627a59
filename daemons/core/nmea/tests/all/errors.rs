//! Every error kind, from a line made to have exactly that defect; each error
//! names what it should (sentence, field number and name).

use crate::common::line;
use nmea0183::{Error, ErrorKind, decode_line};

fn err(l: &[u8]) -> Error {
    match decode_line(l) {
        Ok(d) => panic!("{}: decoded as {d:?}", String::from_utf8_lossy(l)),
        Err(e) => e,
    }
}

#[test]
fn framing_errors() {
    assert_eq!(err(b""), Error::Empty);
    assert_eq!(err(b"GPGGA,1*00"), Error::NoStart);
    assert_eq!(err(b"$GPHDT,1.0,T").kind(), ErrorKind::NoChecksum);
    assert_eq!(err(b"$GPHDT,1.0,T*4").kind(), ErrorKind::BadChecksumDigits);
    assert_eq!(err(b"$GPHDT,1.0,T*XY").kind(), ErrorKind::BadChecksumDigits);
    // Correct checksum of "GPHDT,1.0,T" is 0x1F ^ ... computed by the helper; flip it.
    let good = line("GPHDT,1.0,T");
    let bad = format!("{}00", &good[..good.len() - 2]);
    let e = err(bad.as_bytes());
    assert!(matches!(e, Error::ChecksumMismatch { stated: 0, .. }), "{e}");
    // Lowercase hex digits are accepted (same value).
    assert!(
        decode_line(good.to_lowercase().replace("$gphdt", "$GPHDT").replace(",t*", ",T*").as_bytes()).is_ok()
    );
    // The reader's limit is ReadOptions::max_len (default 240) from $ to the
    // checksum: 241 is one too many, 240 frames fine (counted long by the decoder).
    let long = line(&format!("GPTXT,{}", "A".repeat(241 - 10)));
    assert_eq!(long.len(), 241);
    assert_eq!(err(long.as_bytes()), Error::TooLong { len: 241, max: 240 });
    let ok240 = line(&format!("GPTXT,{}", "A".repeat(240 - 10)));
    assert_eq!(err(ok240.as_bytes()), Error::Unsupported("TXT".into()), "240 characters frame fine");
    assert!(matches!(err(b"$GPHDT,1.0\x07,T*00"), Error::NotPrintable { byte: 7, pos: 10 }));
    assert!(matches!(err(line("GPHD,1.0,T").as_bytes()), Error::BadAddress(a) if a == "GPHD"));
    assert!(matches!(err(line("gpHDT,1.0,T").as_bytes()), Error::BadAddress(_)));
    assert_eq!(err(line("GPXYZ,1").as_bytes()), Error::Unsupported("XYZ".into()));
    let e = err(b"\\s:GP0001*00\\$GPHDT,1.0,T*00");
    assert_eq!(e.kind(), ErrorKind::TagBlock);
    assert_eq!(err(b"\\s:GP0001*00").kind(), ErrorKind::TagBlock, "no closing backslash");
}

#[test]
fn field_errors_name_sentence_and_field() {
    let cases: &[(&str, &str)] = &[
        ("GPGGA,123519,4807.038,N,01131.000,E,9,08,0.9,545.4,M,46.9,M,,", "GGA field 6 (quality)"),
        ("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,F,46.9,M,,", "GGA field 10 (altitude)"),
        ("GPGGA,126019,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,", "GGA field 1 (UTC time)"),
        ("GPGGA,123519,4807.038,N,1131.000,E,1,08,0.9,545.4,M,46.9,M,,", "GGA field 4 (longitude)"),
        (
            "GPGGA,123519,4807.038,Q,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",
            "GGA field 3 (latitude hemisphere)",
        ),
        ("GPGGA,123519,4807.038,N,01131.000,E,1,08,-0.9,545.4,M,46.9,M,,", "GGA field 8 (HDOP)"),
        ("GPRMC,123519,X,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W", "RMC field 2 (status)"),
        ("GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,310294,003.1,W", "RMC field 9 (date)"),
        (
            "GPRMC,123519,A,4807.038,N,01131.000,E,022.4,361.0,230394,003.1,W",
            "RMC field 8 (course over ground)",
        ),
        ("GPVTG,054.7,T,034.4,M,1e3,N,010.2,K", "VTG field 5 (speed over ground, knots)"),
        (
            "GNGNS,014035.00,4332.69262,S,17235.48549,E,RX,13,0.9,25.63,11.24,,",
            "GNS field 6 (mode indicator)",
        ),
        ("GPZDA,241530.00,31,02,2402,00,00", "ZDA field 2 (day)"),
        ("VDVBW,12.5,-0.3,Z,12.8,-0.5,A", "VBW field 3 (water speed status)"),
        ("VDVBW,12.5,abc,A,12.8,-0.5,A", "VBW field 2 (transverse water speed)"),
        ("INTHS,12.3,", "THS field 2 (mode indicator)"),
        ("INROT,NaN,A", "ROT field 1 (rate of turn)"),
    ];
    for (body, needle) in cases {
        let e = err(line(body).as_bytes());
        assert_eq!(e.kind(), ErrorKind::Field, "{body}: {e}");
        assert!(e.to_string().starts_with(needle), "{body}: {e}");
    }
}

#[test]
fn wrong_field_counts() {
    for (body, needle) in [
        ("GPGGA,123519,4807.038,N", "GGA: 3 data fields, expected 6 to 15"),
        ("GPHDT,1.0", "HDT: 1 data fields, expected 2"),
        ("VDVBW,1,2,A,3,4,A,5,A", "VBW: 8 data fields, expected 6 or 10"),
        ("GPRMC,1,2,3,4,5,6,7,8,9,10,11,12,13,14", "RMC: 14 data fields"),
    ] {
        let e = err(line(body).as_bytes());
        assert_eq!(e.kind(), ErrorKind::FieldCount, "{body}");
        assert!(e.to_string().starts_with(needle), "{body}: {e}");
    }
}

#[test]
fn garbage_kind_from_frame() {
    // decode_line is strict about the start; the stream decoder skips the noise.
    let tag = format!("\\s:GP0001*{:02X}\\", nmea0183::frame::checksum(b"s:GP0001"));
    let l = format!("{tag}xx{}", line("GPHDT,1.0,T"));
    assert_eq!(err(l.as_bytes()).kind(), ErrorKind::Garbage, "{l}");
}
