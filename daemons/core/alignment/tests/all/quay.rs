//! Fine alignment at the quay (gyrocompassing) on the simulated moored ship at 60° N
//! with the paper's IMU (sim defaults = method.md "Sensors" and "Simulation case":
//! drifts [0.02, 0.01, −0.03]°/h, biases [−0.001, 0.01, 0.001] m/s², noise
//! 0.02°/h/√Hz and 3e-4 m/s²/√Hz), sway as scenarios/moored.toml, no speed.
//!
//! Expected values come from the steady state of the error equations
//! (`alignment::accuracy`, Britting §10.2): heading `−ε_E/(Ω cosφ) + tanφ ∇_E/g`,
//! level `∇/g`, and the white-noise term.

use crate::common::*;
use alignment::{AlignPhase, QuayAlignment, QuayConfig, accuracy};
use shared_types::units::{DEG, DEG_PER_HOUR};

/// Ten minutes after the start of the alignment (2 min coarse + 8 min fine).
const T_CHECK_S: f64 = 600.0;

struct Outcome {
    sigma_heading: f64,
    sigma_level: [f64; 2],
    phi: nalgebra::Vector3<f64>,
    predicted: nalgebra::Vector3<f64>,
    phase_at_end: AlignPhase,
    t_aligned: Option<f64>,
}

fn run_quay(heading_deg: f64, cfg: &QuayConfig) -> Outcome {
    let run = simulate(&moored_toml(heading_deg, T_CHECK_S + 60.0, false, 3));
    let mut q = QuayAlignment::new(*cfg, run.t0);
    let mut at_check = None;
    let mut t_aligned = None;
    for s in &run.imu {
        let Some(st) = q.push(s).expect("alignment step") else { continue };
        if st.phase == AlignPhase::Aligned && t_aligned.is_none() {
            t_aligned = Some(st.t);
        }
        if (st.t - (run.t0 + T_CHECK_S)).abs() < 1e-6 {
            let f = q.fine().expect("fine phase");
            let c = f.solution().q_b_n.to_rotation_matrix().into_inner();
            at_check = Some((st, c));
        }
    }
    let (st, c) = at_check.expect("a filter epoch at the check time");
    let tr = truth_at(&run, st.t);
    let c_true = c_b_n_true(tr);
    let (eps, bias) = mean_sensor_errors(&run, run.t0, st.t);
    Outcome {
        sigma_heading: st.sigma_heading,
        sigma_level: st.sigma_level,
        phi: phi_error(&c, &c_true),
        predicted: accuracy::steady_state_error(&c_true, &eps, &bias, cfg.lat, cfg.h),
        phase_at_end: q.status().phase,
        t_aligned,
    }
}

/// The heading σ after 10 min is within 20 % of the gyrocompassing limit (east drift
/// σ / (Ω cosφ), with the east-bias term tanφ σ_∇/g) combined with the white-noise
/// limit, both combined with the prior the filter starts from (1° after the coarse
/// phase: information adds, 1/σ² = 1/σ₀² + 1/σ_lim²). The actual heading error
/// follows the deterministic steady state of the true drift and bias.
#[test]
fn quay_heading_reaches_the_gyrocompassing_limit_in_10_min() {
    let lat = 60.0 * DEG;
    let cfg = QuayConfig::paper_imu(lat, 30.0 * DEG, 0.0);
    let s0 = &cfg.filter.initial_sigma;
    let fine_s = T_CHECK_S - cfg.coarse_duration_s;
    let noise = accuracy::noise_heading_sigma(0.02 * DEG_PER_HOUR, 3e-4, lat, 0.0, fine_s);
    for heading in [0.0, 120.0, 250.0] {
        let o = run_quay(heading, &cfg);
        let c = shared_types::conventions::Attitude::from_degrees(heading, 0.0, 0.0).c_o_n();
        let lim = accuracy::steady_state_sigma(&c, &s0.gyro_drift_radps, &s0.accel_bias_mps2, lat, 0.0);
        let lim_u = (lim.z.powi(2) + noise.powi(2)).sqrt();
        let expected = 1.0 / (1.0 / s0.attitude_rad.z.powi(2) + 1.0 / lim_u.powi(2)).sqrt();
        let ratio = o.sigma_heading / expected;
        println!(
            "K {heading:5.1}°: σK {:.4}° vs limit {:.4}° (drift+bias {:.4}°, noise {:.4}°, prior {:.1}°): ratio {ratio:.3}; \
             heading error {:+.4}° vs steady state {:+.4}°; level φ_E {:+.4}° φ_N {:+.4}° vs ∇/g {:+.4}° {:+.4}°, σ {:.4}° {:.4}°",
            o.sigma_heading / DEG,
            expected / DEG,
            lim.z / DEG,
            noise / DEG,
            s0.attitude_rad.z / DEG,
            o.phi.z / DEG,
            o.predicted.z / DEG,
            o.phi.x / DEG,
            o.phi.y / DEG,
            o.predicted.x / DEG,
            o.predicted.y / DEG,
            o.sigma_level[0] / DEG,
            o.sigma_level[1] / DEG,
        );
        assert!((0.8..=1.2).contains(&ratio), "K {heading}: heading σ {ratio:.3} × the limit");
        // Actual error: the steady state of the true drift/bias, within 20 % of it plus
        // 2σ of the white-noise term (the deterministic part is what the 20 % is about).
        let tol = 0.2 * o.predicted.z.abs() + 2.0 * noise;
        assert!(
            (o.phi.z - o.predicted.z).abs() <= tol,
            "K {heading}: heading error {:.4}° vs steady state {:.4}° ± {:.4}°",
            o.phi.z / DEG,
            o.predicted.z / DEG,
            tol / DEG
        );
        // Level: within the filter's 2σ of the true error, and σ not above b/g
        // combined with the prior (the filter may do better: docs/alignment.md).
        let lev_lim = 1.0 / (1.0 / s0.attitude_rad.x.powi(2) + 1.0 / lim.x.powi(2)).sqrt();
        for i in 0..2 {
            assert!(o.phi[i].abs() <= 2.0 * o.sigma_level[i], "K {heading}: level {i} error vs σ");
            assert!(
                o.sigma_level[i] <= 1.2 * lev_lim,
                "K {heading}: level σ {i} {} > 1.2 × {}",
                o.sigma_level[i],
                lev_lim
            );
        }
        assert_eq!(o.phase_at_end, AlignPhase::Aligned);
        let t_al = o.t_aligned.expect("aligned");
        assert!(t_al >= cfg.coarse_duration_s + cfg.criteria.min_time_s - 1.0, "aligned at {t_al}");
    }
}
