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
    /// A key this daemon's config does not have (misspelt, or another daemon's:
    /// the message names the daemons whose config has it).
    #[error("{}, line {line}: {message}", file.display())]
    UnknownKey {
        /// The file.
        file: PathBuf,
        /// 1-based line of the key.
        line: usize,
        /// The dotted key (`source.baud`).
        key: String,
        /// The daemons whose config accepts the key's table or value.
        owners: Vec<&'static str>,
        /// The whole message: key, daemon, owners or the keys expected.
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
    toml::from_str(text).map_err(|e| explain(text, file, None, &e))
}

/// A daemon that a misplaced key may belong to: its name, and a probe of whether
/// its config accepts a piece of TOML (`toml::from_str` into its config struct).
#[derive(Debug, Clone, Copy)]
pub struct Owner {
    /// The daemon (`sinsd-imu`).
    pub daemon: &'static str,
    /// Parse a TOML text as this daemon's config.
    pub accepts: fn(&str) -> Result<(), toml::de::Error>,
}

/// Parse TOML `text` as the config of `daemon`. An unknown key (or an unknown
/// variant, e.g. a `[source] kind` of another daemon) is refused naming the file,
/// the line, the dotted key and those of `others` whose config would accept it:
/// `imu.toml, line 19: unknown key `source` for sinsd-integrator; it is a key of
/// sinsd-imu, sinsd-gnss, sinsd-log`.
pub fn parse_daemon_toml<C: DeserializeOwned>(
    text: &str,
    file: &Path,
    daemon: &'static str,
    others: &[Owner],
) -> Result<C, ConfigError> {
    toml::from_str(text).map_err(|e| explain(text, file, Some((daemon, others)), &e))
}

/// The error of `e`, naming the dotted key at its position and, for an unknown
/// key of `daemon`, the daemons that accept it.
fn explain(
    text: &str,
    file: &Path,
    daemon: Option<(&'static str, &[Owner])>,
    e: &toml::de::Error,
) -> ConfigError {
    let message = e.message().trim_end().to_string();
    let located = e.span().and_then(|s| locate(text, s.start, &message));
    let at = located.as_ref().map(|l| l.1).or_else(|| e.span().map(|s| s.start));
    let (line, column) = at.map_or((0, 0), |a| line_column(text, a));
    let key = located.map(|l| l.0);
    let (Some((daemon, others)), Some(key)) = (daemon, key.clone()) else {
        let message = match key {
            Some(k) => format!("key `{}`: {message}", k.join(".")),
            None => message,
        };
        return ConfigError::Parse { file: file.to_path_buf(), line, column, message };
    };
    let dotted = key.join(".");
    let field = message.starts_with("unknown field");
    if !(field || message.starts_with("unknown variant")) {
        return ConfigError::Parse {
            file: file.to_path_buf(),
            line,
            column,
            message: format!("key `{dotted}`: {message}"),
        };
    }
    let owners = owners(text, &key[0], others);
    let mut m = if field {
        format!("unknown key `{dotted}` for {daemon}")
    } else {
        format!("key `{dotted}` of {daemon}: {message}")
    };
    if owners.is_empty() {
        // toml's own hint: "expected one of `a`, `b`".
        if let Some((_, expected)) = message.split_once(", ").filter(|_| field) {
            m += &format!(" ({expected})");
        }
    } else {
        m += &format!("; it is a key of {}", owners.join(", "));
    }
    ConfigError::UnknownKey { file: file.to_path_buf(), line, key: dotted, owners, message: m }
}

/// The daemons of `others` whose config accepts the top-level entry `top` of
/// `text` alone (a missing required key or a bad value still counts: the key
/// itself is theirs).
fn owners(text: &str, top: &str, others: &[Owner]) -> Vec<&'static str> {
    let Some(value) = text.parse::<toml::Table>().ok().and_then(|t| t.get(top).cloned()) else {
        return Vec::new();
    };
    let mut alone = toml::Table::new();
    alone.insert(top.to_string(), value);
    let Ok(snippet) = toml::to_string(&alone) else { return Vec::new() };
    others
        .iter()
        .filter(|o| match (o.accepts)(&snippet) {
            Ok(()) => true,
            Err(e) => {
                !(e.message().starts_with("unknown field") || e.message().starts_with("unknown variant"))
            }
        })
        .map(|o| o.daemon)
        .collect()
}

