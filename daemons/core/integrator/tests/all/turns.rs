//! Test 5: sign tests of turns, bow-up and starboard-down through the mounting.
//!
//! Motion: the ship, stationary at 59.9° N, rotates at a constant rate `w_no_o`
//! about one of its own axes: `C_o^n(t) = C_o^n(0) exp(t [w_no_o×])`. Expected
//! attitude (conventions.rs): about z_o (up) by −r: heading K0 + r t; about x_o
//! (starboard) by +q from level: pitch q t; about y_o (bow) by +p from level:
//! roll p t. Increments: `ω_ib_b(t) = C_o^b w_no_o + C_n^b(t) w_ie_n` and
//! `f_b(t) = C_n^b(t) [0,0,γ]`, integrated over each step by 3-point Gauss–Legendre
//! quadrature (error ~ (ω h)⁶, far below the tolerances).

use crate::common::*;
use integrator::{ImuIncrement, Integrator, IntegratorConfig};
use nalgebra::{Matrix3, Rotation3, Vector3};
use shared_types::conventions::{Attitude, Mounting, wrap_pi};
use shared_types::earth;
use shared_types::units::DEG;

fn rodrigues(v: &Vector3<f64>) -> Matrix3<f64> {
    Rotation3::from_scaled_axis(*v).into_inner()
}

/// Run `seconds` at 100 Hz; returns the integrator.
fn rotate(mounting: Mounting, start: Attitude, w_no_o: Vector3<f64>, seconds: f64) -> Integrator {
    let config = IntegratorConfig { mounting, ..Default::default() };
    let mut nav = Integrator::from_ship_attitude(config, 0.0, lat(), 0.3, 0.0, Vector3::zeros(), &start);
    let c_b_o = mounting.c_b_o;
    let c_b_n0 = mounting.c_b_n(&start.c_o_n());
    let w_nb_b = c_b_o.transpose() * w_no_o;
    let w_ie = earth::earth_rate_n(lat());
    let g_up = Vector3::new(0.0, 0.0, earth::gravity(lat(), 0.0));
    let c_b_n = |t: f64| c_b_n0 * rodrigues(&(w_nb_b * t));
    let dt = 0.01;
    let (gx, gw) = ([-(0.6f64).sqrt(), 0.0, (0.6f64).sqrt()], [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0]);
    for k in 1..=(seconds / dt).round() as usize {
        let (t0, t1) = ((k - 1) as f64 * dt, k as f64 * dt);
        let (mut dtheta_b, mut dv_b) = (Vector3::zeros(), Vector3::zeros());
        for (x, wgt) in gx.iter().zip(gw) {
            let t = 0.5 * (t0 + t1) + 0.5 * dt * x;
            let c_n_b = c_b_n(t).transpose();
            dtheta_b += 0.5 * dt * wgt * (w_nb_b + c_n_b * w_ie);
            dv_b += 0.5 * dt * wgt * (c_n_b * g_up);
        }
        assert!(nav.step(&ImuIncrement { t: t1, dtheta_b, dv_b }).is_ok());
    }
    nav
}

fn assert_attitude(got: Attitude, want: Attitude, tol: f64) {
    assert!(wrap_pi(got.heading - want.heading).abs() < tol, "heading {} vs {}", got.heading, want.heading);
    assert!((got.pitch - want.pitch).abs() < tol, "pitch {} vs {}", got.pitch, want.pitch);
    assert!(wrap_pi(got.roll - want.roll).abs() < tol, "roll {} vs {}", got.roll, want.roll);
}

fn mountings() -> [Mounting; 3] {
    [
        Mounting::default(),
        Mounting::from_angles(90.0 * DEG, 0.0, 0.0),
        Mounting::from_angles(-30.0 * DEG, 2.0 * DEG, 180.0 * DEG),
    ]
}

