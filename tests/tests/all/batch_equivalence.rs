//! The CSV path (`sinsctl run` on the files `sinsctl simulate` wrote) and the
//! in-memory path (`pipeline::Navigator` over `merge_rows` of the simulator's
//! `VecSink`) compute the same navigation, bit for bit. Expected: equality,
//! because the recording writers write shortest round-trip numbers and the
//! readers parse correctly rounded (docs/formats.md "Writers"), and both paths
//! use the one driver and merge (`pipeline::Navigator`, `pipeline::TimeMerge`).
//!
//! Data: the paper's case (sim `Scenario::default()`: sensor errors, Markov
//! current, GNSS until 0.3 h, then the log) for 30 min, with the 90° turn at
//! 20 min so the turn detector, the schedule and the log updates all run.

use e2e_tests::{Streams, Table, nav_output_values, run_in_memory, simulate_in_memory};
use pipeline::config::RunConfig;
use recording::Recording;
use sim::{Scenario, Turn};
use sinsctl_commands::run::run;
use sinsctl_commands::simulate::simulate;

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

#[test]
fn csv_and_in_memory_runs_agree_bit_for_bit() {
    let s = Scenario {
        duration_s: 1800.0,
        turns: vec![Turn { start_s: 1200.0, ..Turn::default() }],
        ..Scenario::default()
    };

    let tmp = tempfile::tempdir().expect("tempdir");
    let rec_dir = tmp.path().join("rec");
    simulate(&s, &rec_dir).expect("simulate");
    let mem = simulate_in_memory(&s).expect("simulate in memory");

    // Precondition: the files read back as exactly the simulator's rows.
    let rec = Recording::open(&rec_dir).expect("recording");
    let imu: Vec<_> = rec.imu().expect("imu").collect::<Result<_, _>>().expect("imu rows");
    let gnss: Vec<_> =
        rec.gnss().expect("gnss").expect("gnss.csv").collect::<Result<_, _>>().expect("gnss rows");
    let log: Vec<_> = rec.log().expect("log").expect("log.csv").collect::<Result<_, _>>().expect("log rows");
    assert!(imu == mem.imu, "imu.csv does not read back as the simulated rows");
    assert!(gnss == mem.gnss && log == mem.log, "gnss.csv/log.csv do not read back as the simulated rows");

    // One configuration for both paths: simulate's nav.toml, outputs at 10 Hz.
    let text = std::fs::read_to_string(rec_dir.join("nav.toml")).expect("nav.toml")
        + "\n[output]\nnav_rate_hz = 10\nestimates_rate_hz = 1\n";
    let cfg = RunConfig::from_toml_str(&text, "nav.toml").expect("cfg");

    let out = tmp.path().join("out");
    let summary = run(&rec_dir, cfg.clone(), &out).expect("csv run");
    let (nav, expected) = run_in_memory(cfg, &mem, Streams::ALL).expect("in-memory run");

    let nav_csv = Table::read(&out.join("nav.csv")).expect("nav.csv");
    assert_eq!(nav_csv.rows.len(), expected.nav.len());
    assert_eq!(nav_csv.rows.len(), 18_001, "30 min at 10 Hz plus the start row");
    for (i, (got, want)) in nav_csv.rows.iter().zip(&expected.nav).enumerate() {
        let want = nav_output_values(want);
        assert!(same_bits(got, &want), "nav row {i}: csv {got:?} vs memory {want:?}");
    }

    let est_csv = Table::read(&out.join("estimates.csv")).expect("estimates.csv");
    assert_eq!(est_csv.rows.len(), expected.estimates.len());
    for (i, (got, want)) in est_csv.rows.iter().zip(&expected.estimates).enumerate() {
        let mut w = vec![want.t_s];
        w.extend_from_slice(&want.values);
        w.extend_from_slice(&want.sigmas);
        assert!(same_bits(got, &w), "estimates row {i}: csv {got:?} vs memory {w:?}");
    }

    // events.csv: same times and kinds, in order (the kind is the second field; the
    // writer replaces commas in the detail, so only t_s and kind are compared).
    let events = std::fs::read_to_string(out.join("events.csv")).expect("events.csv");
    let csv_events: Vec<(f64, String)> = events
        .lines()
        .skip(1)
        .map(|l| {
            let mut f = l.splitn(3, ',');
            let t: f64 = f.next().and_then(|t| t.parse().ok()).expect("event time");
            (t, f.next().unwrap_or_default().to_owned())
        })
        .collect();
    let mem_events: Vec<(f64, String)> = expected.events.iter().map(|e| (e.t_s, e.kind.to_owned())).collect();
    assert_eq!(csv_events, mem_events);
    // The run exercised what it should: GNSS, log, a turn.
    let c = summary.counters;
    assert!(c.gnss_fixes > 1000 && c.log_samples > 1700 && c.turns == 1, "{c:?}");
    assert_eq!(c.filter_epochs, nav.counters().filter_epochs);
}
