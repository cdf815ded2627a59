//! The Python twin (python/): its ctypes layout and layout hash against the Rust
//! NavState, and the Python consumer, with iceoryx2's Python bindings of the pinned
//! release, against `--publish-test`.
//!
//! The interpreter: `$PYTHON`, else the venv that `.ci/python-venv` creates
//! (`target/py-venv`, with the pinned iceoryx2), else `python3`. A test whose
//! interpreter or package is missing fails and says how to install it: a test that
//! passed without running would hide a broken Python twin.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common::{
    Publisher, assert_clean_and_remove_global_segment, assert_plausible_line, run_limited, show,
};
use shared_types::messages::{Header, NavState};
use shared_types::services::layout_hash_text;

/// What to do when the interpreter or its iceoryx2 is missing.
const INSTALL: &str = "run `.ci/python-venv` (creates target/py-venv with the pinned iceoryx2) \
                       or set PYTHON to an interpreter that has it";

fn workspace_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn python() -> String {
    if let Some(p) = std::env::var_os("PYTHON") {
        return p.to_string_lossy().into_owned();
    }
    let venv = workspace_dir().join("target/py-venv/bin/python");
    if venv.exists() { venv.display().to_string() } else { "python3".to_string() }
}

fn python_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("python")
}

/// The iceoryx2 version pinned in python/requirements.txt.
fn pinned_version() -> String {
    let text = std::fs::read_to_string(python_dir().join("requirements.txt")).expect("read requirements.txt");
    text.lines()
        .find_map(|l| l.trim().strip_prefix("iceoryx2=="))
        .map(|v| v.trim().to_string())
        .expect("requirements.txt pins iceoryx2==<version>")
}

/// The interpreter; panics (the test fails) if it cannot run.
fn plain_python() -> String {
    let py = python();
    match Command::new(&py).arg("--version").output() {
        Ok(o) if o.status.success() => py,
        Ok(o) => panic!("`{py} --version` failed: {}; {INSTALL}", String::from_utf8_lossy(&o.stderr)),
        Err(e) => panic!("cannot run `{py}`: {e}; {INSTALL}"),
    }
}

/// The interpreter, which must import iceoryx2 of the pinned release (else the
/// test fails, saying which).
fn python_with_iceoryx2() -> String {
    let py = plain_python();
    let probe = "import importlib.metadata as m, iceoryx2; print(m.version('iceoryx2'))";
    let out = Command::new(&py)
        .args(["-c", probe])
        .output()
        .unwrap_or_else(|e| panic!("cannot run `{py}`: {e}; {INSTALL}"));
    assert!(
        out.status.success(),
        "`{py}` cannot import iceoryx2 ({}); {INSTALL}",
        String::from_utf8_lossy(&out.stderr).lines().last().unwrap_or_default()
    );
    let version = String::from_utf8_lossy(&out.stdout).trim().to_string();
    let pinned = pinned_version();
    assert_eq!(
        version, pinned,
        "`{py}` has iceoryx2 {version}, requirements.txt pins {pinned} (other shared-memory names); {INSTALL}"
    );
    py
}

fn python_consumer(py: &str, prefix: &str, args: &[&str]) -> std::process::Output {
    let mut cmd = Command::new(py);
    cmd.current_dir(python_dir()).arg("consumer.py").args(["--prefix", prefix]).args(args);
    run_limited(cmd, "the Python consumer")
}

#[test]
fn requirements_pin_the_iceoryx2_release_of_cargo_lock() {
    // Shared-memory names embed the full iceoryx2 version: the Python bindings must be
    // exactly the release the daemons are built with.
    let lock_path = workspace_dir().join("Cargo.lock");
    let lock = std::fs::read_to_string(&lock_path).expect("read the workspace Cargo.lock");
    let rust = lock
        .split("[[package]]")
        .find(|p| p.contains("\nname = \"iceoryx2\"\n"))
        .and_then(|p| p.lines().find_map(|l| l.strip_prefix("version = \"")?.strip_suffix('"')))
        .expect("iceoryx2 in Cargo.lock");
    assert_eq!(pinned_version(), rust, "python/requirements.txt and Cargo.lock disagree on iceoryx2");
}

