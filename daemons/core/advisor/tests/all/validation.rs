//! The predictor against the real filter (docs/advisor.md, "Validation against the
//! real filter": the evidence that the predicted σ can be trusted), short version for
//! the test suite: 3 seeds of the paper's case at a 20 Hz IMU (the paper's sea-trial
//! rate; 5× cheaper than 100 Hz), a 90° turn at 1°/s at t = 1 h predicted 60 s
//! before it, 3 h after. The large Monte Carlo is `cargo bench -p advisor --bench
//! monte_carlo` (docs/advisor.md).

#[path = "../common/mc.rs"]
mod mc;

use advisor::Candidate;

#[test]
fn predicted_sigma_matches_the_filter_sigma_after_a_90_degree_turn() {
    let (turn, lead, horizon, every) = (3600.0, 60.0, 3.0 * 3600.0, 60.0);
    let cand = Candidate { angle_deg: 90.0, rate_dps: 1.0, delay_s: lead };
    let runs: Vec<_> = (1..=3)
        .map(|seed| {
            let s = mc::scenario(seed, 20.0, 90.0, 1.0, turn, lead, horizon);
            mc::run_seed(&s, turn - lead, cand, horizon, every).expect("run")
        })
        .collect();
    let t0 = turn - lead;
    let (vs_filter, vs_error) = mc::ratios(&runs, t0, t0 + horizon);
    let worst = mc::worst_pointwise(&runs, t0, t0 + horizon);
    for k in 0..7 {
        eprintln!(
            "{:<8} RMS predicted/filter σ {:.3}  worst sample {:.3} at t = {}  predicted σ / RMS error {:.3}",
            mc::NAMES[k],
            vs_filter[k],
            worst[k].0,
            worst[k].1,
            vs_error[k]
        );
    }
    // Measured (3 seeds, this test): RMS ratios 1.000–1.018, worst sample 5.1 % (roll).
    // Bounds: the 10 % on every single sample, 5 % on the RMS over the horizon.
    for k in 0..7 {
        assert!(
            (vs_filter[k] - 1.0).abs() < 0.05,
            "{}: RMS predicted/filter σ = {:.3}",
            mc::NAMES[k],
            vs_filter[k]
        );
        assert!(
            worst[k].0 < 0.10,
            "{}: a sample differs by {:.3} at t = {}",
            mc::NAMES[k],
            worst[k].0,
            worst[k].1
        );
    }
}
