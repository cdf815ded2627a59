//! `sinsctl run` with `[initial] align = "quay"`: the run aligns itself on a moored
//! ship (the nav.toml heading 90° wrong) and navigates from the aligned state.

use e2e_tests::Table;
use sim::Scenario;
use std::path::Path;

/// Moored at 60° N (scenarios/moored.toml's motion), paper's IMU, 15 min.
fn scenario() -> Scenario {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/moored.toml"))
            .expect("scenarios/moored.toml");
    let mut s = Scenario::from_toml_str(&text).expect("scenario");
    s.duration_s = 900.0;
    s
}

/// `nav.toml` text without the `[initial]` attitude and velocity keys, which an
/// alignment finds (and refuses when given: docs/nav-toml.md).
pub fn without_attitude_and_velocity(nav_toml: &str) -> String {
    const FOUND: [&str; 6] = ["heading_deg", "pitch_deg", "roll_deg", "ve_mps", "vn_mps", "vu_mps"];
    nav_toml
        .lines()
        .filter(|l| {
            !FOUND
                .iter()
                .any(|k| l.trim_start().strip_prefix(k).is_some_and(|r| r.trim_start().starts_with('=')))
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

/// `nav.toml` text with its `[initial] heading_deg` replaced.
fn with_heading(nav_toml: &str, heading_deg: f64) -> String {
    nav_toml
        .lines()
        .map(
            |l| {
                if l.starts_with("heading_deg") {
                    format!("heading_deg = {heading_deg}")
                } else {
                    l.to_owned()
                }
            },
        )
        .collect::<Vec<_>>()
        .join("\n")
}

/// Expected: the alignment finishes at 420 s (120 s coarse + 300 s minimum fine,
/// the σ criteria met: docs/alignment.md) whatever the nav.toml heading, and the
/// navigated heading then stays within 0.5° of the truth (the quay alignment's
/// limit is 0.18° σ for this IMU at 60° N; 0.5° ≈ 3σ). With `align` absent the run
/// starts from the (wrong) given heading — the comparison shows the key is used.
#[test]
fn run_aligns_at_the_quay_before_navigating() {
    let tmp = tempfile::tempdir().expect("tmp");
    let rec = tmp.path().join("rec");
    let sc = scenario();
    sinsctl_commands::simulate::simulate(&sc, &rec).expect("simulate");
    let given = std::fs::read_to_string(rec.join("nav.toml")).expect("nav.toml");
    let truth = Table::read(&rec.join("truth.csv")).expect("truth");
    let k_true = truth.column("heading_deg").expect("heading");
    let t_truth = truth.column("t_s").expect("t");
    let wrong = with_heading(&given, k_true[0] + 90.0);
    let aligned =
        without_attitude_and_velocity(&wrong).replace("[initial]\n", "[initial]\nalign = \"quay\"\n");
    std::fs::write(rec.join("aligned.toml"), &aligned).expect("write");
    let out = tmp.path().join("out");
    sinsctl_commands::run::run_with_config_file(&rec, Some(&rec.join("aligned.toml")), &out).expect("run");
    let events = std::fs::read_to_string(out.join("events.csv")).expect("events");
    let line = events.lines().find(|l| l.contains(",aligned,")).expect("an aligned event");
    let t_aligned: f64 = line.split(',').next().and_then(|t| t.parse().ok()).expect("time");
    let t0 = t_truth[0];
    assert!((t_aligned - t0 - 420.0).abs() < 1.0, "aligned at {} s: {line}", t_aligned - t0);
    let nav = Table::read(&out.join("nav.csv")).expect("nav");
    let (tn, kn) = (nav.column("t_s").expect("t"), nav.column("heading_deg").expect("heading"));
    assert!(tn[0] >= t_aligned - 1e-6, "navigation starts at the aligned row");
    let mut worst = 0f64;
    for (t, k) in tn.iter().zip(&kn) {
        let i = t_truth.partition_point(|x| *x < t - 1e-6);
        if i < t_truth.len() && (t_truth[i] - t).abs() < 1e-6 {
            let d = (k - k_true[i] + 540.0).rem_euclid(360.0) - 180.0;
            worst = worst.max(d.abs());
        }
    }
    println!("aligned at {:.0} s ({line}); worst heading error while navigating {worst:.3}°", t_aligned - t0);
    assert!(worst < 0.5, "heading error {worst}°");
    // Without `align` the given (wrong) heading is used: the key changes the run.
    std::fs::write(rec.join("wrong.toml"), &wrong).expect("write");
    let out2 = tmp.path().join("out2");
    sinsctl_commands::run::run_with_config_file(&rec, Some(&rec.join("wrong.toml")), &out2).expect("run");
    let nav2 = Table::read(&out2.join("nav.csv")).expect("nav");
    let k2 = nav2.column("heading_deg").expect("heading");
    let d0 = (k2[0] - k_true[0] + 540.0).rem_euclid(360.0) - 180.0;
    assert!((d0 - 90.0).abs() < 1.0, "given heading used: {d0}");
}

/// `align = "sea"`: after the alignment the observation phase still lasts its full
/// 0.3 h, so an alignment never shortens the GNSS phase the paper's schedule
/// relies on (docs/method.md, "Estimation schedule"). The paper's motion at 10 m/s
/// (yaw/pitch/roll 1°/2°/6°), no turn, GNSS throughout, the nav.toml heading 90°
/// wrong, the paper's trial schedule.
///
/// Expected: aligned within 700 s (docs/alignment.md measured 577 s to stay under
/// 0.1° from 90° off; the σ criteria and the 300 s minimum fine phase end it
/// earlier); the observation period then lasts exactly 0.3 h = 1080 s from the
/// navigation start (`Schedule::set_origin`: counted from t = 0, an alignment
/// would eat most of it); and the heading stays within 0.5° of the truth
/// from the hand-over to the end — the sea alignment's σK is ≈ 0.15° (east-drift
/// limit on a straight course, docs/alignment.md), so 0.5° ≈ 3σ. Measured (seed 1),
/// with the full hand-over (drift/bias and covariance): aligned at 600 s with
/// 0.325° error, worst 0.376° at 604 s, 0.15° at 700 s and 0.11° from 900 s on;
/// observation over at 1680 s. (With only the attitude σ handed over: worst 0.406°
/// at 775 s, 0.16° from 1200 s.)
#[test]
fn run_aligns_at_sea_then_observes_for_0_3_h() {
    let tmp = tempfile::tempdir().expect("tmp");
    let rec = tmp.path().join("rec");
    let mut sc = Scenario { duration_s: 2100.0, turns: vec![], ..Scenario::default() };
    sc.gnss.available_until_s = None;
    sinsctl_commands::simulate::simulate(&sc, &rec).expect("simulate");
    let given = std::fs::read_to_string(rec.join("nav.toml")).expect("nav.toml");
    let truth = Table::read(&rec.join("truth.csv")).expect("truth");
    let k_true = truth.column("heading_deg").expect("heading");
    let t_truth = truth.column("t_s").expect("t");
    let wrong = with_heading(&given, k_true[0] + 90.0);
    let text = without_attitude_and_velocity(&wrong).replace("[initial]\n", "[initial]\nalign = \"sea\"\n");
    assert!(text.contains("align = \"sea\"") && text.contains("mode = \"trial\""), "{text}");
    std::fs::write(rec.join("sea.toml"), &text).expect("write");
    let out = tmp.path().join("out");
    sinsctl_commands::run::run_with_config_file(&rec, Some(&rec.join("sea.toml")), &out).expect("run");
    let events = std::fs::read_to_string(out.join("events.csv")).expect("events");
    let time_of = |l: &str| -> f64 { l.split(',').next().and_then(|t| t.parse().ok()).expect("time") };
    let aligned = events.lines().find(|l| l.contains(",aligned,")).expect("an aligned event");
    let t_a = time_of(aligned);
    let t0 = t_truth[0];
    assert!(t_a - t0 < 700.0, "aligned at {} s: {aligned}", t_a - t0);
    let over = events
        .lines()
        .find(|l| l.contains("mode_changed") && l.contains("ObservationPeriodOver"))
        .unwrap_or_else(|| panic!("no end of the observation period in\n{events}"));
    // The first epoch at or after t_a + 1080 s (epochs every 1 s).
    let t_over = time_of(over);
    assert!(
        (t_over - t_a - 1080.0).abs() <= 1.0 + 1e-6,
        "observation over {} s after the start",
        t_over - t_a
    );
    let nav = Table::read(&out.join("nav.csv")).expect("nav");
    let (tn, kn) = (nav.column("t_s").expect("t"), nav.column("heading_deg").expect("heading"));
    let (mut worst, mut t_worst) = (0f64, f64::NAN);
    for (t, k) in tn.iter().zip(&kn) {
        let i = t_truth.partition_point(|x| *x < t - 1e-6);
        if i < t_truth.len() && (t_truth[i] - t).abs() < 1e-6 {
            let e = ((k - k_true[i] + 540.0).rem_euclid(360.0) - 180.0).abs();
            if e > worst {
                (worst, t_worst) = (e, *t);
            }
            if ((t - t0) as i64) % 100 == 0 {
                println!("t {:.0} s heading error {e:.3}°", t - t0);
            }
        }
    }
    println!(
        "aligned at {:.0} s, observation over at {:.0} s; worst heading error {worst:.3}° at {:.0} s",
        t_a - t0,
        t_over - t0,
        t_worst - t0
    );
    assert!(worst < 0.5, "heading error {worst}°");
}
