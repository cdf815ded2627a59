//! Accuracy of the ideal IMU increments and of the truth, each against an
//! independent route: closed-form stationary values, brute-force quadrature,
//! fine-step quaternion integration of the rates, a coning-corrected re-integration
//! of the increments, and Earth-fixed finite differences of the truth position.

use crate::common;

use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};
use recording::NavRow;
use shared_types::conventions::{Attitude, Mounting};
use shared_types::earth;
use shared_types::units::DEG;
use sim::current::CurrentModel;
use sim::motion::MotionModel;
use sim::physics::{ImuTruth, imu_truth};
use sim::{MountingAngles, Scenario, Turn, VecSink, simulate};

/// A moving scenario that exercises everything: the paper's oscillations, heave,
/// a turn whose phase boundaries fall inside IMU periods, a fast Markov current
/// whose knots fall inside periods, a skewed mounting.
fn busy(duration_s: f64, rate: f64) -> Scenario {
    let mut s = common::ideal(duration_s);
    s.imu_rate_hz = rate;
    s.truth_rate_hz = rate;
    s.turns = vec![Turn {
        start_s: 100.003_7,
        angle_deg: 90.0,
        rate_dps: 1.0,
        ramp_s: 10.0,
        drift_angle_deg: None,
    }];
    s.current.sigma_mps = 0.3;
    s.current.tau_s = 200.0;
    s.current.knot_spacing_s = 7.31;
    s.current.mean_en_mps = [0.2, -0.1];
    s.mounting = MountingAngles { yaw_deg: 1.5, pitch_deg: -0.7, roll_deg: 0.4 };
    s
}

fn c_b_o(s: &Scenario) -> Matrix3<f64> {
    Mounting::from_angles(s.mounting.yaw_deg * DEG, s.mounting.pitch_deg * DEG, s.mounting.roll_deg * DEG)
        .c_b_o
}

/// The analytic rates of a scenario, evaluated independently of the simulation loop
/// (monotone in time because the current generator streams).
struct Analytic {
    motion: MotionModel,
    current: CurrentModel,
    c_b_o: Matrix3<f64>,
}

impl Analytic {
    fn new(s: &Scenario) -> Self {
        Self { motion: MotionModel::new(s), current: CurrentModel::new(&s.current, s.seed), c_b_o: c_b_o(s) }
    }
    fn imu(&mut self, t: f64, lat: f64) -> ImuTruth {
        let c = self.current.at(t);
        imu_truth(&self.motion.attitude(t), &self.motion.velocity(t, &c), lat, &self.c_b_o)
    }
}

fn run(s: &Scenario) -> VecSink {
    let mut sink = VecSink::default();
    simulate(s, &mut sink).expect("simulate");
    sink
}

/// Latitude at elapsed time t by linear interpolation of truth rows at the IMU rate
/// (error ≲ φ̈ dt²/8 ≈ 2e-13 rad, which moves ω and f by < 1e-17).
fn lat_at(truth: &[NavRow], rate: f64, t: f64) -> f64 {
    let i = ((t * rate).floor() as usize).min(truth.len() - 2);
    let u = t * rate - i as f64;
    (truth[i].lat_deg * (1.0 - u) + truth[i + 1].lat_deg * u) * DEG
}

