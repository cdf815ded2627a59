//! Sentences → measurements: validity of fix qualities and modes, epoch assembly,
//! GST σ, repeated/backwards/stale UTC, and log speeds (V or a null field is no
//! measurement, never zero).

use crate::common::{line, sentence};
use nmea0183::gnss::{EpochAssembler, GnssEpoch, NoSpeed, is_reference, log_speed};
use nmea0183::{KNOT_MPS, Sentence};
use shared_types::messages::FixQuality;

fn feed(a: &mut EpochAssembler, bodies: &[&str], receipt: Option<f64>) -> Vec<GnssEpoch> {
    bodies.iter().flat_map(|b| a.push(&sentence(&line(b)), receipt)).collect()
}

fn gga(t: &str, q: u8) -> String {
    format!("GPGGA,{t},5955.00000,N,01030.00000,E,{q},10,0.9,10.00,M,20.00,M,,")
}

fn rmc(t: &str, status: char, mode: char) -> String {
    format!("GPRMC,{t},{status},5955.00000,N,01030.00000,E,10.00,90.00,191226,,,{mode}")
}

#[test]
fn fix_quality_to_validity() {
    // (GGA quality digit, expected validity) — the table of gnss.rs / docs/nmea.md.
    for (q, want) in [
        (0, FixQuality::None),
        (1, FixQuality::Autonomous),
        (2, FixQuality::Differential),
        (3, FixQuality::Autonomous),
        (4, FixQuality::RtkFixed),
        (5, FixQuality::RtkFloat),
        (6, FixQuality::DeadReckoning),
        (7, FixQuality::None),
        (8, FixQuality::None),
    ] {
        let mut a = EpochAssembler::new(0.5);
        let mut e = feed(&mut a, &[&gga("120000.00", q), &rmc("120000.00", 'A', 'A')], None);
        e.extend(a.finish());
        assert_eq!(e.len(), 1);
        assert_eq!(e[0].fix_quality(), want, "GGA quality {q}");
        assert_eq!(e[0].to_fix(0).is_some(), is_reference(want), "GGA quality {q}");
    }
    // DR from the RMC mode alone is not a reference; RMC status V overrides a GGA fix.
    let mut a = EpochAssembler::new(0.5);
    let e: Vec<_> =
        feed(&mut a, &[&rmc("120000.00", 'A', 'E')], None).into_iter().chain(a.finish()).collect();
    assert_eq!(e[0].fix_quality(), FixQuality::DeadReckoning);
    assert!(e[0].to_fix(0).is_none());
    let mut a = EpochAssembler::new(0.5);
    let e: Vec<_> = feed(&mut a, &[&gga("120000.00", 4), &rmc("120000.00", 'V', 'R')], None)
        .into_iter()
        .chain(a.finish())
        .collect();
    assert_eq!(e[0].fix_quality(), FixQuality::None);
    // GNS: the best constellation's mode.
    let mut a = EpochAssembler::new(0.5);
    let e: Vec<_> = feed(
        &mut a,
        &[
            "GNGNS,120000.00,5955.00000,N,01030.00000,E,NFD,10,0.9,10.0,20.0,,",
            "GNVTG,90.0,T,,M,10.0,N,18.52,K,D",
        ],
        None,
    )
    .into_iter()
    .chain(a.finish())
    .collect();
    assert_eq!(e[0].fix_quality(), FixQuality::RtkFloat);
}

