//! What the advisor's tests share: the paper's case as a decision point.

use advisor::{Aiding, Candidate, NavPoint, PredictorConfig, WindowState, predict_augmented};
use estimator::state::StateMatrix;
use estimator::{Estimator, EstimatorConfig};

/// The paper's simulation case (method.md "Simulation case", tools/sim defaults):
/// 59.9° N, 10 m/s, heading 30°.
pub fn paper_nav(t_s: f64) -> NavPoint {
    NavPoint {
        t_s,
        lat: 59.9f64.to_radians(),
        lon: 30.3f64.to_radians(),
        h: 0.0,
        speed_mps: 10.0,
        heading: 30f64.to_radians(),
    }
}

/// The paper's yaw oscillation, 1° amplitude (method.md "Simulation case"): RMS 1°/√2.
pub fn paper_yaw_rms() -> f64 {
    1f64.to_radians() / std::f64::consts::SQRT_2
}

/// The filter's covariance on the paper's schedule at `t_decision`: the initial P
/// of the default configuration, 0.3 h of GNSS, then the log on a straight course
/// (predicted with the filter cadence, i.e. the filter's own recursion on that path).
pub fn paper_prior(t_decision: f64) -> StateMatrix {
    let mut cfg = PredictorConfig {
        cadence: advisor::Cadence::Filter,
        yaw_rms_rad: paper_yaw_rms(),
        ..PredictorConfig::default()
    };
    // Chained in the augmented layout: the split of constant and Gauss–Markov parts
    // follows the path (the supervisor's advisor gets the 17-state totals only).
    let p0 = *Estimator::new(EstimatorConfig::default()).expect("default config").augmented_covariance();
    cfg.horizon_s = 1080.0;
    let gnss =
        predict_augmented(&cfg, &p0, paper_nav(0.0), Aiding::Gnss, WindowState::Closed, &Candidate::STRAIGHT)
            .expect("gnss");
    cfg.horizon_s = t_decision - 1080.0;
    let log = predict_augmented(
        &cfg,
        &gnss.p_end_augmented,
        paper_nav(1080.0),
        Aiding::Log,
        WindowState::Closed,
        &Candidate::STRAIGHT,
    )
    .expect("log");
    log.p_end
}
