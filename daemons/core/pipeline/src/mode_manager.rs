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
    /// Moored after a quay alignment: zero velocity and position hold (and GNSS
    /// when present), `crate::moored`.
    Moored,
}

impl Aiding {
    /// The mode published in `Correction`/`Estimates`.
    #[must_use]
    pub fn aiding_mode(self) -> AidingMode {
        match self {
            Self::Gnss => AidingMode::Observation,
            Self::Log => AidingMode::Autonomous,
            Self::FreeInertial => AidingMode::None,
            Self::Moored => AidingMode::Moored,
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
        self.update_moored(t, false, gnss, log, why)
    }

    /// As [`ModeManager::update`], with the moored mode first: while moored the
    /// aiding is `Moored` whatever else is present.
    pub fn update_moored(
        &mut self,
        t: f64,
        moored: bool,
        gnss: bool,
        log: bool,
        why: &str,
    ) -> (Aiding, Option<Event>) {
        let a = match (moored, gnss, log) {
            (true, _, _) => Aiding::Moored,
            (false, true, _) => Aiding::Gnss,
            (false, false, true) => Aiding::Log,
            (false, false, false) => Aiding::FreeInertial,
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

    #[test]
    fn moored_comes_first_and_its_end_is_a_change() {
        let mut m = ModeManager::default();
        let (a, ev) = m.update_moored(0.0, true, true, false, "");
        assert_eq!((a, a.aiding_mode(), ev), (Aiding::Moored, AidingMode::Moored, None));
        assert_eq!(AidingMode::Moored.as_raw(), 3, "docs/formats.md: nav.csv mode 3 = moored");
        let (a, ev) = m.update_moored(700.0, false, true, false, "moored_end");
        assert_eq!(a, Aiding::Gnss);
        assert_eq!(ev.map(|e| e.detail), Some("Moored -> Gnss moored_end".into()));
    }
}
