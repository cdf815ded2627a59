//! The paper's central contrast on a shortened case (5 h, turn at 1 h): a 90° turn
//! makes the horizontal gyro drifts observable, a 10° turn practically does not
//! (method.md "Results to reproduce"). One simulation per turn, default filter.

use paper::cases::{Case, main_case, maneuver_on};
use paper::harness::{RunResult, run_case};
use paper::metrics::{DRIFT_XY_ERR, DRIFT_XY_SIGMA, sigma_ratio, value_at};
use shared_types::units::HOUR;

/// The main case shortened to 5 h with the turn at 1 h (`angle` degrees at 1°/s).
fn short_case(angle: f64, ramp: f64) -> Case {
    let mut c = main_case(1).expect("embedded scenario parses");
    c.scenario.duration_s = 5.0 * HOUR;
    c.scenario.turns[0].start_s = HOUR;
    c.scenario.turns[0].angle_deg = angle;
    c.scenario.turns[0].ramp_s = ramp;
    c
}

fn run(c: &Case) -> RunResult {
    let mut r = run_case(&c.name, &c.scenario, &[maneuver_on()], 10.0, c.start_error_deg).expect("case runs");
    r.pop().expect("one variant")
}

#[test]
fn ninety_degree_turn_estimates_the_horizontal_drifts() {
    let c = short_case(90.0, 10.0);
    let r = run(&c);
    let (ts, te) = (c.turn_start(), c.turn_end());
    for (axis, (e, s)) in DRIFT_XY_ERR.into_iter().zip(DRIFT_XY_SIGMA).enumerate() {
        // Paper: the relative σ "drops sharply" after 90° (its Fig. 4 goes well
        // below 0.5); < 0.5 two hours after the turn is a loose reading of that
        // (later, the in-run Gauss–Markov part of the drift grows σ back towards
        // its stationary level; docs/paper-reproduction.md, 90° at 1°/s: 0.257 / 0.366
        // at t_e + 3 h for the 8 h case).
        let ratio = sigma_ratio(&r.samples, te + 2.0 * HOUR, ts, s);
        assert!(ratio < 0.5, "axis {axis}: σ ratio {ratio}");
        // Paper: 0.003–0.004 °/h after a 90° turn. One seed's error is one draw
        // (the Monte Carlo RMS is ≈ 0.005 °/h, docs/paper-reproduction.md), so the
        // level is asserted on the filter's σ — within 2× the paper's upper value,
        // < 0.008 °/h (the filter models the in-run drift as the simulator's
        // first-order Markov σ 0.003 °/h, τ = 2 h, plus a constant part; the Monte
        // Carlo σ at t_e + 2 h is 0.0043 °/h) — and the error within 3σ of it
        // (99.7 % for a consistent filter).
        let t = te + 2.0 * HOUR;
        let sigma = value_at(&r.samples, t, s);
        let err = value_at(&r.samples, t, e).abs();
        assert!(sigma < 0.008, "axis {axis}: drift σ {sigma} °/h at t_e + 2 h");
        assert!(err < 3.0 * sigma, "axis {axis}: drift error {err} °/h vs 3σ = {} at t_e + 2 h", 3.0 * sigma);
    }
}

#[test]
fn ten_degree_turn_practically_does_not_estimate_them() {
    let c = short_case(10.0, 5.0);
    let r = run(&c);
    let (ts, te) = (c.turn_start(), c.turn_end());
    for (axis, s) in DRIFT_XY_SIGMA.into_iter().enumerate() {
        // Paper: "a 10° turn practically does not estimate the drifts": σ stays
        // near its value before the turn (> 0.8 of it; 0.841 / 0.899 in the 8 h
        // case of docs/paper-reproduction.md with the Gauss–Markov model).
        let ratio = sigma_ratio(&r.samples, te + 3.0 * HOUR, ts, s);
        assert!(ratio > 0.8, "axis {axis}: σ ratio {ratio}");
    }
}
