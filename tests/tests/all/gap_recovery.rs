//! IMU gaps in which samples are truly lost (a crashed `sinsd-imu` restarted, a
//! cable), in process through the navigator `sinsctl run` uses: the integrator
//! carries the solution across (heading along the trend of the last seconds,
//! re-level from the specific force, velocity and position extrapolated), grows
//! the σ by the bounds of docs/faults-imu.md ("Gap recovery"), resets the
//! filter's covariance (`FilterEpoch::GAP_RESET`), publishes degraded and
//! returns to valid by itself once the filter's σ is under the thresholds.
//!
//! The expected numbers are the consistency of the published σ with the truth
//! of the simulation (heading error within 3σ in ≥ 95 % of the 1 Hz rows, the
//! issue's criterion) and the thresholds of `pipeline::gap_recovery`.

use e2e_tests::{Streams, nav_errors, run_config, run_in_memory, simulate_in_memory};
use pipeline::MemorySink;
use pipeline::gap_recovery::{VALID_SIGMA_HEADING_RAD, VALID_SIGMA_LEVEL_RAD};
use shared_types::messages::NavState;
use sim::{NavSchedule, Scenario, Turn};

const DEGRADED: u32 = NavState::DEGRADED;
const ALL_VALID: u32 = NavState::VALID_MASK;

/// The drill's voyage: 10 minutes, a 90° turn from 90 s to 190 s, GNSS until
/// 250 s then the log, automatic modes.
fn drill_scenario(duration_s: f64, gnss_until_s: Option<f64>, turn_start_s: f64) -> Scenario {
    let mut s = Scenario {
        duration_s,
        nav_schedule: NavSchedule::Automatic,
        turns: vec![Turn { start_s: turn_start_s, ..Turn::default() }],
        ..Scenario::default()
    };
    s.gnss.available_until_s = gnss_until_s;
    s
}

/// Run the scenario with the IMU rows in `(cut.0, cut.1]` removed.
fn run_with_gap(s: &Scenario, cut: (f64, f64)) -> (MemorySink, Vec<recording::NavRow>) {
    let mut rec = simulate_in_memory(s).expect("simulate");
    let n = rec.imu.len();
    rec.imu.retain(|r| !(r.t_s > cut.0 && r.t_s <= cut.1));
    let lost = n - rec.imu.len();
    assert_eq!(lost as f64, ((cut.1 - cut.0) * 100.0).round(), "IMU rows removed");
    let cfg = run_config(&rec, s, "").expect("nav.toml");
    let (_, out) = run_in_memory(cfg, &rec, Streams { gnss: true, log: true }).expect("run");
    (out, rec.truth)
}

/// Heading errors over the rows in `[t0, t1]`: (rows, rows within 3σ, largest |error|/σ).
fn heading_consistency(
    out: &MemorySink,
    truth: &[recording::NavRow],
    t0: f64,
    t1: f64,
) -> (usize, usize, f64) {
    let rows: Vec<_> = out.nav.iter().filter(|o| o.row.t_s >= t0 && o.row.t_s <= t1).copied().collect();
    let errors = nav_errors(&rows, truth).expect("errors");
    let mut within = 0;
    let mut worst: f64 = 0.0;
    for (o, e) in rows.iter().zip(&errors) {
        let ratio = e.heading_rad.abs() / o.heading_sigma_deg.to_radians();
        worst = worst.max(ratio);
        within += usize::from(ratio <= 3.0);
    }
    (rows.len(), within, worst)
}

