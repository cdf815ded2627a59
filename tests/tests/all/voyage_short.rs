//! The 72-hour voyage (deploy/scenarios/voyage-72h.toml, `sinsd-voyage`)
//! compressed to 2 h with each of its ingredients once: turns (one inside the
//! GNSS outage), a 30 min GNSS outage, a spoofing ramp of 0.1 m/s² and a 5 min
//! log dropout, the changing current (σ 0.2 m/s, τ 2 h), automatic modes. The
//! simulator streams into the navigator (e2e_tests::voyage); nothing is stored.
//!
//! Asserted: nothing dropped (every IMU row integrated, every fix and log sample
//! received, one scored nav row per second); memory flat (VmRSS at 2 h within
//! 1 MB of 0.5 h: nothing in the loop grows with time); the position error in
//! the outage within 3 σ of the filter's own DRMS (consistency); no false alarm
//! and no missed detection of the injected faults. Measured (this commit, printed
//! with --nocapture) in the report below each assertion's bound.

use e2e_tests::voyage::{run_voyage, voyage_config};
use sim::Scenario;

fn scenario() -> Scenario {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../deploy/scenarios/voyage-72h.toml");
    let mut s = Scenario::from_file(std::path::Path::new(path)).expect("voyage-72h.toml");
    s.duration_s = 7200.0;
    let mut turns = s.turns.clone();
    turns.truncate(3);
    for (t, start) in turns.iter_mut().zip([1200.0, 3000.0, 4800.0]) {
        t.start_s = start;
    }
    s.turns = turns;
    s.gnss.outages = vec![[2400.0, 4200.0]];
    let f = &mut s.faults;
    f.gnss_ramp.truncate(1);
    f.gnss_ramp[0].start_s = 5400.0;
    f.gnss_ramp[0].end_s = 5700.0;
    f.log_dropout.truncate(1);
    f.log_dropout[0].start_s = 6300.0;
    f.log_dropout[0].end_s = 6600.0;
    f.log_stuck.clear();
    s
}

#[test]
fn two_hour_voyage_loses_nothing_stays_flat_and_is_consistent() {
    let s = scenario();
    let cfg = voyage_config(&s, "").expect("nav.toml");
    let r = run_voyage(&s, cfg, &[0.5, 2.0 - 1e-6]).expect("voyage");
    println!("{r}");
    assert_eq!(r.counters.imu_samples + 1, r.imu_rows, "IMU rows integrated");
    assert_eq!((r.counters.gnss_fixes, r.counters.log_samples), (r.gnss_rows, r.log_rows));
    assert_eq!((r.nav_rows, r.scored_rows), (7201, 7201));
    let [(_, a), (_, b)] = r.rss_kb[..] else { panic!("two RSS samples: {:?}", r.rss_kb) };
    assert!(b.abs_diff(a) < 1024, "VmRSS {a} kB at 0.5 h, {b} kB at 2 h");
    let o = r.outages[0];
    assert!(o.max_error_over_sigma < 3.0, "outage error vs σ: {o:?}");
    assert!(r.false_alarms.is_empty(), "false alarms: {:?}", r.false_alarms);
    assert!(r.missed.is_empty(), "missed: {:?}", r.missed);
}
