//! A daemon refuses a bad configuration with exit status 2 (which the systemd
//! units list in `RestartPreventExitStatus=`: restarting cannot fix a file) and a
//! message naming the file and the key; it never starts half-configured.

use std::process::Command;

/// Remove what iceoryx2 keeps per prefix once the daemon (the prefix's only user) is gone.
fn clean(prefix: &str) {
    let iox = runtime::IpcConfig::with_prefix(prefix)
        .iceoryx2(std::path::Path::new("test"))
        .expect("iceoryx2 config");
    runtime::remove_global_segment(&iox).expect("remove the global segment");
}

fn run(bin: &str, config_text: &str) -> (Option<i32>, String) {
    let dir = tempfile::tempdir().expect("tempdir");
    let cfg = dir.path().join("d.toml");
    std::fs::write(&cfg, config_text).expect("write config");
    let out = Command::new(bin).arg("--config").arg(&cfg).output().expect("spawn daemon");
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn unknown_key_is_exit_2_naming_the_key() {
    let (code, err) =
        run(env!("CARGO_BIN_EXE_sinsd-integrator"), "timing = \"lockstep\"\nnavv = \"nav.toml\"\n");
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("navv") && err.contains("d.toml"), "{err}");
}

#[test]
fn missing_nav_config_is_exit_2() {
    let (code, err) = run(env!("CARGO_BIN_EXE_sinsd-estimator"), "[ipc]\nprefix = \"sinsd_cfgtest_\"\n");
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("`nav`"), "{err}");
    clean("sinsd_cfgtest_");
}

#[test]
fn ingest_without_source_is_exit_2() {
    let (code, err) = run(env!("CARGO_BIN_EXE_sinsd-gnss"), "[ipc]\nprefix = \"sinsd_cfgtest2_\"\n");
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("`source`"), "{err}");
    let (code, err) = run(env!("CARGO_BIN_EXE_sinsd-imu"), "[source]\nkind = \"serial\"\n");
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("serial"), "{err}");
    for b in [env!("CARGO_BIN_EXE_sinsd-log"), env!("CARGO_BIN_EXE_sinsd-supervisor")] {
        let (code, _) = run(b, "stall_timeout_s = 0\n");
        assert_eq!(code, Some(2));
    }
}

/// Every daemon refuses a misspelt key and a key of another daemon's file, with
/// exit status 2, naming the file, the key and (for a misplaced one) the daemons
/// whose file it belongs in. The file is refused before any port exists, so
/// nothing is left in /dev/shm.
#[test]
fn every_daemon_refuses_a_wrong_key_naming_file_and_key() {
    let source = "[source]\nkind = \"inject\"\n";
    let nav = "nav = \"nav.toml\"\n";
    let output = "[output]\nudp = \"127.0.0.1:10110\"\n[output.rates_hz]\nHDT = 10.0\n";
    // (daemon, its own valid keys, a key of another daemon, whose it is)
    let cases = [
        ("sinsd-imu", env!("CARGO_BIN_EXE_sinsd-imu"), source, nav, "sinsd-integrator"),
        (
            "sinsd-gnss",
            env!("CARGO_BIN_EXE_sinsd-gnss"),
            source,
            "[sensors]\ngnss = true\n",
            "sinsd-integrator",
        ),
        (
            "sinsd-log",
            env!("CARGO_BIN_EXE_sinsd-log"),
            source,
            "[advisor]\nenabled = false\n",
            "sinsd-supervisor",
        ),
        ("sinsd-integrator", env!("CARGO_BIN_EXE_sinsd-integrator"), nav, source, "sinsd-imu"),
        ("sinsd-estimator", env!("CARGO_BIN_EXE_sinsd-estimator"), nav, output, "sinsd-nmea-out"),
        (
            "sinsd-supervisor",
            env!("CARGO_BIN_EXE_sinsd-supervisor"),
            nav,
            "state_file = \"s\"\n",
            "sinsd-estimator",
        ),
        ("sinsd-nmea-out", env!("CARGO_BIN_EXE_sinsd-nmea-out"), output, nav, "sinsd-supervisor"),
    ];
    for (daemon, bin, own, foreign, owner) in cases {
        let (code, err) = run(bin, &format!("stall_timeout = 1.0\n{own}"));
        assert_eq!(code, Some(2), "{daemon}: {err}");
        assert!(
            err.contains("d.toml, line 1: unknown key `stall_timeout` for ") && err.contains(daemon),
            "{daemon}: {err}"
        );
        let (code, err) = run(bin, &format!("{foreign}{own}"));
        assert_eq!(code, Some(2), "{daemon}: {err}");
        assert!(err.contains("d.toml, line 1: unknown key") && err.contains(owner), "{daemon}: {err}");
    }
}

/// `[estimator] mounting_c_b_o` in the navigation config is refused by the daemons
/// that read it, naming the key and where the mounting is configured.
#[test]
fn the_estimator_mounting_key_is_exit_2() {
    let dir = tempfile::tempdir().expect("tempdir");
    let nav = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../deploy/config/nav.toml"))
        .expect("deploy/config/nav.toml")
        .replace(
            "[estimator]\n",
            "[estimator]\nmounting_c_b_o = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]\n",
        );
    std::fs::write(dir.path().join("nav.toml"), nav).expect("write nav.toml");
    let cfg = dir.path().join("d.toml");
    std::fs::write(&cfg, "nav = \"nav.toml\"\n[ipc]\nprefix = \"sinsd_cfgtest3_\"\n").expect("write config");
    for bin in [env!("CARGO_BIN_EXE_sinsd-estimator"), env!("CARGO_BIN_EXE_sinsd-integrator")] {
        let out = Command::new(bin).arg("--config").arg(&cfg).output().expect("spawn daemon");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains("mounting_c_b_o") && err.contains("[imu] mounting_yaw_deg"), "{err}");
    }
    clean("sinsd_cfgtest3_");
}