#[test]
fn stationary_increments_are_earth_rate_and_gravity() {
    // Closed form at rest: dθ = C_n^b w_ie_n dt and |dv| = γ(φ, h) dt.
    let mut s = common::ideal(20.0);
    common::calm(&mut s);
    s.turns.clear();
    s.motion.speed_mps = 0.0;
    s.motion.hold_position = true;
    s.start.h_m = 100.0;
    s.mounting = MountingAngles { yaw_deg: 10.0, pitch_deg: -3.0, roll_deg: 2.0 };
    let sink = run(&s);
    let lat = s.start.lat_deg * DEG;
    let dt = 0.01;
    let c_b_n = Attitude::from_degrees(30.0, 0.0, 0.0).c_o_n() * c_b_o(&s);
    let expected = c_b_n.transpose() * earth::earth_rate_n(lat) * dt;
    let gamma = earth::gravity(lat, 100.0);
    assert_eq!(sink.imu.len(), 2001);
    for r in &sink.imu[1..] {
        let d = Vector3::from(r.dtheta_rad);
        assert!((d - expected).norm() < 1e-12 * expected.norm(), "t {}: {d} vs {expected}", r.t_s);
        let f = Vector3::from(r.dv_mps).norm() / dt;
        assert!((f - gamma).abs() < 1e-12 * gamma, "t {}: |f| {f} vs γ {gamma}", r.t_s);
        // The specific force points up in n: f_n = C_b^n f_b = [0, 0, γ].
        let f_n = c_b_n * Vector3::from(r.dv_mps) / dt;
        assert!(f_n.xy().norm() < 1e-12 * gamma);
    }
}

/// Composite Simpson with `n` (even) sub-intervals on each listed period.
fn check_against_simpson(rate: f64, periods: &[usize], tol_rad: f64, tol_mps: f64) {
    let s = busy(130.0, rate);
    let sink = run(&s);
    let mut a = Analytic::new(&s);
    let n = 2000;
    for &k in periods {
        let (t0, t1) = ((k - 1) as f64 / rate, k as f64 / rate);
        let h = (t1 - t0) / n as f64;
        let mut dth = Vector3::zeros();
        let mut dv = Vector3::zeros();
        for j in 0..=n {
            let t = t0 + j as f64 * h;
            let w = if j == 0 || j == n {
                1.0
            } else if j % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let m = a.imu(t, lat_at(&sink.truth, rate, t));
            dth += m.w_ib_b * (w * h / 3.0);
            dv += m.f_b * (w * h / 3.0);
        }
        let row = &sink.imu[k];
        assert!((row.t_s - t1).abs() < 1e-12);
        let e_th = (Vector3::from(row.dtheta_rad) - dth).norm();
        let e_v = (Vector3::from(row.dv_mps) - dv).norm();
        assert!(e_th < tol_rad, "{rate} Hz period {k}: dθ error {e_th:e}");
        assert!(e_v < tol_mps, "{rate} Hz period {k}: dv error {e_v:e}");
    }
}

#[test]
fn increments_match_brute_force_quadrature_at_100_hz() {
    // Periods at the start, across the turn's phase boundaries (100.0037, 110.0037,
    // 190.0037 s are outside the run; 100.0037 and 110.0037 are inside periods
    // 10001 and 11001) and across current knots (7.31 s → period 731/732).
    check_against_simpson(100.0, &[1, 2, 732, 5000, 10_001, 10_002, 10_500, 11_001, 12_999], 1e-12, 1e-12);
}

#[test]
fn increments_match_brute_force_quadrature_at_20_hz() {
    check_against_simpson(20.0, &[1, 147, 2001, 2101, 2201, 2600], 1e-12, 1e-12);
}

/// `q̇ = ½ q ⊗ (0, ω)`.
fn q_dot(q: &Quaternion<f64>, w: &Vector3<f64>) -> Quaternion<f64> {
    q * Quaternion::from_parts(0.0, *w) * 0.5
}

