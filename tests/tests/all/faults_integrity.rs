//! GNSS and log faults (docs/faults.md): each injected fault is
//! detected, with the detection delay and the position/heading disturbance before
//! detection asserted against bounds derived from the tests' thresholds and the
//! filter's noise model; the clean paper case raises no integrity event.
//!
//! Numbers used in the bounds (defaults): GNSS per-fix σ 2 m / 0.05 m/s (the sim
//! writes them in the rows), the jump threshold NIS 50 on 3 dof, 3 consecutive
//! rejections to untrust; log R σ 0.1 m/s, CUSUM κ = 1, h = 20, stuck count 30.
//! In a converged filter the predicted covariance of the measured quantity is at
//! most R (P_v ≲ (0.05 m/s)², P_p ≲ (2 m)²), so S ≤ 2R — the factor 2 used below.

#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

use e2e_tests::{Streams, nav_errors, run_config, run_in_memory, simulate_in_memory};
use pipeline::{Event, MemorySink, NavMode};
use sim::faults::{GnssJump, GnssRamp, Interval, LogBias, LogNoise};
use sim::{NavSchedule, Scenario};

const FAULT_S: f64 = 1500.0;
const LOG_FAULT_S: f64 = 1500.0;

struct Run {
    out: MemorySink,
    /// (t, horizontal error [m], heading error [deg], position σ DRMS [m], heading σ [deg]).
    errors: Vec<(f64, f64, f64, f64, f64)>,
}

fn run(s: &Scenario) -> Run {
    let rec = simulate_in_memory(s).unwrap();
    let cfg = run_config(&rec, s, "").unwrap();
    let (_, out) = run_in_memory(cfg, &rec, Streams::ALL).unwrap();
    let errors = nav_errors(&out.nav, &rec.truth)
        .unwrap()
        .iter()
        .zip(&out.nav)
        .map(|(e, o)| {
            (
                e.t_s,
                e.east_m.hypot(e.north_m),
                e.heading_rad.to_degrees(),
                o.position_sigma_m,
                o.heading_sigma_deg,
            )
        })
        .collect();
    Run { out, errors }
}

impl Run {
    fn first(&self, kind: &str) -> Option<&Event> {
        self.out.events.iter().find(|e| e.kind == kind)
    }
    fn count(&self, kind: &str) -> usize {
        self.out.events.iter().filter(|e| e.kind == kind).count()
    }
    fn at(&self, t: f64) -> (f64, f64, f64, f64, f64) {
        *self.errors.iter().find(|e| e.0 >= t).unwrap()
    }
    /// Largest horizontal error and heading change from `t0` over [t0, t1].
    fn disturbance(&self, t0: f64, t1: f64) -> (f64, f64) {
        let h0 = self.at(t0).2;
        self.errors
            .iter()
            .filter(|e| e.0 >= t0 && e.0 <= t1)
            .fold((0.0, 0.0), |(p, h), e| (f64::max(p, e.1), f64::max(h, (e.2 - h0).abs())))
    }
}

/// Automatic mode, GNSS all along, no turn.
fn gnss_case(seed: u64, duration_s: f64) -> Scenario {
    let mut s = Scenario { seed, duration_s, nav_schedule: NavSchedule::Automatic, ..Scenario::default() };
    s.gnss.available_until_s = Some(1e12);
    s.turns = vec![];
    s
}

/// Automatic mode, GNSS for 0.3 h then the log alone, no turn.
fn log_case(seed: u64) -> Scenario {
    let mut s = gnss_case(seed, LOG_FAULT_S + 700.0);
    s.gnss.available_until_s = Some(1080.0);
    s
}

#[test]
fn gnss_jump_of_100_m_is_rejected_at_once_and_does_not_move_the_solution() {
    let mut s = gnss_case(1, FAULT_S + 260.0);
    s.faults.gnss_jump =
        vec![GnssJump { start_s: FAULT_S, end_s: FAULT_S + 100.0, offset_en_m: [0.0, 100.0] }];
    let r = run(&s);
    // NIS of a 100 m offset ≈ 100²/S ≥ 100²/(2·2²) = 1250 ≫ 50: the first faulty fix.
    let j = r.first("gnss_jump").unwrap();
    assert_eq!(j.t_s, FAULT_S, "{j:?}");
    let u = r.first("gnss_untrusted").unwrap();
    assert_eq!(u.t_s, FAULT_S + 2.0, "third consecutive rejection: {u:?}");
    // No faulty fix reached the filter: the solution stays within its own 3σ.
    for e in r.errors.iter().filter(|e| e.0 >= FAULT_S && e.0 < FAULT_S + 100.0) {
        assert!(e.1 <= 3.0 * e.3, "t {} error {} m vs 3σ {} m", e.0, e.1, 3.0 * e.3);
    }
    // Back to GNSS after the jump ends + gnss_recover_s (120 s) of consistent fixes.
    let t = r.first("gnss_trusted").unwrap().t_s;
    assert!((t - (FAULT_S + 100.0 + 120.0)).abs() <= 1.0, "trusted again at {t}");
    println!("jump: rejected at {} s, untrusted at {} s, trusted at {t} s", j.t_s, u.t_s);
}

