//! IMU faults handled by the integrator node (docs/faults-imu.md): bridged gaps,
//! gaps too long, NaN and saturated samples, time going backwards, a restarted
//! stream. None stops the run or puts a non-finite number into the state.
//!
//! Data: `scenarios/ideal-2h-90deg.toml` shortened to 200 s, no turn, heave 0,
//! ideal IMU at 100 Hz (the increments are the exact integrals of the motion, so a
//! faulty run differs from the clean one only by what the fault costs). Motion:
//! roll 6°/6 s, pitch 2°/12 s, yaw 1°/15 s. Each faulty run is compared with the
//! clean run of the same samples at the same time (the attitude difference), so
//! the numbers are the fault's alone.
//!
//! Expected attitude cost of bridging a gap of length T by the mean of the rates
//! either side (trapezoid rule, error T³/12·|ω̈|): roll dominates, |ω̈| ≤ A ω³ =
//! 0.1047 rad · (2π/6 s)³ = 0.120 rad/s³ ⇒ 8.0e-5 rad at T = 0.2 s; holding the
//! last rate would cost up to T²/2·Aω² = 2.3e-3 rad.

use nalgebra::{Quaternion, UnitQuaternion};
use pipeline::IntegratorNode;
use pipeline::config::RunConfig;
use pipeline::convert::imu_sample;
use recording::ImuRow;
use shared_types::messages::{ImuSample, NavMode, NavState};
use sim::Scenario;

const ALL_VALID: u32 =
    NavState::ATTITUDE_VALID | NavState::HEADING_VALID | NavState::VELOCITY_VALID | NavState::POSITION_VALID;

fn data() -> (Vec<ImuRow>, RunConfig) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/ideal-2h-90deg.toml");
    let mut s = Scenario::from_file(std::path::Path::new(path)).expect("scenario");
    s.duration_s = 200.0;
    s.turns.clear();
    s.motion.heave.amplitude_m = 0.0;
    s.truth_rate_hz = 1.0;
    let rec = e2e_tests::simulate_in_memory(&s).expect("simulate");
    let cfg = e2e_tests::run_config(&rec, &s, "").expect("nav.toml");
    (rec.imu, cfg)
}

/// The samples of `rows` as the navigator converts them.
fn samples(rows: &[ImuRow]) -> Vec<ImuSample> {
    let mut prev = None;
    rows.iter()
        .map(|r| {
            let s = imu_sample(r, prev);
            prev = Some(r.t_s);
            s
        })
        .collect()
}

/// Free-inertial node over `samples`: every result, in order.
fn run(cfg: &RunConfig, samples: &[ImuSample]) -> (IntegratorNode, Vec<Option<NavState>>) {
    let mut node = IntegratorNode::new(cfg, false, false, None);
    let out = samples.iter().map(|s| node.on_imu(s).ok()).collect();
    (node, out)
}

fn angle_between(a: &NavState, b: &NavState) -> f64 {
    let q = |n: &NavState| {
        let [w, x, y, z] = n.q_b_n;
        UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z))
    };
    q(a).angle_to(&q(b))
}

fn finite(n: &NavState) -> bool {
    [n.lat, n.lon, n.h, n.heading, n.pitch, n.roll]
        .iter()
        .chain(&n.v_n)
        .chain(&n.q_b_n)
        .all(|v| v.is_finite())
}

fn last(out: &[Option<NavState>]) -> NavState {
    out.iter().rev().find_map(|o| *o).expect("a state")
}

fn kinds(node: &mut IntegratorNode) -> Vec<&'static str> {
    node.take_events().iter().map(|e| e.kind).collect()
}

/// Index of the row at `t` [s] (100 Hz from 0).
fn at(t: f64) -> usize {
    (t * 100.0).round() as usize
}