/// The dotted key whose name or value covers byte `at` of `text`, and where it
/// starts. serde reports an error inside an internally tagged enum (`[source]`
/// with its `kind`) at the enclosing table's header: then the key is found by the
/// name in `message` (`unknown field `x``, or the value of `unknown variant `v``).
fn locate(text: &str, at: usize, message: &str) -> Option<(Vec<String>, usize)> {
    type Table<'i> = toml::de::DeTable<'i>;
    fn find(table: &Table<'_>, at: usize, path: &mut Vec<String>) -> Option<usize> {
        for (k, v) in table {
            path.push(k.get_ref().to_string());
            if k.span().contains(&at) {
                return Some(k.span().start);
            }
            match v.get_ref().as_table() {
                Some(t) => {
                    if let Some(found) = find(t, at, path) {
                        return Some(found);
                    }
                    if v.span().contains(&at) {
                        return Some(v.span().start);
                    }
                }
                None if v.span().contains(&at) => return Some(k.span().start),
                None => {}
            }
            path.pop();
        }
        None
    }
    fn table_at<'a, 'i>(doc: &'a Table<'i>, path: &[String]) -> Option<&'a Table<'i>> {
        path.iter()
            .try_fold(doc, |t, k| t.iter().find(|(name, _)| name.get_ref() == k)?.1.get_ref().as_table())
    }
    let doc = toml::de::DeTable::parse(text).ok()?;
    let doc = doc.get_ref();
    let mut path = Vec::new();
    let mut start = find(doc, at, &mut path)?;
    let quoted = message.split('`').nth(1);
    if let (Some(table), Some(name)) = (table_at(doc, &path), quoted) {
        let unknown_field = message.starts_with("unknown field");
        let entry = table.iter().find(|(k, v)| {
            if unknown_field {
                k.get_ref() == name
            } else {
                message.starts_with("unknown variant") && v.get_ref().as_str() == Some(name)
            }
        });
        if let Some((k, _)) = entry {
            path.push(k.get_ref().to_string());
            start = k.span().start;
        }
    }
    Some((path, start))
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

    /// Two daemons' configs: one with a `[source]`, one with a `nav` key.
    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Ingest {
        #[allow(dead_code)]
        source: Source,
    }

    #[derive(Debug, Deserialize)]
    #[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
    enum Source {
        Inject,
        Serial {
            #[allow(dead_code)]
            baud: u32,
        },
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Nav {
        #[serde(default)]
        #[allow(dead_code)]
        nav: Option<String>,
        #[serde(default)]
        #[allow(dead_code)]
        ipc: IpcConfig,
    }

    fn probe<C: DeserializeOwned>(text: &str) -> Result<(), toml::de::Error> {
        toml::from_str::<C>(text).map(|_| ())
    }

    const OTHERS: [Owner; 2] = [
        Owner { daemon: "ingest", accepts: probe::<Ingest> },
        Owner { daemon: "nav", accepts: probe::<Nav> },
    ];

    #[test]
    fn a_misplaced_key_names_the_daemons_that_have_it() {
        let file = Path::new("imu.toml");
        let text = "nav = \"n.toml\"\n\n[source]\nkind = \"serial\"\nbaud = 4800\n";
        let e = parse_daemon_toml::<Nav>(text, file, "nav", &OTHERS[..1]).expect_err("[source] is not nav's");
        let m = e.to_string();
        assert_eq!(m, "imu.toml, line 3: unknown key `source` for nav; it is a key of ingest", "{m}");
        let e =
            parse_daemon_toml::<Ingest>(text, file, "ingest", &OTHERS[1..]).expect_err("nav is not ingest's");
        assert!(
            matches!(&e, ConfigError::UnknownKey { key, owners, line: 1, .. } if key == "nav" && owners == &["nav"]),
            "{e}"
        );
        // Inside a known table: the dotted key, and the keys expected.
        let e =
            parse_daemon_toml::<Nav>("[ipc]\nprefx = \"p_\"\n", file, "nav", &OTHERS[..1]).expect_err("typo");
        let m = e.to_string();
        assert!(m.starts_with("imu.toml, line 2: unknown key `ipc.prefx` for nav (expected one of"), "{m}");
        // A variant of another daemon's.
        let e = parse_daemon_toml::<Ingest>("[source]\nkind = \"file\"\n", file, "ingest", &OTHERS[1..])
            .expect_err("no such kind");
        let m = e.to_string();
        assert!(m.contains("key `source.kind` of ingest: unknown variant `file`"), "{m}");
        // An unknown key inside a tagged table (serde reports it at the table).
        let e = parse_daemon_toml::<Ingest>(
            "[source]\nkind = \"serial\"\nbaud = 1\nparity = 1\n",
            file,
            "ingest",
            &[],
        )
        .expect_err("no parity");
        assert!(e.to_string().starts_with("imu.toml, line 4: unknown key `source.parity` for ingest"), "{e}");
        // Other errors name the key too.
        let e =
            parse_daemon_toml::<Nav>("[ipc]\nprefix = 3\n", file, "nav", &[]).expect_err("3 is no prefix");
        assert!(e.to_string().contains("line 2, column 1: key `ipc.prefix`: invalid type"), "{e}");
    }

    #[test]
    fn line_column_counts_from_one() {
        assert_eq!(line_column("a\nbc\n", 3), (2, 2));
        assert_eq!(line_column("abc", 0), (1, 1));
    }
}
