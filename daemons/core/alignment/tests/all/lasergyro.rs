//! Real data: PSINS `lasergyro.imu` (ring-laser-gyro IMU on a vehicle at rest with
//! disturbance, 100 Hz, 1847 s, 34.246° N; tests/data/psins-lasergyro/README.md, with its licence).
//!
//! Sensor grade (assumed where the data cannot tell, docs/alignment.md): a
//! navigation-grade RLG, gyro bias 0.01°/h (1σ) — the filter's estimate of the one
//! observable horizontal drift, the north-south x gyro, comes out at 0.007°/h after
//! 10 min (0.009°/h at the end of the file), the same grade — ARW 0.002°/√h, accelerometer bias 1e-3 m/s² (100 µg), noise
//! 1e-4 m/s²/√Hz. The spread of the 1-s gyro sums (7–60°/h) is the disturbance, not
//! sensor noise, so it cannot give the ARW.
//!
//! Expected accuracy after 10 min: heading σ = ε/(Ω cosφ) = 0.01/(15.04 · 0.827)
//! rad = 0.046°, combined with the east-bias term (tanφ ∇/g = 0.004°) and the
//! noise term (0.025°), and the reference's rounding (given to 0.1°: σ 0.029°).
//! Level σ = ∇/g = 0.006°.

use alignment::{AlignPhase, QuayAlignment, QuayConfig, accuracy, psins};
use integrator::ImuIncrement;
use nalgebra::Vector3;
use shared_types::earth::OMEGA_E;
use shared_types::units::{DEG, DEG_PER_HOUR};
use std::path::Path;

/// In the repository, so that the test always runs: a missing file is a failure.
const FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/psins-lasergyro/lasergyro.imu");
const T_CHECK_S: f64 = 600.0;

/// Level from the mean specific force over a window (independent of the filter):
/// pitch = atan2(f_y, √(f_x²+f_z²)), roll = atan2(−f_x, f_z) (x starboard, y bow).
fn accelerometer_level(samples: &[ImuIncrement]) -> (f64, f64) {
    let f = samples.iter().fold(Vector3::zeros(), |s, x| s + x.dv_b);
    (f.y.atan2(f.x.hypot(f.z)), (-f.x).atan2(f.z))
}

#[test]
fn lasergyro_quay_alignment_matches_the_reference_heading() {
    let data = psins::read(Path::new(FILE)).unwrap_or_else(|e| panic!("read {FILE}: {e}"));
    let h = data.header;
    let [lat, lon, hgt] = h.position;
    let mut cfg = QuayConfig::paper_imu(lat, lon, hgt);
    let eps = 0.01 * DEG_PER_HOUR;
    let bias = 1e-3;
    let arw = 0.002 * 60.0 * DEG_PER_HOUR; // 0.002°/√h = 0.12°/h/√Hz
    let vrw = 1e-4;
    cfg.filter.initial_sigma.gyro_drift_radps = Vector3::repeat(eps);
    cfg.filter.initial_sigma.accel_bias_mps2 = Vector3::repeat(bias);
    cfg.filter.process_noise.gyro_arw_psd = Vector3::repeat(arw * arw);
    cfg.filter.process_noise.accel_vrw_psd = Vector3::repeat(vrw * vrw);
    // A vehicle at rest: the disturbance moves it by millimetres.
    cfg.zero_velocity_sigma_mps = [0.01, 0.01];
    let mut q = QuayAlignment::new(cfg, h.t0);
    let mut check = None;
    for (i, s) in data.samples.iter().enumerate() {
        let Some(st) = q.push(s).expect("alignment step") else { continue };
        if (st.t - (h.t0 + T_CHECK_S)).abs() < 1e-6 {
            check = Some((st, q.ship_attitude().expect("attitude"), i));
            break;
        }
    }
    let (st, att, i) = check.expect("a filter epoch at 600 s");
    assert_eq!(st.phase, AlignPhase::Aligned);
    let g = shared_types::earth::gravity(lat, hgt);
    let drift_lim = eps / (OMEGA_E * lat.cos());
    let bias_lim = lat.tan() * bias / g;
    let noise = accuracy::noise_heading_sigma(arw, vrw, lat, hgt, T_CHECK_S - cfg.coarse_duration_s);
    let lim = (drift_lim.powi(2) + bias_lim.powi(2) + noise.powi(2)).sqrt();
    let prior = cfg.filter.initial_sigma.attitude_rad.z;
    let expected_sigma = 1.0 / (1.0 / prior.powi(2) + 1.0 / lim.powi(2)).sqrt();
    let ref_rounding = 0.1 * DEG / 12f64.sqrt();
    let dk = shared_types::conventions::wrap_pi(att.heading - h.heading());
    let (pitch_acc, roll_acc) = accelerometer_level(&data.samples[i + 1 - 1000..=i]);
    println!(
        "lasergyro at {T_CHECK_S} s: heading {:.4}° (reference {:.1}°, diff {:+.4}°), σK {:.4}° (expected {:.4}°); \
         pitch {:.4}° roll {:.4}° (accelerometer level over the last 10 s {:.4}° {:.4}°; header 0, 0), σ level {:.4}° {:.4}°; \
         drift estimate {:?} °/h",
        att.heading / DEG,
        h.heading() / DEG,
        dk / DEG,
        st.sigma_heading / DEG,
        expected_sigma / DEG,
        att.pitch / DEG,
        att.roll / DEG,
        pitch_acc / DEG,
        roll_acc / DEG,
        st.sigma_level[0] / DEG,
        st.sigma_level[1] / DEG,
        q.fine().expect("fine").sensor_errors().0 / DEG_PER_HOUR,
    );
    let sigma_ratio = st.sigma_heading / expected_sigma;
    assert!((0.8..=1.2).contains(&sigma_ratio), "heading σ {sigma_ratio:.3} × expected");
    let tol = 3.0 * (expected_sigma.powi(2) + ref_rounding.powi(2)).sqrt();
    assert!(
        dk.abs() <= tol,
        "heading {:.4}° vs reference {:.4}° (± {:.4}°)",
        att.heading / DEG,
        h.heading() / DEG,
        tol / DEG
    );
    // Level: the header's 0/0 is a placeholder (the accelerometers alone say ≈0.9°
    // and ≈0.4°, 17 mg of bias would be needed), so the level is compared with the
    // accelerometer level of the last 10 s: within 3 × ∇/g (0.018°; measured 0.002°).
    let level_tol = 3.0 * bias / g;
    assert!((att.pitch - pitch_acc).abs() <= level_tol, "pitch {} vs {}", att.pitch / DEG, pitch_acc / DEG);
    assert!((att.roll - roll_acc).abs() <= level_tol, "roll {} vs {}", att.roll / DEG, roll_acc / DEG);
}
