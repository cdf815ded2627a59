//! The in-process navigator: the one driver of a navigation run. `sinsctl run`,
//! the paper study, the voyage and fault tests and the advisor's Monte Carlo all
//! go through it; the daemons run its parts (the node chain's nodes, the
//! [`AlignmentStage`], the pairing rule of `crate::merge`, the filter-on rule
//! [`RunConfig::filter_on`]) one per process.
//!
//! It owns what decides what runs when:
//! * the **order**: rows come from a [`SensorSource`] (or are pushed one by one);
//!   each GNSS fix and log sample is queued as it arrives and used at the first
//!   IMU sample at or after its time. An IMU row is held until the next one
//!   arrives, so a producer may give the measurements of an instant after that
//!   instant's IMU row (the simulator does: IMU, truth, GNSS, log);
//! * the **alignment** with `[initial] align = "quay" | "sea"`: the rows go to
//!   the [`AlignmentStage`] until its σ criteria are met, then the navigation
//!   starts at that IMU row from the aligned state, and its filter takes over the
//!   alignment filter's estimates and covariance (docs/alignment.md);
//! * the **filter-on rule** ([`RunConfig::filter_on`]);
//! * the **error policy**: the node chain's (`crate::node_chain`); a bad source
//!   row stops the run after every row before it has been used, so nothing
//!   accepted is lost.

use recording::ImuRow;
use shared_types::messages::{GnssFix, LogSpeed};
use supervisor::Plan;

use crate::alignment_phase::{AlignPhaseError, AlignmentStage, NavigationStart};
use crate::config::RunConfig;
use crate::convert;
use crate::merge::{SensorRow, SensorSource, SourceError};
use crate::node_chain::NodeChain;
use crate::outputs::{NavError, NavSink, RunCounters};
use crate::supervisor_node::SupervisorNode;

