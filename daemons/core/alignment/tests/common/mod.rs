//! Shared helpers of the alignment tests: the moored-ship simulation and error scoring.
#![allow(dead_code)]

use integrator::ImuIncrement;
use nalgebra::{Matrix3, Vector3};
use recording::{NavRow, SensorTruthRow};
use shared_types::conventions::{Attitude, wrap_pi};
use shared_types::units::DEG;

/// A moored ship at the quay (scenarios/moored.toml's motion: sway, heave, no speed,
/// no current) at 60° N with the heading `heading_deg`, for `duration_s`, the paper's
/// IMU unless `ideal`.
pub fn moored_toml(heading_deg: f64, duration_s: f64, ideal: bool, seed: u64) -> String {
    format!(
        r#"
seed = {seed}
duration_s = {duration_s}
imu_rate_hz = 100.0
turn = []
[start]
lat_deg = 60.0
lon_deg = 30.0
h_m = 0.0
[motion]
heading_deg = {heading_deg}
speed_mps = 0.0
hold_position = true
yaw   = {{ amplitude_deg = 0.2, period_s = 40.0 }}
pitch = {{ amplitude_deg = 0.3, period_s = 9.0, phase_deg = 30.0 }}
roll  = {{ amplitude_deg = 1.5, period_s = 7.0, phase_deg = 70.0 }}
heave = {{ amplitude_m = 0.1, period_s = 7.0 }}
[current]
sigma_mps = 0.0
[imu]
ideal = {ideal}
"#
    )
}

/// The simulated run: IMU increments (the t0 row with zero increments dropped),
/// truth rows, sensor-truth rows.
pub struct Run {
    pub t0: f64,
    pub imu: Vec<ImuIncrement>,
    pub truth: Vec<NavRow>,
    pub sensors: Vec<SensorTruthRow>,
}

pub fn simulate(toml: &str) -> Run {
    let sc = sim::Scenario::from_toml_str(toml).expect("scenario");
    let mut sink = sim::VecSink::default();
    sim::simulate(&sc, &mut sink).expect("simulate");
    let t0 = sink.imu[0].t_s;
    let imu = sink
        .imu
        .iter()
        .skip(1)
        .map(|r| ImuIncrement {
            t: r.t_s,
            dtheta_b: Vector3::from(r.dtheta_rad),
            dv_b: Vector3::from(r.dv_mps),
        })
        .collect();
    Run { t0, imu, truth: sink.truth, sensors: sink.sensor_truth }
}

/// The truth row at time `t` (truth at 1 Hz; `t` must be on a truth epoch).
pub fn truth_at(run: &Run, t: f64) -> &NavRow {
    let i = run.truth.partition_point(|r| r.t_s < t - 1e-6);
    &run.truth[i.min(run.truth.len() - 1)]
}

/// True `C_b^n` (identity mounting: b = o) of a truth row.
pub fn c_b_n_true(r: &NavRow) -> Matrix3<f64> {
    Attitude::from_degrees(r.heading_deg, r.pitch_deg, r.roll_deg).c_o_n()
}

/// φ = [φ_E, φ_N, φ_U] of `computed` with respect to the truth (computed − true,
/// `C' = (I − [φ×]) C`): from `C C'ᵀ ≈ I + [φ×]`.
pub fn phi_error(c_computed: &Matrix3<f64>, c_true: &Matrix3<f64>) -> Vector3<f64> {
    let m = c_true * c_computed.transpose();
    Vector3::new(0.5 * (m[(2, 1)] - m[(1, 2)]), 0.5 * (m[(0, 2)] - m[(2, 0)]), 0.5 * (m[(1, 0)] - m[(0, 1)]))
}

/// Heading, pitch, roll errors (computed − true) \[deg\].
pub fn hpr_error_deg(c_computed: &Matrix3<f64>, r: &NavRow) -> [f64; 3] {
    let a = Attitude::from_c_o_n(c_computed);
    [
        wrap_pi(a.heading - r.heading_deg * DEG) / DEG,
        (a.pitch - r.pitch_deg * DEG) / DEG,
        wrap_pi(a.roll - r.roll_deg * DEG) / DEG,
    ]
}

/// Mean of the sensor truth over `[t_a, t_b]`: (gyro drift \[rad/s\], accel bias \[m/s²\]).
pub fn mean_sensor_errors(run: &Run, t_a: f64, t_b: f64) -> (Vector3<f64>, Vector3<f64>) {
    let rows: Vec<_> = run.sensors.iter().filter(|r| r.t_s >= t_a && r.t_s <= t_b).collect();
    let n = rows.len().max(1) as f64;
    let g = rows.iter().fold(Vector3::zeros(), |s, r| s + Vector3::from(r.gyro_drift_dph)) / n;
    let a = rows.iter().fold(Vector3::zeros(), |s, r| s + Vector3::from(r.accel_bias_mps2)) / n;
    (g * shared_types::units::DEG_PER_HOUR, a)
}
