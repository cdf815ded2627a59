//! Time-weighted means of `C_b^n` and `f_n` over a filter propagation interval.
//!
//! The filter propagates at the measurement rate (1 Hz), but the ship rolls 6°
//! with a 6 s period: the drift and bias couplings `∓C_b^n` and the specific
//! force coupling `f_n ×` in the error model (docs/error-model.md) must be the
//! averages over the interval, not the end-point values, or the roll aliases into
//! the level channels.

use nalgebra::{Matrix3, Vector3};

/// Accumulates IMU-rate samples between two filter epochs.
#[derive(Debug, Clone, Copy)]
pub struct IntervalMeans {
    c_b_n_sum: Matrix3<f64>,
    f_n_sum: Vector3<f64>,
    w_ib_b_sum: Vector3<f64>,
    duration: f64,
}

impl Default for IntervalMeans {
    fn default() -> Self {
        Self {
            c_b_n_sum: Matrix3::zeros(),
            f_n_sum: Vector3::zeros(),
            w_ib_b_sum: Vector3::zeros(),
            duration: 0.0,
        }
    }
}

/// The means over an interval.
#[derive(Debug, Clone, Copy)]
pub struct Means {
    /// Mean body-to-navigation matrix (not orthonormal; used only in the linear model).
    pub c_b_n: Matrix3<f64>,
    /// Mean specific force in navigation axes [m/s²].
    pub f_n: Vector3<f64>,
    /// Mean angular rate in IMU axes [rad/s].
    pub w_ib_b: Vector3<f64>,
    /// Length of the interval [s].
    pub duration: f64,
}

impl IntervalMeans {
    /// Add one IMU step of length `dt` whose state is `c_b_n`, `f_n`, `w_ib_b`.
    pub fn add(&mut self, dt: f64, c_b_n: &Matrix3<f64>, f_n: &Vector3<f64>, w_ib_b: &Vector3<f64>) {
        self.c_b_n_sum += c_b_n * dt;
        self.f_n_sum += f_n * dt;
        self.w_ib_b_sum += w_ib_b * dt;
        self.duration += dt;
    }

    /// Length accumulated so far [s].
    #[must_use]
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The means so far, and a reset for the next interval. With nothing
    /// accumulated, the fallback values are returned.
    pub fn take(&mut self, fallback_c_b_n: &Matrix3<f64>, fallback_f_n: &Vector3<f64>) -> Means {
        let m = if self.duration > 0.0 {
            Means {
                c_b_n: self.c_b_n_sum / self.duration,
                f_n: self.f_n_sum / self.duration,
                w_ib_b: self.w_ib_b_sum / self.duration,
                duration: self.duration,
            }
        } else {
            Means { c_b_n: *fallback_c_b_n, f_n: *fallback_f_n, w_ib_b: Vector3::zeros(), duration: 0.0 }
        };
        *self = Self::default();
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_of_a_full_roll_period_removes_the_oscillation() {
        // The mean of R_y(θ0 sin ωt) over a whole period is diag(J0(θ0), 1, J0(θ0))-like:
        // the off-diagonal (sin) terms average to zero exactly (odd in t).
        let mut acc = IntervalMeans::default();
        let n = 600;
        let dt = 6.0 / f64::from(n);
        for k in 0..n {
            let t = (f64::from(k) + 0.5) * dt;
            let c =
                shared_types::conventions::rot_y(6f64.to_radians() * (std::f64::consts::TAU * t / 6.0).sin());
            acc.add(dt, &c, &Vector3::zeros(), &Vector3::zeros());
        }
        let m = acc.take(&Matrix3::identity(), &Vector3::zeros());
        assert!((m.duration - 6.0).abs() < 1e-12);
        assert!(m.c_b_n[(0, 2)].abs() < 1e-12, "{}", m.c_b_n);
        // cos term: the mean of cos(θ0 sin ωt) over a period is the Bessel function
        // J0(θ0) = 1 − x²/4 + x⁴/64 − x⁶/2304 + … (Abramowitz & Stegun 9.1.10); the
        // midpoint rule is spectrally accurate for a periodic integrand.
        let x = 6f64.to_radians();
        let j0 = 1.0 - x.powi(2) / 4.0 + x.powi(4) / 64.0 - x.powi(6) / 2304.0;
        assert!((m.c_b_n[(0, 0)] - j0).abs() < 1e-10, "{} vs {j0}", m.c_b_n[(0, 0)]);
        assert_eq!(acc.duration(), 0.0);
    }
}
