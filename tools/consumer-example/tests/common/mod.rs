//! Helpers of the end-to-end tests: a synthetic publisher (`consumer-example
//! --publish-test`) under a prefix of the test's own, consumers run to completion
//! with a time limit, and the cleanup of the prefix's shared memory.

#![allow(dead_code, reason = "each test file uses its own subset")]

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// The binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_consumer-example");

/// Time limit of one consumer run and of the publisher's start.
pub const LIMIT: Duration = Duration::from_secs(30);

/// An iceoryx2 prefix no other test (nor a second run of this one) shares.
pub fn unique_prefix(test: &str) -> String {
    let nanos =
        std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.subsec_nanos());
    format!("cex_{test}_{}_{nanos}_", std::process::id())
}

/// Send SIGTERM (the way systemd stops a unit), so that the process drops its ports
/// and its node; std's `Child::kill` would send SIGKILL and leave stale resources.
pub fn terminate(child: &Child) {
    let _ = Command::new("kill").args(["-TERM", &child.id().to_string()]).status();
}

/// Wait for `child` at most `limit`; on timeout terminate it (then kill it) and fail.
pub fn wait_limited(child: &mut Child, limit: Duration, what: &str) -> ExitStatus {
    let start = Instant::now();
    loop {
        match child.try_wait() {
            Ok(Some(status)) => return status,
            Ok(None) if start.elapsed() < limit => std::thread::sleep(Duration::from_millis(20)),
            Ok(None) => {
                terminate(child);
                std::thread::sleep(Duration::from_millis(500));
                let _ = child.kill();
                let _ = child.wait();
                panic!("{what} did not finish within {limit:?}");
            }
            Err(e) => panic!("cannot wait for {what}: {e}"),
        }
    }
}

/// Run `cmd` to completion (at most [`LIMIT`]) and collect its output.
pub fn run_limited(mut cmd: Command, what: &str) -> Output {
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {what}: {e}"));
    // Read both pipes on threads so that a chatty child never blocks on a full pipe.
    let out = child.stdout.take().map(read_all);
    let err = child.stderr.take().map(read_all);
    let status = wait_limited(&mut child, LIMIT, what);
    let collect =
        |h: Option<std::thread::JoinHandle<Vec<u8>>>| h.and_then(|h| h.join().ok()).unwrap_or_default();
    Output { status, stdout: collect(out), stderr: collect(err) }
}

fn read_all(mut r: impl std::io::Read + Send + 'static) -> std::thread::JoinHandle<Vec<u8>> {
    std::thread::spawn(move || {
        let mut buf = Vec::new();
        let _ = r.read_to_end(&mut buf);
        buf
    })
}

/// The Rust consumer with `args` under `prefix`.
pub fn rust_consumer(prefix: &str, args: &[&str]) -> Output {
    let mut cmd = Command::new(BIN);
    cmd.args(["--prefix", prefix]).args(args);
    run_limited(cmd, "the Rust consumer")
}

/// A running `--publish-test`; stopped with SIGTERM when dropped.
pub struct Publisher {
    child: Child,
    prefix: String,
    stderr: Option<std::thread::JoinHandle<Vec<u8>>>,
}

