//! Heading-change profile: a sequence of turns, each with raised-cosine rate ramps.
//!
//! One turn with signed full rate r, ramp τ and hold T_h = |Δ|/|r| − τ, in the time
//! s since its start:
//!
//! ```text
//! ramp up   0 ≤ s ≤ τ:        rate = r (1 − cos(πs/τ))/2,  angle = r (s − τ/π sin(πs/τ))/2
//! hold      τ ≤ s ≤ τ + T_h:  rate = r,                     angle = rτ/2 + r(s − τ)
//! ramp down u = s − τ − T_h:  rate = r (1 + cos(πu/τ))/2,  angle = rτ/2 + rT_h + r(u + τ/π sin(πu/τ))/2
//! ```
//!
//! so the total change is r(τ + T_h) = Δ exactly, the rate is C¹ (its derivative
//! `±rπ/(2τ) sin(·)` vanishes at the phase boundaries) and the angle C². The phase
//! boundaries are returned by [`TurnProfile::breakpoints`] so that quadrature never
//! straddles a kink of the rate's derivative.

use std::f64::consts::PI;

use shared_types::units::DEG;

use crate::scenario::Turn;

/// One turn in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
struct TurnSi {
    start: f64,
    /// Signed full rate [rad/s] (positive = starboard).
    rate: f64,
    ramp: f64,
    hold: f64,
    /// Drift angle at full rate [rad] (≥ 0).
    drift: f64,
}

impl TurnSi {
    fn end(&self) -> f64 {
        self.start + 2.0 * self.ramp + self.hold
    }
    fn total(&self) -> f64 {
        self.rate * (self.ramp + self.hold)
    }
}

/// Heading offset of the turns at an instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TurnState {
    /// Heading change so far [rad].
    pub angle: f64,
    /// Heading rate [rad/s].
    pub rate: f64,
    /// Heading acceleration [rad/s²].
    pub accel: f64,
    /// Drift (sideslip) angle [rad], signed like the turn: positive in a starboard
    /// turn, where the velocity through the water points to port of the bow.
    pub drift: f64,
    /// Its rate [rad/s].
    pub drift_rate: f64,
}

/// All turns of a scenario.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TurnProfile {
    turns: Vec<TurnSi>,
    /// Heading change accumulated before turn i.
    before: Vec<f64>,
}

impl TurnProfile {
    /// From the scenario's turns (validated: sorted, not overlapping) and the
    /// default drift angle [deg].
    #[must_use]
    pub fn new(turns: &[Turn], default_drift_deg: f64) -> Self {
        let mut acc = 0.0;
        let mut out = Self::default();
        for t in turns {
            let rate = t.rate_dps.abs() * DEG * t.angle_deg.signum();
            let hold = t.angle_deg.abs() / t.rate_dps.abs() - t.ramp_s;
            let si = TurnSi {
                start: t.start_s,
                rate,
                ramp: t.ramp_s,
                hold: hold.max(0.0),
                drift: t.drift_angle_deg.unwrap_or(default_drift_deg) * DEG,
            };
            out.before.push(acc);
            acc += si.total();
            out.turns.push(si);
        }
        out
    }

    /// Phase boundaries of all turns, sorted [s after start].
    #[must_use]
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut b: Vec<f64> = self
            .turns
            .iter()
            .flat_map(|t| [t.start, t.start + t.ramp, t.start + t.ramp + t.hold, t.end()])
            .collect();
        b.sort_by(f64::total_cmp);
        b.dedup();
        b
    }

    /// Heading offset, rate and drift at elapsed time `t` [s].
    #[must_use]
    pub fn at(&self, t: f64) -> TurnState {
        // Few turns: a linear scan is cheaper than anything clever.
        let mut acc = 0.0;
        for (i, tr) in self.turns.iter().enumerate() {
            if t < tr.start {
                return TurnState { angle: self.before[i], ..TurnState::default() };
            }
            if t < tr.end() {
                let s = t - tr.start;
                let (r, tau) = (tr.rate, tr.ramp);
                let k = PI / tau;
                let (angle, rate, accel) = if s <= tau {
                    let (sn, cs) = (k * s).sin_cos();
                    (r * (s - sn / k) / 2.0, r * (1.0 - cs) / 2.0, r * k / 2.0 * sn)
                } else if s <= tau + tr.hold {
                    (r * tau / 2.0 + r * (s - tau), r, 0.0)
                } else {
                    let u = s - tau - tr.hold;
                    let (sn, cs) = (k * u).sin_cos();
                    (
                        r * tau / 2.0 + r * tr.hold + r * (u + sn / k) / 2.0,
                        r * (1.0 + cs) / 2.0,
                        -r * k / 2.0 * sn,
                    )
                };
                // Drift angle proportional to the turn rate (the sign of r cancels:
                // drift has the turn's sign through rate).
                let f = tr.drift / tr.rate.abs();
                return TurnState {
                    angle: self.before[i] + angle,
                    rate,
                    accel,
                    drift: f * rate,
                    drift_rate: f * accel,
                };
            }
            acc = self.before[i] + tr.total();
        }
        TurnState { angle: acc, ..TurnState::default() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profile(angle: f64, rate: f64, ramp: f64) -> TurnProfile {
        TurnProfile::new(
            &[Turn { start_s: 100.0, angle_deg: angle, rate_dps: rate, ramp_s: ramp, drift_angle_deg: None }],
            6.0,
        )
    }

    #[test]
    fn total_angle_and_peak_rate() {
        for (angle, rate, ramp) in [(90.0, 1.0, 10.0), (-180.0, 0.15, 30.0), (10.0, 1.0, 10.0)] {
            let p = profile(angle, rate, ramp);
            let end = p.at(1e6);
            assert!((end.angle - angle * DEG).abs() < 1e-15, "{angle}");
            let mid = p.at(100.0 + angle.abs() / rate / 2.0 + ramp / 2.0);
            assert!((mid.rate - rate * DEG * angle.signum()).abs() < 1e-15);
            assert!((mid.drift - 6.0 * DEG * angle.signum()).abs() < 1e-15, "drift has the turn's sign");
        }
    }

    #[test]
    fn rate_and_accel_are_derivatives_and_continuous() {
        // Central differences (step 1e-5 s, truncation ~1e-12) as the independent route.
        let p = profile(90.0, 1.0, 10.0);
        let h = 1e-5;
        let mut t = 95.0;
        while t < 200.0 {
            let (a, b, c) = (p.at(t - h), p.at(t), p.at(t + h));
            assert!(((c.angle - a.angle) / (2.0 * h) - b.rate).abs() < 1e-9, "rate at {t}");
            assert!(((c.rate - a.rate) / (2.0 * h) - b.accel).abs() < 1e-7, "accel at {t}");
            assert!(((c.drift - a.drift) / (2.0 * h) - b.drift_rate).abs() < 1e-8, "drift rate at {t}");
            t += 0.37;
        }
        for bp in p.breakpoints() {
            let (l, r) = (p.at(bp - 1e-9), p.at(bp + 1e-9));
            assert!((l.rate - r.rate).abs() < 1e-10 && (l.angle - r.angle).abs() < 1e-10, "jump at {bp}");
        }
    }
}
