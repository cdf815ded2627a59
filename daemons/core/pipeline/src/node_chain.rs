//! The three nodes chained by direct calls, in the order the daemons follow in
//! lockstep (docs/daemons.md), so that the in-process run and the multi-process
//! system compute the same numbers from the same messages. The
//! [`Navigator`](crate::Navigator) drives it (merge, alignment, hand-over).
//!
//! At each IMU sample: the integrator steps and gives the
//! [`NavState`](shared_types::messages::NavState) (using the measurements queued
//! before it that are due, `crate::merge`); the supervisor turns it into the
//! maneuver state; the rows due are written; then every filter epoch due at the
//! sample runs and its correction is applied.
//!
//! Error policy (the same as the daemons'): an IMU fault is an event and the run
//! goes on (docs/faults-imu.md); a navigation state the turn detector refuses
//! (a non-finite heading rate, a time that does not increase) is an event
//! `supervisor_input_refused`, the maneuver state and the output rows of that
//! sample are skipped (the supervisor daemon publishes no `ManeuverState` for it,
//! and the recorder writes no row without one) and the filter epochs still run.
//! Only a sink that cannot write stops the run.

use recording::ImuRow;
use shared_types::messages::{AidingMode, GnssFix, LogSpeed, ManeuverState};
use supervisor::{Plan, TurnEvent};

use crate::config::RunConfig;
use crate::convert;
use crate::estimator_node::EstimatorNode;
use crate::integrator_node::{IntegratorNode, SampleState};
use crate::join::OutputJoin;
use crate::outputs::{Event, NavError, NavSink, RunCounters};
use crate::supervisor_node::SupervisorNode;

/// The output join of a run with (or without) GNSS and log: the rows start with
/// the filter's initial estimates (the same in process and in the daemons' recorder).
pub fn output_join(cfg: &RunConfig, have_gnss: bool, have_log: bool) -> Result<OutputJoin, NavError> {
    let filter_on = cfg.filter_on(have_gnss, have_log);
    let aiding = if have_gnss { AidingMode::Observation } else { AidingMode::Autonomous };
    let initial = if filter_on {
        Some(EstimatorNode::new(cfg, have_gnss)?.estimates_now(0, [0.0; 3], [0.0; 3], aiding))
    } else {
        None
    };
    Ok(OutputJoin::new(cfg.output, initial))
}

/// The integrator, supervisor and estimator nodes chained in one process.
#[derive(Debug)]
pub struct NodeChain {
    integrator: IntegratorNode,
    supervisor: SupervisorNode,
    estimator: Option<EstimatorNode>,
    join: OutputJoin,
    have_gnss: bool,
    have_log: bool,
    started: bool,
    previous_t: Option<f64>,
    turns: u64,
    imu_samples: u64,
    gnss_fixes: u64,
    log_samples: u64,
}

impl NodeChain {
    /// A chain for a recording that has (or lacks) GNSS and log data. Without
    /// either — or with `[filter] enabled = false` — the run is free inertial.
    pub fn new(cfg: &RunConfig, have_gnss: bool, have_log: bool) -> Result<Self, NavError> {
        let filter_on = cfg.filter_on(have_gnss, have_log);
        let estimator = filter_on.then(|| EstimatorNode::new(cfg, have_gnss)).transpose()?;
        let initial_sigma = filter_on.then(|| EstimatorNode::initial_sigma(cfg)).transpose()?;
        let integrator = IntegratorNode::new(cfg, filter_on, have_gnss, initial_sigma);
        let supervisor = SupervisorNode::new(cfg.maneuver, cfg.filter.sideslip_lag_time_constant_s)
            .map_err(|e| NavError::Config(e.to_string()))?;
        let join = output_join(cfg, have_gnss, have_log)?;
        Ok(Self {
            integrator,
            supervisor,
            estimator,
            join,
            have_gnss,
            have_log,
            started: false,
            previous_t: None,
            turns: 0,
            imu_samples: 0,
            gnss_fixes: 0,
            log_samples: 0,
        })
    }

    /// Queue a GNSS fix; it is used at the first IMU sample at or after its time.
    pub fn push_gnss(&mut self, fix: GnssFix) {
        self.gnss_fixes += 1;
        self.integrator.push_gnss(fix);
    }

    /// Queue a log sample (as [`NodeChain::push_gnss`]).
    pub fn push_log(&mut self, log: LogSpeed) {
        self.log_samples += 1;
        self.integrator.push_log(log);
    }

    /// Process one IMU row and every filter epoch due at it.
    pub fn on_imu(&mut self, row: &ImuRow, sink: &mut impl NavSink) -> Result<(), NavError> {
        let sample = convert::imu_sample(row, self.previous_t);
        // IMU faults do not stop the run (integrator_node.rs, docs/faults-imu.md):
        // they are events, and the one `Err` is a sample dropped for its time.
        let result = self.integrator.step_imu(&sample);
        for ev in self.integrator.take_events() {
            sink.event(&ev).map_err(NavError::Output)?;
        }
        let Ok(state) = result else { return Ok(()) };
        self.previous_t = Some(row.t_s);
        if self.started {
            self.imu_samples += 1;
        } else {
            self.started = true;
            let detail = format!(
                "{} gnss={} log={}",
                if self.estimator.is_some() { "filter" } else { "free-inertial" },
                self.have_gnss,
                self.have_log
            );
            sink.event(&Event { t_s: row.t_s, kind: "start", detail }).map_err(NavError::Output)?;
        }
        match self.supervisor.on_heading_rate(state.sensor_time_ns, state.sequence, state.heading_rate) {
            Ok((man, event)) => {
                if let Some(ev) = event {
                    self.note_turn(&ev, sink)?;
                }
                self.on_maneuver(&state, &man, sink)?;
            }
            Err(e) => {
                let ev = Event { t_s: row.t_s, kind: "supervisor_input_refused", detail: e.to_string() };
                sink.event(&ev).map_err(NavError::Output)?;
            }
        }
        self.run_epochs(sink)
    }

