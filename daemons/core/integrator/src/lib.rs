//! Strapdown integrator of sinsd: integrates IMU angle and velocity increments
//! into attitude (`q_b_n`), ENU velocity and geodetic position.
//!
//! Pure library, no IPC. The algorithm (see `README.md` of this crate):
//!
//! * attitude: rotation vector with multi-sample coning compensation from the
//!   current and the two previous increments ([`coning`]), then the rotation of the
//!   navigation frame (Earth + transport rate at the extrapolated mid-interval state)
//!   as a second quaternion (Savage, "Strapdown Analytics", §7.1–7.1.2);
//! * velocity: rotation (½ Δθ×Δv) and sculling compensation with the same
//!   coefficients as the coning algorithm, Coriolis and gravity at the extrapolated
//!   mid-interval state (Savage §7.2);
//! * position: trapezoidal integration of the velocity (Savage §7.3);
//! * vertical channel: free, or damped by a third-order loop toward a height
//!   reference ([`VerticalDamping`], method.md eq. 4).
//!
//! Conventions (frames, signs, the error convention `C_b^{n'} = (I − [φ×]) C_b^n`)
//! are those of [`shared_types::conventions`].

mod config;
pub mod coning;
pub mod earth_terms;
mod error;
mod integrator;
pub mod rotation;
mod types;
mod vertical;

pub use config::{DEFAULT_MAX_DT_S, IntegratorConfig, VerticalChannel, VerticalDamping};
pub use error::StepError;
pub use integrator::{CONING_PREVIOUS_SAMPLES, Integrator};
pub use types::{ImuIncrement, NavCorrection, NavSolution};
