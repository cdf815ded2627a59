//! The daemon's TOML configuration file and the iceoryx2 configuration.
//!
//! A daemon's config struct is its own (`#[serde(deny_unknown_fields)]`) and
//! contains the two common tables as fields, because serde's `flatten` does not
//! work together with `deny_unknown_fields`:
//!
//! ```toml
//! [ipc]
//! iceoryx2_config = "/etc/sinsd/iceoryx2.toml"  # optional; built-in defaults if absent
//! prefix = "sinsd_test_"                        # optional; isolates tests
//! root_path = "/run/sinsd/"                     # optional; overrides the file's root path
//!
//! [log]
//! level = "info"        # a tracing EnvFilter directive; RUST_LOG overrides it
//! journald = "auto"     # "auto" (journald when JOURNAL_STREAM is set), "on", "off"
//! ```
//!
//! The iceoryx2 configuration is always built explicitly ([`IpcConfig::iceoryx2`]):
//! iceoryx2's own lookup starts at `$PWD/config/iceoryx2.toml`, and under systemd the
//! working directory is `/` (docs/iceoryx2-notes.md, pitfall 6).

use std::path::{Path, PathBuf};

use iceoryx2::config::Config as IoxConfig;
use iceoryx2::prelude::{FileName, FilePath, Path as IoxPath, SemanticString};
use serde::Deserialize;
use serde::de::DeserializeOwned;

/// The command-line arguments every daemon takes (flatten into its clap parser).
#[derive(Debug, Clone, clap::Args)]
pub struct CommonArgs {
    /// The daemon's TOML configuration file.
    #[arg(long, value_name = "PATH")]
    pub config: PathBuf,
}

/// Loading a configuration failed.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read config file {}: {source}", file.display())]
    Read {
        /// The file.
        file: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The TOML is malformed, has an unknown key or a value of the wrong type; the
    /// message names the key and shows the offending line.
    #[error("config file {}, line {line}, column {column}: {message}", file.display())]
    Parse {
        /// The file.
        file: PathBuf,
        /// 1-based line of the offending key or value (0 if unknown).
        line: usize,
        /// 1-based column (0 if unknown).
        column: usize,
        /// toml's message, naming the key (`unknown field `x``, `invalid type ... for key ...`).
        message: String,
    },
    /// A value parsed but is not acceptable.
    #[error("config file {}, key `{key}`: {message}", file.display())]
    Invalid {
        /// The file.
        file: PathBuf,
        /// Dotted key (`ipc.prefix`).
        key: &'static str,
        /// What is wrong.
        message: String,
    },
    /// The iceoryx2 configuration file could not be loaded.
    #[error("iceoryx2 config file {}: {message}", file.display())]
    Iceoryx2 {
        /// The iceoryx2 config file.
        file: PathBuf,
        /// iceoryx2's error.
        message: String,
    },
}

/// Read and parse a daemon's TOML file into `C` (which should use
/// `#[serde(deny_unknown_fields)]` on every table).
pub fn load_toml<C: DeserializeOwned>(file: &Path) -> Result<C, ConfigError> {
    let text = std::fs::read_to_string(file)
        .map_err(|source| ConfigError::Read { file: file.to_path_buf(), source })?;
    parse_toml(&text, file)
}

/// Parse TOML `text` into `C`; `file` names the source in errors.
pub fn parse_toml<C: DeserializeOwned>(text: &str, file: &Path) -> Result<C, ConfigError> {
    toml::from_str(text).map_err(|e| {
        let (line, column) = e.span().map_or((0, 0), |span| line_column(text, span.start));
        ConfigError::Parse { file: file.to_path_buf(), line, column, message: e.message().to_string() }
    })
}

/// 1-based line and column of byte offset `at` in `text`.
fn line_column(text: &str, at: usize) -> (usize, usize) {
    let before = &text[..at.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// The `[ipc]` table: which iceoryx2 configuration the daemon uses.
#[derive(Debug, Clone, Default, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IpcConfig {
    /// iceoryx2 config file; iceoryx2's built-in defaults if absent (never its CWD lookup).
    #[serde(default)]
    pub iceoryx2_config: Option<PathBuf>,
    /// Overrides `global.prefix` (all shared-memory names start with it); tests use a
    /// unique prefix so that they never share services.
    #[serde(default)]
    pub prefix: Option<String>,
    /// Overrides `global.root_path` (must end with `/`), e.g. `/run/sinsd/` under systemd.
    #[serde(default)]
    pub root_path: Option<String>,
}

impl IpcConfig {
    /// An `[ipc]` table with only a prefix (for tests and `sinsctl demo`).
    #[must_use]
    pub fn with_prefix(prefix: &str) -> Self {
        Self { prefix: Some(prefix.to_string()), ..Self::default() }
    }

    /// Build the iceoryx2 configuration: the file if given (else the defaults), then
    /// the prefix and root-path overrides. `file` is the daemon config, for errors.
    pub fn iceoryx2(&self, file: &Path) -> Result<IoxConfig, ConfigError> {
        let mut cfg = match &self.iceoryx2_config {
            Some(path) => {
                let iox_path =
                    FilePath::new(path.as_os_str().as_encoded_bytes()).map_err(|e| ConfigError::Invalid {
                        file: file.to_path_buf(),
                        key: "ipc.iceoryx2_config",
                        message: format!("not a valid file path ({e:?})"),
                    })?;
                IoxConfig::from_file(&iox_path)
                    .map_err(|e| ConfigError::Iceoryx2 { file: path.clone(), message: format!("{e:?}") })?
            }
            None => IoxConfig::default(),
        };
        if let Some(prefix) = &self.prefix {
            cfg.global.prefix = FileName::new(prefix.as_bytes()).map_err(|e| ConfigError::Invalid {
                file: file.to_path_buf(),
                key: "ipc.prefix",
                message: format!("`{prefix}` is not a valid file name ({e:?})"),
            })?;
        }
        if let Some(root) = &self.root_path {
            let path = IoxPath::new(root.as_bytes()).map_err(|e| ConfigError::Invalid {
                file: file.to_path_buf(),
                key: "ipc.root_path",
                message: format!("`{root}` is not a valid path ({e:?})"),
            })?;
            cfg.global.set_root_path(&path);
        }
        Ok(cfg)
    }
}

/// When to log to the systemd journal.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JournaldMode {
    /// Journald when `JOURNAL_STREAM` is set (stderr is connected to the journal).
    #[default]
    Auto,
    /// Always journald (fails if there is no journal socket).
    On,
    /// Never: formatted text to stderr.
    Off,
}

