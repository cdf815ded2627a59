//! Recovery from an IMU gap in which samples are truly lost (a crashed IMU
//! daemon restarted, a cable pulled): the state across the gap by extrapolation
//! of the motion of the last seconds, a re-level from the specific force of the
//! first sample after it, and the 1σ of what the gap can have hidden
//! (docs/faults-imu.md, "Gap recovery", where the bounds are derived).
//!
//! Pure: [`MotionHistory`] keeps one point per second of the published solution
//! (heading unwrapped, horizontal velocity); [`plan`] turns it into the
//! extrapolated heading change, velocity and displacement over the gap with their
//! bounds; [`relevel`] tilts a provisional attitude so that the specific force
//! points where gravity plus the predicted acceleration does. The integrator node
//! (`crate::integrator_node`) applies the plan and tells the estimator
//! ([`GapPlan::reset_sigma`], `FilterEpoch::gap_sigma`).

use std::collections::VecDeque;

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use shared_types::conventions::wrap_pi;

/// Seconds of motion history kept (one point per second): two periods of the
/// paper's yaw (15 s), five of its roll (6 s).
pub const HISTORY_S: usize = 30;

/// Fewest history points (seconds) a plan needs: below that the rate bounds
/// would rest on less than one yaw period, and the gap is handled as before
/// (outputs invalid until re-aligned).
pub const MIN_HISTORY_S: usize = 10;

/// Longest gap recovered [s]. The bounds assume the gap hides no manoeuvre the
/// last seconds did not show; a minute is about the time a ship needs to put
/// its rudder over and build up a turn rate, so a longer outage is not
/// recovered (outputs invalid until re-aligned, as before).
pub const MAX_RECOVERED_GAP_S: f64 = 60.0;

/// Heading 1σ at or below which a recovered heading is published valid again
/// [rad]: 0.5° (twice that is the 1° static error allowed to a transmitting
/// heading device, IMO MSC.116(73)).
pub const VALID_SIGMA_HEADING_RAD: f64 = 0.5 * std::f64::consts::PI / 180.0;

/// Level (pitch/roll) 1σ at or below which a recovered attitude is published
/// valid again [rad]: 0.1°.
pub const VALID_SIGMA_LEVEL_RAD: f64 = 0.1 * std::f64::consts::PI / 180.0;

/// A horizontal acceleration above this [m/s²] (trend of the last seconds,
/// centripetal included) means the ship was manoeuvring when the gap began: the
/// re-level still removes the predicted acceleration, the event says so.
pub const ACCELERATING_MPS2: f64 = 0.05;

/// Gravity used for the re-level's direction and its angle bounds [m/s²].
const G: f64 = 9.81;

/// One point of history: the published state at the first sample at or after
/// a whole second.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Point {
    t: f64,
    /// Heading, unwrapped (continuous through 0/2π) [rad].
    heading: f64,
    /// East and north velocity [m/s].
    v: [f64; 2],
}

/// The last [`HISTORY_S`] seconds of the navigation solution, one point a second.
#[derive(Debug, Clone)]
pub struct MotionHistory {
    points: VecDeque<Point>,
    next_t: f64,
}

impl Default for MotionHistory {
    fn default() -> Self {
        Self { points: VecDeque::with_capacity(HISTORY_S + 1), next_t: f64::NEG_INFINITY }
    }
}

impl MotionHistory {
    /// Record the state at `t` if a second has passed since the last point (one
    /// comparison per sample otherwise).
    pub fn observe(&mut self, t: f64, heading: f64, v_e: f64, v_n: f64) {
        if t < self.next_t || !(heading.is_finite() && v_e.is_finite() && v_n.is_finite()) {
            return;
        }
        let heading = match self.points.back() {
            Some(p) => p.heading + wrap_pi(heading - p.heading),
            None => heading,
        };
        if self.points.len() == HISTORY_S + 1 {
            self.points.pop_front();
        }
        self.points.push_back(Point { t, heading, v: [v_e, v_n] });
        self.next_t = t.floor() + 1.0;
    }

    /// Whether [`MotionHistory::observe`] at `t` would record a point (so that the
    /// caller computes the heading only then).
    #[must_use]
    pub fn wants(&self, t: f64) -> bool {
        t >= self.next_t
    }

    /// Forget the history (after a gap the solution restarts its own).
    pub fn clear(&mut self) {
        self.points.clear();
        self.next_t = f64::NEG_INFINITY;
    }

    /// Seconds of history held.
    #[must_use]
    pub fn span_s(&self) -> f64 {
        match (self.points.front(), self.points.back()) {
            (Some(a), Some(b)) => b.t - a.t,
            _ => 0.0,
        }
    }

