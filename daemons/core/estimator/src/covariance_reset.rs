//! The covariance reset after an IMU gap the integrator recovered
//! (docs/faults-imu.md, "Gap recovery"): the integrator re-levelled its attitude
//! from the specific force and extrapolated heading, velocity and position over
//! the gap; the filter's covariance must say what that left.
//!
//! * Level (φ_E, φ_N): **replaced**. The re-level's error is the unpredicted
//!   horizontal acceleration (and the residual accelerometer bias) over g; it does
//!   not depend on the level error before the gap, so the rows and columns of φ_E
//!   and φ_N are cleared and their variances set to the re-level's.
//! * Heading (φ_U), velocity, position: **inflated**. The extrapolation's error is
//!   added to the error the state had before (independent of it): their variances
//!   grow by the gap's σ², the correlations with the other states stay.
//!
//! Uses the named blocks of [`crate::state`] only.

use nalgebra::SMatrix;

use crate::state::{ATT, POS, VEL};

/// What an IMU gap did to the navigation errors (1σ, ENU; rad, m/s, m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GapReset {
    /// The re-level's 1σ of φ_E, φ_N (replaces the filter's).
    pub level: [f64; 2],
    /// 1σ added to φ_U (heading).
    pub heading: f64,
    /// 1σ added to δv_E, δv_N, δv_U.
    pub velocity: [f64; 3],
    /// 1σ added to δr_E, δr_N, δr_U.
    pub position: [f64; 3],
}

/// A gap reset with a σ that is not a finite non-negative number, or a level σ
/// of zero (a level variance of zero would make the covariance singular).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("gap reset: 1σ #{index} = {value} is not a finite non-negative number (level: positive)")]
pub struct BadGapReset {
    /// Index in the `[φ_E, φ_N, φ_U, δv_E, δv_N, δv_U, δr_E, δr_N, δr_U]` order.
    pub index: usize,
    /// The value.
    pub value: f64,
}

impl GapReset {
    /// From the order `[φ_E, φ_N, φ_U, δv_E, δv_N, δv_U, δr_E, δr_N, δr_U]`
    /// (the `FilterEpoch::gap_sigma` layout).
    pub fn from_sigma(s: &[f64; 9]) -> Result<Self, BadGapReset> {
        for (index, &value) in s.iter().enumerate() {
            let level = index < 2;
            if !value.is_finite() || value < 0.0 || (level && value <= 0.0) {
                return Err(BadGapReset { index, value });
            }
        }
        Ok(Self {
            level: [s[0], s[1]],
            heading: s[2],
            velocity: [s[3], s[4], s[5]],
            position: [s[6], s[7], s[8]],
        })
    }

    /// Apply to `p` (symmetric in, symmetric out): the reported 17-state
    /// covariance or the filter's augmented one (state.rs: the navigation states
    /// have the same indices in both, so the level rows and columns are cleared
    /// over every state, the Gauss–Markov parts included).
    pub fn apply<const D: usize>(&self, p: &mut SMatrix<f64, D, D>) {
        for (i, s) in self.level.iter().enumerate() {
            let k = ATT.at(i);
            p.row_mut(k).fill(0.0);
            p.column_mut(k).fill(0.0);
            p[(k, k)] = s * s;
        }
        p[(ATT.at(2), ATT.at(2))] += self.heading * self.heading;
        for i in 0..3 {
            p[(VEL.at(i), VEL.at(i))] += self.velocity[i] * self.velocity[i];
            p[(POS.at(i), POS.at(i))] += self.position[i] * self.position[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::{AugMatrix, BIAS, DRIFT_GM, N, N_AUG, StateMatrix};

    fn spd() -> StateMatrix {
        // A dense symmetric positive-definite matrix: A Aᵀ + I.
        let a = StateMatrix::from_fn(|i, j| ((i * 7 + j * 3) % 11) as f64 * 0.1 - 0.5);
        a * a.transpose() + StateMatrix::identity()
    }

    #[test]
    fn level_is_replaced_the_rest_inflated_and_p_stays_positive_definite() {
        let p0 = spd();
        let mut p = p0;
        let r = GapReset::from_sigma(&[0.01, 0.02, 0.1, 0.5, 0.6, 0.0, 10.0, 20.0, 0.0]).expect("valid");
        r.apply(&mut p);
        assert_eq!(p[(ATT.at(0), ATT.at(0))], 1e-4);
        assert_eq!(p[(ATT.at(1), ATT.at(1))], 4e-4);
        for j in 0..N {
            if j != ATT.at(0) {
                assert_eq!((p[(ATT.at(0), j)], p[(j, ATT.at(0))]), (0.0, 0.0));
            }
        }
        assert!((p[(ATT.at(2), ATT.at(2))] - p0[(ATT.at(2), ATT.at(2))] - 0.01).abs() < 1e-15);
        assert!((p[(POS.at(1), POS.at(1))] - p0[(POS.at(1), POS.at(1))] - 400.0).abs() < 1e-9);
        assert_eq!(p[(VEL.at(2), VEL.at(2))], p0[(VEL.at(2), VEL.at(2))]);
        // Correlations of the inflated states are kept.
        assert_eq!(p[(ATT.at(2), BIAS.at(0))], p0[(ATT.at(2), BIAS.at(0))]);
        assert_eq!(p, p.transpose());
        assert!(p.cholesky().is_some(), "still positive definite");
    }

    #[test]
    fn on_the_augmented_covariance_the_level_rows_are_cleared_over_the_markov_parts_too() {
        let a = AugMatrix::from_fn(|i, j| ((i * 5 + j * 3) % 13) as f64 * 0.1 - 0.6);
        let p0 = a * a.transpose() + AugMatrix::identity();
        let mut p = p0;
        let r = GapReset::from_sigma(&[0.01, 0.02, 0.1, 0.5, 0.6, 0.0, 10.0, 20.0, 0.0]).expect("valid");
        r.apply(&mut p);
        for j in (0..N_AUG).filter(|j| *j != ATT.at(1)) {
            assert_eq!((p[(ATT.at(1), j)], p[(j, ATT.at(1))]), (0.0, 0.0), "column {j}");
        }
        // A Gauss–Markov part's variance and its cross term with the heading stay.
        let gm = DRIFT_GM.at(2);
        assert_eq!(p[(gm, gm)], p0[(gm, gm)]);
        assert_eq!(p[(ATT.at(2), gm)], p0[(ATT.at(2), gm)]);
        assert!(p.cholesky().is_some(), "still positive definite");
    }

    #[test]
    fn bad_sigmas_are_refused_with_their_index() {
        assert_eq!(
            GapReset::from_sigma(&[0.0, 0.1, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
            Err(BadGapReset { index: 0, value: 0.0 })
        );
        let e = GapReset::from_sigma(&[0.1, 0.1, f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]).expect_err("NaN");
        assert_eq!(e.index, 2);
        assert!(GapReset::from_sigma(&[0.1, 0.1, 0.1, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0]).is_err());
    }
}