#[test]
fn clockwise_turn_increases_heading() {
    let r = 1.0 * DEG; // 1°/s to starboard = −1°/s about z_o
    for m in mountings() {
        let nav = rotate(m, Attitude::from_degrees(30.0, 0.0, 0.0), Vector3::new(0.0, 0.0, -r), 60.0);
        assert_attitude(nav.ship_attitude(), Attitude::from_degrees(90.0, 0.0, 0.0), 1e-7);
        // euler_rates uses the step's mean gyro rate (mid-step) with the end-of-step
        // attitude: the Earth rate seen in turning body axes differs by
        // ≈ Ω·r·h/2 ≈ 6e-9 rad/s, hence the 1e-8 tolerance.
        let [k_dot, p_dot, r_dot] = nav.euler_rates();
        assert!(
            (k_dot - r).abs() < 1e-8 && p_dot.abs() < 1e-8 && r_dot.abs() < 1e-8,
            "{k_dot} {p_dot} {r_dot}"
        );
    }
}

#[test]
fn rotation_about_starboard_lifts_the_bow() {
    let q = 0.5 * DEG;
    for m in mountings() {
        let nav = rotate(m, Attitude::from_degrees(30.0, 0.0, 0.0), Vector3::new(q, 0.0, 0.0), 10.0);
        assert_attitude(nav.ship_attitude(), Attitude::from_degrees(30.0, 5.0, 0.0), 1e-7);
        let [_, p_dot, _] = nav.euler_rates();
        assert!((p_dot - q).abs() < 1e-8, "{p_dot}");
    }
}

#[test]
fn rotation_about_the_bow_lowers_starboard() {
    let p = 0.6 * DEG;
    for m in mountings() {
        let nav = rotate(m, Attitude::from_degrees(300.0, 0.0, 0.0), Vector3::new(0.0, p, 0.0), 10.0);
        assert_attitude(nav.ship_attitude(), Attitude::from_degrees(300.0, 0.0, 6.0), 1e-7);
        let [_, _, r_dot] = nav.euler_rates();
        assert!((r_dot - p).abs() < 1e-8, "{r_dot}");
    }
}

#[test]
fn ship_attitude_round_trips_through_the_mounting() {
    for m in mountings() {
        let a = Attitude::from_degrees(217.0, 3.0, -8.0);
        let nav = Integrator::from_ship_attitude(
            IntegratorConfig { mounting: m, ..Default::default() },
            0.0,
            lat(),
            0.0,
            0.0,
            Vector3::zeros(),
            &a,
        );
        assert_attitude(nav.ship_attitude(), a, 1e-12);
        // c_b_n is the matrix of q_b_n and equals C_o^n C_b^o.
        assert!((nav.c_b_n() - a.c_o_n() * m.c_b_o).abs().max() < 1e-12);
    }
}

#[test]
fn the_heading_rate_alone_is_that_of_the_euler_rates() {
    // Expected: `heading_rate()` is `euler_rates()[0]` bit for bit (the same
    // operations; the navigator computes only it at every sample), through
    // every mounting, at turning, pitching and rolling states, and after the
    // attitude changes by a correction.
    for m in mountings() {
        for w in [Vector3::new(0.0, 0.0, -0.02), Vector3::new(0.01, 0.0, 0.0), Vector3::new(0.0, 0.03, 0.005)]
        {
            let mut nav = rotate(m, Attitude::from_degrees(350.0, 2.0, -4.0), w, 3.0);
            assert_eq!(nav.heading_rate().to_bits(), nav.euler_rates()[0].to_bits());
            nav.apply_correction(&integrator::NavCorrection {
                phi_n: Vector3::new(1e-4, -2e-4, 3e-3),
                dv_n: Vector3::zeros(),
                d_lat: 0.0,
                d_lon: 0.0,
                d_h: 0.0,
            });
            assert_eq!(nav.heading_rate().to_bits(), nav.euler_rates()[0].to_bits());
        }
    }
}
