//! The aiding mode the node reports (docs/faults.md, "Modes"): GNSS (observation), log
//! (autonomous) or none (free inertial, vertical channel still damped by the
//! height measurement, method.md eq. 4), and an event at every change with its
//! reason.
//!
//! The schedule (supervisor) decides observation vs autonomous from the GNSS
//! status the integrity monitor gives it; this adds the third level: autonomous
//! mode with no usable log is free inertial.

use shared_types::messages::AidingMode;

use crate::outputs::Event;

/// The aiding in force.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Aiding {
    /// GNSS position and velocity (observation mode).
    Gnss,
    /// Water-speed log and height (autonomous mode).
    Log,
    /// Height only (no reference): free inertial, vertical damped.
    FreeInertial,
}

impl Aiding {
    /// The mode published in `Correction`/`Estimates`.
    #[must_use]
    pub fn aiding_mode(self) -> AidingMode {
        match self {
            Self::Gnss => AidingMode::Observation,
            Self::Log => AidingMode::Autonomous,
            Self::FreeInertial => AidingMode::None,
        }
    }
}

/// Tracks the aiding and reports its changes.
#[derive(Debug, Clone, Default)]
pub struct ModeManager {
    current: Option<Aiding>,
}

impl ModeManager {
    /// The aiding now, after the first epoch.
    #[must_use]
    pub fn current(&self) -> Option<Aiding> {
        self.current
    }

    /// The aiding at `t` given the schedule's choice of GNSS and the log's
    /// usability; `why` explains the inputs (GNSS and log status) for the event.
    pub fn update(&mut self, t: f64, gnss: bool, log: bool, why: &str) -> (Aiding, Option<Event>) {
        let a = match (gnss, log) {
            (true, _) => Aiding::Gnss,
            (false, true) => Aiding::Log,
            (false, false) => Aiding::FreeInertial,
        };
        let ev = match self.current {
            Some(prev) if prev != a => Some(Event {
                t_s: t,
                kind: if a == Aiding::FreeInertial { "free_inertial" } else { "aiding_changed" },
                detail: format!("{prev:?} -> {a:?} {why}"),
            }),
            _ => None,
        };
        self.current = Some(a);
        (a, ev)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn changes_are_events_with_their_reason() {
        let mut m = ModeManager::default();
        assert_eq!(m.update(0.0, true, true, "").1, None);
        let (a, ev) = m.update(5.0, false, true, "gnss=lost");
        assert_eq!(a, Aiding::Log);
        assert_eq!(ev.map(|e| (e.kind, e.detail)), Some(("aiding_changed", "Gnss -> Log gnss=lost".into())));
        let (a, ev) = m.update(9.0, false, false, "log=isolated");
        assert_eq!((a, a.aiding_mode()), (Aiding::FreeInertial, AidingMode::None));
        assert_eq!(ev.map(|e| e.kind), Some("free_inertial"));
        assert_eq!(m.update(10.0, false, false, "").1, None);
    }
}
