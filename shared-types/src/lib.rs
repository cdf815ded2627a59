//! Everything the sinsd processes must agree on, written once:
//!
//! * [`conventions`]: frames, axes, Euler angles and their signs, time and units;
//! * [`earth`]: the WGS-84 Earth model (radii, normal gravity, Earth and transport rate);
//! * [`units`]: conversions between the units people write in files (deg, deg/h) and SI;
//! * [`civil`]: calendar dates and days since 1970-01-01 (UTC).
//!
//! Every other crate converts to SI and to these conventions at its boundary and
//! nowhere else.

pub mod civil;
pub mod conventions;
pub mod earth;
pub mod messages;
pub mod services;
pub mod units;

pub use nalgebra::{Matrix3, UnitQuaternion, Vector3};
