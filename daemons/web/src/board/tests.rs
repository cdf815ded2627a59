use super::*;
use shared_types::messages::Header;

const S: i64 = 1_000_000_000;

fn at(s: f64) -> Now {
    Now { mono_ns: (s * 1e9) as i64, wall_ms: 1_766_000_000_000 + (s * 1e3) as i64 }
}

fn nav(t_s: f64) -> NavState {
    let mut n = NavState {
        heading: 30.0_f64.to_radians(),
        pitch: 1.5_f64.to_radians(),
        roll: -2.25_f64.to_radians(),
        lat: 60.5_f64.to_radians(),
        lon: (-5.25_f64).to_radians(),
        h: 0.0,
        v_n: [3.0, 4.0, 0.0],
        sigma_heading: 0.05_f64.to_radians(),
        sigma_level_n: [0.01_f64.to_radians(), 0.01_f64.to_radians()],
        sigma_pos_n: [3.0, 4.0, 1.0],
        attitude_rates: [0.1_f64.to_radians(), 0.0, 0.0],
        ..NavState::default()
    };
    n.header.sensor_time_ns = (t_s * 1e9) as i64;
    n.header.flags = NavState::VALID_MASK;
    n.set_mode(NavMode::Navigating);
    n.set_aiding(AidingMode::Observation);
    n
}

fn health(name: &str, pid: u32) -> Health {
    let mut h = Health::new(name).expect("name fits");
    h.pid = pid;
    h.input_rate_hz = 100.0;
    h.output_rate_hz = f64::NAN;
    h
}

fn board() -> Board {
    Board::new(3.0, 1.0, at(0.0))
}

#[test]
fn the_solution_in_bridge_units() {
    let mut b = board();
    b.on_nav(&nav(12.5), at(1.0));
    let mut log = LogSpeed { v_long: 5.0, v_trans: f64::NAN, header: Header::default() };
    log.header.sensor_time_ns = 12 * S;
    b.on_log(&log);
    let s = b.snapshot(at(1.25));
    let n = s.nav.expect("a solution");
    // Degrees from radians round trip to 1e-12; the page shows these numbers.
    let close = |a: Option<f64>, e: f64, tol: f64| a.is_some_and(|a| (a - e).abs() < tol);
    assert!(
        close(n.heading_deg, 30.0, 1e-12)
            && close(n.pitch_deg, 1.5, 1e-12)
            && close(n.roll_deg, -2.25, 1e-12)
    );
    assert!(close(n.lat_deg, 60.5, 1e-12) && close(n.lon_deg, -5.25, 1e-12));
    // 0.1 °/s = 6 °/min.
    assert!(close(n.rot_deg_min, 6.0, 1e-9));
    // |v| = 5 m/s (3-4-5) = 5 · 3600/1852 kn; course atan2(E, N) = atan2(3, 4) = 36.87°.
    assert!(close(n.sog_kn, 5.0 * 3600.0 / 1852.0, 1e-12));
    assert!(close(n.cog_deg, 3.0_f64.atan2(4.0).to_degrees(), 1e-12));
    assert!(close(n.stw_kn, 5.0 * 3600.0 / 1852.0, 1e-12), "the log's speed through the water");
    // Horizontal σ = hypot(3, 4) = 5 m; equal level σ rotate to equal pitch/roll σ.
    assert!(close(n.sigma_pos_m, 5.0, 1e-12));
    assert!(close(n.sigma_pitch_deg, 0.01, 1e-12) && close(n.sigma_roll_deg, 0.01, 1e-12));
    assert!(close(Some(n.t_s), 12.5, 1e-12) && close(Some(n.age_s), 0.25, 1e-9));
    assert_eq!(n.mode, "observation");
    assert!(n.valid.heading && n.valid.attitude && n.valid.position && n.valid.velocity);
    assert!(
        s.alarms.iter().all(|a| a.severity != Severity::Alarm || a.id.starts_with("lost:")),
        "{:?}",
        s.alarms
    );
}

#[test]
fn the_json_has_null_for_unknown_values() -> Result<(), serde_json::Error> {
    let mut b = board();
    let mut n = nav(1.0);
    n.sigma_heading = f64::NAN;
    n.v_n = [f64::NAN; 3];
    b.on_nav(&n, at(1.0));
    let v = serde_json::to_value(b.snapshot(at(1.0)))?;
    assert!(
        v["nav"]["sigma_heading_deg"].is_null()
            && v["nav"]["sog_kn"].is_null()
            && v["nav"]["cog_deg"].is_null()
    );
    assert_eq!(v["nav"]["heading_deg"].as_f64(), Some(30.0_f64.to_radians().to_degrees()));
    assert_eq!(v["daemons"].as_array().map(Vec::len), Some(6), "the six expected daemons, reported or not");
    assert_eq!(v["daemons"][0]["state"], "not running");
    // Bit-exact through JSON (serde_json float_roundtrip): the e2e test compares the
    // page's data-value with the NavState it came from.
    let text = serde_json::to_string(&b.snapshot(at(1.0)))?;
    let back: serde_json::Value = serde_json::from_str(&text)?;
    assert_eq!(back["nav"]["roll_deg"].as_f64(), Some((-2.25_f64).to_radians().to_degrees()));
    Ok(())
}

