//! Issue 17's model audit: every statistic of the simulated truth beside the
//! value the filter assumes, for the shipped defaults and for the consistency
//! study's filter ([`crate::cases::matched`]), and the NIS each measurement kind
//! should show with them. Written from the scenario and the configurations
//! themselves, so the table cannot drift from the code.

use estimator::{EstimatorConfig, FileConfig};
use pipeline::config::RunConfig;
use shared_types::units::{DEG, DEG_PER_HOUR, HOUR};
use sim::Scenario;

use crate::harness::Variant;

/// The filter configuration a variant runs (its edit on the nav.toml defaults).
///
/// # Panics
/// Never for the embedded variants: the minimal nav.toml is valid (tested).
#[must_use]
pub fn variant_config(v: &Variant) -> FileConfig {
    let text = "[initial]\nlat_deg = 59.9\nlon_deg = 30.3\nh_m = 0\nheading_deg = 30\npitch_deg = 0\n\
                roll_deg = 0\nve_mps = 0\nvn_mps = 0\nvu_mps = 0\n";
    let mut c = RunConfig::from_toml_str(text, "audit").expect("minimal nav.toml is valid");
    (v.edit)(&mut c);
    c.estimator
}

fn si(f: &FileConfig) -> EstimatorConfig {
    f.to_config().unwrap_or_default()
}

/// RMS of the simulated heave \[m\] (a sinusoid: A/√2), what the height
/// pseudo-measurement (method.md eq. 4, h_ref = 0) sees as its noise.
#[must_use]
pub fn heave_rms(sc: &Scenario) -> f64 {
    sc.motion.heave.amplitude_m / std::f64::consts::SQRT_2
}

/// Expected NIS of measurement kind `k` (`montecarlo::KIND_NAMES` order) with the
/// filter `f` on the scenario `sc`: `Σ σ_true²/σ_cfg²` over the components, the
/// value of `E[νᵀS⁻¹ν]` when the prediction's variance HPHᵀ is small against R
/// (true for the fixes and the log once the filter has converged; the measured
/// NIS is then a little below it when the filter is conservative, above when it
/// is optimistic). The σ a fix carries overrides the configured horizontal σ and
/// the vertical keeps the configured ratio (`estimator::measurement`).
#[must_use]
pub fn expected_nis(k: usize, sc: &Scenario, f: &FileConfig) -> Option<f64> {
    let r = |t: f64, c: f64| (t / c).powi(2);
    let g = &sc.gnss;
    match k {
        0 => {
            let h = if g.sigma_pos_m > 0.0 { g.sigma_pos_m } else { f.gnss_position_sigma_horizontal_m };
            let v = h * f.gnss_position_sigma_vertical_m / f.gnss_position_sigma_horizontal_m;
            Some(2.0 * r(g.sigma_pos_m, h) + r(g.sigma_h_m, v))
        }
        1 => {
            let h =
                if g.sigma_vel_mps > 0.0 { g.sigma_vel_mps } else { f.gnss_velocity_sigma_horizontal_mps };
            let v = h * f.gnss_velocity_sigma_vertical_mps / f.gnss_velocity_sigma_horizontal_mps;
            Some(2.0 * r(g.sigma_vel_mps, h) + r(g.sigma_vel_mps, v))
        }
        2 => Some(r(sc.log.sigma_mps, f.log_long_sigma_mps)),
        3 => Some(r(sc.log.sigma_mps, f.log_long_sigma_mps) + r(sc.log.sigma_mps, f.log_trans_sigma_mps)),
        4 => Some(r(heave_rms(sc), f.height_sigma_m)),
        _ => None,
    }
}

