//! The estimation schedule ("freezing", method.md "Estimation schedule"): which
//! sensor-error states the Kalman filter may correct at each step.
//!
//! # Rules
//!
//! * **Observation mode** while GNSS is usable (present, and trusted by the
//!   caller's integrity monitor) and `t < observation_until_s` (default 0.3 h, the
//!   paper's trial; the navigator's automatic mode sets it to infinity): every drift and bias is estimated, including the azimuth drift
//!   dw_zb — the only time it is (method.md: "estimate it in observation mode only").
//! * **Autonomous mode** (log) otherwise. The drift/bias states are FROZEN (zero gain,
//!   covariance still propagated — the estimator's job) except inside a window: from
//!   the detected start of a turn to `window_after_turn_s` (default 3 h) after its
//!   estimated end. A turn detected while a window is open extends it (open-ended
//!   until that turn ends, then its own end + 3 h). The window end uses the
//!   detector's estimate of the true end (method.md: "for 3 h after the turn ends");
//!   it precedes the end's detection by the cascade delay (≈ 1.5–2.5 min, ≪ 3 h).
//! * Inside a window: gyro drifts x, y and accelerometer biases x, y **and z**
//!   (IMU axes, IMU z near the deck normal) are estimated; the azimuth drift z is not
//!   (non-orthogonality and the azimuth gyro's scale factor corrupt it, method.md).
//!   The vertical bias da_zb is estimated with the horizontal ones and frozen with
//!   them: none of the reasons to exclude dw_zb applies to it (it is observed through
//!   the height measurement eq. 4, not the log, so the current's model error does not
//!   alias into it), and freezing it outside windows follows the paper's rule that
//!   "the drift and bias estimates are frozen" on straight legs.
//! * **Current** (V_TE, V_TN) is always estimated: it is the log's error, so it must
//!   track whenever the log is used, and in observation mode GNSS-minus-log makes it
//!   observable, which hands the autonomous phase a good starting current (when the
//!   log is not used in observation mode its gain is zero anyway).
//! * Turns are tracked in observation mode too: a turn shortly before the switch to
//!   the log keeps its window after the switch.
//! * With `freeze = false` ([`Policy::NeverFreeze`]) the window mask applies all
//!   through autonomous mode; with `maneuver_estimation = false`
//!   ([`Policy::AlwaysFrozen`]) no window ever opens. Windows are tracked only under
//!   [`Policy::Maneuver`].

use serde::{Deserialize, Serialize};

use crate::detector::TurnEvent;
use crate::error::{ConfigError, InputError};
use crate::schedule_config::{EstimationConfig, Policy, ScheduleConfig};

/// Navigation mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Mode {
    /// GNSS velocity/position measurements.
    Observation,
    /// Relative log (and height) measurements only.
    Autonomous,
}

/// Which sensor-error states the filter may correct. Indices are IMU axes x, y, z.
/// Same field names as the estimator's `EstimationMask`, so the conversion is a
/// field-by-field copy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Mask {
    /// dw_xb, dw_yb, dw_zb.
    pub gyro_drift: [bool; 3],
    /// da_xb, da_yb, da_zb.
    pub accel_bias: [bool; 3],
    /// V_TE, V_TN (sea current).
    pub current: bool,
}

impl Mask {
    /// Observation mode: everything estimated.
    pub const OBSERVATION: Self = Self { gyro_drift: [true; 3], accel_bias: [true; 3], current: true };
    /// Log mode, inside a window (or never-freeze): no azimuth drift.
    pub const LOG_ESTIMATION: Self =
        Self { gyro_drift: [true, true, false], accel_bias: [true; 3], current: true };
    /// Log mode, frozen: only the current.
    pub const FROZEN: Self = Self { gyro_drift: [false; 3], accel_bias: [false; 3], current: true };

    /// True when no drift or bias may be corrected.
    #[must_use]
    pub fn sensor_errors_frozen(&self) -> bool {
        !self.gyro_drift.iter().chain(self.accel_bias.iter()).any(|&b| b)
    }
}

/// The schedule's answer for one step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// Which measurements to use.
    pub mode: Mode,
    /// Which sensor-error states may be corrected.
    pub mask: Mask,
    /// Is a maneuver estimation window open?
    pub window_open: bool,
    /// When it will close (s); None while closed or while the turn is still going on.
    pub window_end_s: Option<f64>,
}

