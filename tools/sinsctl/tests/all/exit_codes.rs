//! The `sinsctl` binary's exit codes and messages (cli.rs: 0 success, 1 runtime
//! failure such as bad input data, 2 configuration error), and that an error is
//! printed on stderr naming what is wrong — a CLI that prints an error and exits 0
//! would break every script that drives it.

use std::path::Path;
use std::process::{Command, Output};

fn sinsctl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sinsctl")).args(args).output().expect("spawn sinsctl")
}

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).expect("write");
}

const NAV_TOML: &str = "[initial]\nlat_deg = 59.9\nlon_deg = 30.3\nh_m = 0\nheading_deg = 0\n\
    pitch_deg = 0\nroll_deg = 0\nve_mps = 0\nvn_mps = 0\nvu_mps = 0\n";

/// A 3-row stationary imu.csv (values need not be physical for these checks).
const IMU: &str = "t_s,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_mps,dv_y_mps,dv_z_mps\n\
    0,0,0,0,0,0,0\n0.01,0,0,0,0,0,0.0981\n0.02,0,0,0,0,0,0.0981\n";

#[test]
fn a_good_run_exits_zero() {
    let tmp = tempfile::tempdir().expect("tempdir");
    write(tmp.path(), "imu.csv", IMU);
    write(tmp.path(), "nav.toml", NAV_TOML);
    let out = tmp.path().join("out");
    let o = sinsctl(&["run", tmp.path().to_str().expect("utf8"), "--out", out.to_str().expect("utf8")]);
    assert!(o.status.success(), "stderr: {}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("nav.csv").is_file());
}

#[test]
fn a_config_error_exits_two_and_names_the_key() {
    let tmp = tempfile::tempdir().expect("tempdir");
    write(tmp.path(), "imu.csv", IMU);
    write(tmp.path(), "nav.toml", &format!("{NAV_TOML}[output]\nnav_rate = 5\n"));
    let out = tmp.path().join("out");
    let o = sinsctl(&["run", tmp.path().to_str().expect("utf8"), "--out", out.to_str().expect("utf8")]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("nav_rate") && err.contains("nav.toml"), "stderr: {err}");
}

#[test]
fn bad_input_data_exits_one_and_names_file_line_and_column() {
    let tmp = tempfile::tempdir().expect("tempdir");
    write(tmp.path(), "imu.csv", &IMU.replace("0.02,0,0,0,0,0,0.0981", "0.02,0,0,0,x,0,0.0981"));
    write(tmp.path(), "nav.toml", NAV_TOML);
    let out = tmp.path().join("out");
    let o = sinsctl(&["run", tmp.path().to_str().expect("utf8"), "--out", out.to_str().expect("utf8")]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("imu.csv:4") && err.contains("dv_x_mps"), "stderr: {err}");
}

#[test]
fn a_usage_error_exits_two() {
    let o = sinsctl(&["run"]);
    assert_eq!(o.status.code(), Some(2), "clap's usage errors exit 2");
}
