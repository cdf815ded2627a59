//! Sign conventions through the whole pipeline (sim → recording rows →
//! Navigator), on ideal data (no sensor errors, no current, no heave).
//!
//! Each test checks the sign twice, with independent references:
//! * against the **raw IMU data**, by the right-hand rule in the ship axes
//!   (x starboard, y bow, z up; conventions.rs): a clockwise (starboard) turn
//!   is a negative rotation about +z; a bow-up ship feels gravity's reaction
//!   with a positive component along +y; a starboard-down ship with a negative
//!   component along +x — physics, not the code under test;
//! * against the **navigator's output**, which must report the positive
//!   heading change / pitch / roll that the formats contract
//!   (docs/formats.md: "a starboard turn increases it", "bow up positive",
//!   "starboard side down positive") prescribes.

use e2e_tests::{
    ErrorMaxima, Streams, first_at_or_after, nav_errors, run_config, run_in_memory, simulate_in_memory,
};
use pipeline::MemorySink;
use shared_types::earth::OMEGA_E;
use sim::{Scenario, Turn, VecSink};

/// Ideal data, 10 Hz truth, no heave (height reference true, see
/// ideal_free_inertial.rs), `duration_s` long, with the given turns.
fn ideal(duration_s: f64, turns: Vec<Turn>) -> Scenario {
    let mut s = Scenario { duration_s, truth_rate_hz: 10.0, turns, ..Scenario::default() };
    s.imu.ideal = true;
    s.current.sigma_mps = 0.0;
    s.gnss.enabled = false;
    s.log.enabled = false;
    s.motion.heave.amplitude_m = 0.0;
    s
}

fn free_inertial(s: &Scenario, rec: &VecSink) -> MemorySink {
    let cfg = run_config(rec, s, "[output]\nnav_rate_hz = 10\n").expect("nav.toml");
    run_in_memory(cfg, rec, Streams::NONE).expect("run").1
}

/// The navigator's output row at the first time at or after `t`.
fn nav_at(out: &MemorySink, t: f64) -> recording::NavRow {
    first_at_or_after(&out.nav, t - 1e-6, |o| o.row.t_s).expect("output at t").row
}

#[test]
fn starboard_turn_raises_heading() {
    // 90° starboard turn at 1°/s starting at 60 s: ramp 10 s + hold 80 s + ramp 10 s,
    // over by 160 s (sim turns.rs). Heading compared 150 s apart, 10 whole periods of
    // the 15 s yaw harmonic, so the harmonic cancels and the change is exactly +90°.
    let s = ideal(
        300.0,
        vec![Turn { start_s: 60.0, angle_deg: 90.0, rate_dps: 1.0, ramp_s: 10.0, drift_angle_deg: None }],
    );
    let rec = simulate_in_memory(&s).expect("sim");

    // Raw data: Σ dθ_z over the turn ≈ −π/2 (clockwise about +z), plus the Earth
    // rate's vertical component Ω sinφ over the interval and roll/pitch cross-talk
    // (≪ 0.1 rad).
    let dtheta_z: f64 =
        rec.imu.iter().filter(|r| r.t_s > 50.0 && r.t_s <= 200.0).map(|r| r.dtheta_rad[2]).sum();
    let earth = OMEGA_E * s.start.lat_deg.to_radians().sin() * 150.0;
    assert!(
        (dtheta_z - (-std::f64::consts::FRAC_PI_2 + earth)).abs() < 0.05,
        "Σ dθ_z = {dtheta_z} rad over a starboard turn, expected ≈ −π/2 + {earth}"
    );

    let out = free_inertial(&s, &rec);
    let (a, b) = (nav_at(&out, 50.0), nav_at(&out, 200.0));
    let dk = b.heading_deg - a.heading_deg;
    // 1 arcsec = 2.8e-4° is the free-inertial accuracy on ideal data; 1e-3° margin.
    assert!(
        (dk - 90.0).abs() < 1e-3,
        "starboard turn: heading {} → {} (Δ {dk}°), expected +90°",
        a.heading_deg,
        b.heading_deg
    );
    // And mid-turn the heading rises monotonically through the 1°/s hold.
    let mid = [100.0, 110.0, 120.0].map(|t| nav_at(&out, t).heading_deg);
    assert!(mid[0] < mid[1] && mid[1] < mid[2], "heading during the hold: {mid:?}");
}

/// The truth row with the largest value of `f` in (1 s, `t_max`).
fn extreme(rec: &VecSink, t_max: f64, f: impl Fn(&recording::NavRow) -> f64) -> recording::NavRow {
    *rec.truth
        .iter()
        .filter(|r| r.t_s > 1.0 && r.t_s < t_max)
        .max_by(|a, b| f(a).total_cmp(&f(b)))
        .expect("truth rows")
}

