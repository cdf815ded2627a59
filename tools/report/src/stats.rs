//! Summary statistics of an error series over a window: RMS, max |·|, mean and
//! final value.

/// Statistics of one quantity over one window, in the quantity's display unit.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Stats {
    /// Number of samples.
    pub n: usize,
    /// Root mean square `√(Σx²/n)`.
    pub rms: f64,
    /// Largest absolute value.
    pub max_abs: f64,
    /// Mean `Σx/n`.
    pub mean: f64,
    /// Value of the last sample in the window.
    pub final_value: f64,
    /// Time of the largest absolute value \[s\].
    pub t_max_abs_s: f64,
}

/// Statistics of `(t, x)` samples; `None` for an empty series. NaN samples
/// (a quantity absent on some rows) are skipped.
#[must_use]
pub fn stats(samples: impl IntoIterator<Item = (f64, f64)>) -> Option<Stats> {
    let mut n = 0usize;
    let (mut sum, mut sum_sq, mut max_abs, mut t_max, mut last) = (0.0, 0.0, -1.0, f64::NAN, f64::NAN);
    for (t, x) in samples {
        if x.is_nan() {
            continue;
        }
        n += 1;
        sum += x;
        sum_sq += x * x;
        if x.abs() > max_abs {
            max_abs = x.abs();
            t_max = t;
        }
        last = x;
    }
    if n == 0 {
        return None;
    }
    let nf = n as f64;
    Some(Stats {
        n,
        rms: (sum_sq / nf).sqrt(),
        max_abs,
        mean: sum / nf,
        final_value: last,
        t_max_abs_s: t_max,
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;

    #[test]
    fn rms_max_mean_final_of_a_known_series() {
        // x = 3, −4, 0, 1: Σx² = 26, RMS = √6.5; max |x| = 4 at t = 1; mean = 0; final = 1.
        let s = stats([(0.0, 3.0), (1.0, -4.0), (2.0, 0.0), (3.0, 1.0)]).unwrap();
        assert_eq!(s.n, 4);
        assert!((s.rms - 6.5f64.sqrt()).abs() < 1e-15);
        assert_eq!((s.max_abs, s.t_max_abs_s, s.mean, s.final_value), (4.0, 1.0, 0.0, 1.0));
    }

    #[test]
    fn sine_over_whole_periods_has_rms_amplitude_over_root_two() {
        // Analytic: RMS of A sin(ωt) over whole periods is A/√2, mean 0.
        let a = 2.5;
        let n = 10_000;
        let s = stats((0..n).map(|i| {
            let t = i as f64 / n as f64;
            (t, a * (std::f64::consts::TAU * 3.0 * t).sin())
        }))
        .unwrap();
        assert!((s.rms - a / 2f64.sqrt()).abs() < 1e-9, "{}", s.rms);
        assert!(s.mean.abs() < 1e-12);
        assert!((s.max_abs - a).abs() < 1e-6);
    }

    #[test]
    fn empty_and_nan_series() {
        assert!(stats(std::iter::empty()).is_none());
        assert!(stats([(0.0, f64::NAN)]).is_none());
        let s = stats([(0.0, f64::NAN), (1.0, -2.0)]).unwrap();
        assert_eq!((s.n, s.rms, s.final_value), (1, 2.0, -2.0));
    }
}
