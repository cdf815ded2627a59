//! Errors of the supervisor: configuration (naming the key) and bad inputs at run time.

use thiserror::Error;

/// A configuration that cannot be used. `key` is `section.key` as written in the TOML file.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigError {
    /// One key has a value outside its range.
    #[error("config key `{key}`: {reason}")]
    Invalid {
        /// `section.key`.
        key: String,
        /// What is wrong and what was found.
        reason: String,
    },
    /// Two keys contradict each other.
    #[error("config keys `{key}` and `{other}` contradict each other: {reason}")]
    Contradiction {
        /// `section.key` of the first.
        key: String,
        /// `section.key` of the second.
        other: String,
        /// Why.
        reason: String,
    },
    /// The TOML text does not parse or has unknown/ill-typed keys (toml's message
    /// names the key and the line).
    #[error("supervisor config{}: {message}", origin.as_ref().map(|o| format!(" {o}")).unwrap_or_default())]
    Parse {
        /// File name, if known.
        origin: Option<String>,
        /// The parser's message.
        message: String,
    },
}

/// A sample the supervisor cannot use. Nothing is updated when one is returned.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum InputError {
    /// Time did not advance (`t` must increase from call to call; the schedule accepts equal times).
    #[error("time went backwards: t = {t} s after {previous} s")]
    TimeNotIncreasing {
        /// The offending time.
        t: f64,
        /// The previous accepted time.
        previous: f64,
    },
    /// A NaN or infinite input.
    #[error("non-finite input `{what}` = {value} at t = {t} s")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Its value.
        value: f64,
        /// Time of the sample (may itself be the non-finite value).
        t: f64,
    },
}
