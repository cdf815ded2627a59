//! Linear interpolation of sampled series at query times, with angles
//! interpolated along the shorter arc (headings across 0/360°).

/// Where a query time falls in a sampled time axis: between samples `i` and
/// `i + 1`, a fraction `frac` ∈ [0, 1] of the way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bracket {
    /// Index of the sample at or before the query time.
    pub i: usize,
    /// Fraction of the way from sample `i` to `i + 1` (0 when `i` is the last).
    pub frac: f64,
}

/// Locates `t` in the strictly increasing `times`; `None` outside
/// `[times[0], times[last]]` (no extrapolation: a report must not invent truth).
#[must_use]
pub fn bracket(times: &[f64], t: f64) -> Option<Bracket> {
    let (&first, &last) = (times.first()?, times.last()?);
    if !(t >= first && t <= last) {
        return None;
    }
    // Number of samples ≤ t, at least 1 because t ≥ first.
    let i = times.partition_point(|&s| s <= t) - 1;
    if i + 1 == times.len() {
        return Some(Bracket { i, frac: 0.0 });
    }
    Some(Bracket { i, frac: (t - times[i]) / (times[i + 1] - times[i]) })
}

impl Bracket {
    /// Linear interpolation of `values` (same length as the time axis).
    #[must_use]
    pub fn linear(&self, values: &[f64]) -> f64 {
        let y0 = values[self.i];
        if self.frac == 0.0 {
            return y0;
        }
        y0 + self.frac * (values[self.i + 1] - y0)
    }

    /// Interpolation of angles in degrees along the shorter arc: the step
    /// between the two samples is wrapped to (−180°, 180°] first, so 359° → 1°
    /// passes through 0°, not 180°. The result is not wrapped (callers wrap
    /// differences as they need).
    #[must_use]
    pub fn angle_deg(&self, values: &[f64]) -> f64 {
        let y0 = values[self.i];
        if self.frac == 0.0 {
            return y0;
        }
        y0 + self.frac * wrap_deg_180(values[self.i + 1] - y0)
    }
}

/// Wraps an angle difference in degrees to (−180°, 180°] via
/// [`shared_types::conventions::wrap_pi`] (one convention for the project).
#[must_use]
pub fn wrap_deg_180(a_deg: f64) -> f64 {
    shared_types::conventions::wrap_pi(a_deg.to_radians()).to_degrees()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;

    #[test]
    fn bracket_inside_on_samples_and_outside() {
        let t = [0.0, 1.0, 3.0];
        assert_eq!(bracket(&t, 0.0), Some(Bracket { i: 0, frac: 0.0 }));
        assert_eq!(bracket(&t, 2.0), Some(Bracket { i: 1, frac: 0.5 }));
        assert_eq!(bracket(&t, 3.0), Some(Bracket { i: 2, frac: 0.0 }));
        assert_eq!(bracket(&t, -1e-9), None);
        assert_eq!(bracket(&t, 3.000_001), None);
        assert_eq!(bracket(&t, f64::NAN), None);
        assert_eq!(bracket(&[], 0.0), None);
    }

    #[test]
    fn linear_matches_the_line_through_two_samples() {
        // y = 2 + 3 t sampled at 0, 1, 3: interpolation is exact for a line.
        let t = [0.0, 1.0, 3.0];
        let y: Vec<f64> = t.iter().map(|t| 2.0 + 3.0 * t).collect();
        for q in [0.0, 0.25, 1.0, 2.2, 3.0] {
            let v = bracket(&t, q).unwrap().linear(&y);
            assert!((v - (2.0 + 3.0 * q)).abs() < 1e-12, "{q}: {v}");
        }
    }

    #[test]
    fn heading_interpolates_across_the_wrap() {
        // 358° at t=0 to 4° at t=1 is a 6° clockwise step through north: a
        // quarter of the way is 359.5°, halfway is 1° (= 361° unwrapped).
        let t = [0.0, 1.0];
        let y = [358.0, 4.0];
        let q = bracket(&t, 0.25).unwrap().angle_deg(&y);
        assert!((q - 359.5).abs() < 1e-12, "{q}");
        let h = bracket(&t, 0.5).unwrap().angle_deg(&y);
        assert!((wrap_deg_180(h - 1.0)).abs() < 1e-12, "{h}");
        // And the other way round (counter-clockwise through north).
        let y = [2.0, 350.0];
        let m = bracket(&t, 0.5).unwrap().angle_deg(&y);
        assert!((wrap_deg_180(m - 356.0)).abs() < 1e-12, "{m}");
    }

    #[test]
    fn wrap_deg_is_half_open() {
        assert!((wrap_deg_180(190.0) + 170.0).abs() < 1e-12);
        assert!((wrap_deg_180(-180.0) - 180.0).abs() < 1e-12);
        assert!((wrap_deg_180(540.0) - 180.0).abs() < 1e-12);
        assert!((wrap_deg_180(-0.5) + 0.5).abs() < 1e-12);
    }
}
