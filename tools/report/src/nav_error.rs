//! Navigation errors, computed − true: heading/pitch/roll, the small-angle
//! attitude error vector φ, position (east/north metres, height) and velocity.

use nalgebra::{Matrix3, Vector3};
use shared_types::conventions::{Attitude, wrap_pi};
use shared_types::earth::delta_geodetic_to_enu;

use crate::interp::{Bracket, wrap_deg_180};

/// One row of `nav.csv` or `truth.csv` (the first ten columns), in file units:
/// the recording crate's row, so the report and the readers share one definition.
pub use recording::NavRow as NavState;

/// The attitude of a navigation row in the project's convention (radians).
#[must_use]
pub fn attitude(s: &NavState) -> Attitude {
    Attitude::from_degrees(s.heading_deg, s.pitch_deg, s.roll_deg)
}

/// Navigation error at one time, computed − true, SI units (rad, m, m/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NavError {
    /// Time \[s\].
    pub t_s: f64,
    /// Heading error δK wrapped to (−π, π] \[rad\].
    pub heading_rad: f64,
    /// Pitch error \[rad\].
    pub pitch_rad: f64,
    /// Roll error wrapped to (−π, π] \[rad\].
    pub roll_rad: f64,
    /// Small-angle attitude error vector `φ = [φ_E, φ_N, φ_U]` \[rad\]
    /// (the paper's `[β, γ, α]`).
    pub phi_enu_rad: [f64; 3],
    /// Position error east \[m\].
    pub east_m: f64,
    /// Position error north \[m\].
    pub north_m: f64,
    /// Height error \[m\].
    pub height_m: f64,
    /// Velocity error `[δv_E, δv_N, δv_U]` \[m/s\].
    pub vel_enu_mps: [f64; 3],
}

/// Samples of truth interpolated at one time: linear in every column, with
/// heading, roll and longitude along the shorter arc (so a heading of 359° →
/// 1° passes through north, and a track across the antimeridian is continuous).
#[must_use]
pub fn interpolate_state(truth: &[NavState], b: &Bracket) -> NavState {
    let s0 = &truth[b.i];
    if b.frac == 0.0 {
        return *s0;
    }
    let s1 = &truth[b.i + 1];
    let f = b.frac;
    let lin = |a: f64, c: f64| a + f * (c - a);
    let ang = |a: f64, c: f64| a + f * wrap_deg_180(c - a);
    NavState {
        t_s: lin(s0.t_s, s1.t_s),
        lat_deg: lin(s0.lat_deg, s1.lat_deg),
        lon_deg: ang(s0.lon_deg, s1.lon_deg),
        h_m: lin(s0.h_m, s1.h_m),
        v_enu_mps: std::array::from_fn(|k| lin(s0.v_enu_mps[k], s1.v_enu_mps[k])),
        heading_deg: ang(s0.heading_deg, s1.heading_deg),
        pitch_deg: lin(s0.pitch_deg, s1.pitch_deg),
        roll_deg: ang(s0.roll_deg, s1.roll_deg),
    }
}

/// The small-angle attitude error vector φ between a computed and a true
/// ship-to-navigation matrix. The project's convention (shared_types::conventions)
/// is `C' = (I − [φ×]) C`, so `[φ×] = I − C' Cᵀ`; for finite errors `C' Cᵀ` is a
/// rotation whose antisymmetric part is `−sin|φ| [u×]`, so taking the
/// antisymmetric part of `I − C' Cᵀ` gives φ to second order
/// (Titterton & Weston 2nd ed. §12.3.1, attitude error as a small rotation).
#[must_use]
pub fn attitude_error_vector(c_o_n_computed: &Matrix3<f64>, c_o_n_true: &Matrix3<f64>) -> Vector3<f64> {
    let m = Matrix3::identity() - c_o_n_computed * c_o_n_true.transpose();
    let a = (m - m.transpose()) * 0.5;
    // [φ×] = [[0, −φ_U, φ_N], [φ_U, 0, −φ_E], [−φ_N, φ_E, 0]].
    Vector3::new(a[(2, 1)], a[(0, 2)], a[(1, 0)])
}

