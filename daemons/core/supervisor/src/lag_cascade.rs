//! The smoothing filter of method.md eq. 2, `W = (1/(T p + 1))^N`, discretized
//! exactly for any (uneven) step.
//!
//! # Which discretization, and why
//!
//! The input K̇ is a point sample of a continuous signal. Between two samples it is
//! taken as the straight line joining them (first-order hold, FOH), and the cascade's
//! state is propagated with the exact solution of the continuous equations
//! `T ẋ₁ = u − x₁`, `T ẋ_k = x_{k−1} − x_k` for that input (closed forms in
//! [`crate::erlang`]): with `a = h/T` and slope `s = (u₁ − u₀)/h`,
//!
//! ```text
//! x_k(t+h) = Σ_{j≤k} e^{−a} a^{k−j}/(k−j)! · x_j(t) + u₀ P(k, a) + s T S(k, a)
//! ```
//!
//! Consequences:
//!
//! * for an input that is piecewise linear with breakpoints on the sample times
//!   (e.g. a ramp-limited turn-rate step) the output equals the continuous filter's
//!   output exactly, whatever the rate and spacing of the samples: 20 Hz and 100 Hz
//!   agree to rounding (tested to 1e-9 rad/s);
//! * for a smooth input the error is O(h²) (linear interpolation), against O(h) for a
//!   zero-order hold, whose staircase delays the signal by h/2;
//! * the per-stage update `x ← x + (1 − e^{−h/T})(u − x)` applied down the chain is
//!   exact only for the first stage (it treats every later stage's input as constant
//!   over the step), so this module does not use it.

use crate::erlang::{ramp_response, step_response, transfer};

/// N cascaded first-order lags with time constant T, exact FOH propagation.
#[derive(Debug, Clone)]
pub struct LagCascade {
    time_constant_s: f64,
    /// Stage outputs x_1..x_N.
    state: Vec<f64>,
    /// Last input sample and its time (None before the first sample).
    last: Option<(f64, f64)>,
    /// Coefficients for the last step length (IMU steps are nearly always equal).
    cache: Option<Coefficients>,
}

#[derive(Debug, Clone)]
struct Coefficients {
    h: f64,
    /// `e^{−a} a^d/d!`, d = 0..N−1.
    transfer: Vec<f64>,
    /// `P(k, a)`, k = 1..N.
    step: Vec<f64>,
    /// `T·S(k, a)`, k = 1..N.
    ramp: Vec<f64>,
}

impl LagCascade {
    /// A cascade of `count` lags of `time_constant_s`, at rest (all stages zero).
    /// The caller validates `count ≥ 1` and `time_constant_s > 0` (see the config).
    #[must_use]
    pub fn new(count: usize, time_constant_s: f64) -> Self {
        Self { time_constant_s, state: vec![0.0; count.max(1)], last: None, cache: None }
    }

    /// Feed the sample `u` taken at time `t` (s). The first sample only sets the
    /// starting point of the hold (the filter starts at rest). Samples with `t` not
    /// after the previous one are ignored and return false (the caller reports them).
    pub fn update(&mut self, t: f64, u: f64) -> bool {
        let Some((t0, u0)) = self.last else {
            self.last = Some((t, u));
            return true;
        };
        let h = t - t0;
        if h <= 0.0 || !h.is_finite() {
            return false;
        }
        self.refresh_coefficients(h);
        let Some(c) = self.cache.as_ref() else { return false };
        let slope = (u - u0) / h;
        let n = self.state.len();
        // Slices of one length: the loops below run without index checks (the
        // same operations in the same order, so the same bits).
        let (step, ramp, transfer) = (&c.step[..n], &c.ramp[..n], &c.transfer[..n]);
        let state = &mut self.state[..n];
        // Lower-triangular Toeplitz propagation; go from the last stage down so each
        // x_j(t) is still the old value when it is used.
        for k in (0..n).rev() {
            let mut x = step[k] * u0 + ramp[k] * slope;
            for (j, s) in state[..=k].iter().enumerate() {
                x += transfer[k - j] * s;
            }
            state[k] = x;
        }
        self.last = Some((t, u));
        true
    }

    fn refresh_coefficients(&mut self, h: f64) {
        // Sample times t = i/f carry rounding jitter of ≈ ulp(t) (9e-13 s at t = 2 h), so
        // equal steps differ in relative terms by up to ~1e-9 at 100 Hz over a long run.
        // Reusing the coefficients within 1e-9 means propagating by h(1 ± 1e-9): a time
        // error of ≤ 1e-11 s per step, far below anything the detector resolves.
        if self.cache.as_ref().is_some_and(|c| (c.h - h).abs() <= 1e-9 * h) {
            return;
        }
        let t_c = self.time_constant_s;
        let n = self.state.len();
        let a = h / t_c;
        self.cache = Some(Coefficients {
            h,
            transfer: (0..n).map(|d| transfer(d, a)).collect(),
            step: (1..=n).map(|k| step_response(k, a)).collect(),
            ramp: (1..=n).map(|k| t_c * ramp_response(k, a)).collect(),
        });
    }

    /// Output of the last stage (the smoothed signal).
    #[must_use]
    pub fn output(&self) -> f64 {
        self.state.last().copied().unwrap_or(0.0)
    }

    /// Output of stage `k` (0 = the last input sample, 1..=N the lags).
    #[must_use]
    pub fn stage(&self, k: usize) -> f64 {
        if k == 0 { self.last.map_or(0.0, |(_, u)| u) } else { self.state.get(k - 1).copied().unwrap_or(0.0) }
    }

    /// Number of lags N.
    #[must_use]
    pub fn count(&self) -> usize {
        self.state.len()
    }

