//! The planned motion of a candidate maneuver and the synthetic navigation
//! snapshots along it.
//!
//! A turn has the simulator's shape (tools/sim `turns.rs`): raised-cosine rate
//! ramps of `ramp_s`, a hold at the full rate, the heading changing by exactly the
//! angle. The ship keeps its speed through the water; in the turn the velocity
//! through the water turns to the **outside** of the turn by the drift angle scaled
//! by rate/full rate (method.md "Simulation case": drift angle 6° in the maneuver;
//! the paper's "sway"). No yaw/pitch/roll oscillation and no current: the advisor
//! predicts the mean behaviour (docs/advisor.md, "Limits").

use estimator::NavSnapshot;
use nalgebra::{Matrix3, Vector3};
use shared_types::conventions::Attitude;
use shared_types::earth;
use std::f64::consts::PI;

/// One candidate maneuver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// Heading change \[deg\], positive = starboard (clockwise); 0 = keep the course.
    pub angle_deg: f64,
    /// Full turn rate \[deg/s\], > 0 (ignored for a zero angle).
    pub rate_dps: f64,
    /// Time from the decision to the start of the turn \[s\], ≥ 0.
    pub delay_s: f64,
}

impl Candidate {
    /// Keep the course.
    pub const STRAIGHT: Self = Self { angle_deg: 0.0, rate_dps: 1.0, delay_s: 0.0 };

    /// Whether this candidate turns at all.
    #[must_use]
    pub fn turns(&self) -> bool {
        self.angle_deg != 0.0
    }

    /// A short label, e.g. `+90° @1.00°/s +0 min`.
    #[must_use]
    pub fn label(&self) -> String {
        if self.turns() {
            format!("{:+.0}° @{:.2}°/s +{:.0} min", self.angle_deg, self.rate_dps, self.delay_s / 60.0)
        } else {
            "straight".to_owned()
        }
    }
}

/// The ship's state at the decision time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavPoint {
    /// Sensor time \[s\].
    pub t_s: f64,
    /// Latitude \[rad\].
    pub lat: f64,
    /// Longitude \[rad\].
    pub lon: f64,
    /// Height \[m\].
    pub h: f64,
    /// Speed through the water \[m/s\].
    pub speed_mps: f64,
    /// Heading \[rad\], clockwise from true north.
    pub heading: f64,
}

/// Heading and drift angle of the planned motion at an instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathState {
    /// Heading \[rad\].
    pub heading: f64,
    /// Heading rate \[rad/s\].
    pub rate: f64,
    /// Drift angle \[rad\], signed like the turn.
    pub drift: f64,
    /// Rate of the course over the water (heading rate − drift rate) \[rad/s\].
    pub course_rate: f64,
}

/// The heading profile of one candidate from the decision point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannedMotion {
    nav: NavPoint,
    /// Turn start \[s\] (absolute).
    start: f64,
    /// Signed full rate \[rad/s\] (0 = straight).
    rate: f64,
    ramp: f64,
    hold: f64,
    /// Drift angle at the full rate \[rad\].
    drift_full: f64,
    c_b_o: Matrix3<f64>,
}

impl PlannedMotion {
    /// The motion of `c` from `nav`, with raised-cosine ramps of `ramp_s` (shortened
    /// to half the turn for a short turn), drift angle `drift_angle_deg` at the full
    /// rate, IMU mounting `c_b_o`.
    #[must_use]
    pub fn new(nav: NavPoint, c: &Candidate, ramp_s: f64, drift_angle_deg: f64, c_b_o: Matrix3<f64>) -> Self {
        let start = nav.t_s + c.delay_s;
        if !c.turns() {
            return Self { nav, start, rate: 0.0, ramp: 1.0, hold: 0.0, drift_full: 0.0, c_b_o };
        }
        let rate = c.rate_dps.to_radians() * c.angle_deg.signum();
        // Total change r(τ + T_h) = Δ (turns.rs); τ ≤ |Δ|/r keeps T_h ≥ 0.
        let t_total = c.angle_deg.abs() / c.rate_dps;
        let ramp = ramp_s.min(t_total);
        Self { nav, start, rate, ramp, hold: t_total - ramp, drift_full: drift_angle_deg.to_radians(), c_b_o }
    }

