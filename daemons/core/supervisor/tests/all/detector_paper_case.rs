//! The turn detector on the paper's simulated ship (method.md "Simulation case").

#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

use crate::common::{Ship, Turn, ramp_in_crossing};
use shared_types::units::{DEG, DEG_PER_S};
use supervisor::{DetectorConfig, TurnDetector, TurnDirection, TurnEvent, gain_at};

fn run(ship: &Ship, hz: f64, t_end: f64) -> (Vec<TurnEvent>, Vec<(f64, f64)>) {
    let mut det = TurnDetector::new(DetectorConfig::default()).unwrap();
    let mut events = Vec::new();
    let mut smoothed = Vec::new();
    let n = (t_end * hz).round() as u64;
    for i in 0..=n {
        let t = i as f64 / hz;
        if let Some(e) = det.update(t, ship.measured_heading_rate(t)).unwrap() {
            events.push(e);
        }
        smoothed.push((t, det.smoothed_rate()));
    }
    (events, smoothed)
}

#[test]
fn stays_quiet_through_two_hours_of_yaw_pitch_and_roll() {
    // 2 h at 100 Hz of 1°/15 s yaw, 2°/12 s pitch, 6°/6 s roll (with their coupling
    // through eq. 1, a tilted mounting and the paper's drifts). Expected steady-state
    // amplitude of the smoothed K̇: A ω |W(jω)| for the yaw, 4.018e-5 °/s (analytic),
    // on top of the z drift −0.03 °/h, which reads as K̇ = +0.03 °/h = 8.33e-6 °/s
    // (DC gain 1); the x, y drifts leak in through the 6° roll and the mounting by
    // ≲ 0.02 °/h · sin 6° = 6e-7 °/s: tolerance 1e-6 °/s.
    let ship = Ship::paper();
    let (events, smoothed) = run(&ship, 100.0, 7200.0);
    assert!(events.is_empty(), "{events:?}");
    let omega = std::f64::consts::TAU / 15.0;
    let expected = 1.0 * DEG * omega * gain_at(5, 15.0, omega);
    let peak = smoothed.iter().filter(|(t, _)| *t > 1200.0).map(|(_, y)| y.abs()).fold(0.0, f64::max);
    let expected = expected + 0.03 * DEG / 3600.0;
    assert!((peak - expected).abs() < 1e-6 * DEG, "peak {} °/s vs {} °/s", peak / DEG, expected / DEG);
    let all = smoothed.iter().map(|(_, y)| y.abs()).fold(0.0, f64::max);
    assert!(all < 0.02 * DEG_PER_S, "start-up transient {} °/s", all / DEG);
}

#[test]
fn detects_a_slow_turn_at_the_erlang_delay() {
    // 90° at 0.15 °/s (600 s), 5 s ramps, at 1800 s, with the yaw etc. on top.
    // Expected detection: the continuous cascade response to the ramp-limited step
    // (common::ramp_in_crossing, Erlang CDF convolved numerically) reaching the
    // on-threshold, plus min_turn_duration; the yaw ripple (4e-5 °/s on a slope of
    // ≈ 2e-3 °/s²) may shift it by ≈ 0.02 s, so the tolerance is one sample + 0.05 s.
    let turn = Turn::of(1800.0, 90.0, 0.15, 5.0);
    let ship = Ship { turns: vec![turn], ..Ship::paper() };
    let cfg = DetectorConfig::default();
    let hz = 20.0;
    let (events, _) = run(&ship, hz, 3000.0);
    assert_eq!(events.len(), 2, "{events:?}");
    let expected = ramp_in_crossing(&turn, 5, 15.0, cfg.on_threshold()) + cfg.min_turn_duration_s;
    let TurnEvent::Started { detected_s, start_estimate_s, direction, .. } = events[0] else { panic!() };
    assert_eq!(direction, TurnDirection::Starboard);
    assert!((detected_s - expected).abs() < 1.0 / hz + 0.05, "detected {detected_s}, expected {expected}");
    // Erlang: P(5, x) = 1/3 at x = 3.806 → ≈ 57 s + half the ramp + 1 s.
    assert!((detected_s - 1800.0 - 60.6).abs() < 1.0, "{detected_s}");
    assert!((start_estimate_s - (turn.start_s + 2.5)).abs() < 1.0, "start estimate {start_estimate_s}");
    let TurnEvent::Ended { detected_s: end_det, end_estimate_s, .. } = events[1] else { panic!() };
    assert!(end_det > turn.end_s(), "end reported after the turn");
    // End estimate (rectangle model at half-peak): the middle of the ramp-out. The yaw
    // ripple left on stage 4 (2.6e-4 °/s) is 0.6 % of its ≈ 0.045 °/s there, moving the
    // estimate by ≈ 0.5 s: tolerance 1 s.
    assert!((end_estimate_s - (turn.end_s() - 2.5)).abs() < 1.0, "end estimate {end_estimate_s}");
}

