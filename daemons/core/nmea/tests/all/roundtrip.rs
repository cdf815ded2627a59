//! Every sentence the project writes is read back by this codec, and by the `nmea`
//! crate (crates.io, an independent nom parser) where it knows the sentence, to the
//! same values. Expected values are the inputs rounded to the written decimals:
//! the tolerance is half a unit of the last decimal (plus f32 resolution for the
//! oracle, which stores most fields as f32).

use crate::common::{close, sentence};
use nmea::ParseResult;
use nmea0183::sentence::{
    Gga, GgaQuality, Gns, Gst, Hdt, Mode, Pashr, Prdid, Rmc, Rot, Ths, Vbw, Vhw, Vtg, Zda,
};
use nmea0183::{Decimals, Sentence, Talker, UtcDate, UtcTime};

const D: Decimals =
    Decimals { heading: 2, attitude: 2, sigma: 3, rate: 1, minutes: 5, speed: 2, height: 2, time: 2 };

fn talker() -> Talker {
    Talker::new("IN").expect("talker")
}

fn write(s: &Sentence) -> String {
    let mut out = String::new();
    if let Err(e) = s.encode(talker(), &D, &mut out) {
        panic!("{s:?}: {e}");
    }
    assert!(out.ends_with("\r\n") && out.len() <= 82, "{out:?}");
    out
}

fn oracle(line: &str) -> ParseResult {
    match nmea::parse_str(line.trim_end()) {
        Ok(r) => r,
        Err(e) => panic!("oracle refused {line:?}: {e:?}"),
    }
}

/// Seconds of day of a chrono time via its `HH:MM:SS[.f]` display (no chrono dependency).
fn oracle_seconds(t: impl std::fmt::Display) -> f64 {
    let s = t.to_string();
    let parts: Vec<f64> = s.split(':').map(|p| p.parse().unwrap_or(f64::NAN)).collect();
    parts[0] * 3600.0 + parts[1] * 60.0 + parts[2]
}

fn f32c(a: Option<f32>, b: Option<f64>, tol: f64) -> bool {
    close(a.map(f64::from), b, tol + b.map_or(0.0, |b| b.abs() * 1e-6))
}

/// Positions covering the quadrants, the equator and date line, and rounding carries.
const POSITIONS: [(f64, f64); 6] = [
    (59.918_540_123, 10.508_950_456),
    (-33.925_000_001, -151.204_166_666),
    (0.0, 0.0),
    (-0.000_000_1, 179.999_999_999),
    (89.999_999, -179.5),
    (48.117_3, 11.516_666_667),
];

/// Half a unit of the last minute decimal, in degrees.
const POS_TOL: f64 = 0.5e-5 / 60.0 + 1e-12;