#[test]
fn a_six_second_imu_gap_after_the_turn_is_carried_degraded_with_an_honest_heading_sigma() {
    let s = drill_scenario(600.0, Some(250.0), 90.0);
    let (out, truth) = run_with_gap(&s, (225.0, 231.0));
    let kinds: Vec<&str> = out.events.iter().map(|e| e.kind).collect();
    let gap = out.events.iter().find(|e| e.kind == "imu_gap_too_long").expect("gap event");
    assert!(gap.detail.contains("recovered"), "{}", gap.detail);
    assert!(kinds.contains(&"filter_gap_reset"), "{kinds:?}");
    println!("{}: {}", gap.t_s, gap.detail);
    for e in out.events.iter().filter(|e| e.kind.starts_with("filter_gap") || e.kind == "imu_gap_recovered") {
        println!("{} {}: {}", e.t_s, e.kind, e.detail);
    }
    let before = out.nav.iter().rev().find(|o| o.row.t_s <= 225.0).expect("row before");
    let after = out.nav.iter().find(|o| o.row.t_s > 231.0).expect("row after");
    assert_eq!(before.valid_flags, ALL_VALID);
    // Degraded, not invalid: velocity and position usable, the attitude's bits
    // per its σ, the σ published and grown.
    assert_ne!(after.valid_flags & DEGRADED, 0, "flags {}", after.valid_flags);
    assert_ne!(after.valid_flags & NavState::POSITION_VALID, 0);
    assert!(
        after.heading_sigma_deg > before.heading_sigma_deg,
        "{} vs {}",
        after.heading_sigma_deg,
        before.heading_sigma_deg
    );
    assert!(after.heading_sigma_deg.is_finite() && after.level_sigma_deg.is_finite());
    // The criterion over the 250 s after the gap.
    let (rows, within, worst) = heading_consistency(&out, &truth, 225.0, 475.0);
    println!(
        "heading within 3σ in {within} of {rows} rows ({:.1} %), worst |error|/σ {worst:.2}; σ after {:.3}°, before {:.4}°",
        100.0 * within as f64 / rows as f64,
        after.heading_sigma_deg,
        before.heading_sigma_deg
    );
    assert!(rows >= 240, "{rows} rows");
    assert!(within as f64 >= 0.95 * rows as f64, "{within} of {rows}");
    // The level re-converges under the log too: its error stays within 3σ.
    let rows: Vec<_> = out.nav.iter().filter(|o| o.row.t_s > 231.0 && o.row.t_s <= 475.0).copied().collect();
    let errs = nav_errors(&rows, &truth).expect("errors");
    let level_ok = rows
        .iter()
        .zip(&errs)
        .filter(|(o, e)| {
            e.phi_enu_rad[0].hypot(e.phi_enu_rad[1])
                <= 3.0 * std::f64::consts::SQRT_2 * o.level_sigma_deg.to_radians()
        })
        .count();
    assert!(level_ok as f64 >= 0.95 * rows.len() as f64, "level within 3σ in {level_ok} of {}", rows.len());
}

#[test]
fn with_gnss_and_a_turn_after_the_gap_the_solution_returns_to_valid_by_itself() {
    // GNSS throughout, the gap at 100 s, the 90° turn from 130 s: the turn makes
    // the heading observable through the GNSS velocity (the filter's sea
    // re-alignment), the σ falls under the thresholds and the bits come back.
    let s = drill_scenario(330.0, None, 130.0);
    let (out, truth) = run_with_gap(&s, (100.0, 106.0));
    let recovered = out.events.iter().find(|e| e.kind == "imu_gap_recovered").expect("recovered event");
    println!("{}: {}", recovered.t_s, recovered.detail);
    let last = out.nav.last().expect("rows");
    assert_eq!(last.valid_flags, ALL_VALID, "valid at the end");
    assert!(last.heading_sigma_deg.to_radians() <= VALID_SIGMA_HEADING_RAD);
    assert!(last.level_sigma_deg.to_radians() <= VALID_SIGMA_LEVEL_RAD * std::f64::consts::SQRT_2);
    // Degraded from the gap until the event, valid after.
    for o in out.nav.iter().filter(|o| o.row.t_s > 106.0) {
        let degraded = o.valid_flags & DEGRADED != 0;
        assert_eq!(degraded, o.row.t_s < recovered.t_s, "t {} flags {}", o.row.t_s, o.valid_flags);
    }
    let (rows, within, worst) = heading_consistency(&out, &truth, 100.0, 330.0);
    println!("heading within 3σ in {within} of {rows} rows, worst |error|/σ {worst:.2}");
    assert!(within as f64 >= 0.95 * rows as f64, "{within} of {rows}");
}