#[test]
fn a_silent_daemon_turns_stale_and_raises_a_sensor_lost_alarm() {
    let mut b = board();
    b.on_health(&health("sinsd-gnss", 10), at(1.0));
    let state = |b: &mut Board, t: f64| {
        let s = b.snapshot(at(t));
        let d = s.daemons.iter().find(|d| d.name == "sinsd-gnss").expect("row").clone();
        (d.state, s.alarms.iter().any(|a| a.id == "lost:sinsd-gnss" && a.severity == Severity::Alarm))
    };
    // Reports come at 1 Hz; stale after 3 s of silence (the board's stale_after_s).
    assert_eq!(state(&mut b, 3.9), ("ok", false));
    assert_eq!(state(&mut b, 4.1), ("stale", true));
    let s = b.snapshot(at(4.2));
    assert!(s.events.iter().any(|e| e.severity == Severity::Alarm && e.text.contains("sinsd-gnss lost")));
    // It reports again: ok, and the alarm's clearing is an event.
    b.on_health(&health("sinsd-gnss", 10), at(5.0));
    assert_eq!(state(&mut b, 5.1), ("ok", false));
    let s = b.snapshot(at(5.2));
    assert!(s.events.iter().any(|e| e.text.starts_with("cleared: sinsd-gnss lost")), "{:?}", s.events);
}

#[test]
fn flags_and_restarts() {
    let mut b = board();
    let mut h = health("sinsd-integrator", 7);
    h.header.flags = Health::INPUT_STALE;
    b.on_health(&h, at(1.0));
    let s = b.snapshot(at(1.0));
    let d = s.daemons.iter().find(|d| d.name == "sinsd-integrator").expect("row");
    assert_eq!(d.state, "input stale");
    assert!(s.alarms.iter().any(|a| a.id == "stale:sinsd-integrator" && a.severity == Severity::Warning));
    b.on_health(&health("sinsd-integrator", 8), at(2.0));
    let s = b.snapshot(at(2.0));
    let d = s.daemons.iter().find(|d| d.name == "sinsd-integrator").expect("row");
    assert_eq!((d.state, d.restarts, d.pid), ("ok", 1, Some(8)));
    assert!(s.events.iter().any(|e| e.text.contains("sinsd-integrator restarted (pid 8")));
    // A daemon not of the six is listed after them.
    b.on_health(&health("sinsd-nmea-out", 9), at(2.0));
    assert_eq!(b.snapshot(at(2.0)).daemons.last().map(|d| d.name.as_str()), Some("sinsd-nmea-out"));
    let mut h = health("sinsd-log", 11);
    h.header.flags = Health::STOPPING;
    b.on_health(&h, at(2.0));
    let s = b.snapshot(at(2.0));
    assert_eq!(s.daemons.iter().find(|d| d.name == "sinsd-log").map(|d| d.state), Some("stopped"));
}

#[test]
fn invalid_heading_is_an_alarm_but_aligning_a_caution() {
    let mut b = board();
    let mut n = nav(1.0);
    n.header.flags = NavState::ATTITUDE_VALID | NavState::VELOCITY_VALID | NavState::POSITION_VALID;
    b.on_nav(&n, at(1.0));
    let s = b.snapshot(at(1.0));
    assert!(s.alarms.iter().any(|a| a.id == "heading-invalid" && a.severity == Severity::Alarm));
    assert_eq!(s.alarms[0].severity, Severity::Alarm, "most severe first");
    n.set_mode(NavMode::Aligning);
    n.header.flags = 0;
    b.on_nav(&n, at(1.1));
    let s = b.snapshot(at(1.1));
    assert!(!s.alarms.iter().any(|a| a.id == "heading-invalid"));
    assert!(s.alarms.iter().any(|a| a.id == "aligning" && a.severity == Severity::Caution));
    assert!(s.events.iter().any(|e| e.text == "mode: observation → aligning"));
    // Large σ: degraded (1.5° > the 1° limit).
    let mut n = nav(2.0);
    n.sigma_heading = 1.5_f64.to_radians();
    b.on_nav(&n, at(2.0));
    assert!(
        b.snapshot(at(2.0))
            .alarms
            .iter()
            .any(|a| a.id == "heading-degraded" && a.severity == Severity::Warning)
    );
    // No NavState for 3 s: the solution is lost.
    assert!(b.snapshot(at(5.5)).alarms.iter().any(|a| a.id == "nav-lost" && a.severity == Severity::Alarm));
}

