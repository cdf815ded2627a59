//! `AidingMode`: which external reference the estimator uses.

use super::raw_enum::raw_enum;

raw_enum! {
    /// The estimator's aiding mode (method.md, "Measurements" and "Estimation
    /// schedule"), shared by [`super::Estimates`] and [`super::ManeuverState`].
    pub enum AidingMode {
        /// No aiding yet (starting up, or no measurement has arrived).
        None = 0,
        /// Observation mode: GNSS position and velocity differences.
        Observation = 1,
        /// Autonomous mode: water-speed log (method.md eq. 3) and height (eq. 4).
        Autonomous = 2,
    }
}
