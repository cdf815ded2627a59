//! The moored mode (docs/alignment.md, "Moored"): after a quay alignment the
//! navigation starts with the ship at its berth. At every filter epoch the
//! estimator applies a zero-velocity update and a position hold at the aligned
//! position (`estimator::moored`, σ of `[moored]`), besides GNSS when present, so
//! that position, velocity and attitude stay bounded for as long as the ship lies
//! there — the fine alignment, continued.
//!
//! The mode ends by itself, once, when the ship is under way:
//! * GNSS speed over ground ≥ `departure_speed_mps` for `departure_count` fixes in
//!   a row;
//! * the log's speed through the water ≥ `departure_speed_mps` for
//!   `departure_count` samples in a row (a berth in a river current reads the
//!   current: raise the threshold there);
//! * the specific force: the horizontal velocity change `∫ f_n,EN dt` over the last
//!   `departure_window_s` (at rest `f_n` is vertical, so this is the ship's own
//!   velocity change; a tilt error of 0.01° adds 0.1 m/s in 60 s) reaches
//!   `departure_speed_mps`;
//! * the zero-velocity update rejected by its χ² gate `departure_count` times in a
//!   row (the ship moves faster than a moored ship can).
//!
//! Then an event `moored_end` names the reason and the aiding falls back to GNSS,
//! the log or free inertial as usual.

use std::collections::VecDeque;

use estimator::UpdateOutcome;
use estimator::moored::{MooredMeasurement, MooredNoise};
use nalgebra::Vector2;
use shared_types::messages::{FilterEpoch, GnssFix, LogSpeed};

use crate::config::MooredConfig;
use crate::outputs::{Event, NisSum};

/// Why the moored mode ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Departure {
    /// GNSS speed over ground \[m/s\].
    Gnss(f64),
    /// The log's speed through the water \[m/s\].
    Log(f64),
    /// The horizontal velocity change over the window from the specific force \[m/s\].
    SpecificForce(f64),
    /// Zero-velocity updates rejected in a row.
    ZeroVelocityRejected(u32),
}

/// The moored mode's state.
#[derive(Debug, Clone)]
pub struct MooredHold {
    cfg: MooredConfig,
    noise: MooredNoise,
    /// The berth: latitude, longitude \[rad\], height \[m\].
    berth: (f64, f64, f64),
    active: bool,
    /// `(t, ∫ f_n,EN dt over the epoch)` of the epochs in the window.
    window: VecDeque<(f64, Vector2<f64>)>,
    sum: Vector2<f64>,
    gnss_fast: u32,
    log_fast: u32,
    zupt_rejected: u32,
    /// NIS sums: zero velocity, position hold.
    nis: [NisSum; 2],
    rejected: [u64; 2],
}

impl MooredHold {
    /// Moored at `berth` (lat, lon \[rad\], h \[m\]).
    #[must_use]
    pub fn new(cfg: MooredConfig, berth: (f64, f64, f64)) -> Self {
        Self {
            cfg,
            noise: cfg.noise(),
            berth,
            active: true,
            window: VecDeque::new(),
            sum: Vector2::zeros(),
            gnss_fast: 0,
            log_fast: 0,
            zupt_rejected: 0,
            nis: [NisSum::default(); 2],
            rejected: [0; 2],
        }
    }

    /// Still moored.
    #[must_use]
    pub fn active(&self) -> bool {
        self.active
    }

    /// The σ of the updates.
    #[must_use]
    pub fn noise(&self) -> &MooredNoise {
        &self.noise
    }

    /// NIS sums of the zero-velocity and the position-hold updates.
    #[must_use]
    pub fn nis(&self) -> [NisSum; 2] {
        self.nis
    }

    /// Updates the χ² gate rejected: zero velocity, position hold.
    #[must_use]
    pub fn rejected(&self) -> [u64; 2] {
        self.rejected
    }