impl Publisher {
    /// Start a synthetic publisher under `prefix` (with extra `args`, e.g.
    /// `--wrong-hash`) and wait for its "ready" line.
    pub fn start(prefix: &str, args: &[&str]) -> Self {
        let mut child = Command::new(BIN)
            .args(["--publish-test", "--prefix", prefix])
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start the publisher: {e}"));
        let stdout = child.stdout.take().expect("piped stdout");
        let stderr = child.stderr.take().map(read_all);
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                let _ = tx.send(line);
            }
        });
        let mut publisher = Self { child, prefix: prefix.to_string(), stderr };
        match rx.recv_timeout(LIMIT) {
            Ok(line) if line.starts_with("publish-test: ready") => publisher,
            other => {
                let err = publisher.stop_output();
                panic!("publisher not ready: {other:?}; stderr: {err}");
            }
        }
    }

    /// Stop with SIGTERM and return the exit status and stderr.
    pub fn stop(mut self) -> (ExitStatus, String) {
        terminate(&self.child);
        let status = wait_limited(&mut self.child, LIMIT, "the publisher");
        let err = self.stderr.take().and_then(|h| h.join().ok()).unwrap_or_default();
        (status, String::from_utf8_lossy(&err).into_owned())
    }

    fn stop_output(&mut self) -> String {
        terminate(&self.child);
        let _ = wait_limited(&mut self.child, LIMIT, "the publisher");
        let err = self.stderr.take().and_then(|h| h.join().ok()).unwrap_or_default();
        String::from_utf8_lossy(&err).into_owned()
    }

    /// Its process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// The prefix it publishes under.
    pub fn prefix(&self) -> &str {
        &self.prefix
    }
}

impl Drop for Publisher {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            terminate(&self.child);
            let _ = wait_limited(&mut self.child, Duration::from_secs(5), "the publisher");
        }
    }
}

/// Files of iceoryx2 under `prefix`: shared memory in /dev/shm and the files under
/// the default root path /tmp/iceoryx2/ (services, nodes, per-node directories).
pub fn leftovers(prefix: &str) -> Vec<PathBuf> {
    fn walk(dir: &Path, prefix: &str, depth: usize, found: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else { return };
        for entry in entries.flatten() {
            let path = entry.path();
            if entry.file_name().to_string_lossy().starts_with(prefix) {
                found.push(path);
            } else if depth > 0 && path.is_dir() {
                walk(&path, prefix, depth - 1, found);
            }
        }
    }
    let mut found = Vec::new();
    walk(Path::new("/dev/shm"), prefix, 0, &mut found);
    walk(Path::new("/tmp/iceoryx2"), prefix, 2, &mut found);
    found
}

/// After every process of `prefix` has exited: assert that iceoryx2 removed every
/// node, port and service of it, then remove the one segment that iceoryx2 0.10
/// keeps by design after the last node of a prefix (`…node.<version>.global_mgmt`, a
/// node counter it never unlinks; the daemons' runtime::remove_global_segment does
/// the same for isolated prefixes). Only for a prefix of this test's own.
pub fn assert_clean_and_remove_global_segment(prefix: &str) {
    assert!(prefix.starts_with("cex_"), "not a test prefix: {prefix}");
    let (global, rest): (Vec<PathBuf>, Vec<PathBuf>) = leftovers(prefix).into_iter().partition(|p| {
        p.parent() == Some(Path::new("/dev/shm")) && p.to_string_lossy().ends_with("global_mgmt")
    });
    for p in &global {
        let _ = std::fs::remove_file(p);
    }
    assert!(rest.is_empty(), "iceoryx2 resources left under `{prefix}`: {rest:?}");
}

/// Fields `key=value` of one output line.
pub fn field<'a>(line: &'a str, key: &str) -> Option<&'a str> {
    line.split_whitespace().find_map(|kv| kv.strip_prefix(key).and_then(|v| v.strip_prefix('=')))
}

/// Number in a field, without its unit suffix (`30.25deg` → 30.25).
pub fn number(line: &str, key: &str, unit: &str) -> f64 {
    let v = field(line, key).unwrap_or_else(|| panic!("no `{key}` in `{line}`"));
    let v = v.strip_suffix(unit).unwrap_or_else(|| panic!("`{key}={v}` lacks the unit {unit}"));
    v.parse().unwrap_or_else(|e| panic!("`{key}={v}` is not a number: {e}"))
}

