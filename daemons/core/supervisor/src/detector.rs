//! The turn ("maneuver") detector of method.md eq. 2: smooth K̇ with the N-lag
//! cascade, threshold |smoothed K̇| with hysteresis and minimum durations.
//!
//! # Times it reports
//!
//! * `crossing_s`: when |smoothed K̇| crossed the threshold (linear interpolation
//!   between the two samples around it);
//! * `detected_s`: the sample at which the flag changed (crossing plus the minimum
//!   duration, rounded up to the next sample);
//! * `start_estimate_s` / `end_estimate_s`: the true start/end, i.e. the detection
//!   minus the cascade's delay. That delay depends on the turn rate (a 1 °/s turn
//!   crosses 0.05 °/s after 30 s, a 0.1 °/s turn after 70 s), which is not known at
//!   the crossing, so it is read off the cascade itself.
//!
//! **Start.** After a step of any size r at t₀, stage k holds `r P(k, (t − t₀)/T)`
//! (Erlang CDF, [`crate::erlang`]), so the ratio of the last stage to stage
//! m = N − 1 is `P(N, x)/P(m, x)`, a function of the elapsed `x = (t − t₀)/T` alone
//! (increasing: Gamma(N) dominates Gamma(m) in likelihood ratio). Inverting it at the
//! on-crossing gives t₀ whatever r is. A ramp-limited step acts as a step at the
//! middle of its ramp.
//!
//! **End.** The turn is modelled as a rectangle of rate r from the start estimate s
//! to the unknown end e: stage k holds `r (Q(k, b) − Q(k, a))`, a = (t − s)/T,
//! b = (t − e)/T. The ratio of stage N to stage N − 1 is then
//! `∫_b^a g_N / ∫_b^a g_{N−1}` (g the Gamma densities, `g_N/g_{N−1} = v/(N−1)`
//! increasing), increasing in b, and is inverted for e. It is evaluated when
//! |smoothed K̇| first falls below half its peak during the turn (not at the
//! off-crossing) because the reference stage must stand well above the yaw ripple
//! it still carries, 0.419 °/s · 0.157^{N−1} = 2.6e-4 °/s for N = 5: at the
//! off-crossing of a 1 °/s turn stage 4 is down to 0.009 °/s and the ripple moves
//! the estimate by ≈ 5 s; at half-peak it is ≈ 0.3 °/s. The rectangle model holds
//! for short turns (impulses) and long ones alike.
//!
//! Stage N − 1 is the reference because it is the best-smoothed one after the last
//! (stage 3 carries 0.0016 °/s of yaw ripple). For N = 1 the start uses the raw
//! input (m = 0) and the end uses the single-lag decay `Q(1, x) = |y|/peak`.
//!
//! A turn that reverses (S-turn) stays one turn when the smoothed rate swings
//! through zero faster than `min_straight_duration_s`; its direction is the first
//! leg's, and its end estimate is late by up to ≈ T (tested), which only lengthens
//! the estimation window.
//!
//! The estimates are clamped to `[previous end, crossing]` (start) and
//! `[start estimate, crossing]` (end).

use crate::detector_config::DetectorConfig;
use crate::erlang::{step_response, survival};
use crate::error::{ConfigError, InputError};
use crate::lag_cascade::LagCascade;
use serde::{Deserialize, Serialize};

/// Sense of a turn, seen from above.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TurnDirection {
    /// Clockwise: heading increasing, K̇ > 0.
    Starboard,
    /// Counter-clockwise: heading decreasing, K̇ < 0.
    Port,
}

impl TurnDirection {
    fn of(rate: f64) -> Self {
        if rate >= 0.0 { Self::Starboard } else { Self::Port }
    }
}