#[test]
fn epoch_values_and_sigma() {
    let mut a = EpochAssembler::new(0.5);
    let bodies = [
        gga("120000.00", 2),
        rmc("120000.00", 'A', 'D'),
        "GPGST,120000.00,0.8,1.2,0.9,45.0,1.1,1.3,2.1".to_string(),
    ];
    let refs: Vec<&str> = bodies.iter().map(String::as_str).collect();
    let mut e = feed(&mut a, &refs, Some(100.2));
    assert!(e.is_empty(), "first epoch: pattern unknown, waits for the next time");
    e.extend(feed(&mut a, &[&gga("120001.00", 2)], Some(101.2)));
    assert_eq!(e.len(), 1);
    let fix = e[0].to_fix(123).expect("a reference");
    // 59°55' = 59.916666…°, 10°30' = 10.5°; h = 10 + 20 (geoid separation) m.
    assert!(
        (fix.lat.to_degrees() - (59.0 + 55.0 / 60.0)).abs() < 1e-9
            && (fix.lon.to_degrees() - 10.5).abs() < 1e-9
    );
    assert!((fix.h - 30.0).abs() < 1e-12);
    // 10 kn on course 090: v_E = 10 × 1852/3600 m/s, v_N = 0 (to rounding of cos 90°), v_U = 0.
    assert!((fix.v_n[0] - 10.0 * KNOT_MPS).abs() < 1e-12 && fix.v_n[1].abs() < 1e-12 && fix.v_n[2].is_nan());
    assert_eq!(fix.sigma_pos_n, [1.3, 1.1, 2.1], "GST σ_lon → E, σ_lat → N, σ_alt → U");
    assert_eq!(
        (fix.fix_quality(), fix.satellites, fix.header.sensor_time_ns),
        (Ok(FixQuality::Differential), 10, 123)
    );
    // 2026-12-19 is day 20 806 after 1970-01-01 (Python: date(2026,12,19) − date(1970,1,1)).
    assert_eq!(e[0].utc_s(), Some(20_806.0 * 86_400.0 + 43_200.0));
    // Once the pattern (GGA+RMC+GST) is known, an epoch is emitted as soon as complete.
    let e = feed(&mut a, &[&rmc("120001.00", 'A', 'D')], Some(101.3));
    assert!(e.is_empty());
    let e = feed(&mut a, &["GPGST,120001.00,0.8,1.2,0.9,45.0,1.1,1.3,2.1"], Some(101.4));
    assert_eq!(e.len(), 1, "complete without waiting for 12:00:02");
}

#[test]
fn repeated_backwards_and_stale_fixes() {
    let mut a = EpochAssembler::new(0.5);
    let mut n = 0;
    for (t, receipt) in [("120000.00", 0.1), ("120001.00", 1.1), ("120002.00", 2.1)] {
        n += feed(&mut a, &[&gga(t, 1), &rmc(t, 'A', 'A')], Some(receipt)).len();
    }
    // The first epoch is emitted when 12:00:01 starts, the next two as soon as they
    // have GGA and RMC (the pattern learnt from the first).
    assert_eq!(n, 3);
    // The receiver repeats 12:00:02 a second later: counted, not emitted.
    n += feed(&mut a, &[&gga("120002.00", 1), &rmc("120002.00", 'A', 'A')], Some(3.1)).len();
    assert_eq!(a.counters.repeated, 2, "both sentences of the repeated fix");
    // Backwards in time on the same day: dropped.
    n += feed(&mut a, &[&gga("115959.00", 1), &rmc("115959.00", 'A', 'A')], Some(3.2)).len();
    assert_eq!(a.counters.backwards, 1);
    // 12:00:03 arriving 1.5 s later than the usual 0.1 s lag: stale, still emitted.
    n += feed(&mut a, &[&gga("120003.00", 1), &rmc("120003.00", 'A', 'A')], Some(4.6)).len();
    assert_eq!(a.counters.stale, 1);
    assert_eq!(n, 4, "the repeated and the backwards epochs are not emitted, the stale one is");
}

#[test]
fn log_speeds_v_or_null_is_no_measurement() {
    let s = |b: &str| log_speed(&sentence(&line(b))).expect("a log sentence");
    let ok = s("VDVBW,12.50,-0.30,A,12.80,-0.50,A").expect("valid");
    assert!(
        (ok.v_long_mps - 12.5 * KNOT_MPS).abs() < 1e-12
            && (ok.v_trans_mps.expect("trans") + 0.3 * KNOT_MPS).abs() < 1e-12
    );
    assert!(ok.ground_speed_ignored);
    assert_eq!(s("VDVBW,12.50,-0.30,V,12.80,-0.50,A"), Err(NoSpeed::Invalid));
    assert_eq!(s("VDVBW,,-0.30,A,,,"), Err(NoSpeed::Missing));
    assert_eq!(s("VDVBW,12.50,-0.30,,,,"), Err(NoSpeed::Missing), "null status is not valid");
    let single = s("VDVBW,12.50,,A,,,V").expect("valid");
    assert_eq!(single.v_trans_mps, None, "null transverse = not measured, not 0");
    let m = single.to_message(5);
    assert!(m.v_trans.is_nan() && m.header.sensor_time_ns == 5);
    let vhw = s("VWVHW,,T,,M,,N,18.52,K").expect("km/h used when knots null");
    assert!((vhw.v_long_mps - 18.52 / 3.6).abs() < 1e-12);
    assert_eq!(s("VWVHW,,T,,M,,N,,K"), Err(NoSpeed::Missing));
    assert!(log_speed(&Sentence::Hdt(Default::default())).is_none());
}