#[test]
fn a_gap_of_0_2_s_is_bridged_by_the_mean_rates_and_stays_valid() {
    let (rows, cfg) = data();
    let clean = samples(&rows);
    let (_, reference) = run(&cfg, &clean);
    // 19 rows lost at 100.01..=100.19 s; the row at 100.20 s still holds only its
    // own 10 ms increment (a logger that dropped rows).
    let mut lost = rows.clone();
    lost.drain(at(100.01)..at(100.20));
    let (mut node, out) = run(&cfg, &samples(&lost));
    assert!(out.iter().all(|o| o.is_some_and(|n| n.header.flags == ALL_VALID && finite(&n))));
    assert_eq!(kinds(&mut node), ["imu_gap_bridged"]);
    let c = node.imu_faults();
    assert_eq!((c.gaps_bridged, c.samples_bridged), (1, 19));
    // Attitude cost just after the gap and at the end (free inertial: it persists).
    let after = out[at(100.01)].expect("state at 100.20 s");
    assert!((after.header.sensor_time_ns - 100_200_000_000).abs() <= 1);
    let d_after = angle_between(&after, &reference[at(100.20)].expect("reference"));
    let d_end = angle_between(&last(&out), &last(&reference));
    println!("bridged 0.2 s: attitude difference {d_after:.3e} rad after, {d_end:.3e} rad at the end");
    // Bound 8.0e-5 rad (module doc) with a factor 1.5 for the pitch and yaw terms.
    assert!(d_after < 1.2e-4 && d_end < 1.2e-4, "{d_after:e} {d_end:e}");
}

#[test]
fn a_gap_whose_increment_spans_it_is_integrated_from_that_increment() {
    let (rows, cfg) = data();
    let (_, reference) = run(&cfg, &samples(&rows));
    // The IMU sums the lost increments into the next one (its counters kept
    // running): the row at 100.20 s covers (100.00, 100.20].
    let mut merged = rows.clone();
    let (a, b) = (at(100.01), at(100.20));
    for r in &rows[a..b] {
        for k in 0..3 {
            merged[b].dtheta_rad[k] += r.dtheta_rad[k];
            merged[b].dv_mps[k] += r.dv_mps[k];
        }
    }
    merged.drain(a..b);
    let (mut node, out) = run(&cfg, &samples(&merged));
    assert_eq!(kinds(&mut node), ["imu_gap_bridged"]);
    assert!(out.iter().all(|o| o.is_some_and(|n| n.header.flags == ALL_VALID)));
    let d = angle_between(&out[a].expect("after"), &reference[b].expect("reference"));
    println!("spanning increment over 0.2 s: attitude difference {d:.3e} rad");
    // The exact total rotation is kept; what is lost is the non-commutativity of
    // the rotation inside the gap (coning ≈ ½|ω×ω̇|T³/6): < 8e-5 rad as above.
    assert!(d < 8e-5, "{d:e}");
}

#[test]
fn a_gap_too_long_invalidates_the_outputs_without_corrupting_the_state() {
    let (rows, cfg) = data();
    let (_, reference) = run(&cfg, &samples(&rows));
    // 0.5 s lost (limit 0.25 s): bridged by the mean (≤ max_dt/2) but the
    // outputs are invalid for the rest of the run.
    let mut lost = rows.clone();
    lost.drain(at(100.01)..at(100.50));
    let (mut node, out) = run(&cfg, &samples(&lost));
    assert_eq!(kinds(&mut node), ["imu_gap_too_long"]);
    assert!(out[..at(100.01)].iter().all(|o| o.is_some_and(|n| n.header.flags == ALL_VALID)));
    for n in out[at(100.01)..].iter().map(|o| o.expect("state")) {
        assert!(n.header.flags == 0 && n.mode() == Ok(NavMode::Aligning) && finite(&n));
        assert_eq!(n.header.reset_counter, 0, "bridged, not rebased");
    }
    let d = angle_between(&last(&out), &last(&reference));
    println!("0.5 s gap: attitude difference {d:.3e} rad");
    // T³/12·Aω³ = 1.25e-3 rad at T = 0.5 s.
    assert!(d < 1.9e-3, "{d:e}");
}

#[test]
fn a_gap_of_minutes_is_dead_reckoned_with_attitude_held() {
    let (rows, cfg) = data();
    let mut lost = rows.clone();
    lost.drain(at(100.01)..at(160.00));
    let (mut node, out) = run(&cfg, &samples(&lost));
    assert_eq!(kinds(&mut node), ["imu_gap_too_long"]);
    let before = out[at(100.00)].expect("before");
    let after = out[at(100.01)].expect("after");
    assert!(after.header.flags == 0 && after.mode() == Ok(NavMode::Aligning) && finite(&after));
    assert_eq!(after.header.reset_counter, 1);
    // Dead reckoning at 10 m/s for 60 s: 600 m along the track (±1 %).
    let r = shared_types::earth::radii(before.lat);
    let dn = (after.lat - before.lat) * r.meridian;
    let de = (after.lon - before.lon) * r.prime_vertical * before.lat.cos();
    assert!((dn.hypot(de) - 600.0).abs() < 6.0, "{} m", dn.hypot(de));
}

