//! A [`NavSink`] that keeps every output in memory (tests, studies, replay checks).

use crate::outputs::{EstimatesOutput, Event, NavOutput, NavSink};

/// Everything a run produced, in order.
#[derive(Debug, Clone, Default)]
pub struct MemorySink {
    /// `nav.csv` rows.
    pub nav: Vec<NavOutput>,
    /// `estimates.csv` rows.
    pub estimates: Vec<EstimatesOutput>,
    /// `events.csv` rows.
    pub events: Vec<Event>,
}

impl NavSink for MemorySink {
    fn nav(&mut self, out: &NavOutput) -> anyhow::Result<()> {
        self.nav.push(*out);
        Ok(())
    }
    fn estimates(&mut self, out: &EstimatesOutput) -> anyhow::Result<()> {
        self.estimates.push(*out);
        Ok(())
    }
    fn event(&mut self, ev: &Event) -> anyhow::Result<()> {
        self.events.push(ev.clone());
        Ok(())
    }
}
