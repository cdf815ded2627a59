//! Numbers taken from one run's samples: values at given times, RMS over
//! windows, σ ratios and transient times (definitions in docs/paper-reproduction.md).

use crate::harness::Sample;

/// A scalar read from a sample.
pub type Pick = fn(&Sample) -> f64;

/// Horizontal gyro drift errors |est − true| x and y \[deg/h\].
pub const DRIFT_XY_ERR: [Pick; 2] = [|s| s.drift_err_dph[0], |s| s.drift_err_dph[1]];
/// Horizontal drift 1σ x, y \[deg/h\].
pub const DRIFT_XY_SIGMA: [Pick; 2] = [|s| s.drift_sigma_dph[0], |s| s.drift_sigma_dph[1]];
/// Horizontal accel bias errors x, y \[m/s²\].
pub const BIAS_XY_ERR: [Pick; 2] = [|s| s.bias_err[0], |s| s.bias_err[1]];
/// Horizontal accel bias 1σ x, y \[m/s²\].
pub const BIAS_XY_SIGMA: [Pick; 2] = [|s| s.bias_sigma[0], |s| s.bias_sigma[1]];
/// Heading, pitch, roll errors \[deg\].
pub const HPR_ERR: [Pick; 3] = [|s| s.hpr_err_deg[0], |s| s.hpr_err_deg[1], |s| s.hpr_err_deg[2]];

/// The sample nearest to time `t` (samples are in time order).
#[must_use]
pub fn at(samples: &[Sample], t: f64) -> Option<&Sample> {
    let i = samples.partition_point(|s| s.t_s < t);
    let cands = [i.checked_sub(1), Some(i)];
    cands
        .into_iter()
        .flatten()
        .filter_map(|j| samples.get(j))
        .min_by(|a, b| (a.t_s - t).abs().total_cmp(&(b.t_s - t).abs()))
}

/// `pick` at time `t` (NaN if there is no sample).
#[must_use]
pub fn value_at(samples: &[Sample], t: f64, pick: Pick) -> f64 {
    at(samples, t).map_or(f64::NAN, pick)
}

/// Root mean square of `pick` over `t0 ≤ t ≤ t1` (NaN if empty).
#[must_use]
pub fn rms(samples: &[Sample], t0: f64, t1: f64, pick: Pick) -> f64 {
    let (sum, n) = samples
        .iter()
        .filter(|s| s.t_s >= t0 && s.t_s <= t1)
        .fold((0.0, 0usize), |(a, n), s| (a + pick(s).powi(2), n + 1));
    if n == 0 { f64::NAN } else { (sum / n as f64).sqrt() }
}

/// Largest |`pick`| over `t0 ≤ t ≤ t1` (NaN if empty).
#[must_use]
pub fn max_abs(samples: &[Sample], t0: f64, t1: f64, pick: Pick) -> f64 {
    samples.iter().filter(|s| s.t_s >= t0 && s.t_s <= t1).map(|s| pick(s).abs()).fold(f64::NAN, f64::max)
}

/// σ ratio `σ(t)/σ(t_ref)` (the relative σ √(P/P0) with P0 = P(t_ref)).
#[must_use]
pub fn sigma_ratio(samples: &[Sample], t: f64, t_ref: f64, pick: Pick) -> f64 {
    value_at(samples, t, pick) / value_at(samples, t_ref, pick)
}

/// Error-based transient: the time after `t_from` \[s\] from which |`pick`| stays
/// below `threshold` up to `t_until`; `None` if it never settles in that span.
#[must_use]
pub fn settle_time(samples: &[Sample], t_from: f64, t_until: f64, threshold: f64, pick: Pick) -> Option<f64> {
    let win: Vec<&Sample> = samples.iter().filter(|s| s.t_s >= t_from && s.t_s <= t_until).collect();
    // Walk back from the end: the last sample above the threshold ends the transient.
    match win.iter().rposition(|s| pick(s).abs() >= threshold) {
        None => win.first().map(|_| 0.0),
        Some(j) if j + 1 < win.len() => Some(win[j + 1].t_s - t_from),
        Some(_) => None,
    }
}

/// σ-based transient: the time after `t_from` \[s\] at which σ first falls to
/// `factor`·σ(`t_ref`) (σ(`t_ref`) is the value the estimation ends with).
#[must_use]
pub fn sigma_settle_time(
    samples: &[Sample],
    t_from: f64,
    t_ref: f64,
    factor: f64,
    pick: Pick,
) -> Option<f64> {
    let target = factor * value_at(samples, t_ref, pick);
    samples
        .iter()
        .filter(|s| s.t_s >= t_from && s.t_s <= t_ref)
        .find(|s| pick(s) <= target)
        .map(|s| s.t_s - t_from)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Matrix3, Vector3};

    /// Samples at 0..n s whose x-drift error is `f(t)` and σ is `g(t)`.
    fn series(n: usize, f: impl Fn(f64) -> f64, g: impl Fn(f64) -> f64) -> Vec<Sample> {
        (0..n)
            .map(|i| {
                let t = i as f64;
                Sample {
                    t_s: t,
                    phi: Vector3::zeros(),
                    hpr_err_deg: [0.0; 3],
                    p_att: Matrix3::identity(),
                    drift_err_dph: [f(t), 0.0, 0.0],
                    drift_sigma_dph: [g(t), 0.0, 0.0],
                    p_drift_xy: Matrix2::identity(),
                    bias_err: [0.0; 3],
                    bias_sigma: [0.0; 3],
                }
            })
            .collect()
    }

    #[test]
    fn rms_and_values_of_a_known_series() {
        // Error = 3 for t < 50, 4 after: RMS over [0, 99] = √((50·9 + 50·16)/100) = √12.5.
        let s = series(100, |t| if t < 50.0 { 3.0 } else { 4.0 }, |_| 1.0);
        assert!((rms(&s, 0.0, 99.0, DRIFT_XY_ERR[0]) - 12.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(value_at(&s, 49.4, DRIFT_XY_ERR[0]), 3.0);
        assert_eq!(value_at(&s, 49.6, DRIFT_XY_ERR[0]), 4.0);
        assert_eq!(max_abs(&s, 0.0, 99.0, DRIFT_XY_ERR[0]), 4.0);
    }

    #[test]
    fn settle_times_of_an_exponential() {
        // Error 10·e^(−t/10) falls below 1 at t = 10 ln 10 = 23.03 → first sample after: 24.
        let s = series(200, |t| 10.0 * (-t / 10.0).exp(), |t| 1.0 + 9.0 * (-t / 10.0).exp());
        assert_eq!(settle_time(&s, 0.0, 199.0, 1.0, DRIFT_XY_ERR[0]), Some(24.0));
        // A spike late in the window moves the settling time past it.
        let mut s2 = s.clone();
        s2[150].drift_err_dph[0] = 5.0;
        assert_eq!(settle_time(&s2, 0.0, 199.0, 1.0, DRIFT_XY_ERR[0]), Some(151.0));
        // σ = 1 + 9e^(−t/10) reaches 1.2·σ(150) ≈ 1.2 when 9e^(−t/10) ≤ 0.2: t ≥ 10 ln 45 = 38.07.
        assert_eq!(sigma_settle_time(&s, 0.0, 150.0, 1.2, DRIFT_XY_SIGMA[0]), Some(39.0));
        assert!((sigma_ratio(&s, 0.0, 0.0, DRIFT_XY_SIGMA[0]) - 1.0).abs() < 1e-12);
    }
}
