//! Error types of the simulator.

use std::path::Path;

/// A scenario that cannot be read, parsed or accepted.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario {file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// The cause.
        source: std::io::Error,
    },
    /// TOML syntax error, wrong type or unknown key (toml's message has line and key).
    #[error("scenario{}: {source}", file.as_ref().map(|f| format!(" {f}")).unwrap_or_default())]
    Parse {
        /// The file, if parsed from a file.
        file: Option<String>,
        /// The cause.
        source: toml::de::Error,
    },
    /// A value out of range or inconsistent with another.
    #[error("scenario{}: invalid `{key}`: {reason}", file.as_ref().map(|f| format!(" {f}")).unwrap_or_default())]
    Invalid {
        /// The file, if read from a file.
        file: Option<String>,
        /// The offending key, dotted as in the TOML (`turn[0].rate_dps`).
        key: String,
        /// What is wrong with it.
        reason: String,
    },
}

impl ScenarioError {
    /// An [`ScenarioError::Invalid`] for `key`.
    pub(crate) fn invalid(key: impl Into<String>, reason: impl Into<String>) -> Self {
        Self::Invalid { file: None, key: key.into(), reason: reason.into() }
    }

    /// Attach the file name to a validation error.
    pub(crate) fn in_file(self, p: &Path) -> Self {
        match self {
            Self::Invalid { key, reason, .. } => {
                Self::Invalid { file: Some(p.display().to_string()), key, reason }
            }
            other => other,
        }
    }

    /// The key an [`ScenarioError::Invalid`] names.
    #[must_use]
    pub fn key(&self) -> Option<&str> {
        match self {
            Self::Invalid { key, .. } => Some(key),
            _ => None,
        }
    }
}

/// An error raised by a [`crate::RecordSink`] (typically I/O).
#[derive(Debug, thiserror::Error)]
pub enum SinkError {
    /// I/O error of a file-writing sink.
    #[error("i/o: {0}")]
    Io(#[from] std::io::Error),
    /// Any other failure of the sink.
    #[error("{0}")]
    Other(Box<dyn std::error::Error + Send + Sync>),
}

/// An error of [`crate::simulate`].
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The scenario failed validation.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The sink refused a record.
    #[error("sink failed on the {record} record at t = {t_s} s: {source}")]
    Sink {
        /// Which record kind (`imu`, `gnss`, `log`, `truth`, `sensor_truth`).
        record: &'static str,
        /// Time of the record [s].
        t_s: f64,
        /// The cause.
        source: SinkError,
    },
}