    fn series(&self, f: impl Fn(&Point) -> f64) -> (Vec<f64>, Vec<f64>) {
        (self.points.iter().map(|p| p.t).collect(), self.points.iter().map(f).collect())
    }
}

/// The motion of one quantity over the history: a trend line plus what moves
/// about it, and how far an extrapolation over a gap can be off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trend {
    /// Slope of the least-squares line [unit/s].
    pub rate: f64,
    /// Largest deviation of a one-second rate from `rate` [unit/s].
    pub rate_dev: f64,
    /// Largest deviation of a point from the line [unit] (the oscillation's amplitude).
    pub amplitude: f64,
    /// Difference of the slopes of the history's two halves [unit/s] (how much
    /// the trend itself changed).
    pub rate_change: f64,
}

impl Trend {
    /// The trend of `y(t)`; `None` with fewer than three points.
    #[must_use]
    pub fn of(t: &[f64], y: &[f64]) -> Option<Self> {
        let n = t.len();
        if n < 3 || y.len() != n {
            return None;
        }
        let (rate, intercept) = line(t, y)?;
        let amplitude = t.iter().zip(y).map(|(t, y)| (y - intercept - rate * t).abs()).fold(0.0, f64::max);
        let rate_dev = t
            .windows(2)
            .zip(y.windows(2))
            .map(|(t, y)| ((y[1] - y[0]) / (t[1] - t[0]) - rate).abs())
            .fold(0.0, f64::max);
        let h = n / 2;
        let rate_change = match (line(&t[..=h], &y[..=h]), line(&t[h..], &y[h..])) {
            (Some((a, _)), Some((b, _))) => (a - b).abs(),
            _ => rate_dev,
        };
        Some(Self { rate, rate_dev, amplitude, rate_change })
    }

    /// Bound of the error of `y(t0) + rate·T` as the value at `t0 + T`: the
    /// quantity moved by `rate` plus something whose rate stayed within
    /// `rate_dev` of it (`rate_dev·T`), and also by at most the oscillation's
    /// phase change plus the trend's change (`2·amplitude + rate_change·T`);
    /// the smaller of the two holds (docs/faults-imu.md, "Gap recovery").
    #[must_use]
    pub fn bound(&self, gap_s: f64) -> f64 {
        (self.rate_dev * gap_s).min(2.0 * self.amplitude + self.rate_change * gap_s)
    }
}

/// Least-squares line `y = a t + b` → `(a, b)`, about the mean time for accuracy.
fn line(t: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let n = t.len() as f64;
    let tm = t.iter().sum::<f64>() / n;
    let ym = y.iter().sum::<f64>() / n;
    let stt: f64 = t.iter().map(|t| (t - tm).powi(2)).sum();
    if stt <= 0.0 {
        return None;
    }
    let sty: f64 = t.iter().zip(y).map(|(t, y)| (t - tm) * (y - ym)).sum();
    let a = sty / stt;
    Some((a, ym - a * tm))
}

/// A uniform error on `[−bound, bound]` has 1σ = bound/√3.
fn uniform_sigma(bound: f64) -> f64 {
    bound / 3f64.sqrt()
}

/// How to carry the solution across a gap, and the 1σ of what it may be off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GapPlan {
    /// Length of the gap [s].
    pub gap_s: f64,
    /// Heading change over the gap (trend rate × gap) [rad], clockwise positive.
    pub heading_change: f64,
    /// 1σ of the heading change's error [rad] (added to the heading's σ).
    pub sigma_heading: f64,
    /// Velocity change over the gap `[E, N]` [m/s] (trend acceleration × gap).
    pub dv: [f64; 2],
    /// 1σ of the velocity's error after the gap `[E, N]` [m/s].
    pub sigma_v: [f64; 2],
    /// 1σ of the displacement's error over the gap `[E, N]` [m].
    pub sigma_pos: [f64; 2],
    /// Predicted horizontal acceleration at the gap's end `[E, N]` [m/s²]: the
    /// velocity trend plus the centripetal term of the heading trend.
    pub accel: [f64; 2],
    /// 1σ of the re-level's tilt [rad]: the horizontal acceleration's deviation
    /// from `accel` (one-second rates of the history) over g.
    pub sigma_level: f64,
    /// The ship was accelerating (|`accel`| over [`ACCELERATING_MPS2`]).
    pub accelerating: bool,
}

