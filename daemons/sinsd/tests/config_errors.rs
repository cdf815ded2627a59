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
    assert!(err.contains("[source]"), "{err}");
    clean("sinsd_cfgtest2_");
    let (code, err) = run(env!("CARGO_BIN_EXE_sinsd-imu"), "[source]\nkind = \"serial\"\n");
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("serial"), "{err}");
    for b in [env!("CARGO_BIN_EXE_sinsd-log"), env!("CARGO_BIN_EXE_sinsd-supervisor")] {
        let (code, _) = run(b, "stall_timeout_s = 0\n");
        assert_eq!(code, Some(2));
    }
}
