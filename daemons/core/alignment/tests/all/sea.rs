//! Alignment at sea with GNSS on the paper's motion (10 m/s, yaw/pitch/roll sway
//! 1°/15 s, 2°/12 s, 6°/6 s, heave 0.5 m; method.md "Simulation case"; the paper's
//! IMU; GNSS 1 Hz with 2 m / 0.05 m/s noise), the nav.toml heading 30° and the true
//! heading 6°, 90° and 180° away from it. The velocity-aided inertial-frame coarse
//! alignment uses no initial heading, so the three cases differ only by the true
//! heading (36°, 120°, 210°).

use crate::common::*;
use alignment::{AlignPhase, Fix, QuayConfig, SeaAlignment};
use nalgebra::Vector3;
use shared_types::units::DEG;

const DURATION_S: f64 = 900.0;

fn fix_of(g: &recording::GnssRow) -> Fix {
    Fix { lat: g.lat_deg * DEG, lon: g.lon_deg * DEG, h: g.h_m, v_n: Vector3::from(g.v_enu_mps) }
}

/// Bounds: coarse heading (300 s) within 3° — it is limited by the GNSS velocity
/// noise, ≈ δv/(g t² Ω cosφ/4) in order of magnitude (1.1–1.3° measured); after
/// 15 min the heading error within 3σ of the filter and σ below 0.25° (measured
/// 0.148–0.156°: the east-drift limit, no turn to separate the drift).
#[test]
fn sea_alignment_from_any_heading_error() {
    for offset in [6.0, 90.0, 180.0] {
        let toml = format!(
            "seed = 5\nduration_s = {DURATION_S}\nturn = []\n[motion]\nheading_deg = {}\n[gnss]\navailable_until_s = 1.0e12\n",
            30.0 + offset
        );
        let sc = sim::Scenario::from_toml_str(&toml).expect("scenario");
        let mut sink = sim::VecSink::default();
        sim::simulate(&sc, &mut sink).expect("simulate");
        let t0 = sink.imu[0].t_s;
        let cfg = QuayConfig::sea_gnss(59.9 * DEG, 30.3 * DEG);
        let mut a = SeaAlignment::new(cfg, t0);
        let truth = Run { t0, imu: vec![], truth: sink.truth.clone(), sensors: vec![] };
        let mut gnss = sink.gnss.iter().peekable();
        while let Some(g) = gnss.next_if(|g| g.t_s <= t0 + 1e-9) {
            a.gnss(&fix_of(g)).expect("fix");
        }
        let (mut t1, mut t01) = (None, None);
        let mut coarse_err = None;
        let mut last = None;
        for r in sink.imu.iter().skip(1) {
            let imu = integrator::ImuIncrement {
                t: r.t_s,
                dtheta_b: Vector3::from(r.dtheta_rad),
                dv_b: Vector3::from(r.dv_mps),
            };
            a.push(&imu).expect("imu");
            while let Some(g) = gnss.next_if(|g| (g.t_s - r.t_s).abs() < 1e-6) {
                let st = a.gnss(&fix_of(g)).expect("fix");
                let Some(f) = a.fine() else { continue };
                let c = f.solution().q_b_n.to_rotation_matrix().into_inner();
                let e = hpr_error_deg(&c, truth_at(&truth, st.t))[0].abs();
                coarse_err.get_or_insert(e);
                // First time after which the error stays below the threshold.
                t1 = if e < 1.0 { t1.or(Some(st.t - t0)) } else { None };
                t01 = if e < 0.1 { t01.or(Some(st.t - t0)) } else { None };
                last = Some((st, e));
            }
        }
        let (st, e) = last.expect("fine phase");
        let ce = coarse_err.expect("coarse result");
        println!(
            "offset {offset:5.1}°: coarse |δK| {ce:.3}° at {:.0} s; after {DURATION_S} s |δK| {e:.3}° σK {:.3}° ({:?}); \
             stays < 1° from {t1:?} s, < 0.1° from {t01:?} s",
            cfg.coarse_duration_s,
            st.sigma_heading / DEG,
            st.phase
        );
        assert!(ce < 3.0, "coarse heading error {ce}°");
        assert!(e <= 3.0 * st.sigma_heading / DEG, "heading error {e}° vs σ {}°", st.sigma_heading / DEG);
        assert!(st.sigma_heading < 0.25 * DEG);
        assert_eq!(st.phase, AlignPhase::Aligned);
    }
}
