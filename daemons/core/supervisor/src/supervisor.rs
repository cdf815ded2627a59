//! Detector and schedule wired together, for a caller that runs the detector at the
//! IMU rate and asks for a plan at the filter rate.

use nalgebra::{Matrix3, Vector3};
use shared_types::conventions::Attitude;

use crate::config::SupervisorConfig;
use crate::detector::{TurnDetector, TurnEvent};
use crate::error::{ConfigError, InputError};
use crate::heading_rate::heading_rate;
use crate::schedule::{Plan, Schedule, ScheduleEvent};

/// A [`TurnDetector`] feeding a [`Schedule`]: turn events collected between plans are
/// handed to the schedule at the next [`Supervisor::plan`].
#[derive(Debug, Clone)]
pub struct Supervisor {
    detector: TurnDetector,
    schedule: Schedule,
    pending: Vec<TurnEvent>,
}

impl Supervisor {
    /// From a validated configuration.
    pub fn new(config: &SupervisorConfig) -> Result<Self, ConfigError> {
        Ok(Self {
            detector: TurnDetector::new(config.maneuver)?,
            schedule: Schedule::new(config.schedule, config.estimation)?,
            pending: Vec::new(),
        })
    }

    /// One IMU step: K̇ from the gyro rate (method.md eq. 1, [`heading_rate()`]) into the
    /// detector. Returns the turn event, if any (it is also queued for the schedule).
    pub fn imu_step(
        &mut self,
        t: f64,
        w_ib_b: &Vector3<f64>,
        c_b_o: &Matrix3<f64>,
        attitude: &Attitude,
        w_in_n: &Vector3<f64>,
    ) -> Result<Option<TurnEvent>, InputError> {
        self.heading_rate_step(t, heading_rate(w_ib_b, c_b_o, attitude, w_in_n))
    }

    /// One detector step with a K̇ (rad/s) the caller already has.
    pub fn heading_rate_step(&mut self, t: f64, k_dot: f64) -> Result<Option<TurnEvent>, InputError> {
        let event = self.detector.update(t, k_dot)?;
        if let Some(e) = event {
            self.pending.push(e);
        }
        Ok(event)
    }

    /// The plan for the filter step at `t`.
    pub fn plan(&mut self, t: f64, gnss_available: bool) -> Result<Plan, InputError> {
        let plan = self.schedule.update(t, gnss_available, &self.pending)?;
        self.pending.clear();
        Ok(plan)
    }

    /// Take the schedule's events produced so far.
    pub fn drain_events(&mut self) -> std::vec::Drain<'_, ScheduleEvent> {
        self.schedule.drain_events()
    }

    /// The detector (turn flag, smoothed rate).
    #[must_use]
    pub fn detector(&self) -> &TurnDetector {
        &self.detector
    }

    /// The schedule (policy, last plan).
    #[must_use]
    pub fn schedule(&self) -> &Schedule {
        &self.schedule
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;
    use crate::schedule::Mask;
    use shared_types::units::DEG_PER_S;

    #[test]
    fn events_reach_the_schedule_at_the_next_plan() {
        // A 0.5 °/s step at 1200 s crosses 0.05 °/s when the Erlang CDF P(5, x) = 0.1,
        // x = 2.4326 (36.49 s), is detected min_turn_duration = 1 s later, and the plan at
        // the next whole second (≤ 1 s later, + half a 10 Hz sample for the FOH step)
        // opens the window.
        let mut s = Supervisor::new(&SupervisorConfig::default()).unwrap();
        let mut opened_at = None;
        for i in 0..=(1400 * 10) {
            let t = f64::from(i) / 10.0;
            let k_dot = if t >= 1200.0 { 0.5 * DEG_PER_S } else { 0.0 };
            s.heading_rate_step(t, k_dot).unwrap();
            if i % 10 == 0 {
                let p = s.plan(t, t < 1080.0).unwrap();
                if p.mask == Mask::LOG_ESTIMATION && opened_at.is_none() {
                    opened_at = Some(t);
                }
            }
        }
        let t = opened_at.unwrap();
        let detected = 1200.0 + 2.4326 * 15.0 + 1.0;
        assert!(t >= detected && t <= detected + 1.06, "opened at {t}, detection expected at {detected}");
        assert!(s.detector().is_turning());
    }
}