impl GapPlan {
    /// The 1σ for the estimator's reset (`FilterEpoch::gap_sigma` order: φ_E,
    /// φ_N, φ_U, δv_E, δv_N, δv_U, δr_E, δr_N, δr_U). The level entries replace the
    /// filter's level (the re-level's error does not depend on the one before);
    /// the others are what the gap added, independent of the filter's error.
    /// The estimator adds the tilt of its residual accelerometer bias to the
    /// level (the re-level takes the compensated specific force).
    #[must_use]
    pub fn reset_sigma(&self) -> [f64; 9] {
        let level = self.sigma_level;
        [
            level,
            level,
            self.sigma_heading,
            self.sigma_v[0],
            self.sigma_v[1],
            0.0,
            self.sigma_pos[0],
            self.sigma_pos[1],
            0.0,
        ]
    }
}

/// The plan for a gap of `gap_s` seconds after the history; `None` if the history is shorter than [`MIN_HISTORY_S`] or the
/// gap longer than [`MAX_RECOVERED_GAP_S`].
#[must_use]
pub fn plan(history: &MotionHistory, gap_s: f64) -> Option<GapPlan> {
    if !(gap_s > 0.0 && gap_s <= MAX_RECOVERED_GAP_S) || history.points.len() < MIN_HISTORY_S + 1 {
        return None;
    }
    let (t, k) = history.series(|p| p.heading);
    let (_, ve) = history.series(|p| p.v[0]);
    let (_, vn) = history.series(|p| p.v[1]);
    let (tk, te, tn) = (Trend::of(&t, &k)?, Trend::of(&t, &ve)?, Trend::of(&t, &vn)?);
    // Centripetal acceleration of the heading trend: the velocity turns with it
    // (clockwise K̇ turns (v_E, v_N) to (v_N K̇, −v_E K̇)), already in the
    // velocity trend's slope when the turn lasts; the one-second rates carry the rest.
    let accel = [te.rate, tn.rate];
    let accelerating = accel[0].hypot(accel[1]) > ACCELERATING_MPS2;
    let (be, bn) = (te.bound(gap_s), tn.bound(gap_s));
    // Displacement error: the integral of a velocity error that grows (at most
    // linearly, by the rate bound) to its bound at the gap's end: half of it.
    Some(GapPlan {
        gap_s,
        heading_change: tk.rate * gap_s,
        sigma_heading: uniform_sigma(tk.bound(gap_s)),
        dv: [te.rate * gap_s, tn.rate * gap_s],
        sigma_v: [uniform_sigma(be), uniform_sigma(bn)],
        sigma_pos: [uniform_sigma(0.5 * be * gap_s), uniform_sigma(0.5 * bn * gap_s)],
        accel,
        sigma_level: uniform_sigma(te.rate_dev.hypot(tn.rate_dev) / G),
        accelerating,
    })
}

/// `c_b_n` turned by `heading_change` (clockwise positive, about Up).
#[must_use]
pub fn turn_heading(c_b_n: &Matrix3<f64>, heading_change: f64) -> Matrix3<f64> {
    // A clockwise heading change is a negative rotation about Up (ENU).
    Rotation3::from_axis_angle(&Vector3::z_axis(), -heading_change).matrix() * c_b_n
}

