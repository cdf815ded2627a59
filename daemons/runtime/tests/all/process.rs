//! The example daemon as a real process: it receives IMU samples published by this
//! test, reports them in its health, and exits 0 on a process-directed SIGTERM
//! (which, the daemon being single-threaded, interrupts its `epoll_wait`: the EINTR
//! path) with a last report flagged STOPPING. `cargo test` builds the example first.

use crate::common;

use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;

use runtime::create_node;
use runtime::{EventLoop, Exit, Flow, Input, LoopOptions, PortConfig, Publisher, Subscriber, Systemd, Wake};
use shared_types::messages::{Header, Health, ImuSample};

fn example_binary() -> anyhow::Result<PathBuf> {
    // target/<profile>/deps/process-<hash> → target/<profile>/examples/daemon
    let exe = std::env::current_exe()?;
    let dir = exe.parent().and_then(|d| d.parent()).ok_or_else(|| anyhow::anyhow!("no target dir"))?;
    let bin = dir.join("examples").join("daemon");
    anyhow::ensure!(
        bin.exists(),
        "{} missing: build it with `cargo build -p runtime --examples`",
        bin.display()
    );
    Ok(bin)
}

/// Wait (in a WaitSet) for the first health report that satisfies `done`; the
/// 20 s stall deadline only turns a hang into a failure, it asserts no timing.
fn wait_health(sub: &Subscriber<Health>, mut done: impl FnMut(&Health) -> bool) -> anyhow::Result<Health> {
    let ev = EventLoop::new(LoopOptions {
        stall_timeout: Some(Duration::from_secs(20)),
        tick: None,
        ..LoopOptions::default()
    })?;
    let mut found = None;
    let inputs: [&dyn Input; 1] = [sub];
    let exit = ev.run(&inputs, None, &Systemd::without_watchdog(), |w| match w {
        Wake::Input(_) => {
            while let Ok(Some(h)) = sub.receive() {
                if done(&h) {
                    found = Some(h);
                    return Flow::Stop;
                }
            }
            Flow::Continue
        }
        _ => Flow::Stop,
    })?;
    anyhow::ensure!(exit == Exit::Requested, "loop ended by {exit:?}");
    found.ok_or_else(|| anyhow::anyhow!("no matching health report within the 20 s guard"))
}

#[test]
fn the_example_daemon_receives_reports_and_stops_cleanly_on_sigterm() -> anyhow::Result<()> {
    let domain = common::Domain::new("proc")?;
    let prefix = domain.cfg.global.prefix.to_string();
    let dir = tempfile::tempdir()?;
    let config = dir.path().join("daemon.toml");
    std::fs::write(
        &config,
        format!(
            "stall_timeout_s = 5.0\n[ipc]\nprefix = \"{prefix}\"\n[log]\nlevel = \"warn\"\njournald = \"off\"\n"
        ),
    )?;
    let (node, _) = create_node("test", &domain.cfg)?;
    let health = Subscriber::<Health>::create(&node, &PortConfig::realtime())?;
    let imu = Publisher::<ImuSample>::create(&node, &PortConfig::realtime())?;
    let mut child = Command::new(example_binary()?).arg("--config").arg(&config).spawn()?;

    let result = (|| -> anyhow::Result<Health> {
        // Its first report means its IMU subscriber exists.
        wait_health(&health, |h| h.daemon_name() == Ok("sinsd-example"))?;
        let last_t = 5 * 10_000_000;
        for i in 1..=5i64 {
            imu.send(ImuSample::new(
                Header::new(0, i * 10_000_000, 0, 0, 0),
                [0.0; 3],
                [0.0; 3],
                10_000_000,
            ))?;
        }
        let seen = wait_health(&health, |h| h.header.sensor_time_ns == last_t)?;
        assert_eq!(seen.drops, 0);
        let status = Command::new("kill").arg("-TERM").arg(child.id().to_string()).status()?;
        anyhow::ensure!(status.success(), "kill -TERM failed");
        wait_health(&health, |h| h.header.has(Health::STOPPING))
    })();
    let exit = child.wait()?;
    let last = result?;
    assert!(exit.success(), "SIGTERM is a clean exit, got {exit}");
    assert_eq!(last.header.sensor_time_ns, 5 * 10_000_000, "the last report keeps the latest input time");
    drop(imu);
    drop(health);
    drop(node);
    let left = common::shm_entries(&prefix);
    assert!(left.iter().all(|n| n.ends_with(".global_mgmt")), "services left in /dev/shm: {left:?}");
    Ok(())
}
