//! The supervisor's advisor worker (`sinsd::run::advisor`): a covariance and a
//! navigation state in, an `Advice` out, off the daemon's loop.
//!
//! Expected values: the worker's advice equals the advisor library's own ranking
//! (`advisor::rank` + `advice_message`) of the same inputs, computed here
//! directly; and on the paper's case (2 h straight at 10 m/s after 0.3 h of GNSS,
//! log only) a turn beats the straight course (the paper's Figs. 4–5, the
//! advisor's ranking test).

use std::time::Duration;

use advisor::{
    Aiding, NavPoint, PredictorConfig, WindowState, rank, standard_candidates, straight_course_prior,
};
use shared_types::messages::{AidingMode, Covariance, Header, NavState};
use shared_types::units::seconds_to_ns;
use sinsd::run::advisor::{Advisor, AdvisorConfig};

#[test]
fn the_worker_publishes_the_libraries_ranking() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../deploy/config/nav.toml"))
        .expect("deploy/config/nav.toml");
    let nav_cfg = pipeline::RunConfig::from_toml_str(&text, "nav.toml").expect("nav.toml");
    let cfg = AdvisorConfig::default();
    let pc = PredictorConfig {
        horizon_s: 6.0 * 3600.0,
        yaw_rms_rad: cfg.yaw_rms_deg.to_radians(),
        ..advisor::from_run_config(&nav_cfg, false).expect("predictor config")
    };
    // The paper's case (deploy/config/nav.toml aligns itself, `align = "auto"`,
    // so its [initial] holds no state): 59.9° N 30.3° E, heading 30°, 10 m/s.
    let point = NavPoint {
        t_s: 7200.0,
        lat: 59.9_f64.to_radians(),
        lon: 30.3_f64.to_radians(),
        h: 0.0,
        speed_mps: 10.0,
        heading: 30.0_f64.to_radians(),
    };
    let p = straight_course_prior(&pc, point, 1080.0).expect("prior");

    // The messages the supervisor would have: the estimator's covariance and the
    // latest navigation sample.
    let mut cov = Covariance {
        header: Header { sensor_time_ns: seconds_to_ns(point.t_s), ..Header::default() },
        ..Covariance::default()
    };
    cov.p.copy_from_slice(p.as_slice());
    cov.set_aiding(AidingMode::Autonomous);
    let nav = NavState {
        lat: point.lat,
        lon: point.lon,
        h: point.h,
        v_n: [point.speed_mps * point.heading.sin(), point.speed_mps * point.heading.cos(), 0.0],
        heading: point.heading,
        ..NavState::default()
    };
    let mut adv = Advisor::start(&cfg, &nav_cfg).expect("advisor");
    adv.on_covariance(&cov);
    adv.maybe_request(Some(&nav), None);
    let got = adv.finish(Duration::from_secs(120));
    assert_eq!(got.len(), 1, "one advice for one covariance");
    let a = got[0];

    let cands = standard_candidates(cfg.turn_rate_dps, &[0.0]);
    let want = rank(&pc, &p, point, Aiding::Log, WindowState::Closed, &cands, pc.horizon_s).expect("rank");
    let best = want.best().expect("a best candidate");
    assert_eq!(a.candidates as usize, cands.len());
    assert_eq!(a.best_angle, best.candidate.angle_deg.to_radians(), "best angle");
    let rel = (a.heading_sigma_rms_best - best.heading_rms).abs() / best.heading_rms;
    assert!(rel < 1e-9, "heading σ RMS {} vs {} (library)", a.heading_sigma_rms_best, best.heading_rms);
    assert!(a.best_angle != 0.0, "a turn is advised");
    assert!(
        a.heading_sigma_rms_best < 0.9 * a.heading_sigma_rms_straight,
        "the turn buys > 10 % of heading σ: {} vs {}",
        a.heading_sigma_rms_best,
        a.heading_sigma_rms_straight
    );
    println!(
        "advice: {:.0}° turn, heading σ RMS {:.2}′ vs {:.2}′ straight, computed in {} ms",
        a.best_angle.to_degrees(),
        a.heading_sigma_rms_best.to_degrees() * 60.0,
        a.heading_sigma_rms_straight.to_degrees() * 60.0,
        a.compute_ns / 1_000_000
    );

    // At most one request per minute of wall time, whatever the replay speed.
    adv.on_covariance(&cov);
    adv.maybe_request(Some(&nav), None);
    assert!(adv.finish(Duration::from_millis(100)).is_empty(), "a second request within a minute is skipped");
}