/// Position error of `computed` relative to `truth` in local east/north/up
/// metres at the true position (shared_types::earth::delta_geodetic_to_enu:
/// `[Δλ (R_N+h) cosφ, Δφ (R_M+h), Δh]`), longitude difference wrapped.
#[must_use]
pub fn position_error_enu(computed: &NavState, truth: &NavState) -> Vector3<f64> {
    delta_geodetic_to_enu(
        truth.lat_deg.to_radians(),
        truth.h_m,
        (computed.lat_deg - truth.lat_deg).to_radians(),
        wrap_deg_180(computed.lon_deg - truth.lon_deg).to_radians(),
        computed.h_m - truth.h_m,
    )
}

/// All navigation errors of one computed state against the truth at its time.
#[must_use]
pub fn nav_error(computed: &NavState, truth: &NavState) -> NavError {
    let (ac, at) = (attitude(computed), attitude(truth));
    let phi = attitude_error_vector(&ac.c_o_n(), &at.c_o_n());
    let pos = position_error_enu(computed, truth);
    NavError {
        t_s: computed.t_s,
        heading_rad: wrap_pi(ac.heading - at.heading),
        pitch_rad: ac.pitch - at.pitch,
        roll_rad: wrap_pi(ac.roll - at.roll),
        phi_enu_rad: [phi.x, phi.y, phi.z],
        east_m: pos.x,
        north_m: pos.y,
        height_m: pos.z,
        vel_enu_mps: std::array::from_fn(|k| computed.v_enu_mps[k] - truth.v_enu_mps[k]),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;
    use crate::interp::bracket;
    use shared_types::conventions::{rot_z, skew};
    use shared_types::earth::radii;

    fn state(t: f64, heading: f64, pitch: f64, roll: f64) -> NavState {
        NavState {
            t_s: t,
            lat_deg: 59.9,
            lon_deg: 30.3,
            h_m: 10.0,
            v_enu_mps: [5.0, 8.66, 0.0],
            heading_deg: heading,
            pitch_deg: pitch,
            roll_deg: roll,
        }
    }

    #[test]
    fn phi_up_equals_the_heading_error_for_small_errors() {
        // A pure heading error of 3 arcmin on a pitched and rolled ship: φ_U must be
        // +δK (conventions: δK = +φ_U) and the level components must be second order.
        let truth = state(0.0, 359.99, 2.0, -6.0);
        let dk_deg = 3.0 / 60.0;
        let computed = NavState { heading_deg: truth.heading_deg + dk_deg - 360.0, ..truth };
        let e = nav_error(&computed, &truth);
        assert!((e.heading_rad - dk_deg.to_radians()).abs() < 1e-12, "{}", e.heading_rad);
        // Pitch/roll about rotated axes: φ_U = δK exactly for a heading rotation
        // about n-up, up to the sin(δK) ≈ δK − δK³/6 of the antisymmetric part.
        let rel = (e.phi_enu_rad[2] - e.heading_rad).abs() / e.heading_rad;
        assert!(rel < 1e-6, "φ_U {} vs δK {}", e.phi_enu_rad[2], e.heading_rad);
        assert!(e.phi_enu_rad[0].abs() < 1e-12 && e.phi_enu_rad[1].abs() < 1e-12);
    }

    #[test]
    fn phi_recovers_an_imposed_small_rotation() {
        // Independent construction: C' = (I − [φ×]) C with a chosen φ of 1e-4 rad,
        // re-orthonormalised through the Euler angles of the perturbed matrix.
        let truth = state(0.0, 123.0, 4.0, 7.0);
        let phi = Vector3::new(1e-4, -2e-4, 3e-4);
        let c = attitude(&truth).c_o_n();
        let c_err = (Matrix3::identity() - skew(&phi)) * c;
        let a = Attitude::from_c_o_n(&c_err);
        let got = attitude_error_vector(&a.c_o_n(), &c);
        // Euler angles of a non-orthogonal matrix reconstruct it to O(φ²) = 1e-8.
        assert!((got - phi).norm() < 5e-8, "{got} vs {phi}");
        // And the heading error from the angles agrees with φ_U to O(φ · level).
        assert!((wrap_pi(a.heading - attitude(&truth).heading) - phi.z).abs() < 5e-5);
        // A heading-only rotation about n-up is exactly a φ_U (conventions sign).
        let got = attitude_error_vector(&(rot_z(-2e-4) * c), &c);
        assert!((got - Vector3::new(0.0, 0.0, 2e-4)).norm() < 1e-11);
    }

    #[test]
    fn position_error_uses_the_wgs84_radii() {
        // 1e-5° of latitude and longitude at 59.9°N, h = 10 m: expected metres are
        // Δφ(R_M + h) and Δλ(R_N + h)cosφ with the radii from earth::radii.
        let truth = state(0.0, 0.0, 0.0, 0.0);
        let d = 1e-5;
        let computed =
            NavState { lat_deg: truth.lat_deg + d, lon_deg: truth.lon_deg - d, h_m: 12.5, ..truth };
        let p = position_error_enu(&computed, &truth);
        let lat = truth.lat_deg.to_radians();
        let r = radii(lat);
        let north = d.to_radians() * (r.meridian + 10.0);
        let east = -d.to_radians() * (r.prime_vertical + 10.0) * lat.cos();
        assert!((p.y - north).abs() < 1e-9 && (p.x - east).abs() < 1e-9, "{p}");
        // Sanity against the textbook size: one degree of latitude at 60° is
        // 111 412.8 m (WGS-84 tables), so 1e-5° is 1.114 m.
        assert!((p.y - 1.1141).abs() < 2e-4, "{}", p.y);
        assert!((p.z - 2.5).abs() < 1e-12);
        // Across the antimeridian the longitude difference is the short one.
        let t2 = NavState { lon_deg: 179.99999, ..truth };
        let c2 = NavState { lon_deg: -179.99999, ..truth };
        let e = position_error_enu(&c2, &t2).x;
        let expected = 2e-5f64.to_radians() * (r.prime_vertical + 10.0) * lat.cos();
        assert!((e - expected).abs() < 1e-6, "{e} vs {expected}");
    }

    #[test]
    fn errors_are_computed_minus_true_and_wrapped() {
        let truth = state(5.0, 1.0, 1.0, 179.5);
        let computed = NavState {
            heading_deg: 359.0,
            pitch_deg: 1.5,
            roll_deg: -179.5,
            v_enu_mps: [5.1, 8.56, 0.02],
            ..truth
        };
        let e = nav_error(&computed, &truth);
        assert!((e.heading_rad.to_degrees() + 2.0).abs() < 1e-9);
        assert!((e.pitch_rad.to_degrees() - 0.5).abs() < 1e-9);
        assert!((e.roll_rad.to_degrees() - 1.0).abs() < 1e-9);
        let dv = [0.1, -0.1, 0.02];
        for (got, want) in e.vel_enu_mps.iter().zip(dv) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
    }

    #[test]
    fn truth_state_interpolates_heading_across_north() {
        let a = state(0.0, 350.0, 0.0, 0.0);
        let b = NavState { t_s: 10.0, heading_deg: 10.0, pitch_deg: 2.0, ..a };
        let s = interpolate_state(&[a, b], &bracket(&[0.0, 10.0], 7.5).unwrap());
        assert!((wrap_deg_180(s.heading_deg - 5.0)).abs() < 1e-12, "{}", s.heading_deg);
        assert!((s.pitch_deg - 1.5).abs() < 1e-12 && (s.t_s - 7.5).abs() < 1e-12);
    }
}
