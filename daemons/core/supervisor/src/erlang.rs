//! Closed forms of the N-lag cascade `W = (1/(T p + 1))^N` (method.md eq. 2).
//!
//! With `a = t/T`, stage k of the cascade (k = 1..N) answers
//!
//! * a unit step with the Erlang (Gamma(k, 1)) CDF
//!   `P(k, a) = 1 − e^{−a} Σ_{i<k} a^i/i!`;
//! * a unit-slope ramp with `T·S(k, a)`, `S(k, a) = ∫₀^a P(k, v) dv = a − Σ_{j=1..k} P(j, a)`
//!   (integrate the step response; `∫₀^a e^{−v} v^i/i! dv = P(i+1, a)`);
//! * a unit initial state of stage j with `e^{−a} a^{k−j}/(k−j)!` (the impulse response
//!   of k−j+1 lags).
//!
//! For small `a` (an IMU step is a = 0.01 s/15 s ≈ 7e-4) the direct forms cancel
//! catastrophically, so they are evaluated by their convergent tails:
//! `P(k, a) = e^{−a} Σ_{i≥k} a^i/i!` and `S(k, a) = Σ_{j>k} P(j, a)` (the last from
//! `Σ_{j≥1} P(j, a) = a`, the mean of a Poisson(a) count).

/// Terms kept in the tail series; the terms shrink at least geometrically by a/(k+1) < 1
/// and the loop stops once they no longer change the sum.
const MAX_TERMS: usize = 400;

/// Erlang CDF `P(k, a)`: step response of k cascaded unit lags at `a = t/T`.
/// `P(0, a) = 1` (zero lags pass the input through).
#[must_use]
pub fn step_response(k: usize, a: f64) -> f64 {
    if k == 0 {
        return 1.0;
    }
    if a <= 0.0 {
        return 0.0;
    }
    if a < k as f64 {
        // Tail: e^{−a} Σ_{i≥k} a^i/i!, every term positive, no cancellation.
        let mut term = (0..k).fold(1.0, |t, i| t * a / (i as f64 + 1.0)); // a^k/k!
        let mut sum = 0.0;
        for i in k..k + MAX_TERMS {
            let next = sum + term;
            if next == sum {
                break;
            }
            sum = next;
            term *= a / (i as f64 + 1.0);
        }
        (-a).exp() * sum
    } else {
        1.0 - survival_head(k, a)
    }
}

/// `Q(k, a) = 1 − P(k, a) = e^{−a} Σ_{i<k} a^i/i!`, accurate for all a (no cancellation).
#[must_use]
pub fn survival(k: usize, a: f64) -> f64 {
    if k == 0 {
        return 0.0;
    }
    if a <= 0.0 {
        return 1.0;
    }
    if a < k as f64 { 1.0 - step_response(k, a) } else { survival_head(k, a) }
}

fn survival_head(k: usize, a: f64) -> f64 {
    let mut term = 1.0;
    let mut sum = 0.0;
    for i in 0..k {
        sum += term;
        term *= a / (i as f64 + 1.0);
    }
    (-a).exp() * sum
}

/// `S(k, a) = ∫₀^a P(k, v) dv`: the response of stage k to a unit-slope ramp is `T·S(k, t/T)`.
#[must_use]
pub fn ramp_response(k: usize, a: f64) -> f64 {
    if a <= 0.0 {
        return 0.0;
    }
    if k == 0 {
        return a;
    }
    if a < 1.0 {
        let mut sum = 0.0;
        for j in k + 1..k + 1 + MAX_TERMS {
            let p = step_response(j, a);
            let next = sum + p;
            if next == sum {
                break;
            }
            sum = next;
        }
        sum
    } else {
        a - (1..=k).map(|j| step_response(j, a)).sum::<f64>()
    }
}

/// Impulse coupling `e^{−a} a^d/d!` from stage j to stage j+d over `a = t/T`.
#[must_use]
pub fn transfer(d: usize, a: f64) -> f64 {
    let mut term = 1.0;
    for i in 0..d {
        term *= a / (i as f64 + 1.0);
    }
    (-a).exp() * term
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;

    fn factorial(n: usize) -> f64 {
        (1..=n).map(|i| i as f64).product()
    }

    /// The textbook form, evaluated naively (fine where there is no cancellation).
    fn cdf_direct(k: usize, a: f64) -> f64 {
        1.0 - (-a).exp() * (0..k).map(|i| a.powi(i as i32) / factorial(i)).sum::<f64>()
    }

    #[test]
    fn cdf_matches_the_direct_formula_away_from_zero() {
        for k in 1..=8 {
            for a in [0.3, 1.0, 2.5, 4.0, 7.9, 15.0, 60.0] {
                let d = cdf_direct(k, a);
                assert!((step_response(k, a) - d).abs() < 1e-14, "k={k} a={a}");
                assert!((survival(k, a) - (1.0 - d)).abs() < 1e-14, "k={k} a={a}");
            }
        }
    }

    #[test]
    fn cdf_is_accurate_for_tiny_steps() {
        // Leading term a^k/k! (Taylor of the Erlang CDF); relative accuracy matters here.
        let a: f64 = 1e-4;
        for k in 1..=6 {
            let lead = a.powi(k as i32) / factorial(k) * (1.0 - a * k as f64 / (k as f64 + 1.0));
            let rel = (step_response(k, a) - lead).abs() / lead;
            assert!(rel < 1e-7, "k={k} rel={rel}");
        }
    }

    #[test]
    fn ramp_response_is_the_integral_of_the_step_response() {
        // Expected: composite Simpson quadrature of the direct CDF (independent route).
        for k in 1..=6 {
            for a in [0.01, 0.5, 0.999, 1.0, 3.0, 12.0] {
                let n = 20_000;
                let h = a / n as f64;
                let mut s = cdf_direct(k, 0.0) + cdf_direct(k, a);
                for i in 1..n {
                    let w = if i % 2 == 1 { 4.0 } else { 2.0 };
                    s += w * cdf_direct(k, i as f64 * h);
                }
                let quad = s * h / 3.0;
                let got = ramp_response(k, a);
                assert!((got - quad).abs() < 1e-12 + 1e-9 * quad, "k={k} a={a}: {got} vs {quad}");
            }
        }
    }

    #[test]
    fn transfer_is_the_poisson_weight() {
        assert!((transfer(0, 0.7) - (-0.7f64).exp()).abs() < 1e-16);
        assert!((transfer(3, 2.0) - (-2.0f64).exp() * 8.0 / 6.0).abs() < 1e-15);
    }
}
