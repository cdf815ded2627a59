//! Errors of the alignment library (one enum, one line per variant).

use integrator::StepError;

/// Why an alignment step or result failed.
#[derive(Debug, thiserror::Error)]
pub enum AlignError {
    /// Too little data for the requested result.
    #[error("not enough data for {what}: {have:.1} s accumulated, {need:.1} s needed")]
    NotEnoughData {
        /// What was asked for.
        what: &'static str,
        /// Seconds of data accumulated.
        have: f64,
        /// Seconds needed.
        need: f64,
    },
    /// The reference vectors are (nearly) parallel or zero: the attitude is not determined.
    #[error("degenerate geometry in {what}: {detail}")]
    Degenerate {
        /// Which computation.
        what: &'static str,
        /// Why (e.g. the angle between the vectors).
        detail: String,
    },
    /// An input value is NaN or infinite.
    #[error("non-finite {field} at t = {t} s")]
    NonFinite {
        /// The field.
        field: &'static str,
        /// Time of the sample.
        t: f64,
    },
    /// An IMU sample the strapdown integrator refused.
    #[error("strapdown step refused: {0}")]
    Step(#[from] StepError),
    /// The filter configuration is invalid.
    #[error("fine-alignment filter: {0}")]
    Config(#[from] estimator::ConfigError),
    /// The filter's covariance became unusable.
    #[error("fine-alignment filter at t = {t} s: {detail}")]
    Filter {
        /// Time of the failing step.
        t: f64,
        /// The filter's message.
        detail: String,
    },
    /// A configuration value is out of range.
    #[error("alignment config `{key}`: {detail}")]
    BadConfig {
        /// The key.
        key: &'static str,
        /// What is wrong.
        detail: String,
    },
}