/// What a consistent spoofing ramp did to one run.
struct RampOutcome {
    run: Run,
    /// The `gnss_untrusted` event.
    untrusted: Event,
    /// Seconds from the ramp's start to it.
    delay: f64,
    /// Largest horizontal error [m] and heading change [deg] while the ramp lasts.
    pos: f64,
    hdg: f64,
}

/// A consistent spoofer (position ½at², velocity at) from `FAULT_S` for `ramp_s`
/// seconds. The velocity offset reaches the jump threshold when (aτ)²/S_v = 50:
/// τ* = √(50 · 2 · 0.05²)/a (S_v ≤ 2 R_v), untrusted two fixes later (+1 s for the
/// noise of one fix); a windowed detection can only be earlier. Before τ* at most
/// the fixes up to τ* were used, so the solution is pulled by less than the offset
/// at τ*, ½ a τ*² (plus its own 3σ). Both bounds are asserted here.
fn consistent_ramp(seed: u64, a: f64, ramp_s: f64) -> RampOutcome {
    let tau_star = (50.0f64 * 2.0 * 0.05 * 0.05).sqrt() / a;
    let mut s = gnss_case(seed, FAULT_S + ramp_s + 10.0);
    s.faults.gnss_ramp = vec![GnssRamp {
        start_s: FAULT_S,
        end_s: FAULT_S + ramp_s,
        accel_mps2: a,
        azimuth_deg: 0.0,
        velocity: true,
    }];
    let run = run(&s);
    let untrusted = run.first("gnss_untrusted").unwrap().clone();
    let delay = untrusted.t_s - FAULT_S;
    assert!(
        delay <= tau_star + 3.0,
        "a {a}, seed {seed}: untrusted after {delay} s (bound {} s): {untrusted:?}",
        tau_star + 3.0
    );
    let (pos, hdg) = run.disturbance(FAULT_S, FAULT_S + ramp_s);
    let bound = 0.5 * a * tau_star * tau_star + 3.0 * run.at(FAULT_S).3;
    assert!(pos <= bound, "a {a}, seed {seed}: pulled {pos} m (bound {bound} m)");
    RampOutcome { run, untrusted, delay, pos, hdg }
}

/// The example, a = 0.1 m/s²: τ* = 5 s, untrusted by 8 s, pulled by less
/// than 1.25 m + 3σ (`consistent_ramp`).
#[test]
fn spoofing_ramp_is_untrusted_within_seconds_before_it_pulls_the_solution() {
    for seed in [1, 2] {
        let RampOutcome { run: r, delay, pos, hdg, .. } = consistent_ramp(seed, 0.1, 100.0);
        // Heading: the few accepted fixes carry ≤ 0.4 m/s of velocity error for ≤ 4 s,
        // far below the heading information of a turn: ≤ 10 % of the filter's heading σ.
        let hs = r.at(FAULT_S).4;
        assert!(hdg <= 0.1 * hs, "seed {seed}: heading moved {hdg}° (σ {hs}°)");
        println!(
            "ramp seed {seed}: untrusted after {delay} s, max error {pos:.2} m, heading change {hdg:.5}° (σ {hs:.3}°)"
        );
    }
}

/// A slow consistent spoofer, a = 0.01 m/s² (ten times slower than the issue's
/// example): the jump test would fire at τ* = 50 s, when the position offset is
/// ½ a τ*² = 12.5 m (`consistent_ramp` asserts τ* + 3 s and 12.5 m + 3σ).
/// Measured: the windowed test fires first, at 22 s, which is what it is for: each
/// fix passes the single-epoch gate, the sum over 30 fixes does not.
#[test]
fn slow_spoofing_ramp_is_untrusted_before_it_pulls_the_solution_by_the_offset_at_the_jump_threshold() {
    for seed in [1, 2] {
        let RampOutcome { untrusted: u, delay, pos, hdg, .. } = consistent_ramp(seed, 0.01, 140.0);
        assert!(u.detail.contains("window"), "seed {seed}: expected the windowed test first: {u:?}");
        println!(
            "slow ramp seed {seed}: untrusted after {delay} s ({}), max error {pos:.2} m, heading change {hdg:.5}°",
            u.detail
        );
    }
}