#[test]
fn detects_a_ten_degree_turn_at_one_degree_per_second() {
    // 10° at 1 °/s with 2 s ramps (12 s long). It acts as an impulse of 10°: smoothed
    // peak ≈ 0.0130·10 = 0.130 °/s (> 0.05), at ≈ 4T = 60 s after the turn's middle.
    let turn = Turn::of(3000.0, 10.0, -1.0, 2.0);
    let ship = Ship { turns: vec![turn], ..Ship::paper() };
    let (events, smoothed) = run(&ship, 20.0, 3600.0);
    assert_eq!(events.len(), 2, "{events:?}");
    let TurnEvent::Started { direction, detected_s, .. } = events[0] else { panic!() };
    assert_eq!(direction, TurnDirection::Port);
    assert!(detected_s > turn.start_s && detected_s < turn.start_s + 60.0, "{detected_s}");
    let peak = smoothed.iter().map(|(_, y)| y.abs()).fold(0.0, f64::max) / DEG;
    assert!((peak - 0.130).abs() < 0.005, "peak {peak} °/s");
    let TurnEvent::Ended { detected_s: end_det, end_estimate_s, start_estimate_s, .. } = events[1] else {
        panic!()
    };
    assert!(end_det > turn.end_s());
    // A short turn is nearly an impulse, so the cascade cannot resolve its length:
    // the estimated interval must contain the turn (ramp middles 3001 s and 3011 s)
    // and lie within 10 s of it (observed: 2994.6 s – 3016.1 s).
    let (ramp_in_mid, ramp_out_mid) = (turn.start_s + 1.0, turn.end_s() - 1.0);
    assert!(start_estimate_s <= ramp_in_mid && start_estimate_s > ramp_in_mid - 10.0, "{start_estimate_s}");
    assert!(end_estimate_s >= ramp_out_mid && end_estimate_s < ramp_out_mid + 10.0, "{end_estimate_s}");
    assert!(end_estimate_s >= start_estimate_s);
}

#[test]
fn twenty_and_hundred_hertz_give_the_same_smoothed_rate() {
    // A ramp-limited turn with no yaw: K̇ is piecewise linear with breakpoints on the
    // 20 Hz grid, so the exact FOH discretization must give the same output at both
    // rates (to rounding; asserted 1e-9 rad/s) and the same events to one 20 Hz sample.
    let turn = Turn::of(100.0, 30.0, 0.5, 4.0);
    let ship = Ship {
        yaw: (0.0, 15.0),
        pitch: (0.0, 12.0),
        roll: (0.0, 6.0),
        drift_b: nalgebra::Vector3::zeros(),
        turns: vec![turn],
        ..Ship::paper()
    };
    let (e20, s20) = run(&ship, 20.0, 600.0);
    let (e100, s100) = run(&ship, 100.0, 600.0);
    let mut worst: f64 = 0.0;
    for (i, (t, y)) in s20.iter().enumerate() {
        let (t1, y1) = s100[i * 5];
        assert!((t - t1).abs() < 1e-9);
        worst = worst.max((y - y1).abs());
    }
    assert!(worst < 1e-9, "worst difference {worst} rad/s");
    assert_eq!(e20.len(), 2);
    assert_eq!(e100.len(), 2);
    for (a, b) in e20.iter().zip(&e100) {
        let (ta, tb) = match (a, b) {
            (TurnEvent::Started { detected_s: x, .. }, TurnEvent::Started { detected_s: y, .. })
            | (TurnEvent::Ended { detected_s: x, .. }, TurnEvent::Ended { detected_s: y, .. }) => (*x, *y),
            _ => panic!("{a:?} vs {b:?}"),
        };
        assert!((ta - tb).abs() <= 0.05 + 1e-9, "{ta} vs {tb}");
    }
}
