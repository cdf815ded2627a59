//! The measurements of a moored ship (docs/alignment.md, "Moored"): after a quay
//! alignment, while the ship lies at its berth, the velocity over ground is zero
//! and the position is the berth's, each up to the ship's motion at the quay.
//!
//! * **Zero velocity** (ZUPT): `ν = (v' − δv̂) − 0`, `H = [0 I 0 0 0 0]` (the
//!   GNSS-velocity model with a zero measurement, docs/error-model.md §5). R is
//!   the moored ship's own velocity: sway and surge (horizontal) and heave
//!   (vertical), which the measurement model calls noise.
//! * **Position hold**: `ν = p(nav ⊖ x̂) − p_berth` in local metres E, N, U,
//!   `H = [0 0 I 0 0 0]` (the GNSS-position model). R: the ship's excursion at
//!   its lines and fenders (horizontal) and the tide and heave (vertical: the tide
//!   is not modelled, so its range is part of σ).
//!
//! With both, the velocity error is observed as in the fine alignment, and so are
//! the level errors (through the velocity error they cause, `δv̇ = f × φ`) and the
//! heading (gyrocompassing through the east drift, method.md): position, velocity
//! and attitude stay bounded for as long as the ship is moored.
//!
//! Default σ (`MooredNoise::default`, keys in docs/nav-toml.md `[moored]`): a ship
//! at a quay surges and sways within its fenders and lines by ~0.3 m at periods of
//! 20–60 s (velocity amplitude 2π·0.3/30 ≈ 0.06 m/s): σ 0.05 m/s horizontally;
//! harbour heave of ~0.1 m at 6–8 s gives up to 0.1 m/s: σ 0.1 m/s vertically;
//! the berth excursion σ 1 m horizontally; the tide and heave σ 2 m vertically.

use crate::filter::{Estimator, UpdateOutcome};
use crate::measurement::{InvalidMeasurement, Linearized};
use crate::nav::{NavSnapshot, corrected, metres_per_radian};
use crate::state::{N, POS, VEL};
use crate::{EstimationMask, SkipReason};
use nalgebra::{Matrix3, SMatrix, Vector3};
use shared_types::conventions::wrap_pi;

/// χ² gate of a 3-dof moored update: the 99.9 % point of χ²₃, as the GNSS updates.
pub const MOORED_GATE_3DOF: f64 = crate::config::CHI2_999_DOF3;

/// The σ of a moored ship's motion (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MooredNoise {
    /// Horizontal velocity σ: sway and surge at the berth \[m/s\].
    pub velocity_horizontal_mps: f64,
    /// Vertical velocity σ: heave \[m/s\].
    pub velocity_vertical_mps: f64,
    /// Horizontal position σ: excursion at the lines and fenders \[m\].
    pub position_horizontal_m: f64,
    /// Vertical position σ: tide range and heave \[m\].
    pub position_vertical_m: f64,
}

impl Default for MooredNoise {
    fn default() -> Self {
        Self {
            velocity_horizontal_mps: 0.05,
            velocity_vertical_mps: 0.1,
            position_horizontal_m: 1.0,
            position_vertical_m: 2.0,
        }
    }
}

/// One moored measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MooredMeasurement {
    /// The velocity over ground is zero.
    ZeroVelocity,
    /// The position is the berth's.
    PositionHold {
        /// Latitude \[rad\].
        lat: f64,
        /// Longitude \[rad\].
        lon: f64,
        /// Ellipsoidal height \[m\].
        h: f64,
    },
}

impl MooredMeasurement {
    /// Degrees of freedom of its NIS.
    #[must_use]
    pub fn dof(&self) -> usize {
        3
    }
}

fn diag3(h: f64, v: f64) -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(h * h, h * h, v * v))
}

/// Zero velocity: `ν = v' − 0`, `H = [0 I 0 0 0 0]`, `R = diag(σ_h², σ_h², σ_v²)`.
pub fn zero_velocity(
    nav: &NavSnapshot,
    x: &crate::state::StateVector,
    noise: &MooredNoise,
) -> Result<Linearized<3>, InvalidMeasurement> {
    let p = corrected(nav, x);
    let mut hm = SMatrix::<f64, 3, N>::zeros();
    hm.fixed_view_mut::<3, 3>(0, VEL.idx).copy_from(&Matrix3::identity());
    Ok(Linearized { nu: p.v_n, H: hm, R: diag3(noise.velocity_horizontal_mps, noise.velocity_vertical_mps) })
}

