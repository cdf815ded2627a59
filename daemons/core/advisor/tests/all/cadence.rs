//! The coarse cadence against the filter's own 1 Hz cadence on the same plan:
//! every σ curve within 1 % (the brief's tolerance for the coarse step).

use crate::common;

use advisor::{Aiding, Cadence, Candidate, PredictorConfig, SigmaCurve, WindowState, predict};

fn max_rel(a: &SigmaCurve, b: &SigmaCurve) -> (f64, &'static str, f64) {
    assert_eq!(a.t_s, b.t_s, "same sample times");
    let mut worst = (0.0, "", 0.0);
    let mut upd = |name: &'static str, x: &[f64], y: &[f64]| {
        for ((xi, yi), t) in x.iter().zip(y).zip(&a.t_s) {
            let r = (xi / yi - 1.0).abs();
            if r > worst.0 {
                worst = (r, name, *t);
            }
        }
    };
    upd("heading", &a.heading, &b.heading);
    upd("pitch", &a.pitch, &b.pitch);
    upd("roll", &a.roll, &b.roll);
    for k in 0..2 {
        let d = |c: &SigmaCurve| c.drift_xy.iter().map(|v| v[k]).collect::<Vec<_>>();
        let bb = |c: &SigmaCurve| c.bias_xy.iter().map(|v| v[k]).collect::<Vec<_>>();
        upd(if k == 0 { "drift x" } else { "drift y" }, &d(a), &d(b));
        upd(if k == 0 { "bias x" } else { "bias y" }, &bb(a), &bb(b));
    }
    worst
}

#[test]
fn coarse_cadence_matches_the_filter_cadence() {
    let t0 = 7200.0;
    let p0 = common::paper_prior(t0);
    let nav = common::paper_nav(t0);
    let yaw = common::paper_yaw_rms();
    let fine = PredictorConfig { cadence: Cadence::Filter, yaw_rms_rad: yaw, ..PredictorConfig::default() };
    let coarse = PredictorConfig { yaw_rms_rad: yaw, ..PredictorConfig::default() };
    let cases = [
        (Aiding::Log, Candidate { angle_deg: 90.0, rate_dps: 1.0, delay_s: 0.0 }),
        (Aiding::Log, Candidate { angle_deg: -90.0, rate_dps: 0.15, delay_s: 600.0 }),
        (Aiding::Log, Candidate { angle_deg: 10.0, rate_dps: 1.0, delay_s: 0.0 }),
        (Aiding::Log, Candidate { angle_deg: 180.0, rate_dps: 1.0, delay_s: 0.0 }),
        (Aiding::Log, Candidate::STRAIGHT),
        (Aiding::Gnss, Candidate { angle_deg: 90.0, rate_dps: 1.0, delay_s: 0.0 }),
    ];
    for (aiding, c) in cases {
        let a = predict(&coarse, &p0, nav, aiding, WindowState::Closed, &c).expect("coarse");
        let b = predict(&fine, &p0, nav, aiding, WindowState::Closed, &c).expect("fine");
        let (r, what, t) = max_rel(&a, &b);
        eprintln!("{aiding:?} {}: max |coarse/fine − 1| = {r:.2e} ({what} at t = {t} s)", c.label());
        assert!(r < 0.01, "{aiding:?} {}: {what} differs by {r:.4} at t = {t}", c.label());
    }
}