    /// Time constant T (s).
    #[must_use]
    pub fn time_constant_s(&self) -> f64 {
        self.time_constant_s
    }

    /// Back to rest, forgetting the last sample.
    pub fn reset(&mut self) {
        self.state.iter_mut().for_each(|x| *x = 0.0);
        self.last = None;
    }
}

/// `|W(jω)| = (1 + (ωT)²)^(−N/2)`: the cascade's gain at angular frequency ω.
#[must_use]
pub fn gain_at(count: usize, time_constant_s: f64, omega: f64) -> f64 {
    (1.0 + (omega * time_constant_s).powi(2)).powf(-(count as f64) / 2.0)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn factorial(n: usize) -> f64 {
        (1..=n).map(|i| i as f64).product()
    }
    fn erlang_direct(n: usize, x: f64) -> f64 {
        if x <= 0.0 {
            return 0.0;
        }
        1.0 - (-x).exp() * (0..n).map(|i| x.powi(i as i32) / factorial(i)).sum::<f64>()
    }

    #[test]
    fn step_response_is_the_erlang_cdf_at_any_rate() {
        // A step sampled as 0 at t = 0 and 1 from t = h on is, under FOH, a ramp over
        // [0, h]: expected output (1/h)∫_{t−h}^{t} P(N, v/T) dv, by Simpson quadrature of
        // the direct Erlang CDF (independent of the crate's series).
        let expected = |t: f64, h: f64| {
            let n = 200;
            let hq = h / n as f64;
            let f = |v: f64| erlang_direct(5, v / 15.0);
            let mut s = f(t - h) + f(t);
            for i in 1..n {
                s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(t - h + i as f64 * hq);
            }
            s * hq / 3.0 / h
        };
        for (h, every) in [(0.01, 1000), (0.05, 200)] {
            let mut c = LagCascade::new(5, 15.0);
            c.update(0.0, 0.0);
            for i in 1..=(300.0 / h) as usize {
                let t = i as f64 * h;
                c.update(t, 1.0);
                if i % every == 0 {
                    let e = expected(t, h);
                    assert!((c.output() - e).abs() < 1e-12, "h={h} t={t}: {} vs {e}", c.output());
                }
            }
            assert!((c.output() - erlang_direct(5, (300.0 - h / 2.0) / 15.0)).abs() < 1e-6);
        }
    }

    #[test]
    fn uneven_steps_give_the_continuous_answer() {
        // Input: ramp from 0 at t=20 s to 1 at t=30 s, then constant — sampled at
        // irregular times that include both breakpoints. Expected: the continuous
        // response, (1/10)∫_{20}^{30} P(5, (t−τ)/T) dτ, by Simpson quadrature.
        let ramp = |t: f64| ((t - 20.0) / 10.0).clamp(0.0, 1.0);
        let expected = |t: f64| {
            let n = 4000;
            let hq = 10.0 / n as f64;
            let f = |tau: f64| erlang_direct(5, (t - tau) / 15.0);
            let mut s = f(20.0) + f(30.0);
            for i in 1..n {
                s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(20.0 + i as f64 * hq);
            }
            s * hq / 3.0 / 10.0
        };
        let mut times = vec![0.0];
        let mut t = 0.0;
        let mut k = 0u32;
        while t < 200.0 {
            k += 1;
            // deterministic irregular spacing 3..37 ms
            t += 0.003 + 0.034 * f64::from((k * 7919) % 97) / 97.0;
            times.push(t);
        }
        times.push(20.0);
        times.push(30.0);
        times.sort_by(f64::total_cmp);
        let mut c = LagCascade::new(5, 15.0);
        let mut worst: f64 = 0.0;
        for (i, &t) in times.iter().enumerate() {
            c.update(t, ramp(t));
            if i % 500 == 0 && t > 21.0 {
                worst = worst.max((c.output() - expected(t)).abs());
            }
        }
        assert!(worst < 1e-10, "worst {worst}");
    }

    #[test]
    fn twenty_and_hundred_hertz_agree_for_piecewise_linear_input() {
        // A ramp-limited turn-rate pulse (up over 10 s, down over 7.5 s); breakpoints
        // on the 20 Hz grid, so the FOH input is the same signal at both rates.
        let mut c20 = LagCascade::new(5, 15.0);
        let mut c100 = LagCascade::new(5, 15.0);
        let mut worst: f64 = 0.0;
        let mut peak: f64 = 0.0;
        let v = |t: f64| {
            0.0174 * ((t - 100.0) / 10.0).clamp(0.0, 1.0) - 0.0174 * ((t - 190.0) / 7.5).clamp(0.0, 1.0)
        };
        for i in 0..=(400 * 100) {
            let t = f64::from(i) * 0.01;
            c100.update(t, v(t));
            if i % 5 == 0 {
                c20.update(t, v(t));
                worst = worst.max((c20.output() - c100.output()).abs());
                peak = peak.max(c100.output().abs());
            }
        }
        assert!(worst < 1e-9, "worst {worst}");
        assert!(peak > 1e-3, "the test signal must have passed through: peak {peak}");
    }

    #[test]
    fn sinusoid_is_attenuated_by_the_analytic_gain() {
        // Steady state of a sinusoid of period 60 s: amplitude |W(jω)| (exact formula).
        let omega = TAU / 60.0;
        let mut c = LagCascade::new(5, 15.0);
        let mut peak: f64 = 0.0;
        for i in 0..=(1200 * 20) {
            let t = f64::from(i) * 0.05;
            c.update(t, (omega * t).sin());
            if t > 900.0 {
                peak = peak.max(c.output().abs());
            }
        }
        let g = gain_at(5, 15.0, omega);
        assert!((peak - g).abs() < 1e-4 * g, "peak {peak} vs |W| {g}");
    }
}