    /// The maneuver state of a sample to the estimator, and the rows due at it.
    fn on_maneuver(
        &mut self,
        state: &SampleState,
        man: &ManeuverState,
        sink: &mut impl NavSink,
    ) -> Result<(), NavError> {
        if let Some(e) = self.estimator.as_mut() {
            e.on_maneuver(man);
        }
        // The whole navigation state only for a row that is written.
        let integrator = &self.integrator;
        let (nav_row, est_row) =
            self.join.on_sample_with(state.sensor_time_ns, || integrator.nav_state_of(state), man);
        if let Some(r) = nav_row {
            sink.nav(&r).map_err(NavError::Output)?;
        }
        if let Some(r) = est_row {
            sink.estimates(&r).map_err(NavError::Output)?;
        }
        Ok(())
    }

    /// Every filter epoch due at the current sample, each correction applied.
    fn run_epochs(&mut self, sink: &mut impl NavSink) -> Result<(), NavError> {
        while let Some(req) = self.integrator.next_epoch() {
            let Some(est) = self.estimator.as_mut() else { break };
            let result = est.on_epoch(&req)?;
            for ev in &result.events {
                sink.event(ev).map_err(NavError::Output)?;
            }
            self.integrator.apply(&result.correction);
            self.join.on_estimates(&result.estimates);
        }
        Ok(())
    }

    fn note_turn(&mut self, ev: &TurnEvent, sink: &mut impl NavSink) -> Result<(), NavError> {
        let e = match *ev {
            TurnEvent::Started { detected_s, start_estimate_s, direction, .. } => {
                self.turns += 1;
                Event {
                    t_s: detected_s,
                    kind: "turn_start",
                    detail: format!("{direction:?} estimated_start_s={start_estimate_s:.2}"),
                }
            }
            TurnEvent::Ended { detected_s, end_estimate_s, peak_smoothed_rate, .. } => Event {
                t_s: detected_s,
                kind: "turn_end",
                detail: format!(
                    "estimated_end_s={end_estimate_s:.2} peak_smoothed_rate_dps={:.3}",
                    peak_smoothed_rate.to_degrees()
                ),
            },
        };
        sink.event(&e).map_err(NavError::Output)
    }

    /// Counters so far.
    #[must_use]
    pub fn counters(&self) -> RunCounters {
        let mut c = RunCounters {
            imu_samples: self.imu_samples,
            gnss_fixes: self.gnss_fixes,
            log_samples: self.log_samples,
            turns: self.turns,
            ..RunCounters::default()
        };
        if let Some(e) = self.estimator.as_ref() {
            let ec = e.counters();
            c.nis = ec.nis;
            c.filter_epochs = ec.epochs;
            c.gate_rejections = ec.gate_rejections;
            c.gnss_integrity_rejections = ec.gnss_integrity_rejections;
            c.gnss_untrusted = ec.gnss_untrusted;
            c.log_isolations = ec.log_isolations;
        }
        c
    }

    /// Measurements skipped because they were older than the first IMU sample.
    #[must_use]
    pub fn skipped_before_start(&self) -> u64 {
        self.integrator.counters().before_start
    }

    /// The integrator, once the first IMU row has been seen.
    #[must_use]
    pub fn integrator(&self) -> Option<&integrator::Integrator> {
        self.integrator.integrator()
    }

    /// Time of the last IMU sample.
    #[must_use]
    pub fn time(&self) -> Option<f64> {
        self.integrator.time()
    }

    /// The current filter plan (mode and mask), if the filter runs.
    #[must_use]
    pub fn plan(&self) -> Option<Plan> {
        self.estimator.as_ref().and_then(EstimatorNode::plan)
    }

    /// Start the filter from an alignment's estimates and covariance
    /// ([`EstimatorNode::take_over`]); nothing without a filter.
    ///
    /// # Errors
    /// A covariance of the wrong size or not positive definite.
    pub fn take_over(&mut self, drift_b: [f64; 3], bias_b: [f64; 3], p: &[f64]) -> Result<(), NavError> {
        self.estimator.as_mut().map_or(Ok(()), |e| e.take_over(drift_b, bias_b, p))
    }

    /// Start moored at the berth (lat, lon \[rad\], h \[m\]), `crate::moored`;
    /// nothing without a filter.
    pub fn start_moored(&mut self, cfg: crate::config::MooredConfig, berth: (f64, f64, f64)) {
        if let Some(e) = self.estimator.as_mut() {
            e.start_moored(cfg, berth);
        }
    }

    /// The estimator node, if the filter runs.
    #[must_use]
    pub fn estimator_node(&self) -> Option<&EstimatorNode> {
        self.estimator.as_ref()
    }

    /// The estimator, if the filter runs.
    #[must_use]
    pub fn estimator(&self) -> Option<&estimator::Estimator> {
        self.estimator.as_ref().map(EstimatorNode::estimator)
    }

    /// The supervisor node.
    #[must_use]
    pub fn supervisor(&self) -> &SupervisorNode {
        &self.supervisor
    }
}