/// Position-only ramp (the velocity stays true): NIS ≈ (½aτ²)²/S_p reaches 50 at
/// ½ a τ*² = √(50 · 2 · 2²) = 20 m, τ* = 20 s; fixes just under the threshold pass,
/// so three consecutive rejections may take a few fixes more (+5 s). The pull is
/// bounded by the offset at τ*, 20 m (the GNSS velocity holds the solution: measured
/// far less).
#[test]
fn position_only_ramp_is_untrusted_before_the_offset_exceeds_20_m() {
    let a = 0.1;
    let offset_star = (50.0f64 * 2.0 * 4.0).sqrt();
    let tau_star = (2.0 * offset_star / a).sqrt();
    for seed in [1, 2] {
        let mut s = gnss_case(seed, FAULT_S + 120.0);
        s.faults.gnss_ramp = vec![GnssRamp {
            start_s: FAULT_S,
            end_s: FAULT_S + 100.0,
            accel_mps2: a,
            azimuth_deg: 0.0,
            velocity: false,
        }];
        let r = run(&s);
        let delay = r.first("gnss_untrusted").unwrap().t_s - FAULT_S;
        assert!(
            delay <= tau_star + 5.0,
            "seed {seed}: untrusted after {delay} s (bound {} s)",
            tau_star + 5.0
        );
        let (pos, hdg) = r.disturbance(FAULT_S, FAULT_S + 100.0);
        assert!(pos <= offset_star, "seed {seed}: pulled {pos} m (bound {offset_star} m)");
        println!(
            "position ramp seed {seed}: untrusted after {delay} s, max error {pos:.2} m, heading change {hdg:.5}°"
        );
    }
}

#[test]
fn repeated_fixes_are_rejected_and_reported() {
    let mut s = gnss_case(1, FAULT_S + 200.0);
    s.faults.gnss_repeat = vec![Interval { start_s: FAULT_S, end_s: FAULT_S + 10.0 }];
    let r = run(&s);
    // A repeat carries the previous fix's time, so it is queued with that fix and
    // handed over at its IMU sample (FAULT_S − 1 s): three repeats there, the third
    // untrusts GNSS (the later ones are counted, not logged).
    let stale: Vec<f64> = r.out.events.iter().filter(|e| e.kind == "gnss_stale").map(|e| e.t_s).collect();
    assert_eq!(stale, [FAULT_S - 1.0; 3], "{:?}", r.out.events);
    let u = r.first("gnss_untrusted").unwrap();
    assert_eq!((u.t_s, u.detail.as_str()), (FAULT_S - 1.0, "stale count=3"));
    let m = r.out.events.iter().find(|e| e.kind == "mode_changed" && e.t_s > 1000.0).unwrap();
    assert!(m.detail.contains("GnssUntrusted"), "{m:?}");
    let t = r.first("gnss_trusted").unwrap().t_s;
    assert!((t - (FAULT_S + 10.0 + 120.0)).abs() <= 1.0, "trusted again at {t}");
}

/// A frozen log: the reading at the fault start repeats; the 30th identical reading
/// in a row (the first frozen sample is the second of the run) isolates it, 28 s
/// after the start. With GNSS gone the system says it is free inertial.
#[test]
fn frozen_log_is_isolated_and_the_system_says_free_inertial() {
    for seed in [1, 3] {
        let mut s = log_case(seed);
        s.faults.log_stuck = vec![Interval { start_s: LOG_FAULT_S, end_s: LOG_FAULT_S + 300.0 }];
        let r = run(&s);
        let iso = r.first("log_isolated").unwrap();
        assert_eq!(iso.t_s, LOG_FAULT_S + 28.0, "seed {seed}: {iso:?}");
        assert!(iso.detail.contains("Stuck"), "{iso:?}");
        assert_eq!(r.first("free_inertial").unwrap().t_s, iso.t_s);
        let row = r.out.nav.iter().find(|o| o.row.t_s >= iso.t_s + 1.0).unwrap();
        assert_eq!(row.mode, NavMode::FreeInertial);
        // Before detection the frozen reading differs from the truth by the log noise
        // only (constant speed): the disturbance is the log-aided one, within 3σ.
        let (pos, _) = r.disturbance(LOG_FAULT_S, iso.t_s);
        let sigma = r.at(iso.t_s).3;
        assert!(pos <= 3.0 * sigma, "seed {seed}: error {pos} m vs 3σ {}", 3.0 * sigma);
        println!(
            "stuck seed {seed}: isolated after {} s, error {pos:.1} m (σ {sigma:.1} m)",
            iso.t_s - LOG_FAULT_S
        );
    }
}

