//! Ship simulator: turns a TOML [`Scenario`] into a truth trajectory and the
//! sensor records of `recording` (IMU increments, GNSS, water-speed log, truth,
//! sensor truth), streaming them into a [`RecordSink`].
//!
//! The motion is analytic ([`motion`]): heading = base + raised-cosine turns +
//! harmonic yaw, harmonic pitch and roll, heave, constant speed through the water
//! with a sideslip that follows the turn rate, plus a smooth Markov current
//! ([`current`]). The IMU increments are Gauss–Legendre integrals of the exact
//! angular rate and specific force along that motion ([`physics`], [`simulate`]),
//! accurate to ≪ 1e-9 rad and m/s per period on ideal data; sensor errors
//! ([`imu_errors`]) and measurement noise come from independent seeded streams
//! ([`rng`]). See `tools/sim/README.md` for every scenario key.

pub mod current;
pub mod error;
pub mod faults;
pub mod imu_errors;
pub mod motion;
pub mod physics;
pub mod quadrature;
pub mod rng;
pub mod scenario;
pub mod simulate;
pub mod sink;
pub mod turns;
mod validate;

pub use error::{ScenarioError, SimError, SinkError};
pub use scenario::{
    Current, Gnss, Harmonic, Heave, ImuErrors, Log, Motion, MountingAngles, NavSchedule, Scenario, Start,
    Turn,
};
pub use simulate::{SimSummary, simulate};
pub use sink::{CountingSink, RecordSink, VecSink};