/// What the detector reports when the flag changes. Times in seconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum TurnEvent {
    /// The turn flag rose.
    Started {
        /// Sample at which the flag rose.
        detected_s: f64,
        /// When |smoothed K̇| crossed the on-threshold.
        crossing_s: f64,
        /// Estimate of the true start of the turn.
        start_estimate_s: f64,
        /// Sense of the turn (sign of the smoothed K̇ at the crossing).
        direction: TurnDirection,
    },
    /// The turn flag fell.
    Ended {
        /// Sample at which the flag fell.
        detected_s: f64,
        /// When |smoothed K̇| crossed the off-threshold.
        crossing_s: f64,
        /// Estimate of the true end of the turn.
        end_estimate_s: f64,
        /// The start estimate of this turn, repeated for convenience.
        start_estimate_s: f64,
        /// Sense of the turn.
        direction: TurnDirection,
        /// Largest |smoothed K̇| during the turn, rad/s.
        peak_smoothed_rate: f64,
    },
}

#[derive(Debug, Clone, Copy)]
struct Pending {
    crossing_s: f64,
    estimate_s: f64,
}

#[derive(Debug, Clone, Copy)]
enum Phase {
    Straight {
        pending: Option<Pending>,
    },
    Turning {
        start_estimate_s: f64,
        direction: TurnDirection,
        peak: f64,
        /// End estimate made when |y| fell below peak/2 (None while above).
        end_candidate: Option<f64>,
        pending: Option<Pending>,
    },
}

/// The turn detector. Feed it every IMU step (or any lower, uneven rate).
#[derive(Debug, Clone)]
pub struct TurnDetector {
    config: DetectorConfig,
    cascade: LagCascade,
    phase: Phase,
    last: Option<(f64, f64)>,
    last_end_estimate_s: f64,
}

