//! Frames, axes, angles and their signs — written once for the whole project.
//!
//! # Frames
//!
//! * **n** — navigation frame, local-level **East-North-Up** (the paper's ENH).
//!   Velocities are `[v_E, v_N, v_U]`; position is geodetic WGS-84 latitude φ,
//!   longitude λ (radians in code, degrees in files) and ellipsoidal height h.
//! * **o** — ship axes: **x to starboard, y along the bow, z up** (normal to the deck).
//! * **b** — IMU (instrument) axes. Related to the ship by the constant mounting
//!   matrix `C_b^o` (the paper's `C_b,o`): `v_o = C_b^o · v_b`. Identity by default.
//! * **i** — inertial frame; **e** — Earth-fixed frame (WGS-84).
//!
//! A matrix named `c_a_b` maps vectors from frame `a` to frame `b`: `v_b = c_a_b · v_a`.
//! A rate named `w_ab_c` is the angular rate of frame b relative to frame a,
//! expressed in frame c (e.g. `w_ie_n` is the Earth rate in navigation axes).
//!
//! # Attitude
//!
//! Ship attitude is heading K, pitch ψ and roll θ (the paper's letters):
//!
//! * **heading K**: clockwise from true north seen from above, in `[0, 2π)`;
//!   a starboard (clockwise) turn increases it;
//! * **pitch ψ**: positive **bow up**, in `[-π/2, π/2]`;
//! * **roll θ**: positive **starboard side down**, in `(-π, π]`.
//!
//! The ship-to-navigation matrix is the product of three active rotations
//! (right-handed, positive counter-clockwise about the axis):
//!
//! ```text
//! C_o^n = R_z(−K) · R_x(ψ) · R_y(θ)
//! ```
//!
//! R_z(−K) turns the bow clockwise from north; R_x(ψ) (about starboard) lifts the
//! bow; R_y(θ) (about the bow) lowers the starboard side. Their order means:
//! heading first, then pitch about the rotated starboard axis, then roll about
//! the rotated bow axis (a yaw–pitch–roll sequence for a y-forward body).
//!
//! # Small attitude errors
//!
//! The computed navigation frame n' differs from the true one by the small-angle
//! vector `φ = [φ_E, φ_N, φ_U]` with `C_b^{n'} = (I − [φ×]) C_b^n`. Its vertical
//! component is the paper's α: `(I − [φ×]) ≈ R_z(−φ_U)` turns the computed ship
//! clockwise, so the heading error is `δK = K_computed − K_true = +φ_U` (tested
//! below), which is the sign of α in the paper's eq. 3
//! (`V_L sin(K + α) ≈ V_L sinK + V_N α`). The paper's `Λ_h = [β, γ, α]`
//! corresponds to `[φ_E, φ_N, φ_U]`.
//!
//! # Time and units
//!
//! SI everywhere inside the libraries (rad, s, m, m/s, m/s²). Files carry time as
//! seconds (f64) and angles in degrees; messages carry time as integer
//! nanoseconds. Conversions are in [`crate::units`].

use nalgebra::{Matrix3, Vector3};
use std::f64::consts::{PI, TAU};

/// Heading, pitch and roll of the ship, radians, with the signs of this module.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Attitude {
    /// Heading K: clockwise from true north, `[0, 2π)`.
    pub heading: f64,
    /// Pitch ψ: bow up positive.
    pub pitch: f64,
    /// Roll θ: starboard down positive.
    pub roll: f64,
}

