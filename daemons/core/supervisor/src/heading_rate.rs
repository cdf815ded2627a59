//! The heading rate K̇ that the turn detector smooths (method.md eq. 1).
//!
//! The paper's eq. 1,
//!
//! ```text
//! K̇ = (ω_xo sinθ − ω_zo cosθ)/cosψ − tanψ(ω_E sinK + ω_N cosK) + ω_H
//! ```
//!
//! is, in this project's conventions, exactly the composition of
//! [`ship_rate_relative_to_nav`] (which removes the navigation-frame rate
//! `w_in_n = [ω_E, ω_N, ω_H]`, giving the `−tanψ(…) + ω_H` terms) and the first
//! component of [`Attitude::euler_rates`] (the `(ω_x sinθ − ω_z cosθ)/cosψ` part).
//! Both are written once in `shared_types::conventions`; this module only composes
//! them so every caller gets the same K̇.

use nalgebra::{Matrix3, Vector3};
use shared_types::conventions::{Attitude, ship_rate_relative_to_nav};

/// Heading rate K̇ (rad/s, positive clockwise seen from above, i.e. a starboard turn)
/// from the gyro rate `w_ib_b` (IMU axes), the mounting `c_b_o`, the current
/// attitude and the navigation-frame rate `w_in_n` (Earth plus transport rate, ENU).
///
/// method.md eq. 1 re-derived for our conventions; see the module doc.
#[must_use]
pub fn heading_rate(
    w_ib_b: &Vector3<f64>,
    c_b_o: &Matrix3<f64>,
    attitude: &Attitude,
    w_in_n: &Vector3<f64>,
) -> f64 {
    let w_no_o = ship_rate_relative_to_nav(w_ib_b, c_b_o, &attitude.c_o_n(), w_in_n);
    attitude.euler_rates(&w_no_o)[0]
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;
    use shared_types::conventions::{Mounting, rot_z};
    use shared_types::earth::{earth_rate_n, transport_rate_n};
    use shared_types::units::DEG;

    /// The paper's eq. 1 written out term by term, as printed (independent route).
    fn paper_eq1(w_o: &Vector3<f64>, a: &Attitude, w_in_n: &Vector3<f64>) -> f64 {
        let (k, psi, theta) = (a.heading, a.pitch, a.roll);
        (w_o.x * theta.sin() - w_o.z * theta.cos()) / psi.cos()
            - psi.tan() * (w_in_n.x * k.sin() + w_in_n.y * k.cos())
            + w_in_n.z
    }

    fn gyro_for(w_no_n: &Vector3<f64>, w_in_n: &Vector3<f64>, a: &Attitude, m: &Mounting) -> Vector3<f64> {
        // w_ib_b = C_n^b (w_in_n + w_nb_n); w_nb_n = w_no_n (the IMU is fixed to the ship).
        let c_b_n = m.c_b_n(&a.c_o_n());
        c_b_n.transpose() * (w_in_n + w_no_n)
    }

    #[test]
    fn clockwise_turn_gives_positive_heading_rate_equal_to_the_turn_rate() {
        // A starboard turn at r with constant pitch and roll: C_o^n(t) = R_z(−K(t))·R_x(ψ)R_y(θ),
        // so w_no_n = [0, 0, −r] (negative rotation about Up). Expected K̇ = +r exactly.
        let lat = 60.0 * DEG;
        let a = Attitude::from_degrees(30.0, 5.0, -4.0);
        let v_n = Vector3::new(10.0 * a.heading.sin(), 10.0 * a.heading.cos(), 0.0);
        let w_in_n = earth_rate_n(lat) + transport_rate_n(lat, 0.0, &v_n);
        let m = Mounting::from_angles(0.02, -0.01, 0.015);
        let r = 1.0 * DEG;
        let w = gyro_for(&Vector3::new(0.0, 0.0, -r), &w_in_n, &a, &m);
        let k_dot = heading_rate(&w, &m.c_b_o, &a, &w_in_n);
        assert!(k_dot > 0.0);
        assert!((k_dot - r).abs() < 1e-12, "K̇ = {k_dot}, expected {r}");
        // Cross-check the direction with the attitude itself: a short clockwise step
        // of the frame increases the heading by r·h.
        let h = 1e-3;
        let a1 = Attitude::from_c_o_n(&(rot_z(-r * h) * a.c_o_n()));
        assert!((a1.heading - a.heading - r * h).abs() < 1e-12);
    }

    #[test]
    fn ship_at_rest_pitched_on_the_rotating_earth_has_zero_heading_rate() {
        // At rest the gyros see only the Earth rate; the nav-rate terms of eq. 1
        // (−tanψ(ω_E sinK + ω_N cosK) + ω_H) must cancel it exactly.
        let lat = 45.0 * DEG;
        let w_in_n = earth_rate_n(lat);
        let a = Attitude::from_degrees(30.0, 5.0, 0.0);
        let m = Mounting::default();
        let w = gyro_for(&Vector3::zeros(), &w_in_n, &a, &m);
        let k_dot = heading_rate(&w, &m.c_b_o, &a, &w_in_n);
        assert!(k_dot.abs() < 1e-12, "K̇ = {k_dot}");
        // The removed terms are not negligible (so this test can fail): without them
        // K̇ would be −(nav terms), of order Ω_e (≈ 5e-5 rad/s here).
        let w_o = m.c_b_o * w;
        let gyro_part = (w_o.x * a.roll.sin() - w_o.z * a.roll.cos()) / a.pitch.cos();
        assert!(gyro_part.abs() > 1e-5, "gyro-only part {gyro_part}");
    }

    #[test]
    fn matches_the_papers_eq1_term_by_term() {
        // Expected value: eq. 1 as printed, with ω_o = C_b^o ω_b and ω_h = w_in_n.
        let lat = -33.0 * DEG;
        let m = Mounting::from_angles(-0.03, 0.02, 0.01);
        for (i, (hdg, p, r)) in
            [(30.0, 5.0, -4.0), (200.0, -3.0, 12.0), (359.0, 1.0, 25.0)].into_iter().enumerate()
        {
            let a = Attitude::from_degrees(hdg, p, r);
            let v_n = Vector3::new(7.0, -3.0, 0.1);
            let w_in_n = earth_rate_n(lat) + transport_rate_n(lat, 10.0, &v_n);
            let w_b = Vector3::new(0.011, -0.023, 0.007) * (i as f64 + 1.0);
            let expected = paper_eq1(&(m.c_b_o * w_b), &a, &w_in_n);
            let got = heading_rate(&w_b, &m.c_b_o, &a, &w_in_n);
            assert!((got - expected).abs() < 1e-14, "case {i}: {got} vs {expected}");
        }
    }
}