#[test]
fn gga_and_gns_both_parsers() {
    for (i, &(lat, lon)) in POSITIONS.iter().enumerate() {
        let time = Some(UtcTime::from_hms(23, 59, 59.0 + i as f64 * 0.1234 % 0.99));
        let g = Gga {
            time,
            lat_deg: Some(lat),
            lon_deg: Some(lon),
            quality: Some([GgaQuality::Autonomous, GgaQuality::RtkFixed, GgaQuality::Estimated][i % 3]),
            satellites: Some(i as u32 * 3),
            hdop: Some(0.9),
            altitude_m: Some(-12.345 + i as f64 * 100.0),
            geoid_separation_m: Some(18.5),
            dgps_age_s: None,
            dgps_station: None,
        };
        let line = write(&Sentence::Gga(g));
        let Sentence::Gga(back) = sentence(line.trim_end()) else { panic!("{line}") };
        assert!(close(back.lat_deg, g.lat_deg, POS_TOL) && close(back.lon_deg, g.lon_deg, POS_TOL), "{line}");
        assert!(close(back.altitude_m, g.altitude_m, 0.005 + 1e-9), "{line}");
        assert_eq!((back.quality, back.satellites, back.dgps_age_s), (g.quality, g.satellites, None));
        let secs = |t: Option<UtcTime>| t.map(|t| t.seconds_of_day());
        assert!(close(secs(back.time), secs(g.time), 0.005 + 1e-9), "{line}");
        let ParseResult::GGA(o) = oracle(&line) else { panic!("oracle: not GGA") };
        assert!(close(o.latitude, back.lat_deg, 1e-12) && close(o.longitude, back.lon_deg, 1e-12), "{line}");
        assert!(
            f32c(o.altitude, back.altitude_m, 0.0) && f32c(o.geoid_separation, back.geoid_separation_m, 0.0)
        );
        assert_eq!(o.fix_satellites, back.satellites);
        let want_fix = match g.quality {
            Some(GgaQuality::Autonomous) => nmea::sentences::FixType::Gps,
            Some(GgaQuality::RtkFixed) => nmea::sentences::FixType::Rtk,
            _ => nmea::sentences::FixType::Estimated,
        };
        assert_eq!(o.fix_type, Some(want_fix), "{line}");
        assert!(close(o.fix_time.map(oracle_seconds), secs(back.time), 1e-9), "{line}");

        let n = Gns {
            time,
            lat_deg: Some(lat),
            lon_deg: Some(lon),
            modes: [Some(Mode::Differential), Some(Mode::Autonomous), None, None, None, None, None, None],
            satellites: Some(14),
            hdop: Some(0.7),
            altitude_m: Some(25.63),
            geoid_separation_m: Some(-11.24),
            dgps_age_s: Some(1.5),
            dgps_station: Some(123),
            nav_status: Some(b'S'),
        };
        let line = write(&Sentence::Gns(n));
        let Sentence::Gns(back) = sentence(line.trim_end()) else { panic!("{line}") };
        assert_eq!(
            (back.modes, back.satellites, back.dgps_station, back.nav_status),
            (n.modes, n.satellites, Some(123), Some(b'S'))
        );
        assert!(
            close(back.lat_deg, n.lat_deg, POS_TOL) && close(back.geoid_separation_m, Some(-11.24), 1e-9)
        );
        let ParseResult::GNS(o) = oracle(&line) else { panic!("oracle: not GNS") };
        assert!(close(o.lat, back.lat_deg, 1e-12) && close(o.lon, back.lon_deg, 1e-12), "{line}");
        assert!(f32c(o.alt, back.altitude_m, 0.0) && f32c(o.geoid_separation, back.geoid_separation_m, 0.0));
        assert_eq!(u32::from(o.nsattelites), 14);
    }
}

#[test]
fn rmc_vtg_both_parsers() {
    for (i, &(lat, lon)) in POSITIONS.iter().enumerate() {
        let (sog, cog) = (i as f64 * 4.321, [0.0, 359.996, 87.654, 180.0, 12.0, 270.005][i]);
        let r = Rmc {
            time: Some(UtcTime::from_hms(12, 0, i as f64)),
            valid: Some(i % 2 == 0),
            lat_deg: Some(lat),
            lon_deg: Some(lon),
            sog_kn: Some(sog),
            cog_deg: Some(cog),
            date: UtcDate::new(2026, 12, 19),
            magnetic_variation_deg: Some(-3.1),
            mode: Some(Mode::Autonomous),
            nav_status: None,
        };
        let line = write(&Sentence::Rmc(r));
        let Sentence::Rmc(back) = sentence(line.trim_end()) else { panic!("{line}") };
        assert!(close(back.sog_kn, Some(sog), 0.005 + 1e-9), "{line}");
        // 359.996 rounds to 360.00, written as 0.00 (a bearing is in [0, 360)).
        let want_cog = if (cog * 100.0).round() >= 36_000.0 { 0.0 } else { cog };
        assert!(close(back.cog_deg, Some(want_cog), 0.005 + 1e-9), "{line}");
        assert_eq!(
            (back.valid, back.date, back.mode, back.magnetic_variation_deg),
            (r.valid, r.date, r.mode, Some(-3.1))
        );
        let ParseResult::RMC(o) = oracle(&line) else { panic!("oracle: not RMC") };
        assert!(close(o.lat, back.lat_deg, 1e-12) && close(o.lon, back.lon_deg, 1e-12), "{line}");
        assert!(
            f32c(o.speed_over_ground, back.sog_kn, 0.0) && f32c(o.true_course, back.cog_deg, 0.0),
            "{line}"
        );
        assert_eq!(o.fix_date.map(|d| d.to_string()).as_deref(), Some("2026-12-19"));
        assert_eq!(
            o.status_of_fix == nmea::sentences::rmc::RmcStatusOfFix::Autonomous,
            r.valid == Some(true),
            "{line}"
        );

        let v = Vtg {
            cog_true_deg: Some(cog),
            cog_magnetic_deg: None,
            sog_kn: Some(sog),
            sog_kmh: Some(sog * 1.852),
            mode: Some(Mode::Differential),
        };
        let line = write(&Sentence::Vtg(v));
        let Sentence::Vtg(back) = sentence(line.trim_end()) else { panic!("{line}") };
        assert!(
            close(back.sog_kmh, v.sog_kmh, 0.005 + 1e-9)
                && close(back.cog_true_deg, Some(want_cog), 0.005 + 1e-9)
        );
        assert_eq!((back.cog_magnetic_deg, back.mode), (None, v.mode));
        let ParseResult::VTG(o) = oracle(&line) else { panic!("oracle: not VTG") };
        assert!(
            f32c(o.true_course, back.cog_true_deg, 0.0) && f32c(o.speed_over_ground, back.sog_kn, 0.0),
            "{line}"
        );
    }
}

