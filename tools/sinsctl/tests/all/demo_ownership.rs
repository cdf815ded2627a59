//! `sinsctl demo` owns its six daemons (issue 20, item 3): after a SIGTERM to it
//! (`timeout sinsctl demo …`, systemd, a `kill`) no daemon process and no
//! shared-memory entry of its iceoryx2 prefix remain; after a SIGKILL, which it
//! cannot catch, the daemons still die with it (parent-death signal). The demo
//! runs the built-in case in real time at 1×, so it is mid-run when signalled.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Liveness bound of each wait (a hung demo fails the test instead of hanging it).
const LIMIT: Duration = Duration::from_secs(180);

/// `sinsctl demo` in real time at 1× on 0.02 h (72 s) of the built-in case.
fn start_demo(out: &Path) -> Child {
    let log = std::fs::File::create(out.with_extension("log")).expect("log");
    Command::new(env!("CARGO_BIN_EXE_sinsctl"))
        .args(["demo", "--hours", "0.02", "--speed", "1", "--out"])
        .arg(out)
        .stdin(Stdio::null())
        .stdout(log.try_clone().expect("log"))
        .stderr(log)
        .spawn()
        .expect("start sinsctl demo")
}

/// The child processes of `pid` (all its threads' children).
fn children(pid: u32) -> Vec<u32> {
    let mut v = Vec::new();
    if let Ok(tasks) = std::fs::read_dir(format!("/proc/{pid}/task")) {
        for t in tasks.flatten() {
            if let Ok(s) = std::fs::read_to_string(t.path().join("children")) {
                v.extend(s.split_whitespace().filter_map(|p| p.parse::<u32>().ok()));
            }
        }
    }
    v
}

/// Whether `pid` is a live sinsd daemon (not gone, not a zombie, not a reused pid).
fn is_daemon(pid: u32) -> bool {
    let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else { return false };
    let state = stat.rsplit(')').next().and_then(|r| r.split_whitespace().next()).unwrap_or("");
    let cmd = std::fs::read(format!("/proc/{pid}/cmdline")).unwrap_or_default();
    let cmd = String::from_utf8_lossy(&cmd);
    state != "Z" && (cmd.contains("sinsd-") || cmd.contains("daemon"))
}

/// Wait until the demo navigates (its first progress line, "  0%  0.00 h of 0.02 h",
/// printed once the recorder has rows) and its six daemons run.
fn wait_running(demo: &mut Child, out: &Path) -> Vec<u32> {
    let start = Instant::now();
    loop {
        assert!(demo.try_wait().expect("wait").is_none(), "demo exited early: {}", log(out));
        let navigating = log(out).lines().any(|l| l.contains("% ") && l.contains(" h of "));
        let kids = children(demo.id());
        if navigating && kids.len() == 6 {
            return kids;
        }
        if navigating && start.elapsed() > Duration::from_secs(20) {
            panic!("demo navigating but {} of 6 daemons found as its children: {kids:?}", kids.len());
        }
        assert!(start.elapsed() < LIMIT, "demo not navigating after {LIMIT:?}: {}", log(out));
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn log(out: &Path) -> String {
    std::fs::read_to_string(out.with_extension("log")).unwrap_or_default()
}

fn signal(pid: u32, sig: &str) {
    let ok = Command::new("kill").args([sig, &pid.to_string()]).status().expect("kill").success();
    assert!(ok, "kill {sig} {pid}");
}

/// Files and directories of iceoryx2 whose name contains `prefix` (shared memory
/// in /dev/shm, the node and service files under /tmp/iceoryx2).
fn leftovers(prefix: &str) -> Vec<PathBuf> {
    fn walk(dir: &Path, prefix: &str, depth: usize, found: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else { return };
        for e in entries.flatten() {
            let p = e.path();
            if e.file_name().to_string_lossy().contains(prefix) {
                found.push(p.clone());
            }
            if depth > 0 && p.is_dir() {
                walk(&p, prefix, depth - 1, found);
            }
        }
    }
    let mut found = Vec::new();
    walk(Path::new("/dev/shm"), prefix, 0, &mut found);
    walk(Path::new("/tmp/iceoryx2"), prefix, 4, &mut found);
    found
}

fn wait_gone(pids: &[u32], what: &str) {
    let start = Instant::now();
    while pids.iter().any(|&p| is_daemon(p)) {
        assert!(start.elapsed() < LIMIT, "{what}: daemons still running: {pids:?}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn sigterm_to_demo_stops_its_daemons_and_removes_their_shared_memory() {
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("demo");
    let mut demo = start_demo(&out);
    // The run's prefix (sinsd::system::unique_prefix: the first of this process).
    let prefix = format!("sinsd_demo_{}_", demo.id());
    let daemons = wait_running(&mut demo, &out);
    assert!(!leftovers(&prefix).is_empty(), "the running system's shared memory is found under {prefix}");
    signal(demo.id(), "-TERM");
    let start = Instant::now();
    let status = loop {
        if let Some(s) = demo.try_wait().expect("wait") {
            break s;
        }
        assert!(start.elapsed() < LIMIT, "demo did not exit after SIGTERM: {}", log(&out));
        std::thread::sleep(Duration::from_millis(50));
    };
    // sinsctl itself waited for its daemons before exiting.
    let running: Vec<u32> = daemons.iter().copied().filter(|&p| is_daemon(p)).collect();
    assert!(running.is_empty(), "daemons left running: {running:?}\n{}", log(&out));
    assert_eq!(leftovers(&prefix), Vec::<PathBuf>::new(), "{}", log(&out));
    assert_eq!(status.code(), Some(1), "{}", log(&out));
    assert!(
        log(&out).contains("stopped by SIGTERM or SIGINT before the end of the recording"),
        "{}",
        log(&out)
    );
}

#[test]
fn sigkill_to_demo_takes_its_daemons_with_it() {
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("demo");
    let mut demo = start_demo(&out);
    let daemons = wait_running(&mut demo, &out);
    signal(demo.id(), "-KILL");
    let _ = demo.wait();
    // PR_SET_PDEATHSIG: each daemon gets SIGTERM and stops as it does under systemd.
    wait_gone(&daemons, "after SIGKILL of sinsctl demo");
    // What a SIGKILLed sinsctl held itself (its recorder node, the prefix's
    // segment) stays until a node of the prefix cleans the dead ones (as the next
    // start does); then nothing of the prefix is left.
    let prefix = format!("sinsd_demo_{}_0_", demo.id());
    let iox = runtime::IpcConfig::with_prefix(&prefix).iceoryx2(Path::new("--iceoryx2-config")).expect("cfg");
    let (node, cleanup) = runtime::create_node("demo-test-cleanup", &iox).expect("node");
    drop(node);
    runtime::remove_global_segment(&iox).expect("remove the segment");
    assert_eq!(leftovers(&prefix), Vec::<PathBuf>::new(), "after cleaning {cleanup:?}");
}