/// Active rotation by `a` (rad) about x.
#[must_use]
pub fn rot_x(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// Active rotation by `a` (rad) about y.
#[must_use]
pub fn rot_y(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// Active rotation by `a` (rad) about z.
#[must_use]
pub fn rot_z(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Skew-symmetric (cross-product) matrix: `skew(a) · b = a × b`.
#[must_use]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Wrap an angle to `[0, 2π)` (headings).
#[must_use]
pub fn wrap_two_pi(a: f64) -> f64 {
    let w = a.rem_euclid(TAU);
    // rem_euclid can return exactly TAU for tiny negative inputs after rounding.
    if w >= TAU { 0.0 } else { w }
}

/// Wrap an angle to `(-π, π]` (angle differences, roll).
#[must_use]
pub fn wrap_pi(a: f64) -> f64 {
    let w = wrap_two_pi(a + PI) - PI;
    if w <= -PI { w + TAU } else { w }
}

impl Attitude {
    /// From degrees, as written in files and configs.
    #[must_use]
    pub fn from_degrees(heading_deg: f64, pitch_deg: f64, roll_deg: f64) -> Self {
        Self {
            heading: wrap_two_pi(heading_deg.to_radians()),
            pitch: pitch_deg.to_radians(),
            roll: roll_deg.to_radians(),
        }
    }

    /// `[heading, pitch, roll]` in degrees, heading in `[0, 360)`.
    #[must_use]
    pub fn to_degrees(&self) -> [f64; 3] {
        [self.heading.to_degrees(), self.pitch.to_degrees(), self.roll.to_degrees()]
    }

    /// Ship-to-navigation matrix `C_o^n = R_z(−K) R_x(ψ) R_y(θ)`.
    #[must_use]
    pub fn c_o_n(&self) -> Matrix3<f64> {
        rot_z(-self.heading) * rot_x(self.pitch) * rot_y(self.roll)
    }

    /// Inverse of [`Attitude::c_o_n`]. With `C = C_o^n`:
    /// the bow axis in n is `C·[0,1,0] = [cosψ sinK, cosψ cosK, sinψ]`, and the up row
    /// of C is `[−cosψ sinθ, sinψ, cosψ cosθ]`, hence the three formulas below.
    #[must_use]
    pub fn from_c_o_n(c: &Matrix3<f64>) -> Self {
        let pitch = c[(2, 1)].clamp(-1.0, 1.0).asin();
        let heading = wrap_two_pi(c[(0, 1)].atan2(c[(1, 1)]));
        let roll = (-c[(2, 0)]).atan2(c[(2, 2)]);
        Self { heading, pitch, roll }
    }

    /// Rates of heading, pitch and roll `[K̇, ψ̇, θ̇]` (rad/s) from the angular rate of
    /// the ship relative to the navigation frame, in ship axes, `w_no_o`.
    ///
    /// Derivation: differentiating `C_o^n = R_z(−K)R_x(ψ)R_y(θ)` gives
    /// `w_no_o = R_y(θ)ᵀR_x(ψ)ᵀ[0,0,−K̇] + R_y(θ)ᵀ[ψ̇,0,0] + [0,θ̇,0]`, i.e.
    ///
    /// ```text
    /// ω_x =  K̇ sinθ cosψ + ψ̇ cosθ
    /// ω_y = −K̇ sinψ      + θ̇
    /// ω_z = −K̇ cosθ cosψ + ψ̇ sinθ
    /// ```
    ///
    /// whose solution is the paper's eq. 1 for the heading rate,
    /// `K̇ = (ω_x sinθ − ω_z cosθ)/cosψ`, plus `ψ̇ = ω_x cosθ + ω_z sinθ` and
    /// `θ̇ = ω_y + K̇ sinψ`. Singular at ψ = ±90° (never reached by a ship).
    #[must_use]
    pub fn euler_rates(&self, w_no_o: &Vector3<f64>) -> [f64; 3] {
        let (st, ct) = self.roll.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        let k_dot = (w_no_o.x * st - w_no_o.z * ct) / cp;
        let pitch_dot = w_no_o.x * ct + w_no_o.z * st;
        let roll_dot = w_no_o.y + k_dot * sp;
        [k_dot, pitch_dot, roll_dot]
    }
}

/// Angular rate of the ship relative to the navigation frame, in ship axes:
/// `w_no_o = w_io_o − C_n^o · w_in_n`, from the gyro rate `w_ib_b`, the mounting
/// `c_b_o`, the attitude `c_o_n` and the navigation-frame rate `w_in_n` (Earth plus
/// transport rate). This is the input of [`Attitude::euler_rates`]; together they
/// are the paper's eq. 1 including its `−tanψ(ω_E sinK + ω_N cosK) + ω_H` terms.
#[must_use]
pub fn ship_rate_relative_to_nav(
    w_ib_b: &Vector3<f64>,
    c_b_o: &Matrix3<f64>,
    c_o_n: &Matrix3<f64>,
    w_in_n: &Vector3<f64>,
) -> Vector3<f64> {
    c_b_o * w_ib_b - c_o_n.transpose() * w_in_n
}

/// The IMU mounting: `C_b^o`, IMU axes to ship axes. Must be a rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mounting {
    /// `v_o = c_b_o · v_b`.
    pub c_b_o: Matrix3<f64>,
}

impl Default for Mounting {
    fn default() -> Self {
        Self { c_b_o: Matrix3::identity() }
    }
}

/// Error from [`Mounting::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NotARotation {
    /// Largest element of `|CᵀC − I|`.
    pub orthogonality_error: f64,
    /// Determinant (must be +1).
    pub determinant: f64,
}

impl std::fmt::Display for NotARotation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "mounting matrix is not a rotation: max |CᵀC − I| = {:.3e}, det = {:.6}",
            self.orthogonality_error, self.determinant
        )
    }
}

