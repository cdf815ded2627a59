//! A ship for the tests: the paper's simulation case (method.md "Simulation case"):
//! 10 m/s, initial heading 30°, harmonic yaw/pitch/roll 1°/15 s, 2°/12 s, 6°/6 s, and
//! an optional turn whose rate is a trapezoid (ramp in, hold, ramp out). The gyro
//! output is built from the analytic Euler-angle motion, the Earth and transport rate,
//! a tilted mounting and the paper's constant drifts; the detector's input K̇ is then
//! computed from it with `supervisor::heading_rate`, as the daemon will.

#![allow(clippy::unwrap_used)] // tests: a panic is the failure report
#![allow(dead_code)]

use nalgebra::Vector3;
use shared_types::conventions::{Attitude, Mounting};
use shared_types::earth::{earth_rate_n, transport_rate_n};
use shared_types::units::{DEG, DEG_PER_HOUR};
use std::f64::consts::TAU;

/// A trapezoidal turn-rate profile.
#[derive(Debug, Clone, Copy)]
pub struct Turn {
    /// Start of the ramp-in (s).
    pub start_s: f64,
    /// Plateau rate (rad/s, > 0 to starboard).
    pub rate: f64,
    /// Ramp-in and ramp-out time (s).
    pub ramp_s: f64,
    /// From the start of the ramp-in to the end of the ramp-out (s).
    pub duration_s: f64,
}

impl Turn {
    /// A turn of `change_deg` at `rate_dps` with `ramp_s` ramps, starting at `start_s`.
    pub fn of(start_s: f64, change_deg: f64, rate_dps: f64, ramp_s: f64) -> Self {
        Self { start_s, rate: rate_dps * DEG, ramp_s, duration_s: change_deg / rate_dps.abs() + ramp_s }
    }
    fn ramp_down_start(&self) -> f64 {
        self.start_s + self.duration_s - self.ramp_s
    }
    /// Rate at t.
    pub fn rate_at(&self, t: f64) -> f64 {
        let c = |tau: f64| (tau / self.ramp_s).clamp(0.0, 1.0);
        self.rate * (c(t - self.start_s) - c(t - self.ramp_down_start()))
    }
    /// Heading change since the start, at t (integral of `rate_at`).
    pub fn heading_at(&self, t: f64) -> f64 {
        let f = |tau: f64| {
            if tau <= 0.0 {
                0.0
            } else if tau < self.ramp_s {
                tau * tau / (2.0 * self.ramp_s)
            } else {
                tau - self.ramp_s / 2.0
            }
        };
        self.rate * (f(t - self.start_s) - f(t - self.ramp_down_start()))
    }
    /// End of the ramp-out.
    pub fn end_s(&self) -> f64 {
        self.start_s + self.duration_s
    }
}

/// The simulated ship.
#[derive(Debug, Clone)]
pub struct Ship {
    pub heading0: f64,
    pub speed: f64,
    pub lat: f64,
    /// (amplitude rad, period s) of yaw, pitch, roll.
    pub yaw: (f64, f64),
    pub pitch: (f64, f64),
    pub roll: (f64, f64),
    pub turns: Vec<Turn>,
    pub mounting: Mounting,
    pub drift_b: Vector3<f64>,
}

impl Ship {
    /// The paper's case, no turn.
    pub fn paper() -> Self {
        Self {
            heading0: 30.0 * DEG,
            speed: 10.0,
            lat: 60.0 * DEG,
            yaw: (1.0 * DEG, 15.0),
            pitch: (2.0 * DEG, 12.0),
            roll: (6.0 * DEG, 6.0),
            turns: Vec::new(),
            mounting: Mounting::from_angles(0.5 * DEG, -0.3 * DEG, 0.2 * DEG),
            drift_b: Vector3::new(0.02, 0.01, -0.03) * DEG_PER_HOUR,
        }
    }