/// Mean specific force along IMU axis `k` over ±`half` s around `t` [m/s²].
fn mean_specific_force(rec: &VecSink, t: f64, half: f64, k: usize) -> f64 {
    let rows: Vec<_> = rec.imu.iter().filter(|r| r.t_s > t - half && r.t_s <= t + half).collect();
    rows.iter().map(|r| r.dv_mps[k]).sum::<f64>() / (2.0 * half)
}

#[test]
fn bow_up_pitch_is_positive_and_starboard_down_roll_is_positive() {
    let s = ideal(60.0, Vec::new());
    let rec = simulate_in_memory(&s).expect("sim");
    let out = free_inertial(&s, &rec);
    let g = 9.82; // |f| at rest at 59.9°N is 9.819 m/s² (WGS-84 normal gravity); 0.5 % tolerance below.

    // Bow up: the instant of largest truth pitch (+2°, the amplitude). The bow axis y
    // then has an upward component sinψ, so f_y = +g sinψ (gravity's reaction is up).
    // Averaged over ±0.05 s (the pitch changes by < 0.01° in that time).
    let up = extreme(&rec, 30.0, |r| r.pitch_deg);
    assert!((up.pitch_deg - 2.0).abs() < 0.01, "scenario pitch amplitude 2°, truth max {}", up.pitch_deg);
    let f_y = mean_specific_force(&rec, up.t_s, 0.05, 1);
    let want = g * up.pitch_deg.to_radians().sin();
    assert!(f_y > 0.0 && (f_y - want).abs() < 0.1 * want, "bow up: f_y = {f_y} m/s², g sinψ = {want}");
    let n = nav_at(&out, up.t_s);
    assert!(
        n.pitch_deg > 1.99,
        "bow up: nav pitch {}° at t = {} (truth {})",
        n.pitch_deg,
        up.t_s,
        up.pitch_deg
    );

    // Starboard down: the instant of largest truth roll (+6°). The starboard axis x
    // then points down by θ, so f_x = −g sinθ. The yaw harmonic adds a lateral
    // acceleration ≤ V·ω_K·A_K = 10·(2π/15)·(1°) = 0.073 m/s² (< 10 % of g sin 6° = 1.03).
    let down = extreme(&rec, 30.0, |r| r.roll_deg);
    assert!((down.roll_deg - 6.0).abs() < 0.01, "scenario roll amplitude 6°, truth max {}", down.roll_deg);
    let f_x = mean_specific_force(&rec, down.t_s, 0.05, 0);
    let want = -g * down.roll_deg.to_radians().sin();
    assert!(
        f_x < 0.0 && (f_x - want).abs() < 0.1 * want.abs(),
        "starboard down: f_x = {f_x} m/s², −g sinθ = {want}"
    );
    let n = nav_at(&out, down.t_s);
    assert!(n.roll_deg > 5.99, "starboard down: nav roll {}° at t = {}", n.roll_deg, down.t_s);
}

#[test]
fn mounted_imu_still_gives_the_ship_attitude() {
    // IMU turned 90° in yaw on its base and mis-levelled by 0.5° / −0.3°; the
    // navigator is told the same mounting in [imu] (nav_toml_text writes the
    // scenario's). The ship attitude it reports must then match the truth to the
    // ideal-data accuracy (1 arcsec, ideal_free_inertial.rs) over 10 min with a turn.
    let turn = Turn { start_s: 120.0, angle_deg: 90.0, rate_dps: 1.0, ramp_s: 10.0, drift_angle_deg: None };
    let mut s = ideal(600.0, vec![turn]);
    s.mounting.yaw_deg = 90.0;
    s.mounting.pitch_deg = 0.5;
    s.mounting.roll_deg = -0.3;
    let rec = simulate_in_memory(&s).expect("sim");
    let out = free_inertial(&s, &rec);
    let m = ErrorMaxima::of(&nav_errors(&out.nav, &rec.truth).expect("errors"));
    println!("mounted IMU: {m}");
    assert!(m.attitude_arcsec() < 1.0, "mounted IMU, same mounting in [imu]: {m}");
    assert!(m.horizontal_velocity_mps < 1e-3, "mounted IMU: {m}");

    // The mounting must matter (so the test above could fail): the same data
    // navigated as if unmounted give a wrong attitude.
    let mut cfg = run_config(&rec, &s, "").expect("nav.toml");
    cfg.imu.mounting_yaw_deg = 0.0;
    cfg.imu.mounting_pitch_deg = 0.0;
    cfg.imu.mounting_roll_deg = 0.0;
    cfg.output.nav_rate_hz = 10.0;
    let (_, wrong) = run_in_memory(cfg, &rec, Streams::NONE).expect("run");
    let w = ErrorMaxima::of(&nav_errors(&wrong.nav, &rec.truth).expect("errors"));
    // Yawed 90°, the IMU's x axis is the ship's bow: the 6° roll would be sensed as pitch.
    assert!(w.attitude_rad.to_degrees() > 1.0, "ignoring the mounting: {w}");
}