impl std::error::Error for NotARotation {}

impl Mounting {
    /// A mounting from a matrix given row by row; rejects anything that is not a
    /// proper rotation to 1e-6.
    pub fn new(c_b_o: Matrix3<f64>) -> Result<Self, NotARotation> {
        let orthogonality_error = (c_b_o.transpose() * c_b_o - Matrix3::identity()).abs().max();
        let determinant = c_b_o.determinant();
        if orthogonality_error > 1e-6 || (determinant - 1.0).abs() > 1e-6 {
            return Err(NotARotation { orthogonality_error, determinant });
        }
        Ok(Self { c_b_o })
    }

    /// The mounting of an IMU whose axes are turned from the ship's by the same
    /// yaw (clockwise, like heading), pitch and roll sequence as the ship's attitude.
    #[must_use]
    pub fn from_angles(yaw: f64, pitch: f64, roll: f64) -> Self {
        Self { c_b_o: Attitude { heading: yaw, pitch, roll }.c_o_n() }
    }

    /// `C_b^n = C_o^n · C_b^o`.
    #[must_use]
    pub fn c_b_n(&self, c_o_n: &Matrix3<f64>) -> Matrix3<f64> {
        c_o_n * self.c_b_o
    }

    /// `C_o^n = C_b^n · (C_b^o)ᵀ` (the paper's `C_o,h = C_b,h C_b,oᵀ`).
    #[must_use]
    pub fn c_o_n(&self, c_b_n: &Matrix3<f64>) -> Matrix3<f64> {
        c_b_n * self.c_b_o.transpose()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EPS: f64 = 1e-12;

    fn bow(c: &Matrix3<f64>) -> Vector3<f64> {
        c * Vector3::y()
    }
    fn starboard(c: &Matrix3<f64>) -> Vector3<f64> {
        c * Vector3::x()
    }

    #[test]
    fn level_ship_heading_east_points_bow_east() {
        // Heading 90° is clockwise from north, i.e. east.
        let c = Attitude::from_degrees(90.0, 0.0, 0.0).c_o_n();
        assert!((bow(&c) - Vector3::x()).norm() < EPS);
        assert!((starboard(&c) + Vector3::y()).norm() < EPS, "starboard points south");
    }

    #[test]
    fn positive_pitch_lifts_the_bow() {
        let c = Attitude::from_degrees(0.0, 10.0, 0.0).c_o_n();
        assert!((bow(&c).z - 10f64.to_radians().sin()).abs() < EPS);
    }

    #[test]
    fn positive_roll_lowers_the_starboard_side() {
        let c = Attitude::from_degrees(0.0, 0.0, 10.0).c_o_n();
        assert!((starboard(&c).z + 10f64.to_radians().sin()).abs() < EPS);
    }

    #[test]
    fn clockwise_turn_increases_heading() {
        // A turn to starboard seen from above is a negative rotation about n-up.
        let a0 = Attitude::from_degrees(30.0, 1.0, -2.0);
        let c1 = rot_z(-1e-3) * a0.c_o_n();
        let a1 = Attitude::from_c_o_n(&c1);
        assert!((a1.heading - a0.heading - 1e-3).abs() < 1e-9);
    }

    #[test]
    fn matrix_is_the_composition_of_three_rotations() {
        // Independent construction: rotate the ship's axes one at a time, as a
        // navigator would describe it, then compare with the closed form.
        let (k, p, r) = (217f64.to_radians(), 4f64.to_radians(), -13f64.to_radians());
        let yawed = rot_z(-k);
        let pitched = yawed * rot_x(p);
        let rolled = pitched * rot_y(r);
        let c = Attitude { heading: k, pitch: p, roll: r }.c_o_n();
        assert!((c - rolled).abs().max() < EPS);
    }

    #[test]
    fn euler_round_trip_over_a_grid() {
        for hk in (0..360).step_by(23) {
            for p in [-60.0, -10.0, 0.0, 5.0, 45.0, 80.0] {
                for r in [-170.0, -30.0, 0.0, 6.0, 90.0, 179.0] {
                    let a = Attitude::from_degrees(f64::from(hk), p, r);
                    let b = Attitude::from_c_o_n(&a.c_o_n());
                    assert!(wrap_pi(a.heading - b.heading).abs() < 1e-9);
                    assert!((a.pitch - b.pitch).abs() < 1e-9);
                    assert!(wrap_pi(a.roll - b.roll).abs() < 1e-9);
                }
            }
        }
    }

    #[test]
    fn euler_rates_match_finite_differences() {
        // Expected values: central differences of the Euler angles of
        // C(t+h) = C(t)·exp([ω h ×]) — an independent route from the closed form.
        let a = Attitude::from_degrees(123.0, 7.0, -21.0);
        let w = Vector3::new(0.013, -0.021, 0.017);
        let h = 1e-6;
        let rot = |t: f64| {
            let v = w * t;
            let ang = v.norm();
            let k = skew(&(v / ang));
            Matrix3::identity() + k * ang.sin() + k * k * (1.0 - ang.cos())
        };
        let ap = Attitude::from_c_o_n(&(a.c_o_n() * rot(h)));
        let am = Attitude::from_c_o_n(&(a.c_o_n() * rot(-h)));
        let fd = [
            wrap_pi(ap.heading - am.heading) / (2.0 * h),
            (ap.pitch - am.pitch) / (2.0 * h),
            (ap.roll - am.roll) / (2.0 * h),
        ];
        let an = a.euler_rates(&w);
        for i in 0..3 {
            assert!((fd[i] - an[i]).abs() < 1e-8, "component {i}: fd {} vs {}", fd[i], an[i]);
        }
    }

    #[test]
    fn yawing_to_starboard_gives_positive_heading_rate() {
        // A clockwise yaw is a negative rotation about the ship's z (up) axis.
        let a = Attitude::from_degrees(10.0, 0.0, 0.0);
        let [k_dot, _, _] = a.euler_rates(&Vector3::new(0.0, 0.0, -0.01));
        assert!((k_dot - 0.01).abs() < EPS);
    }

    #[test]
    fn small_angle_error_sign_phi_up_is_heading_error() {
        // C_b^{n'} = (I − [φ×]) C_b^n with φ = [0, 0, φ_U] must give δK = +φ_U.
        let a = Attitude::from_degrees(40.0, 3.0, 5.0);
        let phi_u = 1e-5;
        let c_err = (Matrix3::identity() - skew(&Vector3::new(0.0, 0.0, phi_u))) * a.c_o_n();
        let b = Attitude::from_c_o_n(&c_err);
        assert!((wrap_pi(b.heading - a.heading) - phi_u).abs() < 1e-9);
    }

    #[test]
    fn wraps() {
        assert!((wrap_two_pi(-1e-3) - (TAU - 1e-3)).abs() < EPS);
        assert!(wrap_two_pi(TAU).abs() < EPS);
        assert!((wrap_pi(3.0 * PI / 2.0) + PI / 2.0).abs() < EPS);
        assert!((wrap_pi(-PI) - PI).abs() < EPS);
        assert!(wrap_two_pi(-1e-18) < TAU);
    }

    #[test]
    fn mounting_rejects_non_rotations_and_composes() {
        assert!(Mounting::new(Matrix3::identity() * 1.01).is_err());
        assert!(Mounting::new(Matrix3::new(-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)).is_err());
        let m = Mounting::from_angles(0.3, -0.1, 0.05);
        let c_o_n = Attitude::from_degrees(200.0, 2.0, 3.0).c_o_n();
        let c_b_n = m.c_b_n(&c_o_n);
        assert!((m.c_o_n(&c_b_n) - c_o_n).abs().max() < EPS);
        assert!(Mounting::new(m.c_b_o).is_ok());
    }
}
