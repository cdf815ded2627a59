//! A daemon's `Health` at 1 Hz: the node's totals turned into rates, the stale
//! flag of its main inputs, readiness and the last report when it stops.

use std::time::{Duration, Instant};

use shared_types::messages::Health;

use super::node::Totals;
use crate::event_loop::WatchdogInputs;
use crate::health::HealthReporter;
use crate::port::Publisher;

/// Period of the health report (the tick may be shorter).
const REPORT_PERIOD: Duration = Duration::from_secs(1);

/// The counters, their publisher and the time of the last report.
#[derive(Debug)]
pub(super) struct Reporter {
    pub(super) health: HealthReporter,
    out: Publisher<Health>,
    last: Instant,
    counted: Totals,
}

impl Reporter {
    pub(super) fn new(health: HealthReporter, out: Publisher<Health>) -> Self {
        Self { health, out, last: Instant::now(), counted: Totals::default() }
    }

    /// Take the node's totals: the inputs and outputs since the last call go into
    /// the current period's rates, drops and gate rejections are totals anyway.
    pub(super) fn count(&mut self, t: Totals) {
        self.health.inputs(t.inputs.saturating_sub(self.counted.inputs));
        self.health.outputs(t.outputs.saturating_sub(self.counted.outputs));
        self.health.set_drops(t.drops);
        self.health.set_gate_rejections(t.gate_rejections);
        self.counted = t;
    }

    /// Publish a report if a period has passed (call at every tick).
    pub(super) fn tick(&mut self) {
        if self.last.elapsed() >= REPORT_PERIOD {
            self.publish();
        }
    }

    /// Publish a report now (readiness, the last one).
    pub(super) fn publish(&mut self) {
        self.last = Instant::now();
        if let Err(e) = self.health.publish(&self.out) {
            tracing::warn!("health report: {e}");
        }
    }

    /// Input `i` arrived: a main input clears the stale flag.
    pub(super) fn arrived(&mut self, main: WatchdogInputs, i: usize) {
        if is_main(main, i) {
            self.health.set_flag(Health::INPUT_STALE, false);
        }
    }

    /// Input `i` stalled: a main input sets the stale flag.
    pub(super) fn stalled(&mut self, main: WatchdogInputs, i: usize) {
        if is_main(main, i) {
            self.health.set_flag(Health::INPUT_STALE, true);
        }
    }
}

/// Whether input `i` counts for the stale flag: every input of a daemon whose
/// watchdog is fed by liveness (its inputs may rightly pause, and a pause is worth
/// reporting), else the watchdog's own inputs.
fn is_main(main: WatchdogInputs, i: usize) -> bool {
    match main {
        WatchdogInputs::Any | WatchdogInputs::Liveness => true,
        WatchdogInputs::Only(j) => i == j,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stale_flag_follows_the_main_inputs() {
        assert!(is_main(WatchdogInputs::Any, 3));
        assert!(is_main(WatchdogInputs::Liveness, 0));
        assert!(is_main(WatchdogInputs::Only(0), 0));
        assert!(!is_main(WatchdogInputs::Only(0), 1), "a 1 Hz side input of a 100 Hz daemon");
    }
}
