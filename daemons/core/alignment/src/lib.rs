//! Initial alignment of the strapdown INS: the system finds its own
//! heading at the quay (gyrocompassing on a swaying base) and at sea (GNSS).
//!
//! Pure library: IMU increments ([`integrator::ImuIncrement`]) in, attitude and
//! status out, no IPC. Method, equations and measured accuracy: `docs/alignment.md`.
//!
//! * [`analytic_static`]: the textbook coarse alignment on a fixed base (mean specific
//!   force and mean Earth rate, TRIAD);
//! * [`InertialFrameCoarse`]: the swaying-base coarse alignment in the inertial
//!   frame, robust to roll/pitch/yaw sway;
//! * [`FineAlignment`]: gyrocompassing with the project's integrator and 17-state
//!   filter, zero-velocity and known-position measurements, status and hand-over;
//! * [`QuayAlignment`]: coarse then fine;
//! * [`SeaAlignment`]: at sea with GNSS from any heading — the velocity-aided
//!   inertial-frame coarse alignment ([`MovingBaseCoarse`]), then the fine filter
//!   with GNSS velocity and position;
//! * [`accuracy`]: the expected accuracy (level ∇/g, heading ε_E/(Ω cosφ), noise);
//! * [`psins`]: a reader of PSINS `.imu` files (real RLG data for the tests).
//!
//! Conventions: [`shared_types::conventions`] (ENU, φ-angle errors computed − true).

pub mod accuracy;
mod analytic;
pub mod attitude_fit;
mod body_integral;
mod error;
mod fine;
mod inertial;
pub mod psins;
mod quay;
mod sea;
mod status;

pub use analytic::{analytic_static, mean_rates};
pub use error::AlignError;
pub use fine::{FineAlignment, Fix, Handover, QuayConfig};
pub use inertial::{InertialFrameCoarse, PAIR_INTERVAL_S};
pub use quay::QuayAlignment;
pub use sea::{MovingBaseCoarse, SeaAlignment};
pub use status::{AlignCriteria, AlignPhase, AlignStatus};