#[test]
fn one_history_point_per_second_for_one_hour() {
    let mut b = board();
    // 100 Hz for 3700 s of sensor time: 3700 points made, the last 3600 kept.
    for k in 0..370_000 {
        b.on_nav(&nav(k as f64 * 0.01), at(1.0));
    }
    let h = b.history();
    assert_eq!(b.snapshot(at(1.0)).history_seq, 3700);
    assert_eq!(h.len(), 3600);
    assert!((h[0].t - 100.0).abs() < 1e-9 && (h[3599].t - 3699.0).abs() < 1e-9, "{} {}", h[0].t, h[3599].t);
    assert!(h.iter().all(|p| p.sigma_deg[0].is_some_and(|s| (s - 0.05).abs() < 1e-12)));
    // A replay that starts again at t = 0 starts a new hour.
    b.on_nav(&nav(0.0), at(2.0));
    assert_eq!(b.history().len(), 1);
}

#[test]
fn turns_gates_and_advice() {
    let mut b = board();
    let mut m = ManeuverState::default();
    m.header.sensor_time_ns = 300 * S;
    m.header.flags = ManeuverState::TURNING;
    m.set_event(TurnEventKind::Started);
    m.set_sense(TurnSense::Starboard);
    m.turns_detected = 1;
    b.on_maneuver(&m, at(1.0));
    let mut e = Estimates { x: [0.0; 17], sigma: [1e-7; 17], ..Estimates::default() };
    b.on_estimates(&e, at(1.0));
    e.gate_rejected_log = 2;
    b.on_estimates(&e, at(2.0));
    let mut a =
        Advice { best_angle: 90.0_f64.to_radians(), best_rate: 1.0_f64.to_radians(), ..Advice::default() };
    a.candidates = 21;
    a.best_delay_ns = 120 * S;
    a.heading_sigma_rms_best = 0.1_f64.to_radians();
    a.heading_sigma_rms_straight = 0.3_f64.to_radians();
    a.header.sensor_time_ns = 250 * S;
    a.window_end_ns = 400 * S;
    a.header.flags = Advice::WINDOW_OPEN;
    b.on_advice(&a);
    b.on_nav(&nav(310.0), at(2.0));
    let s = b.snapshot(at(2.0));
    assert!(s.maneuver.turning && s.maneuver.sense == "starboard" && s.maneuver.turns == 1);
    // The window ends at 400 s; the newest solution is at 310 s: 90 s left.
    assert_eq!(s.maneuver.window_open, Some(true));
    assert!(s.maneuver.window_remaining_s.is_some_and(|r| (r - 90.0).abs() < 1e-9));
    assert!(s.events.iter().any(|e| e.text == "turn to starboard started"));
    assert!(s.events.iter().any(|e| e.text == "log speed rejected by the gate (2 so far)"));
    let advice = s.advice.expect("advice");
    assert_eq!(advice.text, "turn 90° to starboard at 1.00°/s in 2 min: heading 1σ 0.100° instead of 0.300°");
    // ROT σ: drift σ 1e-7 rad/s on every axis projects to 1e-7 rad/s on the vertical
    // (identity attitude: the vertical is the z axis), = 1e-7 · 180/π · 60 °/min.
    let mut n = nav(311.0);
    n.set_attitude_b_n(&shared_types::UnitQuaternion::identity());
    b.on_nav(&n, at(2.1));
    let r = b.snapshot(at(2.1)).nav.and_then(|n| n.sigma_rot_deg_min).expect("rot sigma");
    assert!((r - 1e-7_f64.to_degrees() * 60.0).abs() < 1e-15, "{r}");
}

#[test]
fn the_event_list_keeps_the_last_fifty() {
    let mut b = board();
    for k in 0..60 {
        b.on_health(&health("sinsd-imu", 100 + k), at(1.0));
    }
    let s = b.snapshot(at(1.0));
    assert_eq!(s.events.len(), EVENTS_KEPT);
    assert!(s.events.last().is_some_and(|e| e.text.contains("pid 159")));
}

#[test]
fn the_mode_word_of_each_aiding() {
    // The page's badge words (docs/daemons.md): the aiding while navigating.
    let mut n = nav(1.0);
    for (aiding, word) in [
        (AidingMode::Observation, "observation"),
        (AidingMode::Autonomous, "autonomous"),
        (AidingMode::Moored, "moored"),
        (AidingMode::None, "no aiding"),
    ] {
        n.set_aiding(aiding);
        assert_eq!(mode_name(&n), word, "{aiding:?}");
    }
    n.set_mode(NavMode::Aligning);
    assert_eq!(mode_name(&n), "aligning");
}