/// Why a run stopped.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// A row of the source could not be read (the source names file, line, column).
    #[error("{0}")]
    Source(SourceError),
    /// The alignment failed or did not finish.
    #[error(transparent)]
    Align(#[from] AlignPhaseError),
    /// The navigation failed (a configuration the libraries refused, a sink).
    #[error(transparent)]
    Nav(#[from] NavError),
}

#[derive(Debug)]
enum Stage {
    Aligning(Box<AlignmentStage>),
    Navigating(Box<NodeChain>),
}

/// The in-process navigator.
#[derive(Debug)]
pub struct Navigator {
    stage: Stage,
    have_gnss: bool,
    have_log: bool,
    filter_on: bool,
    /// The IMU row received last, not yet processed.
    held: Option<ImuRow>,
    /// Time of the IMU row before it (the sample's interval starts there).
    previous_t: Option<f64>,
}

impl Navigator {
    /// A navigator for a recording that has (or lacks) GNSS and log data.
    ///
    /// # Errors
    /// A configuration the libraries refuse.
    pub fn new(cfg: RunConfig, have_gnss: bool, have_log: bool) -> Result<Self, RunError> {
        let filter_on = cfg.filter_on(have_gnss, have_log);
        let stage = match AlignmentStage::new(&cfg)? {
            Some(a) => Stage::Aligning(Box::new(a)),
            None => Stage::Navigating(Box::new(NodeChain::new(&cfg, have_gnss, have_log)?)),
        };
        Ok(Self { stage, have_gnss, have_log, filter_on, held: None, previous_t: None })
    }

    /// A navigator for `source`'s streams.
    ///
    /// # Errors
    /// As [`Navigator::new`].
    pub fn for_source(cfg: RunConfig, source: &impl SensorSource) -> Result<Self, RunError> {
        Self::new(cfg, source.has_gnss(), source.has_log())
    }

    /// Whether the filter runs (and `estimates.csv` is written).
    #[must_use]
    pub fn has_filter(&self) -> bool {
        self.filter_on
    }

    /// Run every row of `source` and finish.
    ///
    /// # Errors
    /// A bad row (after every row before it has been used), an alignment that
    /// did not finish, a sink that failed.
    pub fn run(&mut self, source: &mut impl SensorSource, sink: &mut impl NavSink) -> Result<(), RunError> {
        while let Some(row) = source.next_row() {
            match row {
                Ok(row) => self.push(row, sink)?,
                Err(e) => {
                    // Keep what was computed: the held sample is complete (every
                    // measurement before the bad row has been given).
                    self.process_held(sink)?;
                    return Err(RunError::Source(e));
                }
            }
        }
        self.finish(sink)
    }

    /// One row.
    ///
    /// # Errors
    /// As [`Navigator::push_imu`].
    pub fn push(&mut self, row: SensorRow, sink: &mut impl NavSink) -> Result<(), RunError> {
        match row {
            SensorRow::Imu(r) => self.push_imu(r, sink),
            SensorRow::Gnss(r) => {
                self.push_gnss(convert::gnss_fix(&r));
                Ok(())
            }
            SensorRow::Log(r) => {
                self.push_log(convert::log_speed(&r));
                Ok(())
            }
        }
    }

    /// A GNSS fix (the message an ingest daemon publishes for a row).
    pub fn push_gnss(&mut self, fix: GnssFix) {
        match &mut self.stage {
            Stage::Aligning(a) => a.push_gnss(fix),
            Stage::Navigating(n) => n.push_gnss(fix),
        }
    }

    /// A log sample.
    pub fn push_log(&mut self, log: LogSpeed) {
        match &mut self.stage {
            Stage::Aligning(a) => a.push_log(log),
            Stage::Navigating(n) => n.push_log(log),
        }
    }

    /// An IMU row: the row held before it is processed now (every measurement due
    /// at it has arrived), this one is held.
    ///
    /// # Errors
    /// The alignment refused the held row, or the navigation failed.
    pub fn push_imu(&mut self, row: ImuRow, sink: &mut impl NavSink) -> Result<(), RunError> {
        self.process_held(sink)?;
        self.held = Some(row);
        Ok(())
    }

    /// Process the held row: the end of the data (or of what can be read).
    ///
    /// # Errors
    /// As [`Navigator::push_imu`], and the alignment did not finish.
    pub fn finish(&mut self, sink: &mut impl NavSink) -> Result<(), RunError> {
        self.process_held(sink)?;
        match &self.stage {
            Stage::Aligning(a) => Err(a.phase().not_finished().into()),
            Stage::Navigating(_) => Ok(()),
        }
    }

    fn process_held(&mut self, sink: &mut impl NavSink) -> Result<(), RunError> {
        let Some(row) = self.held.take() else { return Ok(()) };
        if let Stage::Aligning(a) = &mut self.stage {
            // Rows go in as the messages an ingest daemon would publish, so the
            // alignment daemon-side sees the same bits.
            let sample = convert::imu_sample(&row, self.previous_t);
            self.previous_t = Some(row.t_s);
            let Some(start) = a.on_imu(&sample)? else { return Ok(()) };
            self.stage = Stage::Navigating(Box::new(self.hand_over(start, sink)?));
        }
        if let Stage::Navigating(n) = &mut self.stage {
            n.on_imu(&row, sink)?;
        }
        Ok(())
    }

    /// The navigation from an aligned start: the chain on the aligned
    /// configuration, the filter taking over the alignment filter's sensor errors
    /// and covariance, the measurements the alignment did not use.
    fn hand_over(&self, start: NavigationStart, sink: &mut impl NavSink) -> Result<NodeChain, RunError> {
        let mut chain = NodeChain::new(&start.cfg, self.have_gnss, self.have_log)?;
        let h = &start.start.handover;
        chain.take_over(h.gyro_drift_b.into(), h.accel_bias_b.into(), h.covariance.as_slice())?;
        sink.event(&start.start.event(start.mode)).map_err(NavError::Output)?;
        for g in start.gnss {
            chain.push_gnss(g);
        }
        for l in start.log {
            chain.push_log(l);
        }
        Ok(chain)
    }

    fn chain(&self) -> Option<&NodeChain> {
        match &self.stage {
            Stage::Navigating(n) => Some(n),
            Stage::Aligning(_) => None,
        }
    }

    /// Counters so far.
    #[must_use]
    pub fn counters(&self) -> RunCounters {
        self.chain().map(NodeChain::counters).unwrap_or_default()
    }

    /// Measurements skipped because they were older than the first IMU sample.
    #[must_use]
    pub fn skipped_before_start(&self) -> u64 {
        self.chain().map_or(0, NodeChain::skipped_before_start)
    }

    /// The integrator, once the navigation has started.
    #[must_use]
    pub fn integrator(&self) -> Option<&integrator::Integrator> {
        self.chain().and_then(NodeChain::integrator)
    }

    /// Time of the last IMU sample processed by the navigation.
    #[must_use]
    pub fn time(&self) -> Option<f64> {
        self.chain().and_then(NodeChain::time)
    }

    /// The current filter plan (mode and mask), if the filter runs.
    #[must_use]
    pub fn plan(&self) -> Option<Plan> {
        self.chain().and_then(NodeChain::plan)
    }

    /// The estimator, if the filter runs and the navigation has started.
    #[must_use]
    pub fn estimator(&self) -> Option<&estimator::Estimator> {
        self.chain().and_then(NodeChain::estimator)
    }

    /// The supervisor node, once the navigation has started.
    #[must_use]
    pub fn supervisor(&self) -> Option<&SupervisorNode> {
        self.chain().map(NodeChain::supervisor)
    }
}