#[test]
fn log_dropout_is_reported_and_free_inertial_until_it_returns() {
    let mut s = log_case(1);
    s.faults.log_dropout = vec![Interval { start_s: LOG_FAULT_S, end_s: LOG_FAULT_S + 300.0 }];
    let r = run(&s);
    // Last sample at start − 1 s, lost once log_timeout_s (5 s) has passed.
    let lost = r.first("log_lost").unwrap();
    assert!((lost.t_s - (LOG_FAULT_S - 1.0 + 5.0)).abs() <= 0.1, "{lost:?}");
    assert_eq!(r.first("free_inertial").unwrap().t_s, lost.t_s);
    assert_eq!(r.first("log_regained").unwrap().t_s, LOG_FAULT_S + 300.0);
    assert_eq!(r.count("log_isolated"), 0);
}

/// Noise raised from 0.05 to 0.3 m/s: NIS ≈ 0.3²/(0.1² + P) ≈ 8 a sample against
/// a window threshold of χ²₆₀(1 − 1e-8)/60 = 2.4 a sample: the 60-sample window
/// crosses it after about 60 · 2.4/8 ≈ 18 samples (the clean samples in the window
/// contribute ≈ 0.3 each). Bound: 30 s.
#[test]
fn noisy_log_is_isolated_by_the_windowed_test() {
    let mut s = log_case(1);
    s.faults.log_noise = vec![LogNoise { start_s: LOG_FAULT_S, end_s: LOG_FAULT_S + 300.0, sigma_mps: 0.3 }];
    let r = run(&s);
    let iso = r.first("log_isolated").unwrap();
    let delay = iso.t_s - LOG_FAULT_S;
    assert!(delay > 0.0 && delay <= 30.0, "{iso:?}");
    println!("noise: isolated after {delay} s ({})", iso.detail);
}

/// A 0.3 m/s bias step (the same as a 3 % scale step at 10 m/s): z = ν/√S ≈ 0.3/0.1
/// = 3 (less as the current absorbs it), CUSUM with κ = 1, h = 20 alarms after
/// about h/(z − κ) = 10 samples. Bound 20 s. Position disturbance before detection:
/// the log-aided solution follows at most all of the bias, 0.3 m/s × 20 s = 6 m,
/// which is within its own 3σ (≈ 45 m at 0.4 h): asserted as consistency.
#[test]
fn log_bias_step_is_isolated_by_the_cusum() {
    for seed in [1, 2] {
        let mut s = log_case(seed);
        s.faults.log_bias = vec![LogBias { start_s: LOG_FAULT_S, end_s: LOG_FAULT_S + 300.0, bias_mps: 0.3 }];
        let r = run(&s);
        let iso = r.first("log_isolated").unwrap();
        let delay = iso.t_s - LOG_FAULT_S;
        assert!(delay > 0.0 && delay <= 20.0, "seed {seed}: {iso:?}");
        let e0 = r.at(LOG_FAULT_S).1;
        let (pos, _) = r.disturbance(LOG_FAULT_S, iso.t_s);
        let sigma = r.at(iso.t_s).3;
        assert!(pos <= 3.0 * sigma, "seed {seed}: error {pos} m vs 3σ {} m", 3.0 * sigma);
        println!(
            "bias seed {seed}: isolated after {delay} s ({}), error growth {:.2} m",
            iso.detail,
            pos - e0
        );
    }
}

/// The paper's case (8 h, trial schedule, a 90° turn at 2 h): no integrity event.
#[test]
fn clean_paper_case_raises_no_integrity_event() {
    let s = Scenario::default();
    let r = run(&s);
    for kind in pipeline::outputs::INTEGRITY_EVENT_KINDS {
        assert_eq!(
            r.count(kind),
            0,
            "{kind}: {:?}",
            r.out.events.iter().filter(|e| e.kind == kind).collect::<Vec<_>>()
        );
    }
}
