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
        /// Moored after a quay alignment: zero-velocity and position-hold updates
        /// at the berth (GNSS too, when present), until the ship is under way
        /// (docs/alignment.md, "Moored").
        Moored = 3,
    }
}
