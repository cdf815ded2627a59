//! The six daemons in lockstep produce byte-identical `nav.csv` and
//! `estimates.csv` to the in-process `sinsctl run` on the same recording and
//! config (issue 4, "Two timing modes, one result").
//!
//! Expected value: equality of the files, byte for byte. Why it holds: both paths
//! convert the rows to the same messages (`pipeline::convert`), run the same nodes
//! (`pipeline::{IntegratorNode, SupervisorNode, EstimatorNode}`) in the same order
//! (lockstep watermarks and epoch hand-shakes, docs/daemons.md), pass f64 values
//! through shared memory unchanged, and write with the same writer.
//!
//! Data: the paper's case (sensor errors, Markov current, GNSS for the first
//! 600 s, then the log) for 40 min with a 90° turn at 20 min — the turn detector,
//! the estimation window, the GNSS-to-log switch and the log updates all run.
//! The real `sinsd-*` binaries are spawned (each with its own iceoryx2 prefix).

use std::path::{Path, PathBuf};

use e2e_tests::daemon_binaries;
use sim::{Scenario, Turn};
use sinsctl::commands::simulate::simulate;
use sinsd::Timing;
use sinsd::system::launch::DaemonCommand;
use sinsd::system::replay::Speed;
use sinsd::system::{SystemRun, run_system, unique_prefix};

fn run_daemons(
    rec: &Path,
    nav_toml: &Path,
    out: &Path,
    timing: Timing,
    speed: Speed,
) -> sinsd::system::SystemRunSummary {
    let mut sink = sinsctl::commands::run::FileOutputs::create(out, true).expect("outputs");
    let run = SystemRun {
        recording: rec.to_path_buf(),
        nav_toml: nav_toml.to_path_buf(),
        work: out.join("daemons"),
        timing,
        speed,
        command: DaemonCommand::Binaries(daemon_binaries()),
        prefix: unique_prefix("e2e"),
    };
    let s = run_system(&run, &mut sink, |_| {}).expect("system run");
    sink.flush().expect("flush");
    assert_no_shared_memory_left(&run.prefix);
    s
}

fn assert_no_shared_memory_left(prefix: &str) {
    let left: Vec<String> = std::fs::read_dir("/dev/shm")
        .expect("/dev/shm")
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .filter(|n| n.starts_with(prefix))
        .collect();
    assert!(left.is_empty(), "left in /dev/shm: {left:?}");
}

fn recording(tmp: &Path) -> (PathBuf, PathBuf) {
    let mut s = Scenario {
        duration_s: 2400.0,
        turns: vec![Turn { start_s: 1200.0, ..Turn::default() }],
        ..Scenario::default()
    };
    s.gnss.available_until_s = Some(600.0);
    let rec = tmp.join("rec");
    simulate(&s, &rec).expect("simulate");
    // Outputs at 10 Hz: more rows compared than the default.
    let nav_toml = tmp.join("nav.toml");
    let text = std::fs::read_to_string(rec.join("nav.toml")).expect("nav.toml")
        + "\n[output]\nnav_rate_hz = 10\nestimates_rate_hz = 1\n";
    std::fs::write(&nav_toml, text).expect("write nav.toml");
    (rec, nav_toml)
}

#[test]
fn lockstep_daemons_write_the_same_bytes_as_sinsctl_run() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let (rec, nav_toml) = recording(tmp.path());
    let batch = tmp.path().join("batch");
    let summary =
        sinsctl::commands::run::run_with_config_file(&rec, Some(&nav_toml), &batch).expect("batch run");
    assert_eq!(summary.counters.turns, 1, "the scenario's turn is detected");
    assert!(summary.counters.gnss_fixes >= 600 && summary.counters.log_samples >= 2400);

    let sys = tmp.path().join("daemons");
    let s = run_daemons(&rec, &nav_toml, &sys, Timing::Lockstep, Speed::Max);
    assert_eq!(s.imu_samples, 240_001, "every IMU row replayed");
    assert_eq!(s.recorded.drops, 0, "lockstep loses nothing");
    assert_eq!(s.recorded.samples, 240_001, "every sample joined");
    for f in ["nav.csv", "estimates.csv"] {
        let a = std::fs::read(batch.join(f)).expect("batch file");
        let b = std::fs::read(sys.join(f)).expect("daemon file");
        assert!(a.len() > 10_000, "{f} has rows");
        if a != b {
            let la: Vec<&[u8]> = a.split(|c| *c == b'\n').collect();
            let lb: Vec<&[u8]> = b.split(|c| *c == b'\n').collect();
            let i = la.iter().zip(&lb).position(|(x, y)| x != y).unwrap_or(la.len().min(lb.len()));
            panic!(
                "{f} differs first at line {} (batch {} lines, daemons {} lines):\n batch:   {}\n daemons: {}",
                i + 1,
                la.len(),
                lb.len(),
                String::from_utf8_lossy(la.get(i).copied().unwrap_or_default()),
                String::from_utf8_lossy(lb.get(i).copied().unwrap_or_default())
            );
        }
    }
}