    fn harmonic(ap: (f64, f64), phase: f64, t: f64) -> (f64, f64) {
        let w = TAU / ap.1;
        (ap.0 * (w * t + phase).sin(), ap.0 * w * (w * t + phase).cos())
    }

    /// Attitude and Euler rates [K̇, ψ̇, θ̇] at t.
    pub fn motion(&self, t: f64) -> (Attitude, [f64; 3]) {
        let (yk, yk_dot) = Self::harmonic(self.yaw, 0.0, t);
        let (p, p_dot) = Self::harmonic(self.pitch, 0.7, t);
        let (r, r_dot) = Self::harmonic(self.roll, 1.9, t);
        let k = self.heading0 + yk + self.turns.iter().map(|tr| tr.heading_at(t)).sum::<f64>();
        let k_dot = yk_dot + self.turns.iter().map(|tr| tr.rate_at(t)).sum::<f64>();
        (Attitude { heading: k, pitch: p, roll: r }, [k_dot, p_dot, r_dot])
    }

    /// True heading rate at t.
    pub fn true_heading_rate(&self, t: f64) -> f64 {
        self.motion(t).1[0]
    }

    /// Navigation-frame rate w_in_n at t.
    pub fn w_in_n(&self, a: &Attitude) -> Vector3<f64> {
        let v_n = Vector3::new(a.heading.sin(), a.heading.cos(), 0.0) * self.speed;
        earth_rate_n(self.lat) + transport_rate_n(self.lat, 0.0, &v_n)
    }

    /// Gyro output w_ib_b (with drift) at t, and the attitude.
    pub fn gyro(&self, t: f64) -> (Vector3<f64>, Attitude) {
        let (a, [k_dot, p_dot, r_dot]) = self.motion(t);
        let (st, ct) = a.roll.sin_cos();
        let (sp, cp) = a.pitch.sin_cos();
        // Inverse of Attitude::euler_rates (shared_types::conventions doc).
        let w_no_o =
            Vector3::new(k_dot * st * cp + p_dot * ct, -k_dot * sp + r_dot, -k_dot * ct * cp + p_dot * st);
        let w_io_o = w_no_o + a.c_o_n().transpose() * self.w_in_n(&a);
        (self.mounting.c_b_o.transpose() * w_io_o + self.drift_b, a)
    }

    /// What the daemon feeds the detector: K̇ from the gyro with `heading_rate`.
    pub fn measured_heading_rate(&self, t: f64) -> f64 {
        let (w, a) = self.gyro(t);
        supervisor::heading_rate(&w, &self.mounting.c_b_o, &a, &self.w_in_n(&a))
    }
}

/// Direct Erlang CDF P(n, x) (independent of the crate).
pub fn erlang(n: usize, x: f64) -> f64 {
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

/// Continuous response of the (n, T) cascade to `u` at time t: ∫ P(n,(t−τ)/T) u'(τ) dτ
/// for u piecewise linear — here by Simpson quadrature of the step response against
/// the turn's rate derivative over the ramp-in (valid until the ramp-out starts).
pub fn ramp_in_response(turn: &Turn, n: usize, t_c: f64, t: f64) -> f64 {
    let m = 2000;
    let hq = turn.ramp_s / m as f64;
    let f = |tau: f64| erlang(n, (t - tau) / t_c);
    let t0 = turn.start_s;
    let mut s = f(t0) + f(t0 + turn.ramp_s);
    for i in 1..m {
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(t0 + i as f64 * hq);
    }
    turn.rate / turn.ramp_s * s * hq / 3.0
}

/// Time at which `ramp_in_response` first reaches `level` (bisection).
pub fn ramp_in_crossing(turn: &Turn, n: usize, t_c: f64, level: f64) -> f64 {
    let (mut lo, mut hi) = (turn.start_s, turn.ramp_down_start().max(turn.start_s + turn.ramp_s));
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if ramp_in_response(turn, n, t_c, mid).abs() < level {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}
