//! `tracing` setup: the systemd journal when the daemon runs under systemd, formatted
//! text on stderr otherwise.

use tracing_subscriber::EnvFilter;
use tracing_subscriber::layer::SubscriberExt;
use tracing_subscriber::util::SubscriberInitExt;

use crate::config::{JournaldMode, LogConfig};

/// Setting up logging failed.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// `[log] level` (or `RUST_LOG`) is not a valid filter directive.
    #[error("config key `log.level`: `{level}` is not a valid tracing filter: {message}")]
    Level {
        /// The directive.
        level: String,
        /// The parser's message.
        message: String,
    },
    /// `journald = "on"` but the journal socket cannot be opened.
    #[error("cannot connect to the systemd journal: {0}")]
    Journald(std::io::Error),
    /// A global subscriber was already installed.
    #[error("a tracing subscriber is already installed: {0}")]
    AlreadySet(String),
}

/// `true` if stderr is connected to the journal (systemd sets `JOURNAL_STREAM`).
#[must_use]
pub fn under_journald() -> bool {
    std::env::var_os("JOURNAL_STREAM").is_some()
}

/// Whether log text may carry ANSI colour codes: only on a terminal, and not
/// when `NO_COLOR` is set to a non-empty value (no-color.org). journald, files
/// and pipes get plain text.
#[must_use]
pub fn ansi_allowed(stderr_is_terminal: bool, no_color: Option<&std::ffi::OsStr>) -> bool {
    stderr_is_terminal && no_color.is_none_or(|v| v.is_empty())
}

/// [`ansi_allowed`] for this process's stderr and environment.
#[must_use]
pub fn stderr_ansi() -> bool {
    use std::io::IsTerminal;
    ansi_allowed(std::io::stderr().is_terminal(), std::env::var_os("NO_COLOR").as_deref())
}

/// Install the global subscriber: the filter from `RUST_LOG` if set, else
/// `cfg.level`; journald per `cfg.journald` (`auto`: when `JOURNAL_STREAM` is set,
/// falling back to stderr if the journal socket is missing). `daemon` is the
/// journal's `SYSLOG_IDENTIFIER`.
pub fn init(cfg: &LogConfig, daemon: &str) -> Result<(), LogError> {
    let level = std::env::var("RUST_LOG").unwrap_or_else(|_| cfg.level.clone());
    let filter = EnvFilter::try_new(&level).map_err(|e| LogError::Level { level, message: e.to_string() })?;
    let want_journal = match cfg.journald {
        JournaldMode::On => true,
        JournaldMode::Off => false,
        JournaldMode::Auto => under_journald(),
    };
    let journal = if want_journal {
        match tracing_journald::layer() {
            Ok(layer) => Some(layer.with_syslog_identifier(daemon.to_string())),
            Err(e) if cfg.journald == JournaldMode::On => return Err(LogError::Journald(e)),
            Err(e) => {
                eprintln!("{daemon}: journald unavailable ({e}), logging to stderr");
                None
            }
        }
    } else {
        None
    };
    let registry = tracing_subscriber::registry().with(filter);
    let result = match journal {
        Some(layer) => registry.with(layer).try_init(),
        None => registry
            .with(tracing_subscriber::fmt::layer().with_writer(std::io::stderr).with_ansi(stderr_ansi()))
            .try_init(),
    };
    result.map_err(|e| LogError::AlreadySet(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::ansi_allowed;
    use std::ffi::OsStr;

    #[test]
    fn colour_only_on_a_terminal_without_no_color() {
        assert!(ansi_allowed(true, None));
        assert!(!ansi_allowed(false, None), "journald, files, pipes: plain text");
        assert!(!ansi_allowed(true, Some(OsStr::new("1"))), "NO_COLOR set");
        assert!(ansi_allowed(true, Some(OsStr::new(""))), "NO_COLOR empty counts as unset (no-color.org)");
    }
}
