//! The sinsd maneuver advisor: which turn, when, buys how much accuracy.
//! Method, limits, measured cost and a worked example: docs/advisor.md.
//!
//! * [`motion`]: a candidate maneuver and the synthetic navigation snapshots along it;
//! * [`timeline`]: the supervisor's detector and schedule run on the planned heading
//!   rate (when the estimation window opens and closes);
//! * [`predict`]: the filter's own `Estimator` propagated along the plan with
//!   zero-innovation measurements — covariance only;
//! * [`rank`]: the standard candidates and their ranking;
//! * [`advice`]: the `sinsd.Advice.v1` message of a ranking;
//! * [`prior`]: the covariance of a straight course from a configuration and a time.
//!
//! ```
//! use advisor::{Aiding, Candidate, NavPoint, PredictorConfig, WindowState, predict};
//! use estimator::{Estimator, EstimatorConfig};
//!
//! let cfg = PredictorConfig { horizon_s: 600.0, ..PredictorConfig::default() };
//! let p0 = *Estimator::new(EstimatorConfig::default())?.covariance();
//! let nav = NavPoint { t_s: 0.0, lat: 1.0, lon: 0.5, h: 0.0, speed_mps: 10.0, heading: 0.5 };
//! let turn = Candidate { angle_deg: 90.0, rate_dps: 1.0, delay_s: 60.0 };
//! let curve = predict(&cfg, &p0, nav, Aiding::Log, WindowState::Closed, &turn)?;
//! assert_eq!(curve.t_s.len(), 11); // every 60 s, both ends included
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod advice;
pub mod config;
pub mod error;
pub mod motion;
pub mod predict;
pub mod prior;
pub mod rank;
pub mod timeline;

pub use advice::{AdviceContext, advice_message};
pub use config::from_run_config;
pub use error::AdvisorError;
pub use motion::{Candidate, NavPoint, PlannedMotion};
pub use predict::{
    Cadence, LogModel, PredictorConfig, SigmaCurve, attitude_sigmas, predict, predict_augmented,
};
pub use prior::straight_course_prior;
pub use rank::{Assessment, Ranking, rank, standard_candidates};
pub use timeline::{Aiding, MaskTimeline, WindowState};