/// Check one sample line of a consumer against what `--publish-test` sends: a
/// navigating ship, all outputs valid, heading 30° + 0.5°/s·t, pitch within ±1°, roll
/// within ±5°, heading rate +0.5°/s, 1σ heading 0.1°.
pub fn assert_plausible_line(line: &str) {
    let t = number(line, "t", "s");
    let heading = number(line, "heading", "deg");
    let pitch = number(line, "pitch", "deg");
    let roll = number(line, "roll", "deg");
    let rate = number(line, "heading_rate", "deg/s");
    let sigma = number(line, "sigma_heading", "deg");
    assert!(t >= 0.0, "{line}");
    let expected_heading = (30.0 + 0.5 * t).rem_euclid(360.0);
    assert!((heading - expected_heading).abs() < 0.011, "{line}: heading should be {expected_heading}");
    assert!(pitch.abs() <= 1.0 && roll.abs() <= 5.0, "{line}");
    assert!((rate - 0.5).abs() < 1e-9 && (sigma - 0.1).abs() < 1e-9, "{line}");
    assert_eq!(field(line, "mode"), Some("Navigating"), "{line}");
    assert_eq!(field(line, "aiding"), Some("Observation"), "{line}");
    assert_eq!(field(line, "valid"), Some("ATT|HDG|VEL|POS"), "{line}");
}

/// stdout and stderr of a run, for assertion messages.
pub fn show(out: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// Send `signal` (`STOP`, `CONT`, `TERM`) to `pid`.
pub fn send(pid: u32, signal: &str) {
    let _ = Command::new("kill").args([&format!("-{signal}"), &pid.to_string()]).status();
}

/// Run `cmd` (a consumer with `--count N`), and once it has printed its first
/// line stop it and the publisher (`SIGSTOP`, as Ctrl-Z or a debugger would) and
/// continue both (`SIGCONT`): each wait of theirs returns EINTR, which must not be
/// taken for a stop. The consumer's output, run to its end.
pub fn run_through_stop_and_continue(mut cmd: Command, publisher: &Publisher, what: &str) -> Output {
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {what}: {e}"));
    let stdout = child.stdout.take().expect("piped stdout");
    let err = child.stderr.take().map(read_all);
    let (tx, rx) = mpsc::channel();
    let reader = std::thread::spawn(move || {
        let mut lines = Vec::new();
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            if lines.is_empty() {
                let _ = tx.send(());
            }
            lines.push(line);
        }
        lines
    });
    // The first line: the consumer is subscribed and waiting in its WaitSet.
    if rx.recv_timeout(LIMIT).is_ok() {
        for pid in [child.id(), publisher.pid()] {
            send(pid, "STOP");
        }
        std::thread::sleep(Duration::from_millis(200));
        for pid in [publisher.pid(), child.id()] {
            send(pid, "CONT");
        }
    }
    let status = wait_limited(&mut child, LIMIT, what);
    let stdout = reader.join().unwrap_or_default().join("\n").into_bytes();
    Output { status, stdout, stderr: err.and_then(|h| h.join().ok()).unwrap_or_default() }
}

/// The Ctrl-Z drill of a consumer (issue 20, item 4): `cmd` (the Rust or the
/// Python consumer, `--prefix prefix --count 300` appended) against a test
/// publisher, both stopped and continued once the consumer is waiting
/// ([`run_through_stop_and_continue`]). 300 samples at 100 Hz take 3 s, so the
/// stop falls inside the run: the consumer must still end by its count, with
/// every sample counted as received or lost, and the publisher stop on SIGTERM
/// only.
pub fn assert_consumer_survives_stop_and_continue(prefix: &str, mut cmd: Command, what: &str) {
    cmd.args(["--prefix", prefix, "--count", "300"]);
    let publisher = Publisher::start(prefix, &[]);
    let out = run_through_stop_and_continue(cmd, &publisher, what);
    let (status, publisher_err) = publisher.stop();
    assert!(out.status.success(), "{}", show(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let last = stdout.lines().last().unwrap_or_default();
    assert!(last.starts_with("received 300 samples, lost "), "{}", show(&out));
    // The publisher was still publishing after SIGCONT (else the consumer would
    // not have reached 300) and stops on SIGTERM only.
    assert!(status.success(), "publisher: {status:?} {publisher_err}");
    assert_clean_and_remove_global_segment(prefix);
}
