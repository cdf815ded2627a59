use std::net::Ipv4Addr;
use std::path::Path;

use runtime::ConfigError;

use super::*;
use crate::ingest::{Gnss, Imu, Log};

fn parse<C: DaemonConfig>(daemon: &'static str, text: &str) -> Result<C, ConfigError> {
    let dir = tempfile::tempdir().expect("tmp");
    let p = dir.path().join("d.toml");
    std::fs::write(&p, text).expect("write");
    load(daemon, &p)
}

fn imu(text: &str) -> Result<Ingest<Imu>, ConfigError> {
    parse("sinsd-imu", text)
}

fn gnss(text: &str) -> Result<Ingest<Gnss>, ConfigError> {
    parse("sinsd-gnss", text)
}

#[test]
fn defaults_and_sources() -> Result<(), ConfigError> {
    let c = imu("[source]\nkind = \"inject\"\n")?;
    assert_eq!((c.timing, c.stall_timeout_s, c.source), (Timing::Realtime, 1.0, ImuSource::Inject));
    let c = gnss("timing = \"lockstep\"\n[source]\nkind = \"recording\"\ndir = \"rec\"\nspeed = 0\n")?;
    assert_eq!(c.timing, Timing::Lockstep);
    assert!(matches!(c.source, MeasurementSource::Recording(RecordingSource { speed, .. }) if speed == 0.0));
    let c: Integrator = parse("sinsd-integrator", "nav = \"nav.toml\"\n")?;
    assert_eq!((c.sensors, c.state_file), (Sensors::default(), None));
    assert!(resolve(Path::new("/etc/sinsd/x.toml"), &c.nav).ends_with("sinsd/nav.toml"));
    Ok(())
}

#[test]
fn bad_values_name_the_key() {
    let e = imu("stall_timeout_s = -1\n[source]\nkind = \"inject\"\n").expect_err("negative");
    assert!(e.to_string().contains("stall_timeout_s"), "{e}");
    let e = imu("[source]\nkind = \"serial\"\n").expect_err("unknown kind");
    assert!(e.to_string().contains("serial") && e.to_string().contains("source.kind"), "{e}");
    let e = gnss("[source]\nkind = \"recording\"\ndir = \"r\"\nspeed = -2\n").expect_err("speed");
    assert!(e.to_string().contains("source.speed"), "{e}");
    let e = gnss("").expect_err("no source");
    assert!(e.to_string().contains("`source`"), "{e}");
}

#[test]
fn nmea_sources() -> Result<(), ConfigError> {
    let c = gnss(
        "[source]\nkind = \"nmea\"\ntransport = \"udp\"\naddress = \"0.0.0.0:10110\"\nmulticast = \"239.192.0.1\"\nlatency_s = 0.05\n",
    )?;
    let MeasurementSource::Nmea(n) = c.source else { panic!("not nmea") };
    assert_eq!(
        (n.transport, n.multicast, n.latency_s, n.baud(), n.stale_after_s()),
        (NmeaTransport::Udp, Some(Ipv4Addr::new(239, 192, 0, 1)), 0.05, 4800, 0.5)
    );
    for (text, key) in [
        ("transport = \"udp\"\n", "source.address"),
        ("transport = \"tcp\"\naddress = \"receiver:2000\"\n", "source.address"),
        ("transport = \"serial\"\n", "source.device"),
        ("transport = \"file\"\n", "source.path"),
        ("transport = \"file\"\npath = \"x\"\nlatency_s = -1\n", "source.latency_s"),
        // Keys another transport uses would be ignored: refused.
        ("transport = \"udp\"\naddress = \"0.0.0.0:1\"\nbaud = 4800\n", "source.baud"),
        ("transport = \"serial\"\ndevice = \"/dev/ttyS0\"\nspeed = 2\n", "source.speed"),
        ("transport = \"udp\"\naddress = \"0.0.0.0:1\"\ninterface = \"10.0.0.2\"\n", "source.interface"),
    ] {
        let e = gnss(&format!("[source]\nkind = \"nmea\"\n{text}")).expect_err(text);
        assert!(e.to_string().contains(key), "{text}: {e}");
    }
    let e = gnss("[source]\nkind = \"nmea\"\ntransport = \"udp\"\naddress = \"0.0.0.0:1\"\nbogus = 1\n")
        .expect_err("unknown key");
    assert!(e.to_string().contains("source.bogus"), "{e}");
    let e = gnss(
        "timing = \"lockstep\"\n[source]\nkind = \"nmea\"\ntransport = \"udp\"\naddress = \"0.0.0.0:1\"\n",
    )
    .expect_err("live in lockstep");
    assert!(e.to_string().contains("realtime"), "{e}");
    // The log daemon has no epochs to call stale.
    let log = "[source]\nkind = \"nmea\"\ntransport = \"udp\"\naddress = \"0.0.0.0:1\"\nstale_after_s = 1\n";
    assert!(gnss(log).is_ok());
    let e = parse::<Ingest<Log>>("sinsd-log", log).expect_err("a GNSS key");
    assert!(e.to_string().contains("source.stale_after_s") && e.to_string().contains("sinsd-gnss"), "{e}");
    Ok(())
}