#[test]
fn python_layout_strings_and_hash_are_the_rust_ones() {
    let py = plain_python();
    let mut cmd = Command::new(&py);
    cmd.current_dir(python_dir()).arg("nav_state.py");
    let out = run_limited(cmd, "nav_state.py");
    assert!(out.status.success(), "{}", show(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    let hash_line = format!("sinsd.layout_hash = {}", layout_hash_text(NavState::LAYOUT_HASH));
    assert_eq!(lines, [Header::LAYOUT, NavState::LAYOUT, hash_line.as_str()], "{}", show(&out));
}

#[test]
fn python_layout_check_refuses_a_drifted_mirror() {
    let py = plain_python();
    // Swap two fields of the mirror: the offset table must catch it.
    let probe = "import ctypes, nav_state as n\n\
                 f = list(n.NavState._fields_); f[6], f[7] = f[7], f[6]\n\
                 class NavState(ctypes.Structure):\n    _fields_ = f\n\
                 n.NavState = NavState\n\
                 try:\n    n.check_layout()\nexcept n.LayoutError as e:\n    print('refused:', e)\n";
    let mut cmd = Command::new(&py);
    cmd.current_dir(python_dir()).args(["-c", probe]);
    let out = run_limited(cmd, "the layout probe");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success() && stdout.starts_with("refused: NavState fields/offsets"), "{}", show(&out));
}

#[test]
fn python_consumer_receives_the_synthetic_attitude() {
    let py = python_with_iceoryx2();
    let prefix = common::unique_prefix("py");
    let publisher = Publisher::start(&prefix, &[]);
    let out = python_consumer(&py, &prefix, &["--count", "5"]);
    let (status, publisher_err) = publisher.stop();
    assert!(out.status.success(), "{}", show(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 2, "{}", show(&out));
    assert_plausible_line(lines[0]);
    assert_eq!(lines[1], "received 5 samples, lost 0 (sequence gaps)", "{}", show(&out));
    assert!(status.success(), "publisher: {status:?} {publisher_err}");
    assert_clean_and_remove_global_segment(&prefix);
}

#[test]
fn python_consumer_refuses_another_layout_hash_and_names_both() {
    let py = python_with_iceoryx2();
    let prefix = common::unique_prefix("pyhash");
    let publisher = Publisher::start(&prefix, &["--wrong-hash"]);
    let out = python_consumer(&py, &prefix, &["--count", "5"]);
    let _ = publisher.stop();
    assert_eq!(out.status.code(), Some(1), "{}", show(&out));
    assert!(out.stdout.is_empty(), "{}", show(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("layout mismatch on `sinsd/nav_state/v1`"), "{stderr}");
    assert!(stderr.contains(&format!("layout hash {}", layout_hash_text(NavState::LAYOUT_HASH))), "{stderr}");
    assert!(
        stderr.contains(&format!("sinsd.layout_hash = {}", layout_hash_text(!NavState::LAYOUT_HASH))),
        "{stderr}"
    );
    assert_clean_and_remove_global_segment(&prefix);
}

#[test]
fn python_consumer_refuses_another_payload_type() {
    let py = python_with_iceoryx2();
    let prefix = common::unique_prefix("pytype");
    let publisher = Publisher::start(&prefix, &["--wrong-type"]);
    let out = python_consumer(&py, &prefix, &["--count", "5"]);
    let _ = publisher.stop();
    assert_eq!(out.status.code(), Some(1), "{}", show(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("type mismatch on `sinsd/nav_state/v1`"), "{stderr}");
    assert_clean_and_remove_global_segment(&prefix);
}

#[test]
fn python_consumer_without_publisher_asks_whether_sinsd_runs() {
    let py = python_with_iceoryx2();
    let prefix = common::unique_prefix("pyabsent");
    let out = python_consumer(&py, &prefix, &["--count", "5"]);
    assert_eq!(out.status.code(), Some(1), "{}", show(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("does not exist") && stderr.contains("is sinsd running?"), "{stderr}");
    assert_clean_and_remove_global_segment(&prefix);
}

/// The Python twin of `roundtrip::consumer_and_publisher_survive_sigstop_and_sigcont`.
#[test]
fn python_consumer_survives_sigstop_and_sigcont() {
    let py = python_with_iceoryx2();
    let mut cmd = Command::new(&py);
    cmd.current_dir(python_dir()).arg("consumer.py");
    common::assert_consumer_survives_stop_and_continue(
        &common::unique_prefix("pystop"),
        cmd,
        "the Python consumer",
    );
}
