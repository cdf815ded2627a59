//! `/etc/sinsd/web.toml`: the config of `sinsd-web` (every table
//! `deny_unknown_fields`, like the other daemons'; docs/daemons.md "sinsd-web").
//!
//! ```toml
//! timing = "realtime"            # the only timing: a display never holds back a replay
//! stall_timeout_s = 2.0          # NavState silence after which Health says stale
//! [ipc]                          # as every daemon
//! [log]
//! [http]
//! listen = "127.0.0.1:8080"      # localhost by default; "0.0.0.0:8080" for the ship's network
//! max_clients = 64               # connections at once (each SSE page holds one)
//! update_hz = 10.0               # SSE updates per second (≥ 5)
//! header_timeout_s = 10.0        # a request's headers must arrive within this (slowloris)
//! write_timeout_s = 10.0         # a client that reads nothing for this long is dropped
//! idle_timeout_s = 60.0          # a connection that moves no byte for this long is closed
//! max_header_bytes = 16384       # larger request heads get 431
//! [page]
//! stale_after_s = 3.0            # a daemon whose 1 Hz health report is older is "stale"
//! heading_sigma_warn_deg = 1.0   # heading 1σ above this raises the "degraded" warning
//! ```

use std::net::SocketAddr;
use std::path::{Path, PathBuf};

use runtime::{ConfigError, IpcConfig, LogConfig, Timing};
use serde::Deserialize;
use sinsd::config::{Common, DaemonConfig};

/// The whole file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WebConfig {
    /// Pacing: real time only (checked).
    #[serde(default)]
    pub timing: Timing,
    /// NavState silence after which the daemon reports its input stale [s].
    #[serde(default = "default_stall")]
    pub stall_timeout_s: f64,
    /// iceoryx2.
    #[serde(default)]
    pub ipc: IpcConfig,
    /// Logging.
    #[serde(default)]
    pub log: LogConfig,
    /// The HTTP server.
    #[serde(default)]
    pub http: HttpConfig,
    /// What the page calls stale or degraded.
    #[serde(default)]
    pub page: PageConfig,
}

fn default_stall() -> f64 {
    2.0
}

/// `[http]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HttpConfig {
    /// Listen address and port.
    pub listen: String,
    /// Connections served at once; one more gets 503 and is closed.
    pub max_clients: usize,
    /// SSE updates per second.
    pub update_hz: f64,
    /// Time for a request's headers to arrive [s].
    pub header_timeout_s: f64,
    /// Time a write may wait for a client that does not read [s].
    pub write_timeout_s: f64,
    /// Time a connection may move no byte at all [s] (an SSE stream moves one
    /// update per period, so only dead keep-alive connections hit it).
    pub idle_timeout_s: f64,
    /// Largest request head (request line and headers) [bytes]; hyper's minimum is 8192.
    pub max_header_bytes: usize,
}

impl Default for HttpConfig {
    fn default() -> Self {
        Self {
            listen: "127.0.0.1:8080".into(),
            max_clients: 64,
            update_hz: 10.0,
            header_timeout_s: 10.0,
            write_timeout_s: 10.0,
            idle_timeout_s: 60.0,
            max_header_bytes: 16 * 1024,
        }
    }
}

/// `[page]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PageConfig {
    /// A daemon whose last health report is older than this is shown stale [s]
    /// (reports come once a second: 3 s is three missed reports).
    pub stale_after_s: f64,
    /// Heading 1σ above which the page raises the "heading degraded" warning [°].
    pub heading_sigma_warn_deg: f64,
}

impl Default for PageConfig {
    fn default() -> Self {
        Self { stale_after_s: 3.0, heading_sigma_warn_deg: 1.0 }
    }
}

impl HttpConfig {
    /// The listen address.
    pub fn addr(&self) -> Result<SocketAddr, String> {
        self.listen.parse().map_err(|_| format!("{:?} is not an IP address and port", self.listen))
    }
}

fn invalid(file: &Path, key: &'static str, message: String) -> ConfigError {
    ConfigError::Invalid { file: file.to_path_buf(), key, message }
}

fn positive(file: &Path, key: &'static str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(file, key, format!("{v} is not a positive number of seconds")))
    }
}