#[test]
fn analytic_rates_reproduce_the_truth_attitude() {
    // Fine-step (1 ms) RK4 of the inertial attitude quaternion driven by the analytic
    // ω_ib^b must land on the truth C_b^i(t) = C_e^i C_n^e C_o^n C_b^o, which is built
    // from the Euler angles and position alone. Tests ω_ib^b including Earth and
    // transport rate, mounting and the turn, independently of the quadrature.
    let duration = 600.0;
    let s = busy(duration, 100.0);
    let sink = run(&s);
    let cbo = c_b_o(&s);
    let mut a = Analytic::new(&s);
    let mut q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(common::c_b_i(
        &sink.truth[0],
        0.0,
        &cbo,
    )))
    .into_inner();
    let h = 1e-3;
    let steps = (duration / h).round() as usize;
    let mut w0 = a.imu(0.0, lat_at(&sink.truth, 100.0, 0.0)).w_ib_b;
    let mut worst: f64 = 0.0;
    for i in 0..steps {
        let t = i as f64 * h;
        let tm = t + h / 2.0;
        let t1 = (i + 1) as f64 * h;
        let wm = a.imu(tm, lat_at(&sink.truth, 100.0, tm)).w_ib_b;
        let w1 = a.imu(t1, lat_at(&sink.truth, 100.0, t1.min(duration - 1e-9))).w_ib_b;
        let k1 = q_dot(&q, &w0);
        let k2 = q_dot(&(q + k1 * (h / 2.0)), &wm);
        let k3 = q_dot(&(q + k2 * (h / 2.0)), &wm);
        let k4 = q_dot(&(q + k3 * h), &w1);
        q += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        q = q.normalize();
        w0 = w1;
        if (i + 1) % 10_000 == 0 {
            let k = (i + 1) / 10; // truth row index at 100 Hz
            let truth = common::c_b_i(&sink.truth[k], t1, &cbo);
            let est = UnitQuaternion::from_quaternion(q).to_rotation_matrix().into_inner();
            worst = worst.max(common::angle_between(&truth, &est));
        }
    }
    assert!(worst < 1e-9, "attitude from the analytic rates drifts from the truth by {worst:e} rad");
}

#[test]
fn reintegrated_increments_reproduce_the_truth_attitude() {
    // The IMU increments fed to a rotation-vector update with the classic
    // previous-sample coning correction φ_k = dθ_k + dθ_{k−1} × dθ_k / 12 (Savage,
    // "Strapdown Analytics" §7.1.1.1; Titterton & Weston eq. 11.32) must follow the
    // truth C_b^i: < 1e-9 rad over one period, < 1e-6 rad over 10 min.
    let duration = 600.0;
    let s = busy(duration, 100.0);
    let sink = run(&s);
    let cbo = c_b_o(&s);
    let mut c = common::c_b_i(&sink.truth[1], 0.01, &cbo);
    let mut prev = Vector3::from(sink.imu[1].dtheta_rad);
    for k in 2..sink.imu.len() {
        let d = Vector3::from(sink.imu[k].dtheta_rad);
        let before = c;
        c *= common::rotation(&(d + prev.cross(&d) / 12.0));
        prev = d;
        let t = k as f64 / 100.0;
        if k == 2 || k == 13_000 {
            // One period, from the truth at k−1 (k = 13 000 is in the turn).
            let start = common::c_b_i(&sink.truth[k - 1], t - 0.01, &cbo);
            let one = start * (before.transpose() * c);
            let e = common::angle_between(&common::c_b_i(&sink.truth[k], t, &cbo), &one);
            assert!(e < 1e-9, "one period at k = {k}: {e:e} rad");
        }
    }
    let e = common::angle_between(&common::c_b_i(sink.truth.last().expect("rows"), duration, &cbo), &c);
    assert!(e < 1e-6, "10 min: {e:e} rad");
}

