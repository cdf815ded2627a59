//! The sinsd 17-state error-state Kalman filter: a pure library.
//!
//! * [`state`]: the state blocks (method.md eq. 5);
//! * [`error_model`]: F, Q_c and their discretization (docs/error-model.md);
//! * [`measurement`]: GNSS position/velocity, one-/two-component log, height,
//!   each as (ν, H, R) from its nonlinear prediction;
//! * [`filter`]: [`Estimator`] — predict, gated Joseph/consider update, feedback;
//! * [`config`]: [`EstimatorConfig`] (SI) and [`FileConfig`] (units in the keys).
//!
//! The caller (integrator glue) passes a [`NavSnapshot`] at each step and applies
//! the [`Correction`] from [`Estimator::take_correction`]; no IPC here.

#![allow(clippy::many_single_char_names)]

pub mod config;
pub mod error_model;
pub mod filter;
pub mod measurement;
pub mod nav;
pub mod state;

pub use config::{ConfigError, EstimatorConfig, FileConfig};
pub use filter::{
    CovarianceError, EstimationMask, Estimator, GateCounters, KindCounters, PredictError, SkipReason,
    UpdateOutcome,
};
pub use measurement::{Measurement, MeasurementKind};
pub use nav::{Correction, NavSnapshot};
