//! Scenario parsing, defaults and validation.

use std::path::PathBuf;

use sim::{Scenario, ScenarioError};

fn scenario_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

#[test]
fn every_scenario_file_parses_and_validates() {
    let mut n = 0;
    let entries = std::fs::read_dir(scenario_dir()).expect("scenarios/ exists");
    for e in entries {
        let p = e.expect("dir entry").path();
        if p.extension().and_then(|x| x.to_str()) != Some("toml") {
            continue;
        }
        if let Err(err) = Scenario::from_file(&p) {
            panic!("{}: {err}", p.display());
        }
        n += 1;
    }
    // The nine files the task asks for (a new file only raises the count).
    assert!(n >= 9, "found only {n} scenario files");
}

#[test]
fn named_scenarios_say_what_their_names_say() {
    let load = |f: &str| Scenario::from_file(&scenario_dir().join(f)).expect(f);
    let p = load("paper-90deg-1dps.toml");
    assert_eq!((p.turns.len(), p.turns[0].angle_deg, p.turns[0].rate_dps), (1, 90.0, 1.0));
    assert_eq!(load("paper-10deg-1dps.toml").turns[0].angle_deg, 10.0);
    assert_eq!(load("paper-180deg-1dps.toml").turns[0].angle_deg, 180.0);
    assert_eq!(load("paper-90deg-0p15dps.toml").turns[0].rate_dps, 0.15);
    assert!(load("paper-90deg-two-component.toml").log.two_component);
    let i = load("ideal-2h-90deg.toml");
    assert!(i.imu.ideal && i.current.sigma_mps == 0.0 && i.duration_s == 7200.0);
    let st = load("stationary-59.9N.toml");
    assert!(st.turns.is_empty() && st.motion.hold_position && st.start.lat_deg == 59.9);
    let b = load("bench-test.toml");
    assert_eq!((b.turns[0].rate_dps, b.imu.gyro_drift_dph), (0.1, [0.02, 0.035, -0.04]));
    let m = load("moored.toml");
    assert!(m.motion.hold_position && m.motion.speed_mps == 0.0 && m.start.lat_deg == 60.0);
}

#[test]
fn empty_file_is_the_papers_case() {
    let s = Scenario::from_toml_str("").expect("empty scenario");
    assert_eq!(s, Scenario::default());
    // Spot-check the paper's numbers (method.md "Simulation case").
    assert_eq!(s.motion.speed_mps, 10.0);
    assert_eq!(s.motion.heading_deg, 30.0);
    assert_eq!((s.motion.roll.amplitude_deg, s.motion.roll.period_s), (6.0, 6.0));
    assert_eq!(s.imu.gyro_drift_dph, [0.02, 0.01, -0.03]);
    assert_eq!(s.imu.accel_bias_mps2, [-0.001, 0.01, 0.001]);
    assert_eq!((s.current.sigma_mps, s.current.tau_s), (0.2, 7200.0));
    assert_eq!(s.motion.drift_angle_deg, 6.0);
    assert!(s.validate().is_ok());
}

#[test]
fn unknown_key_is_rejected_with_its_name() {
    let err = Scenario::from_toml_str("[motion]\nspeed_mps = 5.0\nsped_mps = 3.0\n").expect_err("typo");
    let msg = err.to_string();
    assert!(msg.contains("sped_mps"), "{msg}");
    let err = Scenario::from_toml_str("[[turn]]\nangel_deg = 5.0\n").expect_err("typo");
    assert!(err.to_string().contains("angel_deg"), "{err}");
}

#[test]
fn wrong_type_names_the_key() {
    let err = Scenario::from_toml_str("imu_rate_hz = \"fast\"\n").expect_err("type");
    assert!(err.to_string().contains("imu_rate_hz"), "{err}");
}

#[test]
fn validation_errors_name_the_key() {
    let cases = [
        ("imu_rate_hz = 100.0\ntruth_rate_hz = 3.0\n", "truth_rate_hz"),
        ("duration_s = -1.0\n", "duration_s"),
        ("[[turn]]\nangle_deg = 10.0\nrate_dps = 1.0\nramp_s = 20.0\n", "turn[0].ramp_s"),
        ("[[turn]]\nstart_s = 100.0\n[[turn]]\nstart_s = 150.0\n", "turn[1].start_s"),
        ("[[turn]]\nrate_dps = 0.0\n", "turn[0].rate_dps"),
        ("[motion]\nhold_position = true\n", "motion.speed_mps"),
        ("[motion]\npitch = { amplitude_deg = 50.0, period_s = 10.0 }\n", "motion.pitch.amplitude_deg"),
        ("[start]\nlat_deg = 89.0\n", "start.lat_deg"),
        ("[current]\ntau_s = 100.0\nknot_spacing_s = 60.0\n", "current.knot_spacing_s"),
        ("[imu]\ngyro_markov_sigma_dph = [0.1, -0.1, 0.0]\n", "imu.gyro_markov_sigma_dph"),
        ("[gnss]\noutages = [[100.0, 50.0]]\n", "gnss.outages[0]"),
        ("[log]\nrate_hz = 0.3\n", "log.rate_hz"),
    ];
    for (toml, key) in cases {
        match Scenario::from_toml_str(toml) {
            Err(e @ ScenarioError::Invalid { .. }) => {
                assert_eq!(e.key(), Some(key), "{toml}: {e}");
                assert!(e.to_string().contains(key));
            }
            other => panic!("{toml}: expected Invalid({key}), got {other:?}"),
        }
    }
}

#[test]
fn file_errors_name_the_file() {
    let dir = std::env::temp_dir().join(format!("sim-scenario-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp dir");
    let p = dir.join("bad.toml");
    std::fs::write(&p, "duration_s = 0.0\n").expect("write");
    let e = Scenario::from_file(&p).expect_err("invalid");
    assert!(e.to_string().contains("bad.toml") && e.to_string().contains("duration_s"), "{e}");
    let e = Scenario::from_file(&dir.join("missing.toml")).expect_err("missing");
    assert!(e.to_string().contains("missing.toml"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