/// The `[log]` table.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogConfig {
    /// A `tracing_subscriber::EnvFilter` directive (`info`, `runtime=debug,warn`);
    /// the `RUST_LOG` environment variable overrides it.
    #[serde(default = "default_level")]
    pub level: String,
    /// Journald or stderr.
    #[serde(default)]
    pub journald: JournaldMode,
}

fn default_level() -> String {
    "info".to_string()
}

impl Default for LogConfig {
    fn default() -> Self {
        Self { level: default_level(), journald: JournaldMode::default() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A daemon config as a daemon would write it.
    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct DaemonToml {
        #[serde(default)]
        ipc: IpcConfig,
        #[serde(default)]
        log: LogConfig,
        #[allow(dead_code)]
        rate_hz: f64,
    }

    fn parse(text: &str) -> Result<DaemonToml, ConfigError> {
        parse_toml(text, Path::new("imu.toml"))
    }

    #[test]
    fn defaults_and_tables() -> Result<(), ConfigError> {
        let c = parse("rate_hz = 100.0\n")?;
        assert_eq!(c.ipc, IpcConfig::default());
        assert_eq!(c.log, LogConfig { level: "info".into(), journald: JournaldMode::Auto });
        let c =
            parse("rate_hz = 1.0\n[ipc]\nprefix = \"t_\"\n[log]\nlevel = \"debug\"\njournald = \"off\"\n")?;
        assert_eq!(c.ipc.prefix.as_deref(), Some("t_"));
        assert_eq!(c.log.journald, JournaldMode::Off);
        Ok(())
    }

    #[test]
    fn unknown_key_is_named_with_file_and_line() {
        let e = parse("rate_hz = 1.0\n[ipc]\nprefx = \"t_\"\n").expect_err("typo must be refused");
        let text = e.to_string();
        assert!(text.contains("imu.toml") && text.contains("prefx") && text.contains("line 3"), "{text}");
    }

    #[test]
    fn wrong_type_names_the_line_of_the_key() {
        let e = parse("rate_hz = 1.0\n[log]\nlevel = \"info\"\njournald = 3\n").expect_err("3 is no mode");
        match e {
            ConfigError::Parse { line, .. } => assert_eq!(line, 4, "{e}"),
            other => panic!("unexpected {other}"),
        }
        let e = parse("[log]\n").expect_err("rate_hz is required");
        assert!(e.to_string().contains("rate_hz"), "{e}");
    }

    #[test]
    fn iceoryx2_overrides_and_bad_values() -> Result<(), ConfigError> {
        let ipc = IpcConfig {
            prefix: Some("sinsd_x_".into()),
            root_path: Some("/tmp/sinsd_rt/".into()),
            ..IpcConfig::default()
        };
        let cfg = ipc.iceoryx2(Path::new("d.toml"))?;
        assert_eq!(cfg.global.prefix.to_string(), "sinsd_x_");
        assert_eq!(cfg.global.root_path().to_string(), "/tmp/sinsd_rt/");
        let bad = IpcConfig::with_prefix("a/b");
        let e = bad.iceoryx2(Path::new("d.toml")).expect_err("a slash is not a file name");
        assert!(e.to_string().contains("ipc.prefix"), "{e}");
        let missing =
            IpcConfig { iceoryx2_config: Some("/nonexistent/iox2.toml".into()), ..IpcConfig::default() };
        let e = missing.iceoryx2(Path::new("d.toml")).expect_err("missing file");
        assert!(e.to_string().contains("/nonexistent/iox2.toml"), "{e}");
        Ok(())
    }

    #[test]
    fn line_column_counts_from_one() {
        assert_eq!(line_column("a\nbc\n", 3), (2, 2));
        assert_eq!(line_column("abc", 0), (1, 1));
    }
}