impl TurnDetector {
    /// A detector at rest (smoothed rate zero, no turn).
    pub fn new(config: DetectorConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self {
            cascade: LagCascade::new(config.lag_count, config.lag_time_constant_s),
            config,
            phase: Phase::Straight { pending: None },
            last: None,
            last_end_estimate_s: f64::NEG_INFINITY,
        })
    }

    /// The configuration in use.
    #[must_use]
    pub fn config(&self) -> &DetectorConfig {
        &self.config
    }

    /// Feed the heading rate `k_dot` (rad/s, see [`crate::heading_rate()`]) at time `t` (s).
    /// Returns the event, if the flag changed at this sample.
    pub fn update(&mut self, t: f64, k_dot: f64) -> Result<Option<TurnEvent>, InputError> {
        if !t.is_finite() {
            return Err(InputError::NonFinite { what: "t", value: t, t });
        }
        if !k_dot.is_finite() {
            return Err(InputError::NonFinite { what: "k_dot", value: k_dot, t });
        }
        let previous = self.last.map(|(tp, yp)| (tp, yp.abs()));
        if let Some((tp, _)) = previous
            && t <= tp
        {
            return Err(InputError::TimeNotIncreasing { t, previous: tp });
        }
        self.cascade.update(t, k_dot);
        let y = self.cascade.output();
        self.last = Some((t, y));
        let (tp, yp) = previous.unwrap_or((t, 0.0));
        let cross = |level: f64| {
            let dy = y.abs() - yp;
            let frac = if dy == 0.0 { 1.0 } else { ((level - yp) / dy).clamp(0.0, 1.0) };
            tp + frac * (t - tp)
        };
        let on = self.config.on_threshold();
        let off = self.config.off_threshold();
        match self.phase {
            Phase::Straight { pending } => {
                if y.abs() < on {
                    self.phase = Phase::Straight { pending: None };
                    return Ok(None);
                }
                let p = pending.unwrap_or_else(|| {
                    let crossing_s = cross(on);
                    let est = t - self.cascade.time_constant_s() * self.elapsed_since_rise();
                    Pending {
                        crossing_s,
                        estimate_s: est.clamp(self.last_end_estimate_s.min(crossing_s), crossing_s),
                    }
                });
                if t - p.crossing_s >= self.config.min_turn_duration_s {
                    let direction = TurnDirection::of(y);
                    self.phase = Phase::Turning {
                        start_estimate_s: p.estimate_s,
                        direction,
                        peak: y.abs(),
                        end_candidate: None,
                        pending: None,
                    };
                    return Ok(Some(TurnEvent::Started {
                        detected_s: t,
                        crossing_s: p.crossing_s,
                        start_estimate_s: p.estimate_s,
                        direction,
                    }));
                }
                self.phase = Phase::Straight { pending: Some(p) };
                Ok(None)
            }
            Phase::Turning { start_estimate_s, direction, peak, end_candidate, pending } => {
                let peak = peak.max(y.abs());
                let end_candidate = if y.abs() >= 0.5 * peak {
                    None
                } else {
                    Some(end_candidate.unwrap_or_else(|| self.end_estimate(t, start_estimate_s, peak)))
                };
                if y.abs() >= off {
                    self.phase =
                        Phase::Turning { start_estimate_s, direction, peak, end_candidate, pending: None };
                    return Ok(None);
                }
                let p = pending.unwrap_or_else(|| {
                    let crossing_s = cross(off);
                    let est = end_candidate.unwrap_or_else(|| self.end_estimate(t, start_estimate_s, peak));
                    Pending {
                        crossing_s,
                        estimate_s: est.clamp(start_estimate_s.min(crossing_s), crossing_s),
                    }
                });
                if t - p.crossing_s >= self.config.min_straight_duration_s {
                    self.phase = Phase::Straight { pending: None };
                    self.last_end_estimate_s = p.estimate_s;
                    return Ok(Some(TurnEvent::Ended {
                        detected_s: t,
                        crossing_s: p.crossing_s,
                        end_estimate_s: p.estimate_s,
                        start_estimate_s,
                        direction,
                        peak_smoothed_rate: peak,
                    }));
                }
                self.phase =
                    Phase::Turning { start_estimate_s, direction, peak, end_candidate, pending: Some(p) };
                Ok(None)
            }
        }
    }

    /// Stage compared with the last one for the delay estimates (see the module doc).
    fn reference_stage(&self) -> usize {
        self.cascade.count().saturating_sub(1)
    }

    /// Elapsed time since an equivalent step, in units of T: solves
    /// `P(N, x)/P(m, x) = y_N/y_m`.
    fn elapsed_since_rise(&self) -> f64 {
        let (n, m) = (self.cascade.count(), self.reference_stage());
        let ratio = self.cascade.output() / self.cascade.stage(m);
        invert_increasing(|x| step_response(n, x) / step_response(m, x), ratio, x_cap(n))
    }

    /// End of a rectangle of rate that started at `start_s` (module doc, "End").
    fn end_estimate(&self, t: f64, start_s: f64, peak: f64) -> f64 {
        let (n, m) = (self.cascade.count(), self.reference_stage());
        let t_c = self.cascade.time_constant_s();
        let y = self.cascade.output();
        if m == 0 {
            let q = if peak > 0.0 { y.abs() / peak } else { 1.0 };
            return t - t_c * invert_increasing(|x| -survival(n, x), -q, x_cap(n));
        }
        let a = ((t - start_s) / t_c).max(0.0);
        let ratio = y / self.cascade.stage(m);
        let model = |b: f64| (survival(n, b) - survival(n, a)) / (survival(m, b) - survival(m, a));
        t - t_c * invert_increasing(model, ratio, a)
    }

    /// Back to rest (smoothed rate zero, no turn, no time seen), e.g. after the IMU
    /// stream restarted. A turn in progress is dropped without an `Ended` event.
    pub fn reset(&mut self) {
        self.cascade.reset();
        self.phase = Phase::Straight { pending: None };
        self.last = None;
    }

    /// Is the turn flag up?
    #[must_use]
    pub fn is_turning(&self) -> bool {
        matches!(self.phase, Phase::Turning { .. })
    }

    /// Sense of the current turn, if turning.
    #[must_use]
    pub fn direction(&self) -> Option<TurnDirection> {
        match self.phase {
            Phase::Turning { direction, .. } => Some(direction),
            Phase::Straight { .. } => None,
        }
    }

    /// The smoothed heading rate W·K̇ (rad/s).
    #[must_use]
    pub fn smoothed_rate(&self) -> f64 {
        self.cascade.output()
    }
}

