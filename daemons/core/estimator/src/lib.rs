//! The sinsd 17-state error-state Kalman filter: a pure library.
//!
//! * [`state`]: the state blocks (method.md eq. 5);
//! * [`error_model`]: F, Q_c and their discretization (docs/error-model.md);
//! * [`measurement`]: GNSS position/velocity, one-/two-component log, height,
//!   each as (ν, H, R) from its nonlinear prediction;
//! * [`moored`]: zero velocity and position hold of a moored ship;
//! * [`filter`]: [`Estimator`] — predict, gated Joseph/consider update, feedback;
//! * [`config`]: [`EstimatorConfig`] (SI) and [`FileConfig`] (units in the keys).
//!
//! The caller (integrator glue) passes a [`NavSnapshot`] at each step and applies
//! the [`Correction`] from [`Estimator::take_correction`]; no IPC here.
//!
//! ```
//! use estimator::{EstimationMask, Estimator, EstimatorConfig, Measurement, NavSnapshot, UpdateOutcome};
//! use nalgebra::{Matrix3, Vector3};
//!
//! let nav = NavSnapshot {
//!     t: 1.0, lat: 1.047, lon: 0.5, h: 0.0,
//!     v_n: Vector3::zeros(), c_b_n: Matrix3::identity(),
//!     f_n: Vector3::new(0.0, 0.0, 9.819), w_ib_b: Vector3::zeros(),
//! };
//! let mut est = Estimator::new(EstimatorConfig::default())?;
//! est.predict(1.0, &nav)?;
//! let fix = Measurement::GnssVelocity { v_n: Vector3::new(0.01, -0.02, 0.0), sigma_mps: None };
//! assert!(matches!(est.update(&fix, &nav, &EstimationMask::ALL), UpdateOutcome::Accepted { .. }));
//! let correction = est.take_correction(); // apply to the integrator's state
//! assert!(correction.dv_n.norm() > 0.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![allow(clippy::many_single_char_names)]

pub mod config;
pub mod covariance_reset;
pub mod error_model;
pub mod exact_product;
pub mod filter;
pub mod measurement;
pub mod moored;
pub mod nav;
pub mod state;

pub use config::{ConfigError, EstimatorConfig, FileConfig};
pub use filter::{
    CovarianceError, EstimationMask, Estimator, GateCounters, KindCounters, PredictError, SkipReason,
    UpdateOutcome,
};
pub use measurement::{Measurement, MeasurementKind};
pub use nav::{Correction, NavSnapshot};