#[test]
fn imu_frame_sources() -> Result<(), ConfigError> {
    let c = imu("[source]\nkind = \"imu-frame\"\ntransport = \"serial\"\ndevice = \"/dev/ttyS1\"\n")?;
    let ImuSource::ImuFrame(n) = c.source else { panic!("not imu-frame") };
    assert_eq!(
        (n.transport, n.baud(), n.latency_s, n.max_slew_ppm),
        (FrameTransport::Serial, 460_800, 0.0, 100.0)
    );
    for (text, key) in [
        ("transport = \"udp\"\n", "source.address"),
        ("transport = \"tcp\"\naddress = \"imu:2000\"\n", "source.address"),
        ("transport = \"serial\"\n", "source.device"),
        ("transport = \"serial\"\ndevice = \"x\"\nmax_slew_ppm = 0\n", "source.max_slew_ppm"),
        ("transport = \"serial\"\ndevice = \"x\"\nlatency_s = 11\n", "source.latency_s"),
        ("transport = \"serial\"\ndevice = \"x\"\nbaud = 0\n", "source.baud"),
        ("transport = \"tcp\"\naddress = \"10.0.0.5:5600\"\ndevice = \"x\"\n", "source.device"),
        ("transport = \"serial\"\ndevice = \"x\"\nmulticast = \"239.192.0.1\"\n", "source.multicast"),
    ] {
        let e = imu(&format!("[source]\nkind = \"imu-frame\"\n{text}")).expect_err(text);
        assert!(e.to_string().contains(key), "{text}: {e}");
    }
    let e = imu("[source]\nkind = \"imu-frame\"\ntransport = \"file\"\n").expect_err("file");
    assert!(e.to_string().contains("file"), "{e}");
    // NMEA is the GNSS and log daemons' kind of source.
    let e =
        imu("[source]\nkind = \"nmea\"\ntransport = \"udp\"\naddress = \"0.0.0.0:1\"\n").expect_err("nmea");
    let m = e.to_string();
    assert!(m.contains("source.kind") && m.contains("sinsd-gnss, sinsd-log"), "{m}");
    Ok(())
}

