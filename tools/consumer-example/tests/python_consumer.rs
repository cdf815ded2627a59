//! The Python twin (python/): its ctypes layout and layout hash against the Rust
//! NavState (needs only `python3`), and, where iceoryx2's Python bindings of the pinned
//! release are installed, the Python consumer against `--publish-test`.
//!
//! Tests that lack their interpreter or package print why (`--nocapture` shows it) and
//! pass: CI must not depend on PyPI. `PYTHON=/path/to/venv/bin/python` selects the
//! interpreter (default `python3`).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{Publisher, assert_clean_and_remove_global_segment, assert_plausible_line, run_limited, show};
use shared_types::messages::{Header, NavState};
use shared_types::services::layout_hash_text;

fn python() -> String {
    std::env::var("PYTHON").unwrap_or_else(|_| "python3".to_string())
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

/// The interpreter, or `None` (with the reason printed) if it cannot run.
fn plain_python() -> Option<String> {
    let py = python();
    match Command::new(&py).arg("--version").output() {
        Ok(o) if o.status.success() => Some(py),
        Ok(o) => {
            eprintln!("skipped: `{py} --version` failed: {}", String::from_utf8_lossy(&o.stderr));
            None
        }
        Err(e) => {
            eprintln!("skipped: cannot run `{py}`: {e}");
            None
        }
    }
}

/// The interpreter if it imports iceoryx2 of the pinned release, else `None` with
/// the reason printed.
fn python_with_iceoryx2() -> Option<String> {
    let py = plain_python()?;
    let probe = "import importlib.metadata as m, iceoryx2; print(m.version('iceoryx2'))";
    let out = match Command::new(&py).args(["-c", probe]).output() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("skipped: cannot run `{py}`: {e}");
            return None;
        }
    };
    if !out.status.success() {
        eprintln!(
            "skipped: `{py}` cannot import iceoryx2 (pip install -r tools/consumer-example/python/requirements.txt \
             into a venv and set PYTHON to its python)"
        );
        return None;
    }
    let version = String::from_utf8_lossy(&out.stdout).trim().to_string();
    let pinned = pinned_version();
    if version != pinned {
        eprintln!(
            "skipped: `{py}` has iceoryx2 {version}, requirements.txt pins {pinned} (other shared-memory names)"
        );
        return None;
    }
    Some(py)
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
    let lock_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../Cargo.lock");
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
    let Some(py) = plain_python() else { return };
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
    let Some(py) = plain_python() else { return };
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
    let Some(py) = python_with_iceoryx2() else { return };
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
    let Some(py) = python_with_iceoryx2() else { return };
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
    let Some(py) = python_with_iceoryx2() else { return };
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
    let Some(py) = python_with_iceoryx2() else { return };
    let prefix = common::unique_prefix("pyabsent");
    let out = python_consumer(&py, &prefix, &["--count", "5"]);
    assert_eq!(out.status.code(), Some(1), "{}", show(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("does not exist") && stderr.contains("is sinsd running?"), "{stderr}");
    assert_clean_and_remove_global_segment(&prefix);
}