#[test]
fn gst_zda_vhw_vbw() {
    let g = Gst {
        time: Some(UtcTime::from_hms(17, 28, 14.0)),
        rms_m: Some(0.006),
        semi_major_m: Some(0.023),
        semi_minor_m: Some(0.02),
        orientation_deg: Some(273.6),
        sigma_lat_m: Some(1.2345),
        sigma_lon_m: Some(0.9876),
        sigma_alt_m: None,
    };
    let line = write(&Sentence::Gst(g));
    let Sentence::Gst(back) = sentence(line.trim_end()) else { panic!("{line}") };
    assert!(
        close(back.sigma_lat_m, Some(1.2345), 0.0005 + 1e-9)
            && close(back.sigma_lon_m, Some(0.9876), 0.0005 + 1e-9)
    );
    assert_eq!(back.sigma_alt_m, None);
    let ParseResult::GST(o) = oracle(&line) else { panic!("oracle: not GST") };
    assert!(
        f32c(o.lat_sd, back.sigma_lat_m, 0.0) && f32c(o.long_sd, back.sigma_lon_m, 0.0) && o.alt_sd.is_none(),
        "{line}"
    );

    let z = Zda {
        time: Some(UtcTime::from_hms(20, 15, 30.25)),
        date: UtcDate::new(2002, 7, 4),
        zone_hours: Some(-5),
        zone_minutes: Some(30),
    };
    let line = write(&Sentence::Zda(z));
    assert_eq!(sentence(line.trim_end()), Sentence::Zda(z), "{line}");
    let ParseResult::ZDA(o) = oracle(&line) else { panic!("oracle: not ZDA") };
    assert_eq!((o.day, o.month, o.year), (Some(4), Some(7), Some(2002)), "{line}");
    // The oracle gives the zone minutes the sign of the hours (−5 h −30 min); ours keeps
    // the field as written (30) with the sign in the hours: the same offset, −330 min.
    let oracle_offset =
        o.local_zone_hours.map(|h| i32::from(h) * 60 + o.local_zone_minutes.map_or(0, i32::from));
    assert_eq!(oracle_offset, Some(-330), "{line}");
    assert!(close(o.utc_time.map(oracle_seconds), Some(20.0 * 3600.0 + 15.0 * 60.0 + 30.25), 1e-9));

    let h = Vhw {
        heading_true_deg: Some(87.6),
        heading_magnetic_deg: None,
        speed_kn: Some(12.1),
        speed_kmh: Some(22.41),
    };
    let line = write(&Sentence::Vhw(h));
    assert_eq!(sentence(line.trim_end()), Sentence::Vhw(h), "{line}");
    let ParseResult::VHW(o) = oracle(&line) else { panic!("oracle: not VHW") };
    assert!(
        close(o.relative_speed_knots, Some(12.1), 1e-9) && close(o.heading_true, Some(87.6), 1e-9),
        "{line}"
    );

    // VBW: the oracle does not read it; ours only.
    let v = Vbw {
        water: nmea0183::sentence::SpeedPair {
            longitudinal_kn: Some(-1.25),
            transverse_kn: None,
            valid: Some(true),
        },
        ..Vbw::default()
    };
    let line = write(&Sentence::Vbw(v));
    assert_eq!(sentence(line.trim_end()), Sentence::Vbw(v), "{line}");
}