/// Re-level `c_b_n` from the specific force `f_b` of the first sample after the
/// gap (IMU axes, bias compensated): the smallest rotation (about a horizontal
/// axis, so the heading stays) that takes `C_b^n f_b` to the direction of
/// gravity's reaction plus the predicted acceleration `accel` `[E, N]`. The
/// error left is the unpredicted horizontal acceleration over g
/// ([`GapPlan::sigma_level`]).
#[must_use]
pub fn relevel(c_b_n: &Matrix3<f64>, f_b: &Vector3<f64>, accel: [f64; 2]) -> Matrix3<f64> {
    let f_n = c_b_n * f_b;
    let want = Vector3::new(accel[0], accel[1], G);
    match UnitQuaternion::rotation_between(&f_n, &want) {
        Some(r) => r.to_rotation_matrix().matrix() * c_b_n,
        None => *c_b_n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use shared_types::conventions::Attitude;

    fn history(f: impl Fn(f64) -> (f64, f64, f64)) -> MotionHistory {
        let mut h = MotionHistory::default();
        for i in 0..=40_00 {
            let t = 100.0 + f64::from(i) * 0.01;
            let (k, ve, vn) = f(t);
            h.observe(t, shared_types::conventions::wrap_two_pi(k), ve, vn);
        }
        h
    }

    #[test]
    fn history_keeps_one_point_a_second_unwrapped() {
        // A steady 1°/s turn through north: unwrapped, the LS rate is exact.
        let h = history(|t| ((t - 120.0) * 1f64.to_radians(), 0.0, 10.0));
        assert_eq!(h.points.len(), HISTORY_S + 1);
        assert!((h.span_s() - HISTORY_S as f64).abs() < 1e-9);
        let (t, k) = h.series(|p| p.heading);
        let tr = Trend::of(&t, &k).expect("trend");
        // Exact line: rate 1°/s to rounding, no deviation.
        assert!((tr.rate - 1f64.to_radians()).abs() < 1e-12, "{}", tr.rate);
        assert!(tr.rate_dev < 1e-12 && tr.amplitude < 1e-12 && tr.rate_change < 1e-12);
    }

    #[test]
    fn bound_of_a_harmonic_yaw_covers_its_phase_change() {
        // The paper's yaw: 1° amplitude, 15 s period, about a steady heading.
        // The error of holding the heading over T is A(sin(ω(t0+T)) − sin(ωt0)),
        // at most 2A; the rate bound is A·ω·T for short gaps (analytic).
        let (a, w) = (1f64.to_radians(), 2.0 * std::f64::consts::PI / 15.0);
        let h = history(|t| (0.5 + a * (w * t).sin(), 0.0, 10.0));
        let (t, k) = h.series(|p| p.heading);
        let tr = Trend::of(&t, &k).expect("trend");
        // One-second rates of a harmonic: peak A ω sinc(ω/2) = 0.98 A ω.
        assert!(tr.rate_dev > 0.95 * a * w && tr.rate_dev < 1.3 * a * w, "{} vs {}", tr.rate_dev, a * w);
        // The true extrapolation error over every start phase and gaps of 1–60 s
        // stays within the bound.
        for t0 in 0..15 {
            for gap in [1.0, 3.0, 7.0, 20.0, 60.0] {
                let t0 = f64::from(t0);
                let err = (a * ((w * (t0 + gap)).sin() - (w * t0).sin()) - tr.rate * gap).abs();
                assert!(err <= tr.bound(gap) * 1.001 + 1e-12, "gap {gap} t0 {t0}: {err} > {}", tr.bound(gap));
            }
        }
        // Long gaps: bounded by 2A plus the small trend error, not A ω T.
        assert!(tr.bound(60.0) < 2.3 * a, "{}", tr.bound(60.0).to_degrees());
    }

    #[test]
    fn plan_extrapolates_the_trend_and_refuses_short_histories_and_long_gaps() {
        let h = history(|t| (0.3 + 0.002 * t, 1.0 + 0.01 * t, 5.0));
        let p = plan(&h, 5.0).expect("plan");
        assert!((p.heading_change - 0.01).abs() < 1e-9);
        assert!((p.dv[0] - 0.05).abs() < 1e-9 && p.dv[1].abs() < 1e-9);
        assert!(p.sigma_heading < 1e-9 && p.sigma_level < 1e-9 && !p.accelerating);
        assert!(plan(&h, MAX_RECOVERED_GAP_S + 1.0).is_none());
        let mut short = MotionHistory::default();
        for i in 0..500 {
            short.observe(f64::from(i) * 0.01, 0.0, 0.0, 10.0);
        }
        assert!(plan(&short, 5.0).is_none(), "5 s of history");
    }

    #[test]
    fn turn_heading_is_clockwise_and_relevel_removes_the_tilt_only() {
        let true_att = Attitude::from_degrees(40.0, 2.0, -5.0);
        let c_true = true_att.c_o_n();
        // Heading +10° clockwise.
        let turned = Attitude::from_c_o_n(&turn_heading(&c_true, 10f64.to_radians()));
        assert!((turned.to_degrees()[0] - 50.0).abs() < 1e-9, "{:?}", turned.to_degrees());
        // A provisional attitude with pitch and roll wrong by several degrees and
        // the right heading; the specific force of a ship at rest is g up.
        let c_prov = Attitude::from_degrees(40.0, -3.0, 4.0).c_o_n();
        let f_b = c_true.transpose() * Vector3::new(0.0, 0.0, G);
        let fixed = Attitude::from_c_o_n(&relevel(&c_prov, &f_b, [0.0, 0.0]));
        let [k, p, r] = fixed.to_degrees();
        // The tilt is exact; the heading moves by a second-order amount only
        // (a rotation about a horizontal axis of ~9° changes the Euler heading
        // by at most ~tan(pitch)·Δroll ≈ 0.3°).
        assert!((p - 2.0).abs() < 1e-9 && (r + 5.0).abs() < 1e-9, "{p} {r}");
        assert!((k - 40.0).abs() < 0.6, "{k}");
        // Level: C_b^n f_b is g up to rounding.
        let up = relevel(&c_prov, &f_b, [0.0, 0.0]) * f_b;
        assert!(up.x.abs() < 1e-12 && up.y.abs() < 1e-12);
    }
}