/// Position hold at `(lat, lon, h)`: the innovation in local metres E, N, U with
/// the metric at the computed position, `H = [0 0 I 0 0 0]`.
pub fn position_hold(
    nav: &NavSnapshot,
    x: &crate::state::StateVector,
    (lat, lon, h): (f64, f64, f64),
    noise: &MooredNoise,
) -> Result<Linearized<3>, InvalidMeasurement> {
    if !(lat.is_finite() && lon.is_finite() && h.is_finite()) {
        return Err(InvalidMeasurement::NonFiniteValue);
    }
    let p = corrected(nav, x);
    let (m_lat, m_lon) = metres_per_radian(nav.lat, nav.h);
    let nu = Vector3::new(wrap_pi(p.lon - lon) * m_lon, (p.lat - lat) * m_lat, p.h - h);
    let mut hm = SMatrix::<f64, 3, N>::zeros();
    hm.fixed_view_mut::<3, 3>(0, POS.idx).copy_from(&Matrix3::identity());
    Ok(Linearized { nu, H: hm, R: diag3(noise.position_horizontal_m, noise.position_vertical_m) })
}

impl Estimator {
    /// Update with one moored measurement through the gated Joseph update of the
    /// other measurements ([`MOORED_GATE_3DOF`]); the outcome is not counted in
    /// [`Estimator::gate_counters`] (the caller counts its own kinds).
    pub fn update_moored(
        &mut self,
        meas: &MooredMeasurement,
        nav: &NavSnapshot,
        mask: &EstimationMask,
        noise: &MooredNoise,
    ) -> UpdateOutcome {
        if !nav.is_finite() {
            return UpdateOutcome::Skipped(SkipReason::Invalid(InvalidMeasurement::NonFiniteNav));
        }
        let x = *self.state();
        let lin = match *meas {
            MooredMeasurement::ZeroVelocity => zero_velocity(nav, &x, noise),
            MooredMeasurement::PositionHold { lat, lon, h } => position_hold(nav, &x, (lat, lon, h), noise),
        };
        match lin {
            Ok(l) => self.apply_linearized(nav, &l, mask, MOORED_GATE_3DOF),
            Err(e) => UpdateOutcome::Skipped(SkipReason::Invalid(e)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::EstimatorConfig;

    fn at_rest() -> NavSnapshot {
        NavSnapshot {
            t: 1.0,
            lat: 34.246_f64.to_radians(),
            lon: 108.91_f64.to_radians(),
            h: 380.0,
            v_n: Vector3::new(0.03, -0.02, 0.01),
            c_b_n: Matrix3::identity(),
            f_n: Vector3::new(0.0, 0.0, 9.79),
            w_ib_b: Vector3::zeros(),
        }
    }

    #[test]
    fn zero_velocity_innovation_is_the_velocity_and_its_update_is_the_scalar_kalman_gain() {
        // Expected: with P_v = σ0² I and R = σ² per axis, the velocity estimate after
        // one update is ν σ0²/(σ0² + σ²) (scalar Kalman gain per uncorrelated axis).
        let nav = at_rest();
        let mut est = Estimator::new(EstimatorConfig::default()).expect("filter");
        let s0 = est.sigma()[VEL.at(0)];
        let noise = MooredNoise::default();
        let out = est.update_moored(&MooredMeasurement::ZeroVelocity, &nav, &EstimationMask::ALL, &noise);
        assert!(matches!(out, UpdateOutcome::Accepted { dof: 3, .. }), "{out:?}");
        let sh = noise.velocity_horizontal_mps;
        let k = s0 * s0 / (s0 * s0 + sh * sh);
        assert!((est.state()[VEL.at(0)] - 0.03 * k).abs() < 1e-12, "{}", est.state()[VEL.at(0)]);
        assert!((est.state()[VEL.at(1)] + 0.02 * k).abs() < 1e-12);
    }

    #[test]
    fn position_hold_innovation_is_the_offset_in_metres() {
        // Expected: 10 m north of the berth → ν_N = +10 m (computed minus measured),
        // east and up 0 (metres per radian from the WGS-84 radii, nav.rs).
        let nav = at_rest();
        let x = crate::state::StateVector::zeros();
        let (m_lat, _) = metres_per_radian(nav.lat, nav.h);
        let l = position_hold(&nav, &x, (nav.lat - 10.0 / m_lat, nav.lon, nav.h), &MooredNoise::default())
            .expect("linearized");
        assert!((l.nu.y - 10.0).abs() < 1e-9 && l.nu.x.abs() < 1e-9 && l.nu.z.abs() < 1e-9, "{}", l.nu);
        assert!((l.R[(2, 2)] - 4.0).abs() < 1e-15);
        let e = position_hold(&nav, &x, (f64::NAN, nav.lon, nav.h), &MooredNoise::default());
        assert_eq!(e.expect_err("NaN"), InvalidMeasurement::NonFiniteValue);
    }

    #[test]
    fn a_moving_ship_is_gated_out() {
        // 2 m/s against σ ≈ 0.1 m/s: NIS ≈ 400 » 16.27.
        let mut nav = at_rest();
        nav.v_n = Vector3::new(2.0, 0.0, 0.0);
        let mut est = Estimator::new(EstimatorConfig::default()).expect("filter");
        let out = est.update_moored(
            &MooredMeasurement::ZeroVelocity,
            &nav,
            &EstimationMask::ALL,
            &MooredNoise::default(),
        );
        assert!(matches!(out, UpdateOutcome::Rejected { .. }), "{out:?}");
    }
}
