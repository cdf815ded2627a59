//! The end-to-end test of issue 21: the six daemons in real time on a simulated
//! recording (their own iceoryx2 prefix), `sinsd-web` beside them, the page in
//! headless Chromium; from the rendered DOM:
//!
//! 1. heading, pitch and roll follow the replay: every value the page shows is
//!    bit for bit the `NavState` of the sensor time it shows (the test subscribes
//!    to `NavState` itself; JSON carries f64 exactly), its text that value to two
//!    decimals, and the shown time advances from read to read (the page updates
//!    without reloading); the lag behind the newest sample is reported and
//!    bounded by 2 s of sensor time (20 update periods at the replay speed of 1×:
//!    generous for a loaded machine);
//! 2. `kill -9` of `sinsd-gnss` turns its row "stale" (no health report for the
//!    page's `stale_after_s` = 3 s) and raises the "sinsd-gnss lost" alarm, while
//!    `sinsd-imu` stays "ok".
//!
//! It saves a screenshot (`$CARGO_TARGET_TMPDIR/sinsd-web.png`, and
//! `$SINSD_WEB_SCREENSHOT` if set: docs/figures/web-status.png is made so).
//! Needs the `sinsd-*` daemon binaries (built by the workspace test run, or
//! `cargo build -p sinsd`) and Debian's chromium.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use runtime::{IpcConfig, PortConfig, Subscriber, create_node, remove_global_segment};
use shared_types::messages::NavState;
use sim::{Scenario, Turn};
use sinsd::Timing;
use sinsd::config::Sensors;
use sinsd::system::launch::{DaemonCommand, System, SystemSpec, health_subscriber, signal};
use sinsd::system::replay::{Replay, Speed};
use sinsd::system::unique_prefix;

use crate::cdp::Browser;

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").and_then(|l| l.local_addr()).expect("free port").port()
}

/// `sinsd-web` as a process; SIGTERM and wait on drop.
struct Web(Child);

