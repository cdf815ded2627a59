//! `[faults]` (tools/sim/README.md): parsed with unknown keys rejected, and a faulty run equals
//! the clean run of the same seed outside the fault (the random streams are
//! untouched), with the documented change inside it.

#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

use sim::{Scenario, VecSink, simulate};

const BASE: &str = "duration_s = 60.0\nturn = []\n[gnss]\navailable_until_s = 1.0e12\n";

fn run(text: &str) -> VecSink {
    let s = Scenario::from_toml_str(text).unwrap();
    let mut sink = VecSink::default();
    simulate(&s, &mut sink).unwrap();
    sink
}

#[test]
fn misspelt_fault_key_is_an_error_naming_it() {
    let e = Scenario::from_toml_str(&format!("{BASE}[[faults.log_stuck]]\nstart_s = 1.0\nend = 2.0\n"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("end"), "{e}");
    let e = Scenario::from_toml_str(&format!(
        "{BASE}[[faults.log_scale]]\nstart_s = 1.0\nend_s = 2.0\nscale = 0.0\n"
    ))
    .unwrap_err()
    .to_string();
    assert!(e.contains("faults.log_scale[0].scale"), "{e}");
}

#[test]
fn faults_change_only_their_interval() {
    let clean = run(BASE);
    let faulty = run(&format!(
        "{BASE}[[faults.gnss_jump]]\nstart_s = 20.0\nend_s = 30.0\noffset_en_m = [0.0, 100.0]\n\
         [[faults.log_stuck]]\nstart_s = 40.0\nend_s = 45.0\n[[faults.log_dropout]]\nstart_s = 50.0\nend_s = 55.0\n"
    ));
    assert_eq!(clean.imu, faulty.imu);
    assert_eq!(clean.gnss.len(), faulty.gnss.len());
    for (c, f) in clean.gnss.iter().zip(&faulty.gnss) {
        if (20.0..30.0).contains(&c.t_s) {
            // 100 m north: Δlat = 100 / (M + h) rad, M = 6 383 356 m at 59.9° N
            // (WGS-84 meridian radius a(1−e²)/(1−e² sin²φ)^1.5, computed
            // independently), so 8.9758e-4°; ± 0.1 % covers the heave (h ≤ 0.5 m)
            // and the ship's latitude change over the minute.
            let dlat = f.lat_deg - c.lat_deg;
            assert!((dlat / 8.9758e-4 - 1.0).abs() < 1e-3, "t {} Δlat {dlat}", c.t_s);
            assert_eq!(c.lon_deg, f.lon_deg);
        } else {
            assert_eq!(c, f);
        }
    }
    // Stuck: the reading at 39 s repeats through 44 s; dropout: no rows 50..55 s.
    let at = |rows: &VecSink, t: f64| rows.log.iter().find(|r| r.t_s == t).copied();
    let frozen = at(&faulty, 39.0).unwrap().v_long_mps;
    for t in 40..45 {
        assert_eq!(at(&faulty, f64::from(t)).unwrap().v_long_mps, frozen, "t {t}");
    }
    assert!((50..55).all(|t| at(&faulty, f64::from(t)).is_none()));
    assert_eq!(at(&faulty, 55.0), at(&clean, 55.0));
    assert_eq!(faulty.log.len(), clean.log.len() - 5);
}
