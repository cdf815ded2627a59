//! The two timing modes of a sinsd system, and what each means for a daemon's loop
//! and ports (docs/daemons.md, "Two timing modes, one result").

use std::time::Duration;

use serde::Deserialize;

use crate::port::PortConfig;

/// How the daemons are paced (the `timing` key of every daemon config).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Timing {
    /// Live: safe overflow everywhere, the integrator never waits.
    #[default]
    Realtime,
    /// Replay: back-pressure, the integrator holds at each filter epoch until the
    /// correction arrives; bit-identical to `sinsctl run`.
    Lockstep,
}

impl Timing {
    /// `true` in lockstep.
    #[must_use]
    pub fn lockstep(self) -> bool {
        self == Self::Lockstep
    }

    /// The port settings of the data topics.
    #[must_use]
    pub fn ports(self) -> PortConfig {
        match self {
            Self::Realtime => PortConfig::realtime(),
            Self::Lockstep => PortConfig::lockstep(),
        }
    }

    /// The loop tick: health reports and the safety net for samples that arrived
    /// without a wake-up ([`crate::EventLoop`]). Real time: health goes out once a
    /// second (every 1.0–1.25 s), and each tick is a wake-up, 30–65 µs of CPU on the
    /// target VM (docs/benchmarks.md). Lockstep: every publisher notifies before its
    /// daemon waits, so the net is for a lost wake-up only, and 10 ms bounds what
    /// one costs a replay that runs flat out; a 1 ms tick woke each of the six
    /// lockstep daemons 1000 times a second, about a third of one of the two cores.
    #[must_use]
    pub fn tick(self) -> Duration {
        match self {
            Self::Realtime => Duration::from_millis(250),
            Self::Lockstep => Duration::from_millis(10),
        }
    }

    /// How long the loop polls before it blocks ([`crate::LoopOptions::spin`]):
    /// lockstep only, where every filter epoch is a round trip through three
    /// processes; real time blocks at once (the CPU budget is 2 % of a core).
    #[must_use]
    pub fn spin(self) -> Option<Duration> {
        match self {
            Self::Realtime => None,
            Self::Lockstep => Some(Duration::from_micros(300)),
        }
    }
}