/// Why the mode changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ModeChangeReason {
    /// `t` reached `observation_until_s`.
    ObservationPeriodOver,
    /// GNSS became unavailable during the observation period.
    GnssLost,
    /// GNSS came back during the observation period.
    GnssRegained,
    /// GNSS is present but the integrity monitor declared it untrusted (a jump, a
    /// windowed innovation test, stale fixes).
    GnssUntrusted,
}

/// What the caller knows about GNSS at a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum GnssStatus {
    /// Fixes are arriving and are trusted.
    Usable,
    /// No fix within the timeout.
    Lost,
    /// Fixes arrive but the integrity monitor does not trust them.
    Untrusted,
}

/// What happened, for the log. Times in seconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum ScheduleEvent {
    /// First step: the initial plan.
    Started {
        /// Time.
        t: f64,
        /// Initial mode.
        mode: Mode,
        /// Initial mask.
        mask: Mask,
    },
    /// Observation ↔ autonomous.
    ModeChanged {
        /// Time.
        t: f64,
        /// Old mode.
        from: Mode,
        /// New mode.
        to: Mode,
        /// Why.
        reason: ModeChangeReason,
    },
    /// A turn opened a window.
    WindowOpened {
        /// Time (the turn's detection).
        t: f64,
        /// Estimated true start of the turn.
        turn_start: f64,
    },
    /// A turn was detected while a window was open; it stays open until this turn's end + window.
    WindowExtended {
        /// Time (the turn's detection).
        t: f64,
        /// Estimated true start of the new turn.
        turn_start: f64,
    },
    /// A turn ended; the window now has an end.
    WindowEndSet {
        /// Time (the end's detection).
        t: f64,
        /// Estimated true end of the turn.
        turn_end: f64,
        /// `turn_end + window_after_turn_s`.
        window_end: f64,
    },
    /// The window closed.
    WindowClosed {
        /// Time (first step at or after the window end).
        t: f64,
    },
    /// The drift/bias states became frozen.
    Frozen {
        /// Time.
        t: f64,
    },
    /// The drift/bias states are estimated again.
    Unfrozen {
        /// Time.
        t: f64,
    },
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Window {
    Closed,
    /// Open; `end` is None while a turn is in progress.
    Open {
        end: Option<f64>,
    },
}

/// The schedule state machine. Call [`Schedule::update`] at every filter step (any rate).
#[derive(Debug, Clone)]
pub struct Schedule {
    schedule: ScheduleConfig,
    estimation: EstimationConfig,
    policy: Policy,
    window: Window,
    last: Option<(f64, Plan)>,
    events: Vec<ScheduleEvent>,
    /// Time `observation_until_s` counts from ([`Schedule::set_origin`]).
    origin: f64,
}

impl Schedule {
    /// A schedule that has not seen any step yet.
    pub fn new(schedule: ScheduleConfig, estimation: EstimationConfig) -> Result<Self, ConfigError> {
        schedule.validate()?;
        estimation.validate()?;
        Ok(Self {
            schedule,
            estimation,
            policy: estimation.policy(),
            window: Window::Closed,
            last: None,
            events: Vec::new(),
            origin: 0.0,
        })
    }

    /// Where `observation_until_s` counts from: the navigation start (the
    /// estimator sets it at its first epoch). Recording times have an arbitrary
    /// origin (docs/formats.md) — a receiver's time of day, or the end of an
    /// alignment — so "the first 0.3 h after start" (method.md) cannot be an
    /// absolute time. Without a call the origin is t = 0.
    pub fn set_origin(&mut self, t0: f64) {
        self.origin = t0;
    }

    /// The resolved autonomous-mode policy.
    #[must_use]
    pub fn policy(&self) -> Policy {
        self.policy
    }

    /// One step at time `t` (s, non-decreasing), with GNSS availability and the turn
    /// events the detector produced since the previous call (in order).
    pub fn update(&mut self, t: f64, gnss_available: bool, turns: &[TurnEvent]) -> Result<Plan, InputError> {
        let gnss = if gnss_available { GnssStatus::Usable } else { GnssStatus::Lost };
        self.update_with(t, gnss, turns)
    }

