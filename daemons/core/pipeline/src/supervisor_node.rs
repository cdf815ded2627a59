//! The supervisor node: the turn detector (method.md "Maneuver flag", eq. 1, 2)
//! and the short sideslip lag on the heading rate of every navigation sample.

use shared_types::messages::{Header, ManeuverState, NavState, TurnEventKind, TurnSense};
use shared_types::units::{ns_to_seconds, seconds_to_ns};
use supervisor::{DetectorConfig, LagCascade, TurnDetector, TurnDirection, TurnEvent};

use crate::convert::time_s;

/// The supervisor node.
#[derive(Debug)]
pub struct SupervisorNode {
    detector: TurnDetector,
    /// A fast smoothing of the heading rate for the log's sideslip: the turn flag
    /// rises ~35 s into a 1°/s turn (five 15 s lags), but the ship slips sideways
    /// from the start; de-weighting the log on this faster signal keeps the first
    /// half minute of a turn from being fed to (or gated out of) the filter.
    sideslip: LagCascade,
    turns: u32,
    turn_start_ns: i64,
    turn_end_ns: i64,
    sense: TurnSense,
    sequence: u64,
}

/// Why a navigation sample could not be used.
#[derive(Debug, thiserror::Error)]
#[error("turn detector: {0}")]
pub struct SupervisorError(String);

impl SupervisorNode {
    /// A node with the detector of `[maneuver]` and a two-stage sideslip lag of
    /// `sideslip_lag_time_constant_s`.
    pub fn new(detector: DetectorConfig, sideslip_lag_time_constant_s: f64) -> Result<Self, SupervisorError> {
        Ok(Self {
            detector: TurnDetector::new(detector).map_err(|e| SupervisorError(e.to_string()))?,
            sideslip: LagCascade::new(2, sideslip_lag_time_constant_s),
            turns: 0,
            turn_start_ns: shared_types::messages::TIME_NONE_NS,
            turn_end_ns: shared_types::messages::TIME_NONE_NS,
            sense: TurnSense::Unknown,
            sequence: 0,
        })
    }

    /// The detector.
    #[must_use]
    pub fn detector(&self) -> &TurnDetector {
        &self.detector
    }

    /// Feed one navigation sample; returns the maneuver state after it and the
    /// turn event of this sample, if any.
    pub fn on_nav(&mut self, nav: &NavState) -> Result<(ManeuverState, Option<TurnEvent>), SupervisorError> {
        self.on_heading_rate(nav.header.sensor_time_ns, nav.header.sequence, nav.attitude_rates[0])
    }

    /// [`SupervisorNode::on_nav`] from the only fields of the navigation state
    /// it reads: `header.sensor_time_ns`, `header.sequence` and the heading rate
    /// `attitude_rates[0]` (the in-process chain does not build the whole state
    /// at every sample, `crate::integrator_node::SampleState`).
    ///
    /// # Errors
    /// As [`SupervisorNode::on_nav`].
    pub fn on_heading_rate(
        &mut self,
        sensor_time_ns: i64,
        nav_sequence: u64,
        k_dot: f64,
    ) -> Result<(ManeuverState, Option<TurnEvent>), SupervisorError> {
        let t = ns_to_seconds(sensor_time_ns);
        self.sideslip.update(t, k_dot);
        let event = self.detector.update(t, k_dot).map_err(|e| SupervisorError(e.to_string()))?;
        let mut m = ManeuverState {
            header: Header { sensor_time_ns, sequence: self.sequence, ..Header::default() },
            nav_sequence,
            heading_rate_smoothed: self.detector.smoothed_rate(),
            sideslip_rate: self.sideslip.output(),
            ..ManeuverState::default()
        };
        self.sequence += 1;
        match event {
            Some(TurnEvent::Started { crossing_s, start_estimate_s, direction, .. }) => {
                self.turns += 1;
                self.turn_start_ns = seconds_to_ns(start_estimate_s);
                self.sense = sense(direction);
                m.set_event(TurnEventKind::Started);
                m.event_crossing_ns = seconds_to_ns(crossing_s);
            }
            Some(TurnEvent::Ended { crossing_s, end_estimate_s, peak_smoothed_rate, .. }) => {
                self.turn_end_ns = seconds_to_ns(end_estimate_s);
                m.set_event(TurnEventKind::Ended);
                m.event_crossing_ns = seconds_to_ns(crossing_s);
                m.event_peak_rate = peak_smoothed_rate;
            }
            None => {}
        }
        m.turn_start_ns = self.turn_start_ns;
        m.turn_end_ns = self.turn_end_ns;
        m.turns_detected = self.turns;
        m.set_sense(self.sense);
        m.header.set(ManeuverState::TURNING, self.detector.is_turning());
        Ok((m, event))
    }
}

fn sense(d: TurnDirection) -> TurnSense {
    match d {
        TurnDirection::Starboard => TurnSense::Starboard,
        TurnDirection::Port => TurnSense::Port,
    }
}

/// The turn event a [`ManeuverState`] carries, as the detector's type (times via
/// the message's nanoseconds, so every reader gets the same numbers).
#[must_use]
pub fn turn_event(m: &ManeuverState) -> Option<TurnEvent> {
    let direction = match m.sense() {
        Ok(TurnSense::Port) => TurnDirection::Port,
        _ => TurnDirection::Starboard,
    };
    let detected_s = time_s(&m.header);
    match m.event() {
        Ok(TurnEventKind::Started) => Some(TurnEvent::Started {
            detected_s,
            crossing_s: ns_to_seconds(m.event_crossing_ns),
            start_estimate_s: ns_to_seconds(m.turn_start_ns),
            direction,
        }),
        Ok(TurnEventKind::Ended) => Some(TurnEvent::Ended {
            detected_s,
            crossing_s: ns_to_seconds(m.event_crossing_ns),
            end_estimate_s: ns_to_seconds(m.turn_end_ns),
            start_estimate_s: ns_to_seconds(m.turn_start_ns),
            direction,
            peak_smoothed_rate: m.event_peak_rate,
        }),
        _ => None,
    }
}