impl Drop for Web {
    fn drop(&mut self) {
        signal(self.0.id(), rustix::process::Signal::TERM);
        let deadline = Instant::now() + Duration::from_secs(10);
        while self.0.try_wait().ok().flatten().is_none() && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn start_web(work: &Path, prefix: &str, port: u16) -> Web {
    let cfg = work.join("web.toml");
    std::fs::write(
        &cfg,
        format!(
            "timing = \"realtime\"\nstall_timeout_s = 3.0\n[ipc]\nprefix = {prefix:?}\n[log]\nlevel = \"info\"\n\
             journald = \"off\"\n[http]\nlisten = \"127.0.0.1:{port}\"\nupdate_hz = 10.0\n[page]\nstale_after_s = 3.0\n"
        ),
    )
    .expect("web.toml");
    let log = std::fs::File::create(work.join("sinsd-web.log")).expect("log");
    Web(Command::new(env!("CARGO_BIN_EXE_sinsd-web"))
        .arg("--config")
        .arg(&cfg)
        .stdin(Stdio::null())
        .stdout(log.try_clone().expect("log"))
        .stderr(log)
        .spawn()
        .expect("start sinsd-web"))
}

/// GET `/api/state` until it answers (the daemon is up).
fn wait_http(port: u16, web: &mut Web, work: &Path) {
    use std::io::{Read, Write};
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        if let Ok(mut s) = std::net::TcpStream::connect(("127.0.0.1", port)) {
            let _ = s.set_read_timeout(Some(Duration::from_secs(10)));
            let _ = s.write_all(b"GET /api/state HTTP/1.1\r\nhost: x\r\nconnection: close\r\n\r\n");
            let mut r = String::new();
            let _ = s.read_to_string(&mut r);
            if r.starts_with("HTTP/1.1 200") {
                return;
            }
        }
        if let Ok(Some(st)) = web.0.try_wait() {
            let log = std::fs::read_to_string(work.join("sinsd-web.log")).unwrap_or_default();
            panic!("sinsd-web exited with {st}:\n{log}");
        }
        assert!(Instant::now() < deadline, "sinsd-web did not answer within 60 s");
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// What the page shows: sensor time and the three angles (raw values and text).
const READ_ATTITUDE: &str = "JSON.stringify({t: document.getElementById('nav-time').dataset.t, \
    h: document.getElementById('heading').dataset.value, ht: document.getElementById('heading').textContent, \
    p: document.getElementById('pitch').dataset.value, pt: document.getElementById('pitch').textContent, \
    r: document.getElementById('roll').dataset.value, rt: document.getElementById('roll').textContent, \
    seq: document.body.dataset.seq})";

fn state_of(b: &mut Browser, daemon: &str) -> String {
    b.eval(&format!(
        "(() => {{ const c = document.querySelector('tr[data-name=\"{daemon}\"] td.state'); return c ? c.textContent : ''; }})()"
    ))
    .as_str()
    .unwrap_or_default()
    .to_string()
}

#[test]
fn the_page_follows_the_replay_and_shows_a_killed_sensor_daemon_stale() {
    let tmp = tempfile::tempdir().expect("tempdir");
    // 50 s of the paper's ship with a turn from 10 s: GNSS throughout.
    let s = Scenario {
        duration_s: 50.0,
        turns: vec![Turn { start_s: 10.0, ..Turn::default() }],
        ..Scenario::default()
    };
    let rec = tmp.path().join("rec");
    sinsctl_commands::simulate::simulate(&s, &rec).expect("simulate");
    let prefix = unique_prefix("webtest");
    let iox = IpcConfig::with_prefix(&prefix).iceoryx2(&rec.join("nav.toml")).expect("iceoryx2 config");
    let work = tmp.path().join("daemons");
    {
        let (node, _) = create_node("web-e2e", &iox).expect("node");
        let mut replay =
            Replay::prepare(&rec, &iox, PortConfig::realtime(), Speed::Times(1.0)).expect("replay");
        let health = health_subscriber(&node).expect("health");
        let spec = SystemSpec {
            work: work.clone(),
            nav_toml: std::path::absolute(rec.join("nav.toml")).expect("path"),
            timing: Timing::Realtime,
            sensors: Sensors { gnss: true, log: true },
            prefix: prefix.clone(),
            command: DaemonCommand::Binaries(e2e_tests::daemon_binaries()),
        };
        let mut system = System::start(&spec).expect("daemons");
        system.wait_ready(&health, Duration::from_secs(60)).expect("daemons ready");
        let navs: Subscriber<NavState> = Subscriber::create(&node, &PortConfig::realtime()).expect("nav");
        let port = free_port();
        let mut web = start_web(&work, &prefix, port);
        wait_http(port, &mut web, &work);
        replay.go();
        let mut browser = Browser::open(&format!("http://127.0.0.1:{port}/"), 1400, 1900);

        // Every NavState the test saw, by sensor time [ns].
        let mut seen: BTreeMap<i64, NavState> = BTreeMap::new();
        let drain = |seen: &mut BTreeMap<i64, NavState>| {
            navs.drain(|n| {
                seen.insert(n.header.sensor_time_ns, n);
            })
            .expect("nav receive");
            while seen.len() > 6000 {
                seen.pop_first();
            }
        };
        // The page has a solution.
        let deadline = Instant::now() + Duration::from_secs(90);
        // (null-safe: the first evaluations may run before the page has loaded)
        let shows_time = "(() => { const e = document.getElementById('nav-time'); return e && e.dataset.t ? e.dataset.t : ''; })()";
        while browser.eval(shows_time).as_str().unwrap_or_default().is_empty() {
            drain(&mut seen);
            assert!(Instant::now() < deadline, "the page showed no solution within 90 s");
            std::thread::sleep(Duration::from_millis(50));
        }

        // 1. The values follow the replay.
        let mut shown: Vec<(f64, f64)> = Vec::new(); // (shown t, lag behind the newest sample) [s]
        let mut matched = 0;
        let deadline = Instant::now() + Duration::from_secs(120);
        while matched < 20 {
            assert!(Instant::now() < deadline, "only {matched} page reads matched a NavState in 120 s");
            drain(&mut seen);
            let v: serde_json::Value =
                serde_json::from_str(browser.eval(READ_ATTITUDE).as_str().expect("string"))
                    .expect("page JSON");
            drain(&mut seen);
            let num = |k: &str| v[k].as_str().and_then(|s| s.parse::<f64>().ok());
            let Some(t) = num("t") else { continue };
            let t_ns = (t * 1e9).round() as i64;
            // The sample may be older than what the test's queue still holds only
            // if the test fell behind; then read again.
            let Some(n) = seen.get(&t_ns).copied() else { continue };
            for (raw, text, want) in [("h", "ht", n.heading), ("p", "pt", n.pitch), ("r", "rt", n.roll)] {
                let got = num(raw).expect("a number");
                // Exact: JSON carries the f64 of `to_degrees()` unchanged.
                assert_eq!(got, want.to_degrees(), "{raw} at t = {t} s");
                let shown_text: f64 =
                    v[text].as_str().and_then(|s| s.trim_end_matches('°').parse().ok()).expect("text number");
                assert!((shown_text - got).abs() <= 0.005 + 1e-9, "{text} {shown_text} vs {got}");
            }
            let newest = *seen.keys().next_back().expect("samples") as f64 / 1e9;
            if shown.last().is_none_or(|(last, _)| t > *last) {
                shown.push((t, newest - t));
            }
            matched += 1;
            std::thread::sleep(Duration::from_millis(150));
        }
        assert!(shown.len() >= 5, "the page's time advanced only {} times in {matched} reads", shown.len());
        let mut lags: Vec<f64> = shown.iter().map(|s| s.1).collect();
        lags.sort_by(f64::total_cmp);
        let median = lags[lags.len() / 2];
        eprintln!(
            "page vs newest NavState: {} distinct times shown; lag median {:.3} s, max {:.3} s of sensor time",
            shown.len(),
            median,
            lags[lags.len() - 1]
        );
        assert!(median <= 2.0, "the page lags {median} s behind the replay");

        // 2. A killed sensor daemon turns stale.
        assert_eq!(state_of(&mut browser, "sinsd-gnss"), "ok");
        let pid = system.pid("sinsd-gnss").expect("gnss pid");
        signal(pid, rustix::process::Signal::KILL);
        let killed = Instant::now();
        let deadline = killed + Duration::from_secs(60);
        while state_of(&mut browser, "sinsd-gnss") != "stale" {
            assert!(Instant::now() < deadline, "sinsd-gnss not shown stale 60 s after kill -9");
            std::thread::sleep(Duration::from_millis(100));
        }
        let alarm = browser.eval(
            "(() => { const a = document.querySelector('#alarms li[data-id=\"lost:sinsd-gnss\"]'); return a ? a.className + '|' + a.textContent : ''; })()",
        );
        let alarm = alarm.as_str().unwrap_or_default();
        assert!(alarm.starts_with("alarm|ALARM: sinsd-gnss lost"), "{alarm}");
        assert_eq!(state_of(&mut browser, "sinsd-imu"), "ok", "the other daemons stay ok");
        eprintln!("sinsd-gnss shown stale {:.1} s after kill -9", killed.elapsed().as_secs_f64());

        // Wait one more history point so that the plots have something, then the screenshot.
        std::thread::sleep(Duration::from_millis(1500));
        let png = browser.screenshot();
        assert!(png.starts_with(b"\x89PNG"), "a PNG");
        let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("sinsd-web.png");
        std::fs::write(&out, &png).expect("screenshot");
        if let Some(p) = std::env::var_os("SINSD_WEB_SCREENSHOT") {
            std::fs::write(p, &png).expect("screenshot copy");
        }
        eprintln!("screenshot: {}", out.display());
        drop(browser);
        drop(web);
        system.stop();
        // The replay ends with its recording (50 s at 1×).
        replay.join().expect("replay");
    }
    if let Err(e) = remove_global_segment(&iox) {
        eprintln!("removing the test's iceoryx2 segment: {e}");
    }
}
