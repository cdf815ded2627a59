//! `sinsctl advise --state`: the covariance and decision point come from the
//! daemons' state files (sinsd::persist, postcard), and a missing or corrupt file is
//! an error naming it.

use estimator::{Estimator, EstimatorConfig};
use pipeline::persist::{EstimatorState, IntegratorState};
use sinsctl_commands::advise::{AdviseArgs, advise};

const NAV: &str = "[initial]\nlat_deg = 59.9\nlon_deg = 30.3\nh_m = 0\nheading_deg = 30\n\
    pitch_deg = 0\nroll_deg = 0\nve_mps = 5\nvn_mps = 8.660254\nvu_mps = 0\n";

#[test]
fn advise_from_state_files_uses_their_covariance_and_time() -> anyhow::Result<()> {
    let dir = tempfile::tempdir()?;
    let nav = dir.path().join("nav.toml");
    std::fs::write(&nav, NAV)?;
    // A covariance unlike any the config would give: the initial P with the heading
    // variance scaled by 4 (σ doubled).
    let mut p = *Estimator::new(EstimatorConfig::default())
        .map_err(|e| anyhow::anyhow!("{e}"))?
        .augmented_covariance();
    p[(2, 2)] *= 4.0;
    let est = EstimatorState {
        t_s: 5000.0,
        x: vec![0.0; 25],
        p: p.iter().copied().collect(),
        markov_feedback: vec![0.0; 25],
        last_gnss_t_s: None,
    };
    // Level ship, heading 30°: q_b_n of C_o^n = R_z(−30°) (conventions.rs), IMU = ship axes.
    let k = 30f64.to_radians();
    let q = nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::z_axis(), -k);
    let integ = IntegratorState {
        t_s: 5000.0,
        lat: 59.9f64.to_radians(),
        lon: 30.3f64.to_radians(),
        h: 0.0,
        v_n: [10.0 * k.sin(), 10.0 * k.cos(), 0.0],
        q_b_n: [q.w, q.i, q.j, q.k],
        gyro_drift_b: [0.0; 3],
        accel_bias_b: [0.0; 3],
        sigma: [0.0; 6],
        last_epoch_t_s: 5000.0,
        nominal_dt_s: 0.01,
        nav_sequence: 500_000,
        epoch_sequence: 5000,
        corrections: 5000,
        reset_counter: 0,
        last_correction: None,
    };
    let (fe, fi) = (dir.path().join("estimator.state"), dir.path().join("integrator.state"));
    sinsd::persist::save(&fe, &est)?;
    sinsd::persist::save(&fi, &integ)?;
    let args = AdviseArgs {
        config: nav,
        time_h: 1.0,
        gnss_h: 0.3,
        heading_deg: None,
        speed_mps: None,
        rate_dps: 1.0,
        delays_min: vec![0.0],
        horizon_h: 1.0,
        yaw_rms_deg: 0.0,
        gnss: false,
        plot: None,
        state: Some((fe.clone(), fi.clone())),
    };
    let mut out = Vec::new();
    let r = advise(&args, &mut out)?;
    let base = r.baseline.as_ref().expect("baseline");
    // Expected: the first sample is the state's time and σ_heading = √P[2,2] of the file.
    assert_eq!(base.curve.t_s[0], 5000.0);
    assert!((base.curve.heading[0] - p[(2, 2)].sqrt()).abs() < 1e-15);
    assert_eq!(r.ranked.len(), 11);
    // A corrupt estimator state is an error naming the file.
    std::fs::write(&fe, b"not postcard")?;
    let e = advise(&args, &mut Vec::new()).expect_err("corrupt state");
    assert!(format!("{e:#}").contains("estimator.state"), "{e:#}");
    Ok(())
}
