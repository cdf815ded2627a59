//! Every sentence kind read from a published or hand-written example; expected
//! values are the example's field text converted by hand (ddmm.mmm → degrees as
//! dd + mm.mmm/60, knots as given).

use crate::common::{close, decode, line, sentence};
use nmea0183::sentence::{GgaQuality, Mode};
use nmea0183::{Sentence, UtcDate, UtcTime};

fn hms(h: u32, m: u32, s: f64) -> Option<UtcTime> {
    Some(UtcTime::from_hms(h, m, s))
}

#[test]
fn gga_published_example() {
    // The classic GGA example (gpsd "NMEA 0183 revealed"): checksum 47 is theirs.
    let d = decode("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47");
    assert_eq!(d.talker.map(|t| t.0), Some(*b"GP"));
    let Sentence::Gga(g) = d.sentence else { panic!("not GGA") };
    assert_eq!(g.time, hms(12, 35, 19.0));
    assert!(close(g.lat_deg, Some(48.0 + 7.038 / 60.0), 1e-12));
    assert!(close(g.lon_deg, Some(11.0 + 31.0 / 60.0), 1e-12));
    assert_eq!((g.quality, g.satellites), (Some(GgaQuality::Autonomous), Some(8)));
    assert!(close(g.hdop, Some(0.9), 0.0) && close(g.altitude_m, Some(545.4), 0.0));
    assert!(close(g.geoid_separation_m, Some(46.9), 0.0));
    assert_eq!((g.dgps_age_s, g.dgps_station), (None, None));
    assert!(close(g.ellipsoidal_height_m(), Some(545.4 + 46.9), 1e-9));
}

#[test]
fn rmc_published_example() {
    // The classic RMC example (checksum 6A from the same source), NMEA 2.0 layout
    // (no mode field): 22.4 kn, course 84.4°, 23 March 1994, variation 3.1° W.
    let Sentence::Rmc(r) = sentence("$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A")
    else {
        panic!("not RMC")
    };
    assert_eq!((r.time, r.valid, r.date), (hms(12, 35, 19.0), Some(true), UtcDate::new(1994, 3, 23)));
    assert!(close(r.sog_kn, Some(22.4), 0.0) && close(r.cog_deg, Some(84.4), 0.0));
    assert!(close(r.magnetic_variation_deg, Some(-3.1), 0.0));
    assert_eq!((r.mode, r.nav_status), (None, None));
    // NMEA 4.1 layout with mode and navigational status; southern/western hemisphere.
    let Sentence::Rmc(r) = sentence(&line("GNRMC,001031.00,V,3355.5000,S,15112.2500,W,,,010125,,,N,V"))
    else {
        panic!("not RMC")
    };
    assert_eq!((r.valid, r.mode, r.nav_status), (Some(false), Some(Mode::NotValid), Some(b'V')));
    assert!(close(r.lat_deg, Some(-(33.0 + 55.5 / 60.0)), 1e-12));
    assert!(close(r.lon_deg, Some(-(151.0 + 12.25 / 60.0)), 1e-12));
    assert_eq!((r.sog_kn, r.cog_deg), (None, None));
}

#[test]
fn vtg_published_example_and_mode() {
    // Classic VTG example, checksum 48 from the same source.
    let Sentence::Vtg(v) = sentence("$GPVTG,054.7,T,034.4,M,005.5,N,010.2,K*48") else { panic!("not VTG") };
    assert!(close(v.cog_true_deg, Some(54.7), 0.0) && close(v.cog_magnetic_deg, Some(34.4), 0.0));
    assert!(close(v.sog_kn, Some(5.5), 0.0) && close(v.sog_kmh, Some(10.2), 0.0));
    // 5.5 kn × 1852/3600 = 2.829 444… m/s.
    assert!(close(v.sog_mps(), Some(5.5 * 1852.0 / 3600.0), 1e-12));
    let Sentence::Vtg(v) = sentence(&line("GPVTG,,T,,M,0.00,N,0.00,K,D")) else { panic!() };
    assert_eq!((v.cog_true_deg, v.mode), (None, Some(Mode::Differential)));
}

