//! Monte Carlo consistency statistics over seeds: the average NEES per epoch
//! against the χ² bounds for N runs, and the mean NIS per measurement kind.

use crate::harness::RunResult;
use pipeline::chi2::mean_bounds_95;

/// Names of the measurement kinds, in `RunCounters::nis` order (sinsctl `kind_index`).
pub const KIND_NAMES: [&str; 5] = [
    "GNSS position",
    "GNSS velocity",
    "log, one component",
    "log, two components (eq. 3 zero transverse)",
    "height",
];

/// Average NEES over runs at each epoch.
#[derive(Debug, Clone, Default)]
pub struct NeesSeries {
    /// Epoch times \[s\].
    pub t_s: Vec<f64>,
    /// Average attitude NEES (3 dof).
    pub attitude: Vec<f64>,
    /// Average horizontal-drift NEES (2 dof).
    pub drift_xy: Vec<f64>,
    /// Per-component normalized squared attitude errors φ_i²/P_ii (E, N, U), averaged
    /// over runs: which axis makes the attitude NEES (1 dof each).
    pub attitude_axes: Vec<[f64; 3]>,
    /// Number of runs averaged.
    pub runs: usize,
}

/// Mean NIS of one measurement kind.
#[derive(Debug, Clone, Copy, Default)]
pub struct NisStat {
    /// Degrees of freedom of one update.
    pub dof: usize,
    /// Mean over runs of each run's time-averaged NIS.
    pub mean: f64,
    /// Total updates over all runs.
    pub count: u64,
    /// 95 % bounds of the mean of `count` independent χ²(dof) values.
    pub bounds: (f64, f64),
    /// Smallest and largest per-run mean.
    pub run_range: (f64, f64),
}

/// The average NEES of `runs` (all of the same case and variant) per epoch.
#[must_use]
pub fn average_nees(runs: &[&RunResult]) -> NeesSeries {
    let n = runs.iter().map(|r| r.samples.len()).min().unwrap_or(0);
    let mut out = NeesSeries { runs: runs.len(), ..NeesSeries::default() };
    if runs.is_empty() {
        return out;
    }
    for i in 0..n {
        out.t_s.push(runs[0].samples[i].t_s);
        let (a, d) = runs.iter().fold((0.0, 0.0), |(a, d), r| {
            (a + r.samples[i].nees_attitude(), d + r.samples[i].nees_drift_xy())
        });
        out.attitude.push(a / runs.len() as f64);
        let mut axes = [0.0; 3];
        for r in runs {
            let sm = &r.samples[i];
            for (k, ax) in axes.iter_mut().enumerate() {
                *ax += sm.phi[k].powi(2) / sm.p_att[(k, k)] / runs.len() as f64;
            }
        }
        out.attitude_axes.push(axes);
        out.drift_xy.push(d / runs.len() as f64);
    }
    out
}

/// Fraction of the epochs with `t0 ≤ t ≤ t1` whose value lies in `bounds`.
#[must_use]
pub fn fraction_inside(t_s: &[f64], v: &[f64], t0: f64, t1: f64, bounds: (f64, f64)) -> f64 {
    let (inside, n) =
        t_s.iter().zip(v).filter(|(t, _)| **t >= t0 && **t <= t1).fold((0usize, 0usize), |(i, n), (_, x)| {
            (i + usize::from(*x >= bounds.0 && *x <= bounds.1), n + 1)
        });
    if n == 0 { f64::NAN } else { inside as f64 / n as f64 }
}

/// Mean of `v` over `t0 ≤ t ≤ t1`.
#[must_use]
pub fn window_mean(t_s: &[f64], v: &[f64], t0: f64, t1: f64) -> f64 {
    let (s, n) = t_s
        .iter()
        .zip(v)
        .filter(|(t, _)| **t >= t0 && **t <= t1)
        .fold((0.0, 0usize), |(s, n), (_, x)| (s + x, n + 1));
    if n == 0 { f64::NAN } else { s / n as f64 }
}

/// Mean NIS per measurement kind over runs (kinds without updates are `None`).
#[must_use]
pub fn nis_stats(runs: &[&RunResult]) -> [Option<NisStat>; 5] {
    std::array::from_fn(|k| {
        let per_run: Vec<(f64, u64, usize)> = runs
            .iter()
            .map(|r| r.counters.nis[k])
            .filter(|n| n.count > 0)
            .map(|n| (n.mean(), n.count, n.mean_dof().round() as usize))
            .collect();
        if per_run.is_empty() {
            return None;
        }
        let dof = per_run[0].2;
        let count: u64 = per_run.iter().map(|p| p.1).sum();
        let mean = per_run.iter().map(|p| p.0).sum::<f64>() / per_run.len() as f64;
        let lo = per_run.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        let hi = per_run.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
        // Each run's mean is over its own count; for equal counts the mean of the
        // means is the mean of all `count` values, whose 95 % bounds are those of
        // the average of `count` χ²(dof) values if the innovations are white.
        Some(NisStat {
            dof,
            mean,
            count,
            bounds: mean_bounds_95(count as f64, dof as f64),
            run_range: (lo, hi),
        })
    })
}

/// The 95 % bounds of the average NEES of `runs` runs with `dof` degrees of freedom.
#[must_use]
pub fn nees_bounds(runs: usize, dof: usize) -> (f64, f64) {
    mean_bounds_95(runs as f64, dof as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fraction_and_mean_over_a_window() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let v = [1.0, 5.0, 2.0, 3.0];
        // In [1, 3]: 5, 2, 3 → inside [1.5, 3.5]: 2 of 3; mean 10/3.
        assert!((fraction_inside(&t, &v, 1.0, 3.0, (1.5, 3.5)) - 2.0 / 3.0).abs() < 1e-12);
        assert!((window_mean(&t, &v, 1.0, 3.0) - 10.0 / 3.0).abs() < 1e-12);
        assert!(window_mean(&t, &v, 5.0, 6.0).is_nan());
    }
}