    /// The departure tests on the epoch's data, before its updates; the
    /// `moored_end` event when the ship is under way.
    pub fn check(
        &mut self,
        req: &FilterEpoch,
        gnss: Option<&GnssFix>,
        log: Option<&LogSpeed>,
    ) -> Option<Event> {
        if !self.active {
            return None;
        }
        let t = req.t_s;
        let c = &self.cfg;
        let mut why = None;
        if let Some(g) = gnss {
            let sog = g.v_n[0].hypot(g.v_n[1]);
            self.gnss_fast = if sog >= c.departure_speed_mps { self.gnss_fast + 1 } else { 0 };
            if self.gnss_fast >= c.departure_count {
                why = Some(Departure::Gnss(sog));
            }
        }
        if let Some(l) = log {
            let v = if l.v_trans.is_finite() { l.v_long.hypot(l.v_trans) } else { l.v_long.abs() };
            self.log_fast = if v >= c.departure_speed_mps { self.log_fast + 1 } else { 0 };
            if why.is_none() && self.log_fast >= c.departure_count {
                why = Some(Departure::Log(v));
            }
        }
        let dv = Vector2::new(req.f_n_mean[0], req.f_n_mean[1]) * req.dt_s;
        if dv.iter().all(|v| v.is_finite()) {
            self.window.push_back((t, dv));
            self.sum += dv;
        }
        while self.window.front().is_some_and(|(tw, _)| t - tw >= c.departure_window_s) {
            let (_, old) = self.window.pop_front().expect("front exists");
            self.sum -= old;
        }
        let dv_window = self.sum.norm();
        if why.is_none() && dv_window >= c.departure_speed_mps {
            why = Some(Departure::SpecificForce(dv_window));
        }
        if why.is_none() && self.zupt_rejected >= c.departure_count {
            why = Some(Departure::ZeroVelocityRejected(self.zupt_rejected));
        }
        let why = why?;
        self.active = false;
        let detail = match why {
            Departure::Gnss(v) => format!("gnss speed_over_ground_mps={v:.2}"),
            Departure::Log(v) => format!("log speed_mps={v:.2}"),
            Departure::SpecificForce(v) => {
                format!("specific_force dv_mps={v:.2} window_s={:.0}", c.departure_window_s)
            }
            Departure::ZeroVelocityRejected(n) => format!("zero_velocity rejected_in_a_row={n}"),
        };
        Some(Event { t_s: t, kind: "moored_end", detail })
    }

    /// The updates of a moored epoch.
    #[must_use]
    pub fn measurements(&self) -> [MooredMeasurement; 2] {
        let (lat, lon, h) = self.berth;
        [MooredMeasurement::ZeroVelocity, MooredMeasurement::PositionHold { lat, lon, h }]
    }

    /// Count an update's outcome (`k`: 0 zero velocity, 1 position hold).
    pub fn note(&mut self, k: usize, outcome: &UpdateOutcome, dof: usize) {
        if let UpdateOutcome::Accepted { nis, .. } | UpdateOutcome::Rejected { nis, .. } = *outcome {
            let n = &mut self.nis[k];
            n.sum += nis;
            n.count += 1;
            n.dof_sum += dof as u64;
        }
        let rejected = matches!(outcome, UpdateOutcome::Rejected { .. });
        self.rejected[k] += u64::from(rejected);
        if k == 0 {
            self.zupt_rejected = if rejected { self.zupt_rejected + 1 } else { 0 };
        }
    }
}

/// Name of a moored update for events (`k` as [`MooredHold::note`]).
#[must_use]
pub fn moored_kind_name(k: usize) -> &'static str {
    if k == 0 { "zero_velocity" } else { "position_hold" }
}

#[cfg(test)]
mod tests {
    use super::*;
    use shared_types::messages::Header;

    fn epoch(t: f64, f_e: f64) -> FilterEpoch {
        FilterEpoch { t_s: t, dt_s: 1.0, f_n_mean: [f_e, 0.0, 9.8], ..FilterEpoch::default() }
    }

    fn fix(v_e: f64) -> GnssFix {
        GnssFix { header: Header::default(), v_n: [v_e, 0.0, 0.0], ..GnssFix::default() }
    }

    #[test]
    fn a_ship_at_rest_stays_moored_and_gnss_way_ends_it_after_the_count() {
        let mut m = MooredHold::new(MooredConfig::default(), (0.6, 1.9, 380.0));
        for k in 0..600 {
            // Sway: ±0.01 m/s² alternating each second, no net velocity change.
            let f = if k % 2 == 0 { 0.01 } else { -0.01 };
            assert!(m.check(&epoch(f64::from(k), f), Some(&fix(0.1)), None).is_none(), "{k}");
        }
        assert!(m.check(&epoch(600.0, 0.0), Some(&fix(0.6)), None).is_none());
        assert!(m.check(&epoch(601.0, 0.0), Some(&fix(0.7)), None).is_none());
        let ev = m.check(&epoch(602.0, 0.0), Some(&fix(0.8)), None).expect("third fast fix");
        assert_eq!((ev.kind, ev.t_s), ("moored_end", 602.0));
        assert!(ev.detail.contains("gnss speed_over_ground_mps=0.80"), "{}", ev.detail);
        assert!(!m.active() && m.check(&epoch(603.0, 0.0), None, None).is_none(), "ends once");
    }

    #[test]
    fn a_steady_push_ends_it_when_the_velocity_change_reaches_the_threshold() {
        // Expected: 0.02 m/s² from t = 1 s; ∫ f dt = 0.02 k ≥ 0.5 m/s at k = 25.
        let mut m = MooredHold::new(MooredConfig::default(), (0.6, 1.9, 380.0));
        let mut ended = None;
        for k in 1..=60 {
            if let Some(ev) = m.check(&epoch(f64::from(k), 0.02), None, None) {
                ended = Some(ev);
                break;
            }
        }
        let ev = ended.expect("ended");
        assert!((ev.t_s - 25.0).abs() < 1e-9, "{}", ev.t_s);
        assert!(ev.detail.starts_with("specific_force dv_mps=0.50"), "{}", ev.detail);
    }
}