#[test]
fn a_key_of_another_daemon_names_it() {
    let e = parse::<Integrator>("sinsd-integrator", "nav = \"n.toml\"\n[source]\nkind = \"inject\"\n")
        .expect_err("the ingest daemons' table");
    let m = e.to_string();
    assert!(m.contains("d.toml, line 2: unknown key `source` for sinsd-integrator"), "{m}");
    assert!(m.contains("it is a key of sinsd-imu, sinsd-gnss, sinsd-log"), "{m}");
    let e = parse::<Supervisor>("sinsd-supervisor", "nav = \"n.toml\"\nstate_file = \"s\"\n")
        .expect_err("restart");
    assert!(e.to_string().contains("it is a key of sinsd-integrator, sinsd-estimator"), "{e}");
    let e = imu("nav = \"n.toml\"\n[source]\nkind = \"inject\"\n").expect_err("nav");
    assert!(e.to_string().contains("sinsd-integrator, sinsd-estimator, sinsd-supervisor"), "{e}");
    let e =
        parse::<NmeaOut>("sinsd-nmea-out", "[advisor]\nenabled = false\n[output]\n").expect_err("advisor");
    assert!(e.to_string().contains("it is a key of sinsd-supervisor"), "{e}");
    let e = parse::<Estimator>("sinsd-estimator", "nav = \"n\"\n[sensors]\ngps = true\n").expect_err("typo");
    let m = e.to_string();
    assert!(m.contains("unknown key `sensors.gps` for sinsd-estimator (expected"), "{m}");
}

#[test]
fn a_state_file_applies_in_real_time_only() -> Result<(), ConfigError> {
    let text = "nav = \"n.toml\"\nstate_file = \"e.state\"\n";
    parse::<Estimator>("sinsd-estimator", text)?;
    let e = parse::<Estimator>("sinsd-estimator", &format!("timing = \"lockstep\"\n{text}"))
        .expect_err("a replay starts from its configuration");
    assert!(e.to_string().contains("state_file"), "{e}");
    Ok(())
}

/// Every file of `deploy/config` is what its daemon (or, for `nav.toml`, the
/// navigation) accepts; a file without a daemon here is an error too.
#[test]
fn every_shipped_config_parses() -> anyhow::Result<()> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../deploy/config");
    let mut seen = Vec::new();
    for entry in std::fs::read_dir(&dir)? {
        let p = entry?.path();
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or_default().to_string();
        match name.as_str() {
            "imu.toml" => {
                load::<Ingest<Imu>>("sinsd-imu", &p)?;
            }
            "gnss.toml" => {
                load::<Ingest<Gnss>>("sinsd-gnss", &p)?;
            }
            "log.toml" => {
                load::<Ingest<Log>>("sinsd-log", &p)?;
            }
            "integrator.toml" => {
                load::<Integrator>("sinsd-integrator", &p)?;
            }
            "estimator.toml" => {
                load::<Estimator>("sinsd-estimator", &p)?;
            }
            "supervisor.toml" => {
                load::<Supervisor>("sinsd-supervisor", &p)?;
            }
            "nmea-out.toml" => {
                load::<NmeaOut>("sinsd-nmea-out", &p)?;
            }
            "nav.toml" => {
                RunConfig::from_file(&p)?;
            }
            // sinsd-web's (daemons/web, which depends on this crate): its own test
            // `config::tests::the_shipped_example_is_valid_and_listens_on_localhost` parses it.
            "web.toml" => {}
            other => anyhow::bail!("deploy/config/{other}: no daemon reads it (add it to this test)"),
        }
        seen.push(name);
    }
    assert_eq!(seen.len(), 9, "{seen:?}");
    Ok(())
}

/// The filter's own mounting key would be overridden by `[imu]`'s: refused.
#[test]
fn the_estimator_mounting_key_is_refused_in_nav_toml() -> anyhow::Result<()> {
    let nav =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../deploy/config/nav.toml"))?;
    RunConfig::from_toml_str(&nav, "nav.toml")?;
    let text = nav.replace(
        "[estimator]\n",
        "[estimator]\nmounting_c_b_o = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]\n",
    );
    assert_ne!(text, nav);
    let e = RunConfig::from_toml_str(&text, "nav.toml").expect_err("refused");
    let m = e.to_string();
    assert!(m.contains("mounting_c_b_o") && m.contains("[imu] mounting_yaw_deg"), "{m}");
    Ok(())
}