#[test]
fn a_nan_sample_is_a_fault_state_and_the_next_one_bridges_it() {
    let (rows, cfg) = data();
    let (_, reference) = run(&cfg, &samples(&rows));
    let mut bad = rows.clone();
    bad[at(100.0)].dv_mps[0] = f64::NAN;
    let (mut node, out) = run(&cfg, &samples(&bad));
    let f = out[at(100.0)].expect("a state at the NaN sample");
    assert!(f.header.flags == 0 && f.mode() == Ok(NavMode::Fault) && finite(&f));
    assert!((f.header.sensor_time_ns - 100_000_000_000).abs() <= 1, "stamped at the sample");
    // Valid again at the next sample (a one-sample gap, bridged).
    let n = out[at(100.01)].expect("next");
    assert!(n.header.flags == ALL_VALID && n.mode() == Ok(NavMode::Navigating));
    assert_eq!(kinds(&mut node), ["imu_sample_unusable", "imu_sample_unusable_end", "imu_gap_bridged"]);
    assert_eq!(node.imu_faults().unusable, 1);
    let d = angle_between(&last(&out), &last(&reference));
    println!("NaN sample: attitude difference {d:.3e} rad");
    // T = 0.01 s: T³/12·Aω³ = 1e-8 rad; 1e-6 leaves room for rounding.
    assert!(d < 1e-6, "{d:e}");
}

#[test]
fn saturated_samples_by_flag_or_range_are_faults() {
    let (rows, mut cfg) = data();
    cfg.imu.accel_range_mps2 = Some(50.0);
    let mut bad = samples(&rows);
    bad[at(50.0)].header.set(ImuSample::GYRO_SATURATED, true);
    // 60 m/s² on x over 10 ms: beyond the 50 m/s² range.
    bad[at(60.0)].delta_velocity_b[0] = 0.6;
    let (mut node, out) = run(&cfg, &bad);
    for t in [50.0, 60.0] {
        let f = out[at(t)].expect("state");
        assert!(f.header.flags == 0 && f.mode() == Ok(NavMode::Fault), "t = {t}");
    }
    assert_eq!(node.imu_faults().unusable, 2);
    assert_eq!(kinds(&mut node).iter().filter(|k| **k == "imu_sample_unusable").count(), 2);
    assert!(finite(&last(&out)) && last(&out).header.flags == ALL_VALID);
}

#[test]
fn a_sample_behind_is_dropped_and_the_run_goes_on() {
    let (rows, cfg) = data();
    let (_, reference) = run(&cfg, &samples(&rows));
    let mut bad = samples(&rows);
    // A duplicate of the 100.00 s sample after it.
    bad.insert(at(100.0) + 1, bad[at(100.0)]);
    let (mut node, out) = run(&cfg, &bad);
    assert!(out[at(100.0) + 1].is_none(), "dropped");
    assert_eq!(kinds(&mut node), ["imu_time_backwards"]);
    assert_eq!(node.imu_faults().behind, 1);
    assert!(out.iter().flatten().all(|n| n.header.flags == ALL_VALID));
    // The duplicate left no trace: the same bits as the clean run.
    assert_eq!(last(&out).q_b_n, last(&reference).q_b_n);
}

#[test]
fn a_restarted_stream_is_rebased_and_flagged() {
    let (rows, cfg) = data();
    let mut s = samples(&rows);
    // The IMU restarts at 100 s with its clock at 0: the later samples' times
    // drop by 100 s.
    let cut = at(100.0) + 1;
    for x in &mut s[cut..] {
        x.header.sensor_time_ns -= 100_000_000_000;
    }
    let (mut node, out) = run(&cfg, &s);
    assert!(out[cut].is_none(), "the first sample of the new time base is held back");
    let n = out[cut + 1].expect("restarted");
    assert!((n.header.sensor_time_ns - 20_000_000).abs() <= 1);
    assert!(n.header.flags == 0 && n.mode() == Ok(NavMode::Aligning) && n.header.reset_counter == 1);
    assert_eq!(kinds(&mut node), ["imu_time_backwards", "imu_stream_restart"]);
    // The state went on from where it was: one increment (10 ms) lost.
    let d = angle_between(&out[cut - 1].expect("before"), &n);
    assert!(d < 2e-3, "{d:e}");
    assert!(out[cut + 1..].iter().all(|o| o.is_some_and(|n| finite(&n) && n.header.flags == 0)));
}