#[test]
fn gns_gst_zda() {
    let Sentence::Gns(g) =
        sentence(&line("GNGNS,014035.00,4332.69262,S,17235.48549,E,RRA,13,0.9,25.63,11.24,,"))
    else {
        panic!("not GNS")
    };
    assert_eq!(g.modes().collect::<Vec<_>>(), vec![Mode::Rtk, Mode::Rtk, Mode::Autonomous]);
    assert!(close(g.lat_deg, Some(-(43.0 + 32.69262 / 60.0)), 1e-12));
    assert!(close(g.lon_deg, Some(172.0 + 35.48549 / 60.0), 1e-12));
    assert_eq!(g.satellites, Some(13));
    assert!(close(g.altitude_m, Some(25.63), 0.0) && close(g.geoid_separation_m, Some(11.24), 0.0));

    let Sentence::Gst(s) = sentence(&line("GPGST,172814.0,0.006,0.023,0.020,273.6,0.023,0.020,0.031")) else {
        panic!("not GST")
    };
    assert_eq!(s.time, hms(17, 28, 14.0));
    assert!(close(s.sigma_lat_m, Some(0.023), 0.0) && close(s.sigma_lon_m, Some(0.020), 0.0));
    assert!(close(s.sigma_alt_m, Some(0.031), 0.0) && close(s.orientation_deg, Some(273.6), 0.0));

    let Sentence::Zda(z) = sentence(&line("GPZDA,201530.00,04,07,2002,-05,00")) else { panic!("not ZDA") };
    assert_eq!(
        (z.time, z.date, z.zone_hours, z.zone_minutes),
        (hms(20, 15, 30.0), UtcDate::new(2002, 7, 4), Some(-5), Some(0))
    );
}

#[test]
fn log_sentences() {
    // VBW, NMEA 3 layout (10 fields): 12.5 kn ahead, 0.3 kn to port, valid; ground
    // speeds valid; stern speeds null.
    let Sentence::Vbw(v) = sentence(&line("VDVBW,12.5,-0.3,A,12.8,-0.5,A,,V,,V")) else { panic!("not VBW") };
    assert!(close(v.water.longitudinal_kn, Some(12.5), 0.0) && close(v.water.transverse_kn, Some(-0.3), 0.0));
    assert_eq!((v.water.valid, v.ground.valid), (Some(true), Some(true)));
    assert_eq!(v.stern_water, Some((None, Some(false))));
    let Sentence::Vbw(v) = sentence(&line("VDVBW,,,V,,,V")) else { panic!("not VBW") };
    assert_eq!((v.water.longitudinal_kn, v.water.valid, v.stern_water), (None, Some(false), None));

    let Sentence::Vhw(v) = sentence(&line("VWVHW,,T,,M,5.5,N,10.2,K")) else { panic!("not VHW") };
    assert_eq!(v.heading_true_deg, None);
    assert!(close(v.speed_mps(), Some(5.5 * 1852.0 / 3600.0), 1e-12));
}

#[test]
fn output_sentences_read_back() {
    let Sentence::Hdt(h) = sentence(&line("HEHDT,274.07,T")) else { panic!() };
    assert!(close(h.heading_deg, Some(274.07), 0.0));
    let Sentence::Ths(t) = sentence(&line("INTHS,12.34,E")) else { panic!() };
    assert_eq!(t.mode, Mode::Estimated);
    assert!(close(t.heading_deg, Some(12.34), 0.0));
    let Sentence::Rot(r) = sentence(&line("INROT,-35.2,A")) else { panic!() };
    assert!(r.valid && close(r.rate_deg_per_min, Some(-35.2), 0.0));
    let Sentence::Pashr(p) = sentence(&line("PASHR,123519.250,274.07,T,+1.25,-0.50,,0.010,0.010,0.020,1,3"))
    else {
        panic!()
    };
    assert_eq!(p.time, hms(12, 35, 19.25));
    assert!(close(p.roll_deg, Some(1.25), 0.0) && close(p.pitch_deg, Some(-0.5), 0.0));
    assert_eq!((p.heave_m, p.gnss_quality, p.ins_status), (None, Some(1), Some(3)));
    let d = decode(&line("PRDID,-0.50,+1.25,274.07"));
    assert_eq!(d.talker, None, "proprietary: no talker");
    let Sentence::Prdid(p) = d.sentence else { panic!() };
    assert!(close(p.pitch_deg, Some(-0.5), 0.0) && close(p.roll_deg, Some(1.25), 0.0));
    assert!(close(p.heading_deg, Some(274.07), 0.0));
}

#[test]
fn talkers_are_not_interpreted() {
    for t in ["GP", "GN", "GL", "GA", "GB", "II", "IN", "HE", "VW"] {
        let d = decode(&line(&format!("{t}HDT,1.00,T")));
        assert_eq!(d.talker.map(|x| x.to_string()).as_deref(), Some(t));
        assert!(matches!(d.sentence, Sentence::Hdt(_)));
    }
}