    /// [`Schedule::update`] with the reason GNSS is not usable, so that a mode
    /// change says whether GNSS was lost or declared untrusted.
    pub fn update_with(&mut self, t: f64, gnss: GnssStatus, turns: &[TurnEvent]) -> Result<Plan, InputError> {
        let gnss_available = gnss == GnssStatus::Usable;
        if !t.is_finite() {
            return Err(InputError::NonFinite { what: "t", value: t, t });
        }
        if let Some((tp, _)) = self.last
            && t < tp
        {
            return Err(InputError::TimeNotIncreasing { t, previous: tp });
        }
        let observation_end = self.origin + self.schedule.observation_until_s;
        let mode = if gnss_available && t < observation_end { Mode::Observation } else { Mode::Autonomous };
        if let Some((_, prev)) = self.last
            && prev.mode != mode
        {
            let reason = match (prev.mode, gnss) {
                (Mode::Observation, _) if t >= observation_end => ModeChangeReason::ObservationPeriodOver,
                (Mode::Observation, GnssStatus::Untrusted) => ModeChangeReason::GnssUntrusted,
                (Mode::Observation, _) => ModeChangeReason::GnssLost,
                (Mode::Autonomous, _) => ModeChangeReason::GnssRegained,
            };
            self.events.push(ScheduleEvent::ModeChanged { t, from: prev.mode, to: mode, reason });
        }
        if self.policy == Policy::Maneuver {
            for turn in turns {
                self.apply_turn(turn);
            }
            if let Window::Open { end: Some(end) } = self.window
                && t >= end
            {
                self.window = Window::Closed;
                self.events.push(ScheduleEvent::WindowClosed { t });
            }
        }
        let window_open = matches!(self.window, Window::Open { .. });
        let mask = match (mode, self.policy) {
            (Mode::Observation, _) => Mask::OBSERVATION,
            (Mode::Autonomous, Policy::NeverFreeze) => Mask::LOG_ESTIMATION,
            (Mode::Autonomous, Policy::AlwaysFrozen) => Mask::FROZEN,
            (Mode::Autonomous, Policy::Maneuver) => {
                if window_open {
                    Mask::LOG_ESTIMATION
                } else {
                    Mask::FROZEN
                }
            }
        };
        let window_end_s = match self.window {
            Window::Open { end } => end,
            Window::Closed => None,
        };
        let plan = Plan { mode, mask, window_open, window_end_s };
        match self.last {
            None => self.events.push(ScheduleEvent::Started { t, mode, mask }),
            Some((_, prev)) => match (prev.mask.sensor_errors_frozen(), mask.sensor_errors_frozen()) {
                (false, true) => self.events.push(ScheduleEvent::Frozen { t }),
                (true, false) => self.events.push(ScheduleEvent::Unfrozen { t }),
                _ => {}
            },
        }
        self.last = Some((t, plan));
        Ok(plan)
    }

    fn apply_turn(&mut self, turn: &TurnEvent) {
        let detected = match *turn {
            TurnEvent::Started { detected_s, .. } | TurnEvent::Ended { detected_s, .. } => detected_s,
        };
        // Several events in one call: a window that ran out before this turn closes first.
        if let Window::Open { end: Some(end) } = self.window
            && detected >= end
        {
            self.window = Window::Closed;
            self.events.push(ScheduleEvent::WindowClosed { t: detected });
        }
        match *turn {
            TurnEvent::Started { detected_s, start_estimate_s, .. } => {
                self.events.push(match self.window {
                    Window::Closed => {
                        ScheduleEvent::WindowOpened { t: detected_s, turn_start: start_estimate_s }
                    }
                    Window::Open { .. } => {
                        ScheduleEvent::WindowExtended { t: detected_s, turn_start: start_estimate_s }
                    }
                });
                self.window = Window::Open { end: None };
            }
            TurnEvent::Ended { detected_s, end_estimate_s, .. } => {
                // An end without a start (the detector was fed before the schedule
                // existed) still opens the window for its remainder.
                let window_end = end_estimate_s + self.estimation.window_after_turn_s;
                if self.window == Window::Closed {
                    self.events
                        .push(ScheduleEvent::WindowOpened { t: detected_s, turn_start: end_estimate_s });
                }
                self.window = Window::Open { end: Some(window_end) };
                self.events.push(ScheduleEvent::WindowEndSet {
                    t: detected_s,
                    turn_end: end_estimate_s,
                    window_end,
                });
            }
        }
    }

