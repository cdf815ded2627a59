//! Coarse alignment on the simulated moored ship (sway, no speed) at 60° N.

use crate::common::*;
use alignment::{InertialFrameCoarse, accuracy, analytic_static, mean_rates};
use nalgebra::Vector3;
use shared_types::units::{DEG, DEG_PER_HOUR};

const LAT_DEG: f64 = 60.0;
const T_COARSE_S: f64 = 120.0;

fn coarse(run: &Run) -> (nalgebra::Matrix3<f64>, f64) {
    let mut c = InertialFrameCoarse::new(run.t0, LAT_DEG * DEG, 0.0);
    for s in run.imu.iter().take_while(|s| s.t <= run.t0 + T_COARSE_S + 1e-9) {
        c.push(s).expect("push");
    }
    (c.c_b_n(T_COARSE_S).expect("coarse"), c.time())
}

/// Error-free IMU on the swaying base: only the sway velocity at the pair times and
/// the discretization are left. Bound: 1e-3° (measured ≤ 3e-5° for 30–200 s at
/// headings 0° and 120°).
#[test]
fn ideal_imu_on_a_swaying_base_gives_the_true_attitude() {
    for heading in [0.0, 120.0] {
        let run = simulate(&moored_toml(heading, T_COARSE_S + 5.0, true, 3));
        let (c, t) = coarse(&run);
        let phi = phi_error(&c, &c_b_n_true(truth_at(&run, t)));
        assert!(phi.abs().max() < 1e-3 * DEG, "heading {heading}: {:?}°", phi / DEG);
    }
}

/// The paper's IMU: the level is the bias limit ∇/g (pitch ≈ ∇_y/g, roll ≈ ∇_x/g)
/// within 20 %, the heading the steady state `−ε_E/(Ω cosφ) + tanφ ∇_E/g` within 3σ
/// of the white-noise term after 120 s (`accuracy::noise_heading_sigma`, 0.12°).
/// The analytic fixed-base method on the same data is off by tens of degrees: the
/// mean gyro rate is the sway's, not the Earth's.
#[test]
fn paper_imu_coarse_level_is_bias_over_g_and_heading_within_the_noise() {
    let lat = LAT_DEG * DEG;
    let noise = accuracy::noise_heading_sigma(0.02 * DEG_PER_HOUR, 3e-4, lat, 0.0, T_COARSE_S);
    for heading in [0.0, 120.0, 250.0] {
        let run = simulate(&moored_toml(heading, T_COARSE_S + 5.0, false, 3));
        let (c, t) = coarse(&run);
        let tr = truth_at(&run, t);
        let c_true = c_b_n_true(tr);
        let phi = phi_error(&c, &c_true);
        let (eps, bias) = mean_sensor_errors(&run, run.t0, t);
        let pred = accuracy::steady_state_error(&c_true, &eps, &bias, lat, 0.0);
        let hpr = hpr_error_deg(&c, tr);
        let g = shared_types::earth::gravity(lat, 0.0);
        // Pitch error ≈ −∇_y/g... in this project's signs: the pitch error is the tilt
        // about starboard, δψ = φ·x_o, of the level part of φ = (∇_N/g, ...) — compare
        // in n axes, where the prediction is exact: φ_E = −∇_N/g, φ_N = ∇_E/g.
        let b_h = (c_true * bias).xy().norm() / g;
        println!(
            "K {heading}: φ {:?}° vs {:?}°, hpr err {hpr:?}°, b/g {:.4}°, noise σK {:.3}°",
            phi / DEG,
            pred / DEG,
            b_h / DEG,
            noise / DEG
        );
        for i in 0..2 {
            assert!(
                (phi[i] - pred[i]).abs() <= 0.2 * b_h,
                "K {heading}: level {i}: {} vs {}",
                phi[i],
                pred[i]
            );
        }
        // Pitch and roll errors themselves against ∇_y/g and ∇_x/g (body axes ≈ level).
        let (pitch_pred, roll_pred) = (bias.y / g / DEG, -bias.x / g / DEG);
        assert!((hpr[1] - pitch_pred).abs() <= 0.2 * b_h / DEG, "pitch {} vs {pitch_pred}", hpr[1]);
        assert!((hpr[2] - roll_pred).abs() <= 0.2 * b_h / DEG, "roll {} vs {roll_pred}", hpr[2]);
        assert!(
            (phi.z - pred.z).abs() <= 3.0 * noise,
            "K {heading}: heading {} vs {}",
            phi.z / DEG,
            pred.z / DEG
        );

        let (w, f, _) = mean_rates(&run.imu, run.t0).expect("means");
        let an = analytic_static(&w, &f, lat).expect("analytic");
        assert!(hpr_error_deg(&an, tr)[0].abs() > 10.0, "the analytic method should fail on a swaying base");
    }
    let _ = Vector3::<f64>::zeros();
}
