//! Which sensor-error states the filter will estimate along a planned motion: the
//! supervisor's own turn detector (method.md eq. 2) and schedule (freezing, the
//! 3 h window) run on the planned heading rate at 1 Hz, so the window opens when
//! the real detector would flag the turn (≈ 30 s into a 1°/s turn, 70 s into a
//! 0.1°/s one, detector.rs) and closes 3 h after its estimated end.

use supervisor::{DetectorConfig, EstimationConfig, Mask, Schedule, ScheduleConfig, TurnDetector, TurnEvent};

use crate::error::AdvisorError;
use crate::motion::PlannedMotion;

/// The schedule state at the decision time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WindowState {
    /// Frozen (no estimation window open).
    Closed,
    /// A window is open and closes at this time \[s\].
    OpenUntil(f64),
}

/// The measurement mode the prediction assumes for the whole horizon.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Aiding {
    /// GNSS position and velocity (plus the log if `log_in_observation`); every
    /// drift and bias estimated (observation mode).
    Gnss,
    /// Relative log (and height) only: the schedule's freezing applies.
    Log,
}

/// The mask at each whole second from the decision time.
#[derive(Debug, Clone, PartialEq)]
pub struct MaskTimeline {
    t0: f64,
    masks: Vec<Mask>,
    windows: Vec<bool>,
}

impl MaskTimeline {
    /// Run the detector and the schedule over `[t0, t0 + horizon]` at 1 Hz.
    pub fn build(
        motion: &PlannedMotion,
        t0: f64,
        horizon_s: f64,
        aiding: Aiding,
        window: WindowState,
        detector: DetectorConfig,
        estimation: EstimationConfig,
    ) -> Result<Self, AdvisorError> {
        let err = |e: &dyn std::fmt::Display| AdvisorError::Schedule(e.to_string());
        let schedule_cfg =
            ScheduleConfig { observation_until_s: if aiding == Aiding::Gnss { f64::INFINITY } else { 0.0 } };
        let mut schedule = Schedule::new(schedule_cfg, estimation).map_err(|e| err(&e))?;
        let mut det = TurnDetector::new(detector).map_err(|e| err(&e))?;
        let mut pending: Vec<TurnEvent> = Vec::new();
        if let WindowState::OpenUntil(end) = window {
            // An end event without a start opens the window for its remainder
            // (schedule.rs `apply_turn`): end estimate = window end − window length.
            pending.push(TurnEvent::Ended {
                detected_s: t0,
                crossing_s: t0,
                end_estimate_s: end - estimation.window_after_turn_s,
                start_estimate_s: t0,
                direction: supervisor::TurnDirection::Starboard,
                peak_smoothed_rate: 0.0,
            });
        }
        let n = horizon_s.ceil() as usize + 1;
        let mut masks = Vec::with_capacity(n);
        let mut windows = Vec::with_capacity(n);
        for i in 0..n {
            let t = t0 + i as f64;
            if let Some(ev) = det.update(t, motion.at(t).rate).map_err(|e| err(&e))? {
                pending.push(ev);
            }
            let plan = schedule.update(t, aiding == Aiding::Gnss, &pending).map_err(|e| err(&e))?;
            pending.clear();
            masks.push(plan.mask);
            windows.push(plan.window_open);
        }
        Ok(Self { t0, masks, windows })
    }

    /// The mask in force for a filter epoch at `t` (the last whole second ≤ t).
    #[must_use]
    pub fn mask_at(&self, t: f64) -> Mask {
        self.masks[self.index(t)]
    }

    /// Whether the estimation window is open at `t`.
    #[must_use]
    pub fn window_open_at(&self, t: f64) -> bool {
        self.windows[self.index(t)]
    }

    fn index(&self, t: f64) -> usize {
        (((t - self.t0).floor().max(0.0)) as usize).min(self.masks.len() - 1)
    }

    /// Times (whole seconds after t0, absolute) at which the mask changes.
    #[must_use]
    pub fn changes(&self) -> Vec<f64> {
        self.masks
            .windows(2)
            .enumerate()
            .filter(|(_, w)| w[0] != w[1])
            .map(|(i, _)| self.t0 + (i + 1) as f64)
            .collect()
    }
}
