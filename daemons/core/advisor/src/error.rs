//! Why a prediction could not be made.

/// Errors of the advisor library.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AdvisorError {
    /// A configuration value is out of its domain (the key is named).
    #[error("advisor config: {key} = {value}: {why}")]
    Config {
        /// The key, as in the `[advisor]` table or the struct field.
        key: &'static str,
        /// The offending value.
        value: f64,
        /// What is wrong with it.
        why: &'static str,
    },
    /// A candidate maneuver is malformed.
    #[error("candidate {index}: {what} = {value}: {why}")]
    Candidate {
        /// Index of the candidate in the list given.
        index: usize,
        /// The field.
        what: &'static str,
        /// The value.
        value: f64,
        /// What is wrong with it.
        why: &'static str,
    },
    /// The navigation point has a non-finite value or an impossible latitude.
    #[error("navigation point: {what} = {value} is not usable")]
    NavPoint {
        /// The field.
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// The covariance given is not a usable P (non-positive or non-finite diagonal).
    #[error("initial covariance: {0}")]
    Covariance(String),
    /// The supervisor's detector or schedule refused the planned motion.
    #[error("schedule: {0}")]
    Schedule(String),
    /// The filter's prediction failed along the planned path.
    #[error("prediction at t = {t_s} s: {message}")]
    Filter {
        /// Time of the failure \[s\].
        t_s: f64,
        /// The filter's message.
        message: String,
    },
}