#[test]
fn specific_force_and_velocity_match_earth_fixed_finite_differences() {
    // Independent route (Groves eq. 5.27 in ECEF): f_e = r̈_e + 2Ω×ṙ_e − γ_e, with
    // r_e(t) the ECEF position of the truth rows and γ_e = C_n^e [0, 0, −γ].
    // 5-point stencils, H = 0.1 s: truncation ≈ 1e-7 m/s², rounding ≈ 3e-7 m/s².
    // Stencils that straddle a turn-phase boundary are skipped: there the jerk of
    // the sideslip jumps (β is C¹) and the stencil, not the simulator, is off by
    // ~H·Δjerk ≈ 5e-4 m/s² (the quadrature test covers those periods).
    let s = busy(400.0, 100.0);
    let sink = run(&s);
    let kinks = MotionModel::new(&s).breakpoints();
    let mut a = Analytic::new(&s);
    let r = |i: usize| {
        let x = &sink.truth[i];
        earth::geodetic_to_ecef(x.lat_deg * DEG, x.lon_deg * DEG, x.h_m)
    };
    let omega = Vector3::new(0.0, 0.0, earth::OMEGA_E);
    let (m, hh) = (10usize, 0.1);
    let mut worst_f: f64 = 0.0;
    let mut worst_v: f64 = 0.0;
    for k in (100..sink.truth.len() - 100).step_by(50).chain([10_998, 11_003, 18_997]) {
        let tr = &sink.truth[k];
        let t = k as f64 / 100.0;
        if kinks.iter().any(|b| (b - t).abs() <= 2.0 * hh) {
            continue;
        }
        let (lat, lon) = (tr.lat_deg * DEG, tr.lon_deg * DEG);
        let (p2, p1, p0, m1, m2) = (r(k + 2 * m), r(k + m), r(k), r(k - m), r(k - 2 * m));
        let rd = (-p2 + p1 * 8.0 - m1 * 8.0 + m2) / (12.0 * hh);
        let rdd = (-p2 + p1 * 16.0 - p0 * 30.0 + m1 * 16.0 - m2) / (12.0 * hh * hh);
        let cne = common::c_n_e(lat, lon);
        let f_e = rdd + 2.0 * omega.cross(&rd) - cne * earth::gravity_n(lat, tr.h_m);
        let c_b_n = common::c_o_n(tr) * c_b_o(&s);
        let expected = c_b_n.transpose() * cne.transpose() * f_e;
        let f_b = a.imu(t, lat).f_b;
        worst_f = worst_f.max((f_b - expected).norm());
        worst_v = worst_v.max((cne * Vector3::from(tr.v_enu_mps) - rd).norm());
    }
    assert!(worst_f < 2e-6, "specific force vs ECEF finite differences: {worst_f:e} m/s²");
    assert!(worst_v < 1e-6, "velocity vs ECEF finite differences: {worst_v:e} m/s");
}

#[test]
fn first_row_is_t0_and_times_are_exact() {
    let mut s = common::ideal(10.0);
    s.start_time_s = 1000.25;
    let sink = run(&s);
    assert_eq!(sink.imu.len(), 1001);
    assert_eq!(sink.imu[0].t_s, 1000.25);
    assert_eq!(sink.imu[0].dtheta_rad, [0.0; 3]);
    assert_eq!(sink.imu[0].dv_mps, [0.0; 3]);
    for (k, r) in sink.imu.iter().enumerate() {
        assert_eq!(r.t_s, 1000.25 + k as f64 / 100.0);
    }
    assert_eq!(sink.truth.len(), 11);
    assert_eq!(sink.truth[0].t_s, 1000.25);
    assert_eq!((sink.gnss.len(), sink.log.len(), sink.sensor_truth.len()), (11, 11, 11));
}

#[test]
fn gnss_and_log_are_the_truth_when_noise_free() {
    // Constant current, straight level course: log = speed along the bow, GNSS = truth.
    let mut s = common::ideal(20.0);
    common::calm(&mut s);
    s.turns.clear();
    s.current.mean_en_mps = [0.3, -0.2];
    let sink = run(&s);
    let k = 30f64.to_radians();
    for (i, (g, l)) in sink.gnss.iter().zip(&sink.log).enumerate() {
        let tr = &sink.truth[i];
        assert_eq!((g.t_s, l.t_s), (tr.t_s, tr.t_s));
        assert!((g.lat_deg - tr.lat_deg).abs() < 1e-15 && (g.lon_deg - tr.lon_deg).abs() < 1e-15);
        assert_eq!(g.v_enu_mps, tr.v_enu_mps);
        let expected = [10.0 * k.sin() + 0.3, 10.0 * k.cos() - 0.2, 0.0];
        for (v, e) in tr.v_enu_mps.iter().zip(expected) {
            assert!((v - e).abs() < 1e-12);
        }
        assert!((l.v_long_mps - 10.0).abs() < 1e-12, "{}", l.v_long_mps);
        assert!(l.v_trans_mps.expect("two-component").abs() < 1e-12);
        assert_eq!(sink.sensor_truth[i].current_en_mps, [0.3, -0.2]);
    }
}
