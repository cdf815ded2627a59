//! The harness feeds the navigator one second at a time; that must be the same
//! computation as one `Navigator::run` over the whole recording (the merge
//! rule of `sinsctl run`, `pipeline::merge`). Checked bit for bit on a 4-minute run through GNSS end.

use paper::cases::{main_case, maneuver_on};
use paper::harness::{run_case, sample};
use pipeline::config::RunConfig;
use pipeline::{MemorySink, Navigator, merge_rows};
use sim::VecSink;
use sinsctl_commands::simulate::nav_toml_text;

#[test]
fn chunked_run_equals_one_whole_run() {
    let mut c = main_case(3).expect("embedded scenario parses");
    c.scenario.duration_s = 240.0;
    c.scenario.gnss.available_until_s = Some(120.0);
    let chunked = run_case(&c.name, &c.scenario, &[maneuver_on()], 1.0, c.start_error_deg).expect("runs");
    let last = chunked[0].samples.last().copied().expect("samples");

    let mut rec = VecSink::default();
    sim::simulate(&c.scenario, &mut rec).expect("simulates");
    let cfg =
        RunConfig::from_toml_str(&nav_toml_text(&rec.truth[0], &c.scenario), "nav.toml").expect("config");
    let mut nav = Navigator::new(cfg, true, true).expect("navigator");
    let mut sink = MemorySink::default();
    nav.run(&mut merge_rows(&rec.imu, Some(&rec.gnss), Some(&rec.log)), &mut sink).expect("navigates");
    assert_eq!(nav.skipped_before_start(), 0);
    let whole = sample(&nav, &rec.truth[rec.truth.len() - 1], &rec.sensor_truth[rec.sensor_truth.len() - 1])
        .expect("sample at the last epoch");
    assert_eq!(whole.t_s, last.t_s);
    assert_eq!(whole.phi, last.phi);
    assert_eq!(whole.p_att, last.p_att);
    assert_eq!(whole.drift_err_dph, last.drift_err_dph);
    assert_eq!(chunked[0].counters.filter_epochs, nav.counters().filter_epochs);
    // One sample per second, 0..240 s.
    assert_eq!(chunked[0].samples.len(), 241);
}