    /// Take the events produced so far (the caller logs them).
    pub fn drain_events(&mut self) -> std::vec::Drain<'_, ScheduleEvent> {
        self.events.drain(..)
    }

    /// The last plan, if any step was seen.
    #[must_use]
    pub fn plan(&self) -> Option<Plan> {
        self.last.map(|(_, p)| p)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;
    use crate::detector::TurnDirection;

    fn started(t: f64, start: f64) -> TurnEvent {
        TurnEvent::Started {
            detected_s: t,
            crossing_s: t - 1.0,
            start_estimate_s: start,
            direction: TurnDirection::Port,
        }
    }
    fn ended(t: f64, end: f64) -> TurnEvent {
        TurnEvent::Ended {
            detected_s: t,
            crossing_s: t - 5.0,
            end_estimate_s: end,
            start_estimate_s: 0.0,
            direction: TurnDirection::Port,
            peak_smoothed_rate: 0.01,
        }
    }
    fn schedule(estimation: EstimationConfig) -> Schedule {
        Schedule::new(ScheduleConfig::default(), estimation).unwrap()
    }

    #[test]
    fn without_end_of_observation_mode_follows_gnss_with_reasons() {
        // The navigator's automatic mode: observation_until_s = ∞.
        let cfg = ScheduleConfig { observation_until_s: f64::INFINITY };
        let mut s = Schedule::new(cfg, EstimationConfig::default()).unwrap();
        assert_eq!(s.update_with(0.0, GnssStatus::Usable, &[]).unwrap().mode, Mode::Observation);
        // Past the trial's 1080 s GNSS still means observation mode.
        assert_eq!(s.update_with(5000.0, GnssStatus::Usable, &[]).unwrap().mode, Mode::Observation);
        assert_eq!(s.update_with(5001.0, GnssStatus::Untrusted, &[]).unwrap().mode, Mode::Autonomous);
        assert_eq!(s.update_with(5100.0, GnssStatus::Usable, &[]).unwrap().mask, Mask::OBSERVATION);
        assert_eq!(s.update_with(5200.0, GnssStatus::Lost, &[]).unwrap().mask, Mask::FROZEN);
        let reasons: Vec<_> = s
            .drain_events()
            .filter_map(
                |e| if let ScheduleEvent::ModeChanged { reason, .. } = e { Some(reason) } else { None },
            )
            .collect();
        use ModeChangeReason::*;
        assert_eq!(reasons, [GnssUntrusted, GnssRegained, GnssLost]);
    }

    #[test]
    fn masks_are_what_the_method_says() {
        // method.md: all in observation; log mode: horizontal drifts + biases, never dw_zb.
        assert!(Mask::OBSERVATION.gyro_drift[2]);
        assert_eq!(Mask::LOG_ESTIMATION.gyro_drift, [true, true, false]);
        assert!(Mask::FROZEN.sensor_errors_frozen() && Mask::FROZEN.current);
        assert!(!Mask::LOG_ESTIMATION.sensor_errors_frozen());
    }

    #[test]
    fn second_turn_extends_the_window() {
        let mut s = schedule(EstimationConfig::default());
        s.update(0.0, true, &[]).unwrap();
        s.update(2000.0, false, &[started(2000.0, 1970.0)]).unwrap();
        let p = s.update(2200.0, false, &[ended(2200.0, 2100.0)]).unwrap();
        assert_eq!(p.window_end_s, Some(2100.0 + 10800.0));
        // A second turn 2 h later: open-ended, then its own end + 3 h.
        let p = s.update(9400.0, false, &[started(9400.0, 9370.0)]).unwrap();
        assert!(p.window_open && p.window_end_s.is_none());
        let p = s.update(9600.0, false, &[ended(9600.0, 9500.0)]).unwrap();
        assert_eq!(p.window_end_s, Some(9500.0 + 10800.0));
        // Still open past the first window's end, closed at the second's.
        assert_eq!(s.update(12_901.0, false, &[]).unwrap().mask, Mask::LOG_ESTIMATION);
        assert_eq!(s.update(20_299.9, false, &[]).unwrap().mask, Mask::LOG_ESTIMATION);
        let p = s.update(20_300.0, false, &[]).unwrap();
        assert!(!p.window_open && p.mask == Mask::FROZEN);
        let ev: Vec<_> = s.drain_events().collect();
        let opened = ev.iter().filter(|e| matches!(e, ScheduleEvent::WindowOpened { .. })).count();
        let extended = ev.iter().filter(|e| matches!(e, ScheduleEvent::WindowExtended { .. })).count();
        let closed: Vec<_> = ev.iter().filter(|e| matches!(e, ScheduleEvent::WindowClosed { .. })).collect();
        assert_eq!((opened, extended), (1, 1), "{ev:?}");
        assert_eq!(closed, [&ScheduleEvent::WindowClosed { t: 20_300.0 }]);
        assert_eq!(ev.last(), Some(&ScheduleEvent::Frozen { t: 20_300.0 }));
    }

    #[test]
    fn maneuver_estimation_false_keeps_frozen() {
        let cfg = EstimationConfig { maneuver_estimation: false, ..Default::default() };
        let mut s = schedule(cfg);
        assert_eq!(s.policy(), Policy::AlwaysFrozen);
        assert_eq!(s.update(0.0, true, &[]).unwrap().mask, Mask::OBSERVATION);
        for (t, turns) in
            [(1080.0, vec![]), (7230.0, vec![started(7230.0, 7200.0)]), (7500.0, vec![ended(7500.0, 7290.0)])]
        {
            let p = s.update(t, false, &turns).unwrap();
            assert_eq!(p.mask, Mask::FROZEN, "t = {t}");
            assert!(!p.window_open);
        }
    }

    #[test]
    fn never_freeze_keeps_estimating() {
        let cfg = EstimationConfig { freeze: false, ..Default::default() };
        let mut s = schedule(cfg);
        assert_eq!(s.policy(), Policy::NeverFreeze);
        s.update(0.0, true, &[]).unwrap();
        for t in [1080.0, 5000.0, 50_000.0] {
            assert_eq!(s.update(t, false, &[]).unwrap().mask, Mask::LOG_ESTIMATION, "t = {t}");
        }
        assert!(s.drain_events().all(|e| !matches!(e, ScheduleEvent::Frozen { .. })));
    }

    #[test]
    fn gnss_outage_during_observation_switches_to_log_and_back() {
        let mut s = schedule(EstimationConfig::default());
        assert_eq!(s.update(0.0, false, &[]).unwrap().mode, Mode::Autonomous);
        assert_eq!(s.update(10.0, true, &[]).unwrap().mode, Mode::Observation);
        assert_eq!(s.update(20.0, false, &[]).unwrap().mask, Mask::FROZEN);
        assert_eq!(s.update(30.0, true, &[]).unwrap().mode, Mode::Observation);
        // Past observation_until_s GNSS no longer matters.
        assert_eq!(s.update(1080.0, true, &[]).unwrap().mode, Mode::Autonomous);
        let reasons: Vec<_> = s
            .drain_events()
            .filter_map(
                |e| if let ScheduleEvent::ModeChanged { reason, .. } = e { Some(reason) } else { None },
            )
            .collect();
        use ModeChangeReason::*;
        assert_eq!(reasons, [GnssRegained, GnssLost, GnssRegained, ObservationPeriodOver]);
    }

    /// Recording times have an arbitrary origin: with the navigation starting at
    /// t0 = 43 200 s (a receiver's time of day, noon) the observation period is
    /// still 1080 s long, [t0, t0 + 1080) — expected value from method.md's
    /// "first 0.3 h after start".
    #[test]
    fn observation_period_counts_from_the_navigation_start() {
        let mut s = schedule(EstimationConfig::default());
        let t0 = 43_200.0;
        s.set_origin(t0);
        assert_eq!(s.update(t0 + 1.0, true, &[]).unwrap().mode, Mode::Observation);
        assert_eq!(s.update(t0 + 1079.0, true, &[]).unwrap().mode, Mode::Observation);
        assert_eq!(s.update(t0 + 1080.0, true, &[]).unwrap().mode, Mode::Autonomous);
        // Without an origin, t = 0 is the start (noon is long past 0.3 h).
        let mut s = schedule(EstimationConfig::default());
        assert_eq!(s.update(t0 + 1.0, true, &[]).unwrap().mode, Mode::Autonomous);
    }

    #[test]
    fn window_opened_in_observation_mode_carries_over() {
        let mut s = schedule(EstimationConfig::default());
        s.update(0.0, true, &[]).unwrap();
        s.update(600.0, true, &[started(600.0, 570.0)]).unwrap();
        s.update(900.0, true, &[ended(900.0, 700.0)]).unwrap();
        let p = s.update(1080.0, true, &[]).unwrap();
        assert_eq!(
            (p.mode, p.mask, p.window_end_s),
            (Mode::Autonomous, Mask::LOG_ESTIMATION, Some(11_500.0))
        );
    }

    #[test]
    fn bad_times_are_rejected() {
        let mut s = schedule(EstimationConfig::default());
        s.update(5.0, true, &[]).unwrap();
        s.update(5.0, true, &[]).unwrap(); // equal times are fine
        assert!(matches!(s.update(4.0, true, &[]), Err(InputError::TimeNotIncreasing { .. })));
        assert!(matches!(s.update(f64::NAN, true, &[]), Err(InputError::NonFinite { .. })));
    }
}