impl DaemonConfig for WebConfig {
    fn common(&self) -> Common<'_> {
        Common { timing: self.timing, stall_timeout_s: self.stall_timeout_s, ipc: &self.ipc, log: &self.log }
    }

    fn check(&self, file: &Path) -> Result<(), ConfigError> {
        if self.timing.lockstep() {
            return Err(invalid(
                file,
                "timing",
                "sinsd-web runs in real time only: a display must never hold back a lockstep replay \
                 (back-pressure would wait for the browser)"
                    .into(),
            ));
        }
        self.http.addr().map_err(|m| invalid(file, "http.listen", m))?;
        if !(1..=4096).contains(&self.http.max_clients) {
            return Err(invalid(
                file,
                "http.max_clients",
                format!("{} is not in 1..=4096", self.http.max_clients),
            ));
        }
        if !(self.http.update_hz.is_finite() && (1.0..=50.0).contains(&self.http.update_hz)) {
            return Err(invalid(
                file,
                "http.update_hz",
                format!("{} is not in [1, 50] Hz", self.http.update_hz),
            ));
        }
        positive(file, "http.header_timeout_s", self.http.header_timeout_s)?;
        positive(file, "http.write_timeout_s", self.http.write_timeout_s)?;
        positive(file, "http.idle_timeout_s", self.http.idle_timeout_s)?;
        if !(8192..=1 << 20).contains(&self.http.max_header_bytes) {
            return Err(invalid(
                file,
                "http.max_header_bytes",
                format!(
                    "{} is not in 8192..=1048576 (hyper's minimum buffer is 8192)",
                    self.http.max_header_bytes
                ),
            ));
        }
        positive(file, "page.stale_after_s", self.page.stale_after_s)?;
        if !(self.page.heading_sigma_warn_deg.is_finite() && self.page.heading_sigma_warn_deg > 0.0) {
            return Err(invalid(
                file,
                "page.heading_sigma_warn_deg",
                format!("{} is not a positive angle", self.page.heading_sigma_warn_deg),
            ));
        }
        Ok(())
    }
}

/// Load `file` as the config of `sinsd-web` (unknown keys name the daemons that take them).
pub fn load(file: &Path) -> Result<WebConfig, ConfigError> {
    sinsd::config::load::<WebConfig>(crate::NAME, file)
}

/// The shipped example, for the tests.
#[must_use]
pub fn example_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../deploy/config/web.toml")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(text: &str) -> (tempfile::TempDir, PathBuf) {
        let dir = tempfile::tempdir().expect("tempdir");
        let p = dir.path().join("web.toml");
        std::fs::write(&p, text).expect("write");
        (dir, p)
    }

    #[test]
    fn the_shipped_example_is_valid_and_listens_on_localhost() -> Result<(), ConfigError> {
        let c = load(&example_path())?;
        assert_eq!(c.http.addr().map(|a| a.ip().is_loopback()), Ok(true));
        assert_eq!(c.http, HttpConfig::default(), "the example spells out the defaults");
        assert_eq!(c.page, PageConfig::default());
        Ok(())
    }

    #[test]
    fn bad_files_name_the_key() {
        for (text, key) in [
            ("timing = \"lockstep\"\n", "timing"),
            ("[http]\nlisten = \"localhost\"\n", "http.listen"),
            ("[http]\nupdate_hz = 0.5\n", "http.update_hz"),
            ("[http]\nmax_clients = 0\n", "http.max_clients"),
            ("[http]\nmax_header_bytes = 100\n", "http.max_header_bytes"),
            ("[http]\nheader_timeout_s = -1.0\n", "http.header_timeout_s"),
            ("[page]\nstale_after_s = 0.0\n", "page.stale_after_s"),
            ("[http]\nport = 80\n", "port"),
            ("nav = \"nav.toml\"\n", "nav"),
        ] {
            let (_d, p) = write(text);
            let e = load(&p).expect_err(key);
            let m = e.to_string();
            assert!(m.contains(key) && m.contains("web.toml"), "{key}: {m}");
        }
        // A key of another daemon names it.
        let (_d, p) = write("[output]\nudp = \"127.0.0.1:1\"\n");
        let m = load(&p).expect_err("output").to_string();
        assert!(m.contains("sinsd-nmea-out"), "{m}");
    }
}