    /// Start and end of the turn \[s\] (equal for a straight course).
    #[must_use]
    pub fn turn_span(&self) -> (f64, f64) {
        if self.rate == 0.0 {
            (self.start, self.start)
        } else {
            (self.start, self.start + 2.0 * self.ramp + self.hold)
        }
    }

    /// Heading, rate and drift at `t` (turns.rs formulas).
    #[must_use]
    pub fn at(&self, t: f64) -> PathState {
        let k0 = self.nav.heading;
        let (r, tau) = (self.rate, self.ramp);
        if r == 0.0 || t <= self.start {
            return PathState { heading: k0, ..PathState::default() };
        }
        let s = t - self.start;
        let k = PI / tau;
        let (angle, rate, accel) = if s <= tau {
            let (sn, cs) = (k * s).sin_cos();
            (r * (s - sn / k) / 2.0, r * (1.0 - cs) / 2.0, r * k / 2.0 * sn)
        } else if s <= tau + self.hold {
            (r * tau / 2.0 + r * (s - tau), r, 0.0)
        } else if s <= 2.0 * tau + self.hold {
            let u = s - tau - self.hold;
            let (sn, cs) = (k * u).sin_cos();
            (r * tau / 2.0 + r * self.hold + r * (u + sn / k) / 2.0, r * (1.0 + cs) / 2.0, -r * k / 2.0 * sn)
        } else {
            (r * (tau + self.hold), 0.0, 0.0)
        };
        let f = self.drift_full / r.abs();
        PathState { heading: k0 + angle, rate, drift: f * rate, course_rate: rate - f * accel }
    }

    /// The synthetic snapshot at `t`: level ship on the planned heading, velocity
    /// over ground = velocity through the water (no current), along the course
    /// heading − drift (the simulator's `motion.rs`), specific force
    /// `f = a + (2ω_ie + ω_en) × v − g` (the navigation equation of
    /// docs/error-model.md §3 solved for f). Position: the decision point (over 6 h
    /// at 10 m/s the latitude changes by < 2°, which moves Ω sinφ by < 3 %; docs/advisor.md).
    #[must_use]
    pub fn snapshot(&self, t: f64) -> NavSnapshot {
        self.snapshot_yawed(t, 0.0)
    }

    /// [`PlannedMotion::snapshot`] with the bow turned by `yaw` \[rad\] from the planned
    /// heading and the velocity unchanged: the ship's yaw oscillation about its course
    /// through the water (the simulator's harmonic yaw, `motion.rs`).
    #[must_use]
    pub fn snapshot_yawed(&self, t: f64, yaw: f64) -> NavSnapshot {
        let p = self.at(t);
        let nav = &self.nav;
        let c_o_n = Attitude { heading: p.heading + yaw, pitch: 0.0, roll: 0.0 }.c_o_n();
        let chi = p.heading - p.drift;
        let (s, c) = chi.sin_cos();
        let v_n = Vector3::new(nav.speed_mps * s, nav.speed_mps * c, 0.0);
        let a_n = Vector3::new(nav.speed_mps * p.course_rate * c, -nav.speed_mps * p.course_rate * s, 0.0);
        let w_ie = earth::earth_rate_n(nav.lat);
        let w_en = earth::transport_rate_n(nav.lat, nav.h, &v_n);
        let f_n = a_n + (2.0 * w_ie + w_en).cross(&v_n) - earth::gravity_n(nav.lat, nav.h);
        let c_b_n = c_o_n * self.c_b_o;
        let w_nb_n = Vector3::new(0.0, 0.0, -p.rate);
        NavSnapshot {
            t,
            lat: nav.lat,
            lon: nav.lon,
            h: nav.h,
            v_n,
            c_b_n,
            f_n,
            w_ib_b: c_b_n.transpose() * (w_ie + w_en + w_nb_n),
        }
    }
}
