//! `sinsctl run` on missing files (issue 20, item 5): each said once, with its
//! path and as what it is.

use std::process::Command;

fn run(args: &[&std::ffi::OsStr]) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_sinsctl")).arg("run").args(args).output().expect("sinsctl");
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn a_missing_recording_directory_is_reported_as_such() {
    let dir = tempfile::tempdir().expect("tmp");
    let rec = dir.path().join("no-such-recording");
    let (code, err) = run(&[rec.as_os_str(), "--out".as_ref(), dir.path().join("o").as_os_str()]);
    assert_eq!(code, Some(1), "{err}");
    assert_eq!(err.trim_end(), format!("sinsctl: error: {}: no such recording directory", rec.display()));
}

#[test]
fn a_missing_nav_toml_is_said_once_with_its_path() {
    let dir = tempfile::tempdir().expect("tmp");
    let (code, err) = run(&[dir.path().as_os_str(), "--out".as_ref(), dir.path().join("o").as_os_str()]);
    assert_eq!(code, Some(1), "{err}");
    let nav = dir.path().join("nav.toml");
    assert_eq!(
        err.trim_end(),
        format!(
            "sinsctl: error: {}: no such navigation config (the recording's own; give another with --config)",
            nav.display()
        )
    );
    let other = dir.path().join("other.toml");
    let (code, err) = run(&[
        dir.path().as_os_str(),
        "--config".as_ref(),
        other.as_os_str(),
        "--out".as_ref(),
        dir.path().join("o").as_os_str(),
    ]);
    assert_eq!(code, Some(1), "{err}");
    assert_eq!(err.trim_end(), format!("sinsctl: error: {}: no such navigation config", other.display()));
    assert_eq!(err.matches("No such file").count(), 0, "{err}");
}
