//! Streaming sea-current generator: a first-order Gauss–Markov process per axis
//! (east, north) sampled every Δ = `knot_spacing_s`, used as the control points of a
//! uniform cubic B-spline. The B-spline is C² (continuous acceleration of the water,
//! so the simulated specific force stays smooth) and local: segment j needs only
//! the four control points P_{j−1} … P_{j+2}, so the generator keeps four and memory
//! does not grow with the run length. With Δ ≪ τ the spline's smoothing lowers the
//! variance by a relative O(Δ/τ) only (weights 1/6, 4/6, 1/6 of nearly equal points).

use nalgebra::Vector2;

use crate::rng::{Markov, Normal, Stream};
use crate::scenario::Current;

/// Current (water over ground) at an instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CurrentSample {
    /// East, north velocity of the water [m/s].
    pub v_en: Vector2<f64>,
    /// Its time derivative [m/s²].
    pub a_en: Vector2<f64>,
}

/// The streaming current generator.
#[derive(Debug, Clone)]
pub struct CurrentModel {
    mean: Vector2<f64>,
    spacing: f64,
    /// Markov processes E and N; `None` for a constant current.
    markov: Option<([Markov; 2], Normal)>,
    /// Control points P_{base−1} … P_{base+2} (Markov parts only).
    window: [Vector2<f64>; 4],
    base: i64,
}

impl CurrentModel {
    /// The generator of a scenario's `[current]` with the master seed.
    #[must_use]
    pub fn new(c: &Current, seed: u64) -> Self {
        let mean = Vector2::new(c.mean_en_mps[0], c.mean_en_mps[1]);
        let mut model =
            Self { mean, spacing: c.knot_spacing_s, markov: None, window: [Vector2::zeros(); 4], base: 0 };
        if c.sigma_mps > 0.0 {
            let mut normal = Normal::new(seed, Stream::Current);
            let (n_e, n_n) = (normal.draw(), normal.draw());
            let mut markov = [
                Markov::new(c.sigma_mps, c.tau_s, c.knot_spacing_s, n_e),
                Markov::new(c.sigma_mps, c.tau_s, c.knot_spacing_s, n_n),
            ];
            // P_{−1} is the stationary initial draw; P_0, P_1, P_2 follow the chain.
            model.window[0] = Vector2::new(markov[0].x, markov[1].x);
            for k in 1..4 {
                model.window[k] = Vector2::new(markov[0].step(normal.draw()), markov[1].step(normal.draw()));
            }
            model.markov = Some((markov, normal));
        }
        model
    }

    /// Spacing of the control points Δ [s].
    #[must_use]
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// Index of the spline segment containing elapsed time `t` [s]: ⌊t/Δ⌋.
    #[must_use]
    pub fn segment_of(&self, t: f64) -> i64 {
        (t / self.spacing).floor() as i64
    }

    /// Move the window forward to segment `j` (never backward: streaming).
    pub fn advance_to(&mut self, j: i64) {
        let Some((markov, normal)) = self.markov.as_mut() else {
            self.base = j;
            return;
        };
        while self.base < j {
            self.window.rotate_left(1);
            self.window[3] = Vector2::new(markov[0].step(normal.draw()), markov[1].step(normal.draw()));
            self.base += 1;
        }
    }

    /// Current at elapsed time `t` evaluated on the current segment (the caller
    /// calls [`CurrentModel::advance_to`] with the segment of the interval first;
    /// `t` may lie on either end of it: the spline is C² there).
    #[must_use]
    pub fn eval(&self, t: f64) -> CurrentSample {
        if self.markov.is_none() {
            return CurrentSample { v_en: self.mean, a_en: Vector2::zeros() };
        }
        let u = t / self.spacing - self.base as f64;
        let w = 1.0 - u;
        let u2 = u * u;
        // Uniform cubic B-spline basis and its derivative in u (de Boor, "A Practical
        // Guide to Splines"; e.g. Farin, "Curves and Surfaces for CAGD", §7).
        let b = [
            w * w * w / 6.0,
            (3.0 * u2 * u - 6.0 * u2 + 4.0) / 6.0,
            (-3.0 * u2 * u + 3.0 * u2 + 3.0 * u + 1.0) / 6.0,
            u2 * u / 6.0,
        ];
        let db = [-w * w / 2.0, (3.0 * u2 - 4.0 * u) / 2.0, (-3.0 * u2 + 2.0 * u + 1.0) / 2.0, u2 / 2.0];
        let mut v = self.mean;
        let mut a = Vector2::zeros();
        for k in 0..4 {
            v += self.window[k] * b[k];
            a += self.window[k] * (db[k] / self.spacing);
        }
        CurrentSample { v_en: v, a_en: a }
    }

    /// Advance to the segment of `t` and evaluate there (for monotone sampling).
    pub fn at(&mut self, t: f64) -> CurrentSample {
        let j = self.segment_of(t);
        self.advance_to(j);
        self.eval(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spline_is_continuous_across_knots_and_derivative_matches() {
        let c = Current { sigma_mps: 0.3, knot_spacing_s: 10.0, tau_s: 200.0, ..Current::default() };
        let mut m = CurrentModel::new(&c, 3);
        for knot in 1i64..20 {
            let t = knot as f64 * 10.0;
            m.advance_to(knot - 1);
            let left = m.eval(t);
            let mid = m.eval(t - 5.0);
            // Central difference of the value against the analytic derivative.
            let fd = (m.eval(t - 5.0 + 1e-4).v_en - m.eval(t - 5.0 - 1e-4).v_en) / 2e-4;
            assert!((fd - mid.a_en).norm() < 1e-9, "derivative at knot {knot}");
            m.advance_to(knot);
            let right = m.eval(t);
            assert!((left.v_en - right.v_en).norm() < 1e-14, "value jump at knot {knot}");
            assert!((left.a_en - right.a_en).norm() < 1e-14, "rate jump at knot {knot}");
        }
    }

    #[test]
    fn zero_sigma_gives_the_mean() {
        let c = Current { sigma_mps: 0.0, mean_en_mps: [0.3, -0.1], ..Current::default() };
        let mut m = CurrentModel::new(&c, 3);
        let s = m.at(12345.0);
        assert_eq!(s.v_en, Vector2::new(0.3, -0.1));
        assert_eq!(s.a_en, Vector2::zeros());
    }
}