#[test]
fn heading_and_attitude_sentences() {
    for (h, rate, roll, pitch) in [
        (0.0, 0.0, 0.0, 0.0),
        (359.996, -123.45, -12.344, 3.456),
        (87.654, 35.25, 0.004, -0.004),
        (180.0, 1.0, 45.0, -89.99),
    ] {
        let want_h = if (h * 100.0_f64).round() >= 36_000.0 { 0.0 } else { h };
        let line = write(&Sentence::Hdt(Hdt { heading_deg: Some(h) }));
        let Sentence::Hdt(back) = sentence(line.trim_end()) else { panic!("{line}") };
        assert!(close(back.heading_deg, Some(want_h), 0.005 + 1e-9), "{line}");
        let ParseResult::HDT(o) = oracle(&line) else { panic!("oracle: not HDT") };
        assert!(f32c(o.heading, back.heading_deg, 0.0), "{line}");

        for mode in [Mode::Autonomous, Mode::Estimated, Mode::Invalid] {
            let t = Ths { heading_deg: Some(h), mode };
            let line = write(&Sentence::Ths(t));
            let Sentence::Ths(back) = sentence(line.trim_end()) else { panic!("{line}") };
            assert_eq!(back.mode, mode);
            assert!(close(back.heading_deg, Some(want_h), 0.005 + 1e-9), "{line}");
        }
        let line = write(&Sentence::Rot(Rot { rate_deg_per_min: Some(rate), valid: true }));
        let Sentence::Rot(back) = sentence(line.trim_end()) else { panic!("{line}") };
        assert!(back.valid && close(back.rate_deg_per_min, Some(rate), 0.05 + 1e-9), "{line}");

        let p = Pashr {
            time: Some(UtcTime::from_hms(1, 2, 3.456)),
            heading_deg: Some(h),
            roll_deg: Some(roll),
            pitch_deg: Some(pitch),
            heave_m: None,
            roll_sigma_deg: Some(0.01),
            pitch_sigma_deg: Some(0.01),
            heading_sigma_deg: Some(0.02),
            gnss_quality: Some(1),
            ins_status: Some(3),
        };
        let line = write(&Sentence::Pashr(p));
        let Sentence::Pashr(back) = sentence(line.trim_end()) else { panic!("{line}") };
        assert!(
            close(back.roll_deg, Some(roll), 0.005 + 1e-9)
                && close(back.pitch_deg, Some(pitch), 0.005 + 1e-9),
            "{line}"
        );
        assert!(close(back.heading_deg, Some(want_h), 0.005 + 1e-9));
        assert_eq!(
            (back.heave_m, back.gnss_quality, back.ins_status, back.time),
            (None, Some(1), Some(3), p.time)
        );
        let line = write(&Sentence::Prdid(Prdid {
            pitch_deg: Some(pitch),
            roll_deg: Some(roll),
            heading_deg: Some(h),
        }));
        let Sentence::Prdid(back) = sentence(line.trim_end()) else { panic!("{line}") };
        assert!(
            close(back.roll_deg, Some(roll), 0.005 + 1e-9)
                && close(back.pitch_deg, Some(pitch), 0.005 + 1e-9),
            "{line}"
        );
        assert!(!line.contains("-0.00"), "no negative zero: {line}");
    }
}

#[test]
fn absent_values_are_null_fields_not_zero() {
    let line = write(&Sentence::Gga(Gga::default()));
    assert_eq!(
        line,
        format!("$INGGA,,,,,,,,,,,,,,*{:02X}\r\n", nmea0183::frame::checksum(b"INGGA,,,,,,,,,,,,,,"))
    );
    assert_eq!(sentence(line.trim_end()), Sentence::Gga(Gga::default()));
    let line = write(&Sentence::Hdt(Hdt { heading_deg: Some(f64::NAN) }));
    assert!(line.starts_with("$INHDT,,T*"), "{line}");
}