/// Beyond this many T the last stage of an N-cascade has forgotten a step to 1e-12;
/// the delay estimates are clamped there.
fn x_cap(n: usize) -> f64 {
    4.0 * n as f64 + 30.0
}

/// Solve `f(x) = target` for an increasing `f` on `[0, cap]` by bisection, clamping.
fn invert_increasing(f: impl Fn(f64) -> f64, target: f64, cap: f64) -> f64 {
    if target.is_nan() {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0, cap);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        let v = f(mid);
        if v.is_nan() || v < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;
    use shared_types::units::DEG_PER_S;

    fn run(det: &mut TurnDetector, hz: f64, t_end: f64, k_dot: impl Fn(f64) -> f64) -> Vec<TurnEvent> {
        let n = (t_end * hz).round() as u64;
        let mut events = Vec::new();
        for i in 0..=n {
            let t = i as f64 / hz;
            if let Some(e) = det.update(t, k_dot(t)).unwrap() {
                events.push(e);
            }
        }
        events
    }

    /// Independent Erlang CDF (direct formula).
    fn erlang(n: usize, x: f64) -> f64 {
        if x <= 0.0 {
            return 0.0;
        }
        let mut term = 1.0;
        let mut sum = 0.0;
        for i in 0..n {
            sum += term;
            term *= x / (i as f64 + 1.0);
        }
        1.0 - (-x).exp() * sum
    }

    #[test]
    fn step_start_estimate_is_rate_independent() {
        // A turn-rate step at t0 (FOH turns the sampled step into a ramp over one
        // sample, i.e. an equivalent step at t0 + h/2). The ratio inversion must find
        // it for a fast and a slow turn alike: expected t0 + h/2, tolerance 0.05 s.
        let h = 0.01;
        for rate_dps in [1.0, 0.15, 0.1] {
            let mut det = TurnDetector::new(DetectorConfig::default()).unwrap();
            let t0 = 100.0;
            let ev = run(&mut det, 1.0 / h, 400.0, |t| if t >= t0 { rate_dps * DEG_PER_S } else { 0.0 });
            let Some(TurnEvent::Started { start_estimate_s, direction, .. }) = ev.first().copied() else {
                panic!("no start for {rate_dps} °/s: {ev:?}");
            };
            assert_eq!(direction, TurnDirection::Starboard);
            let expected = t0 - h + h / 2.0;
            assert!(
                (start_estimate_s - expected).abs() < 0.05,
                "{rate_dps} °/s: {start_estimate_s} vs {expected}"
            );
        }
    }

    #[test]
    fn port_turn_and_end_estimate_after_a_long_turn() {
        // 0.5 °/s to port from 50 s to 650 s (steps). Expected end ≈ 650 − h/2 (± 0.5 s:
        // the "long turn" model neglects the start's trace, P(5, 600/15) ≈ 1 − 1e-13).
        let h = 0.05;
        let mut det = TurnDetector::new(DetectorConfig::default()).unwrap();
        let ev =
            run(
                &mut det,
                1.0 / h,
                1200.0,
                |t| if (50.0..650.0).contains(&t) { -0.5 * DEG_PER_S } else { 0.0 },
            );
        assert_eq!(ev.len(), 2, "{ev:?}");
        let TurnEvent::Ended { end_estimate_s, detected_s, direction, crossing_s, .. } = ev[1] else {
            panic!("{ev:?}")
        };
        assert_eq!(direction, TurnDirection::Port);
        assert!((end_estimate_s - (650.0 - h / 2.0)).abs() < 0.5, "{end_estimate_s}");
        // Crossing of the off-threshold: Q(5, x) = 0.025/0.5 = 0.05 → x = 9.154 (Gamma(5)
        // 95 % quantile, χ²₁₀(0.95)/2 = 18.307/2), i.e. 137.3 s after the end.
        assert!((crossing_s - (650.0 - h / 2.0) - 9.1535 * 15.0).abs() < 0.2, "{crossing_s}");
        assert!(detected_s >= crossing_s + 5.0 && detected_s < crossing_s + 5.0 + h + 1e-9);
        assert!(!det.is_turning());
    }

    #[test]
    fn ramp_limited_one_degree_per_second_turn_fires_at_the_erlang_delay() {
        // 90° turn at 1 °/s, rate ramped in over R = 10 s from t0 = 500 s and out over
        // 10 s. Expected crossing: y(t) = (r/R)∫_{t0}^{t0+R} P(5, (t−τ)/T) dτ (the step
        // response convolved with the ramp's derivative), by Simpson quadrature with the
        // direct Erlang formula, solved for y = on by bisection; expected detection =
        // crossing + min_turn_duration, to within one sample.
        let cfg = DetectorConfig::default();
        let (t0, ramp, r) = (500.0, 10.0, 1.0 * DEG_PER_S);
        let plateau_end = t0 + ramp + 80.0; // 5° in each ramp + 80° at full rate = 90°
        let k_dot =
            |t: f64| r * (((t - t0) / ramp).clamp(0.0, 1.0) - ((t - plateau_end) / ramp).clamp(0.0, 1.0));
        let y_exact = |t: f64| {
            let n = 2000;
            let hq = ramp / n as f64;
            let f = |tau: f64| erlang(5, (t - tau) / 15.0);
            let mut s = f(t0) + f(t0 + ramp);
            for i in 1..n {
                s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(t0 + i as f64 * hq);
            }
            r / ramp * s * hq / 3.0
        };
        let (mut lo, mut hi) = (t0, t0 + 200.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if y_exact(mid) < cfg.on_threshold() { lo = mid } else { hi = mid }
        }
        let expected_detection = lo + cfg.min_turn_duration_s;
        for hz in [20.0, 100.0] {
            let dt = 1.0 / hz;
            let mut det = TurnDetector::new(cfg).unwrap();
            let ev = run(&mut det, hz, 1500.0, k_dot);
            let TurnEvent::Started { detected_s, start_estimate_s, .. } = ev[0] else { panic!("{ev:?}") };
            let late = detected_s - expected_detection;
            assert!(
                (-1e-6..=dt + 1e-6).contains(&late),
                "{hz} Hz: detected {detected_s}, expected {expected_detection}"
            );
            // The delay is about 30 s (Gamma(5) 5 % quantile 1.97 T, plus half the ramp).
            assert!((expected_detection - t0 - 35.6).abs() < 1.0, "{expected_detection}");
            // A ramp acts as a step at its middle: start estimate within 1 s of t0 + R/2.
            assert!((start_estimate_s - (t0 + ramp / 2.0)).abs() < 1.0, "{start_estimate_s}");
            let TurnEvent::Ended { detected_s: end_detected, end_estimate_s, .. } = ev[1] else {
                panic!("{ev:?}")
            };
            let true_end = plateau_end + ramp; // rate back to zero
            assert!(end_detected > true_end, "end reported after the turn");
            assert!((end_estimate_s - (plateau_end + ramp / 2.0)).abs() < 1.5, "{end_estimate_s}");
        }
    }

    #[test]
    fn other_lag_counts_estimate_start_and_end() {
        // 0.5 °/s from 100 s to 700 s, sampled at 100 Hz: under FOH an equivalent step at
        // 100 − h/2 up and 700 − h/2 down. N = 1 takes the raw-input / peak branches,
        // the others the stage-ratio ones; all must recover both times to 0.05 s.
        let h = 0.01;
        for n in [1, 2, 3, 7] {
            let cfg = DetectorConfig { lag_count: n, lag_time_constant_s: 10.0, ..Default::default() };
            let mut det = TurnDetector::new(cfg).unwrap();
            let ev = run(&mut det, 1.0 / h, 1200.0, |t| {
                if (100.0..700.0).contains(&t) { 0.5 * DEG_PER_S } else { 0.0 }
            });
            assert_eq!(ev.len(), 2, "N = {n}: {ev:?}");
            let TurnEvent::Ended { start_estimate_s, end_estimate_s, .. } = ev[1] else { panic!("{ev:?}") };
            assert!((start_estimate_s - (100.0 - h / 2.0)).abs() < 0.05, "N = {n}: start {start_estimate_s}");
            assert!((end_estimate_s - (700.0 - h / 2.0)).abs() < 0.05, "N = {n}: end {end_estimate_s}");
        }
    }

    #[test]
    fn s_turn_ends_after_its_second_leg() {
        // 60 s at +1 °/s, then straight away 60 s at −1 °/s (an S-turn, 120 s in all).
        // Reported as one turn (the smoothed rate spends < min_straight_duration below
        // the off-threshold while it swings through zero), with the first leg's direction.
        // The end must be detected after 220 s. The rectangle model does not describe an
        // S-turn, so its end estimate is only asserted between the reversal (160 s) and
        // the end + T (late errs on the safe side: the window gets longer).
        let mut det = TurnDetector::new(DetectorConfig::default()).unwrap();
        let ev = run(&mut det, 20.0, 800.0, |t| {
            if (100.0..160.0).contains(&t) {
                DEG_PER_S
            } else if (160.0..220.0).contains(&t) {
                -DEG_PER_S
            } else {
                0.0
            }
        });
        assert_eq!(ev.len(), 2, "{ev:?}");
        let Some(TurnEvent::Ended { detected_s, end_estimate_s, .. }) = ev.last().copied() else {
            panic!("{ev:?}")
        };
        assert!(detected_s > 220.0);
        assert!((160.0..235.0).contains(&end_estimate_s), "{end_estimate_s}");
    }

    #[test]
    fn hysteresis_and_minimum_duration_reject_a_grazing_peak() {
        // Impulse-like heading change ΔK: smoothed peak 0.013024·ΔK /s (impulse response
        // peak of the cascade, (N−1)^{N−1}e^{−(N−1)}/((N−1)! T)). ΔK = 3.5° peaks at
        // 0.0456 °/s < 0.05: no turn. ΔK = 4.2° peaks at 0.0547 °/s: a turn.
        for (dk, expect_turn) in [(3.5, false), (4.2, true)] {
            let mut det = TurnDetector::new(DetectorConfig::default()).unwrap();
            let ev =
                run(
                    &mut det,
                    20.0,
                    600.0,
                    |t| if (100.0..101.0).contains(&t) { dk * DEG_PER_S } else { 0.0 },
                );
            assert_eq!(!ev.is_empty(), expect_turn, "ΔK = {dk}°: {ev:?}");
        }
    }

    #[test]
    fn bad_inputs_are_rejected_without_changing_state() {
        let mut det = TurnDetector::new(DetectorConfig::default()).unwrap();
        det.update(0.0, 0.0).unwrap();
        det.update(1.0, 0.01).unwrap();
        let y = det.smoothed_rate();
        assert!(matches!(det.update(1.0, 0.0), Err(InputError::TimeNotIncreasing { .. })));
        assert!(matches!(det.update(2.0, f64::NAN), Err(InputError::NonFinite { what: "k_dot", .. })));
        assert!(matches!(det.update(f64::INFINITY, 0.0), Err(InputError::NonFinite { what: "t", .. })));
        assert_eq!(det.smoothed_rate(), y);
        det.reset();
        assert_eq!(det.smoothed_rate(), 0.0);
        det.update(0.5, 0.0).unwrap(); // time may start over after a reset
        assert!(TurnDetector::new(DetectorConfig { lag_count: 0, ..Default::default() }).is_err());
    }
}