/// The audit table (Markdown rows): quantity | simulator | filter default |
/// consistency study | note.
#[must_use]
pub fn audit_table(sc: &Scenario, default: &FileConfig, matched: &FileConfig) -> String {
    let (d, m) = (si(default), si(matched));
    let mut rows: Vec<[String; 5]> = Vec::new();
    let mut row = |q: &str, t: String, a: String, b: String, note: &str| {
        rows.push([q.into(), t, a, b, note.into()]);
    };
    let arw = |c: &EstimatorConfig| format!("{:.4}", c.process_noise.gyro_arw_psd.x.sqrt() / DEG_PER_HOUR);
    row(
        "gyro white noise, °/h/√Hz",
        format!("{:.4}", sc.imu.gyro_noise_dph_per_sqrt_hz),
        arw(&d),
        arw(&m),
        "equal",
    );
    let vrw = |c: &EstimatorConfig| format!("{:.1e}", c.process_noise.accel_vrw_psd.x.sqrt());
    row(
        "accelerometer white noise, m/s²/√Hz",
        format!("{:.1e}", sc.imu.accel_noise_mps2_per_sqrt_hz),
        vrw(&d),
        vrw(&m),
        "equal",
    );
    let gm = |g: estimator::config::GaussMarkov, unit: f64, dec: usize| {
        format!("σ {:.dec$}, τ {:.1} h", g.stationary_variance().sqrt() / unit, g.tau_s / HOUR)
    };
    let gm_e = |g: estimator::config::GaussMarkov| {
        format!("σ {:.1e}, τ {:.1} h", g.stationary_variance().sqrt(), g.tau_s / HOUR)
    };
    row(
        "in-run gyro drift (Gauss–Markov), °/h",
        format!("σ {:.4}, τ {:.1} h", sc.imu.gyro_markov_sigma_dph[0], sc.imu.gyro_markov_tau_s / HOUR),
        gm(d.process_noise.gyro_drift, DEG_PER_HOUR, 4),
        gm(m.process_noise.gyro_drift, DEG_PER_HOUR, 4),
        "equal",
    );
    row(
        "in-run accelerometer bias (Gauss–Markov), m/s²",
        format!("σ {:.1e}, τ {:.1} h", sc.imu.accel_markov_sigma_mps2[0], sc.imu.accel_markov_tau_s / HOUR),
        gm_e(d.process_noise.accel_bias),
        gm_e(m.process_noise.accel_bias),
        "equal",
    );
    row(
        "current (Gauss–Markov), m/s",
        format!("σ {:.2}, τ {:.1} h", sc.current.sigma_mps, sc.current.tau_s / HOUR),
        gm(d.process_noise.current, 1.0, 2),
        gm(m.process_noise.current, 1.0, 2),
        "equal (the simulator's spline lowers its variance by 0.5 %)",
    );
    row(
        "constant current σ, m/s",
        format!("mean {:?} (no random constant part)", sc.current.mean_en_mps),
        format!("{:.2}", default.initial_current_sigma_mps),
        format!("{:.2}", matched.initial_current_sigma_mps),
        "default: a sea area's unknown mean current",
    );
    let v3 = |v: [f64; 3], dec: usize| format!("[{:.dec$}, {:.dec$}, {:.dec$}]", v[0], v[1], v[2]);
    row(
        "constant gyro drift, °/h",
        format!("{} (the same in every seed)", v3(sc.imu.gyro_drift_dph, 3)),
        format!("σ {}", v3(default.initial_gyro_drift_sigma_dph, 3)),
        format!("σ {}", v3(matched.initial_gyro_drift_sigma_dph, 3)),
        "fixed values, not draws: z is 1.5 σ in every seed (a heading error common to the seeds)",
    );
    row(
        "constant accelerometer bias, m/s²",
        format!("{} (the same in every seed)", v3(sc.imu.accel_bias_mps2, 3)),
        format!("σ {}", v3(default.initial_accel_bias_sigma_mps2, 3)),
        format!("σ {}", v3(matched.initial_accel_bias_sigma_mps2, 3)),
        "fixed values, not draws (y is 1 σ, x and z 0.1 σ)",
    );
    row(
        "initial attitude error, deg",
        "0 (the navigator starts from the true state)".into(),
        format!("σ {}", v3(default.initial_attitude_sigma_deg, 2)),
        format!("σ {}", v3(matched.initial_attitude_sigma_deg, 2)),
        "conservative start; forgotten by the end of the GNSS phase for the level, not for the heading",
    );
    row(
        "initial velocity / position error",
        "0".into(),
        format!(
            "σ {:.2} m/s, {:.0} m",
            default.initial_velocity_sigma_mps[0], default.initial_position_sigma_m[0]
        ),
        format!(
            "σ {:.2} m/s, {:.0} m",
            matched.initial_velocity_sigma_mps[0], matched.initial_position_sigma_m[0]
        ),
        "forgotten after a few GNSS fixes",
    );
    let pos_v = |f: &FileConfig| {
        format!(
            "{:.1} m (fix σ) / {:.1} m",
            sc.gnss.sigma_pos_m,
            sc.gnss.sigma_pos_m * f.gnss_position_sigma_vertical_m / f.gnss_position_sigma_horizontal_m
        )
    };
    row(
        "GNSS position σ horizontal / vertical",
        format!("{:.1} m / {:.1} m", sc.gnss.sigma_pos_m, sc.gnss.sigma_h_m),
        pos_v(default),
        pos_v(matched),
        "vertical = fix σ × configured vertical/horizontal",
    );
    let vel_v = |f: &FileConfig| {
        format!(
            "{:.2} / {:.2} m/s",
            sc.gnss.sigma_vel_mps,
            sc.gnss.sigma_vel_mps * f.gnss_velocity_sigma_vertical_mps / f.gnss_velocity_sigma_horizontal_mps
        )
    };
    row(
        "GNSS velocity σ horizontal / vertical",
        format!("{:.2} / {:.2} m/s", sc.gnss.sigma_vel_mps, sc.gnss.sigma_vel_mps),
        vel_v(default),
        vel_v(matched),
        "",
    );
    row(
        "log σ, m/s",
        format!("{:.3} (white, {} Hz)", sc.log.sigma_mps, sc.log.rate_hz),
        format!("{:.3}", default.log_long_sigma_mps),
        format!("{:.3}", matched.log_long_sigma_mps),
        "default: a real log (calibration, flow disturbance)",
    );
    row(
        "height reference noise (heave), m",
        format!(
            "{:.2} m sinusoid, {:.0} s: RMS {:.3} (not white)",
            sc.motion.heave.amplitude_m,
            sc.motion.heave.period_s,
            heave_rms(sc)
        ),
        format!("{:.3}", default.height_sigma_m),
        format!("{:.3}", matched.height_sigma_m),
        "",
    );
    row(
        "ship oscillation yaw / pitch / roll",
        format!(
            "{:.0}° {:.0} s / {:.0}° {:.0} s / {:.0}° {:.0} s",
            sc.motion.yaw.amplitude_deg,
            sc.motion.yaw.period_s,
            sc.motion.pitch.amplitude_deg,
            sc.motion.pitch.period_s,
            sc.motion.roll.amplitude_deg,
            sc.motion.roll.period_s
        ),
        "in the navigation solution (no error state)".into(),
        "same".into(),
        "IMU at the centre of rotation, no lever arm",
    );
    row(
        "scale factors",
        format!(
            "gyro {:?} ppm, accelerometer {:?} ppm",
            sc.imu.gyro_scale_factor_ppm, sc.imu.accel_scale_factor_ppm
        ),
        "not modelled".into(),
        "not modelled".into(),
        "zero in the truth too",
    );
    let _ = DEG;
    let mut o = String::from(
        "| quantity | simulator (truth) | filter default (shipped) | consistency study (\"matched statistics\") | note |\n\
         |---|---|---|---|---|\n",
    );
    for r in rows {
        o.push_str(&format!("| {} | {} | {} | {} | {} |\n", r[0], r[1], r[2], r[3], r[4]));
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cases;

    #[test]
    fn expected_nis_of_the_paper_case() {
        // Hand values (docs/paper-reproduction.md deviations 3–5): default filter
        // log (0.05/0.1)² = 0.25, height (0.3536/1)² = 0.125, GNSS position
        // 1 + 1 + (3/3.333)² = 2.81, velocity 1 + 1 + (0.05/0.1)² = 2.25; the
        // matched filter 1, 1, 3, 3.
        let sc = cases::main_case(1).expect("main case").scenario;
        let d = variant_config(&cases::maneuver_on());
        let m = variant_config(&cases::matched());
        let e = |k, f| expected_nis(k, &sc, f).expect("kind");
        assert!((e(2, &d) - 0.25).abs() < 1e-12);
        assert!((e(4, &d) - 0.125).abs() < 1e-12);
        assert!((e(0, &d) - 2.81).abs() < 1e-12);
        assert!((e(1, &d) - 2.25).abs() < 1e-12);
        for k in [2, 4] {
            assert!((e(k, &m) - 1.0).abs() < 1e-12, "kind {k}");
        }
        for k in [0, 1] {
            assert!((e(k, &m) - 3.0).abs() < 1e-12, "kind {k}");
        }
    }
}
