//! One simulation feeding one or more navigators in the same pass, with a
//! per-second record of the true errors and the filter's covariance.
//!
//! The simulator streams its records in time order (at one epoch: IMU, truth,
//! sensor truth, GNSS, log — `sim::RecordSink`). [`Harness`] pushes each sensor
//! row into every navigator (`pipeline::Navigator`, the driver of `sinsctl run`:
//! a measurement goes in at the first IMU sample at or after its time) and takes
//! a sample once the navigators stand at a truth epoch, past that epoch's filter
//! updates and feedback, so the true errors and the covariance are taken at the
//! same instant. Memory does not grow with the run length.

use nalgebra::{Matrix2, Matrix3, Vector3};
use pipeline::config::RunConfig;
use pipeline::{Event, MemorySink, Navigator, RunCounters};
use recording::{GnssRow, ImuRow, LogRow, NavRow, SensorTruthRow};
use shared_types::conventions::Attitude;
use shared_types::units::DEG_PER_HOUR;
use sim::{RecordSink, Scenario, SinkError};
use sinsctl_commands::simulate::nav_toml_text;

use estimator::state::{ATT, BIAS, DRIFT};

/// Errors of a study run.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The scenario or the simulation failed.
    #[error("simulation of case `{case}`: {source}")]
    Sim {
        /// The case name.
        case: String,
        /// The cause (boxed: it is large and rare).
        source: Box<sim::SimError>,
    },
    /// The nav.toml built from the truth did not parse.
    #[error("run configuration of case `{case}`: {message}")]
    Config {
        /// The case name.
        case: String,
        /// The cause.
        message: String,
    },
    /// Nothing was simulated.
    #[error("case `{case}`: the simulation produced no truth rows")]
    Empty {
        /// The case name.
        case: String,
    },
    /// Writing the document or a figure failed.
    #[error("{what}: {message}")]
    Output {
        /// The file.
        what: String,
        /// The cause.
        message: String,
    },
}

/// A change to the nav.toml built from the truth (documented keys only).
pub type ConfigEdit = fn(&mut RunConfig);

/// One navigator configuration run on a simulation.
#[derive(Debug, Clone)]
pub struct Variant {
    /// Short name (table rows, legends).
    pub name: String,
    /// Edit applied to the default configuration.
    pub edit: ConfigEdit,
}

/// The true errors and the filter's covariance at one truth epoch (1 Hz).
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    /// Time \[s\].
    pub t_s: f64,
    /// Attitude error φ = \[φ_E, φ_N, φ_U\] from truth \[rad\] (conventions.rs).
    pub phi: Vector3<f64>,
    /// Heading, pitch, roll errors computed − true \[deg\].
    pub hpr_err_deg: [f64; 3],
    /// Filter covariance of φ, the ATT block \[rad²\].
    pub p_att: Matrix3<f64>,
    /// Gyro drift estimate − truth, IMU x, y, z \[deg/h\].
    pub drift_err_dph: [f64; 3],
    /// Filter 1σ of the drift states \[deg/h\].
    pub drift_sigma_dph: [f64; 3],
    /// Covariance of the x, y drift states \[(deg/h)²\].
    pub p_drift_xy: Matrix2<f64>,
    /// Accel bias estimate − truth, IMU x, y, z \[m/s²\].
    pub bias_err: [f64; 3],
    /// Filter 1σ of the bias states \[m/s²\].
    pub bias_sigma: [f64; 3],
}

impl Sample {
    /// NEES of the attitude error, 3 dof: φᵀ P_att⁻¹ φ (NaN if P is singular).
    #[must_use]
    pub fn nees_attitude(&self) -> f64 {
        self.p_att.try_inverse().map_or(f64::NAN, |pi| (self.phi.transpose() * pi * self.phi)[0])
    }

    /// NEES of the horizontal drift error (x, y), 2 dof.
    #[must_use]
    pub fn nees_drift_xy(&self) -> f64 {
        let e = nalgebra::Vector2::new(self.drift_err_dph[0], self.drift_err_dph[1]);
        self.p_drift_xy.try_inverse().map_or(f64::NAN, |pi| (e.transpose() * pi * e)[0])
    }
}

/// What one navigator produced over one simulation.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The variant's name.
    pub variant: String,
    /// One sample per truth epoch after the first.
    pub samples: Vec<Sample>,
    /// The navigator's counters (NIS sums per measurement kind).
    pub counters: RunCounters,
    /// Its events (turn detection, schedule changes, gate rejections).
    pub events: Vec<Event>,
}

struct Lane {
    variant: Variant,
    nav: Option<Navigator>,
    sink: MemorySink,
    samples: Vec<Sample>,
}

/// The record sink that drives the navigators (see the module doc).
struct Harness<'a> {
    scenario: &'a Scenario,
    lanes: Vec<Lane>,
    /// IMU rows before the first truth row (the navigators start from it).
    before_start: Vec<ImuRow>,
    truth: Option<NavRow>,
    sensor_truth: Option<SensorTruthRow>,
    /// Keep a sample every this many seconds of truth time.
    every_s: f64,
    /// The latest truth epoch is still to be sampled.
    epoch_open: bool,
    /// Error of the navigators' initial attitude, heading/pitch/roll \[deg\]
    /// (`Case::start_error_deg`).
    start_error_deg: [f64; 3],
}

fn other(msg: String) -> SinkError {
    SinkError::Other(msg.into())
}

impl Harness<'_> {
    /// The navigators, from the true state of the first truth row (the first IMU
    /// row has the same time).
    fn start(&mut self, t0: &NavRow) -> Result<(), SinkError> {
        let have_gnss = self.scenario.gnss.enabled;
        let have_log = self.scenario.log.enabled;
        let mut start = *t0;
        start.heading_deg += self.start_error_deg[0];
        start.pitch_deg += self.start_error_deg[1];
        start.roll_deg += self.start_error_deg[2];
        for lane in &mut self.lanes {
            let text = nav_toml_text(&start, self.scenario);
            let mut cfg =
                RunConfig::from_toml_str(&text, "nav.toml (from truth)").map_err(|e| other(e.to_string()))?;
            (lane.variant.edit)(&mut cfg);
            lane.nav = Some(Navigator::new(cfg, have_gnss, have_log).map_err(|e| other(e.to_string()))?);
        }
        for r in std::mem::take(&mut self.before_start) {
            self.push_imu(r)?;
        }
        Ok(())
    }

    fn push_imu(&mut self, r: ImuRow) -> Result<(), SinkError> {
        for lane in &mut self.lanes {
            if let Some(nav) = lane.nav.as_mut() {
                nav.push_imu(r, &mut lane.sink).map_err(|e| other(format!("{e:#}")))?;
            }
        }
        self.sample_epoch()
    }

    /// Sample every navigator once it stands at the open truth epoch: past that
    /// epoch's IMU sample, its filter updates and feedback.
    fn sample_epoch(&mut self) -> Result<(), SinkError> {
        let (Some(tr), Some(st)) = (self.truth.as_ref(), self.sensor_truth.as_ref()) else { return Ok(()) };
        let at_epoch = |nav: &Option<Navigator>| {
            nav.as_ref().and_then(Navigator::time).is_some_and(|t| (t - tr.t_s).abs() < 1e-6)
        };
        if !self.epoch_open || !self.lanes.iter().all(|l| at_epoch(&l.nav)) {
            return Ok(());
        }
        self.epoch_open = false;
        if !on_grid(tr.t_s - self.scenario.start_time_s, self.every_s) {
            return Ok(());
        }
        for lane in &mut self.lanes {
            if let Some(s) = lane.nav.as_ref().and_then(|nav| sample(nav, tr, st)) {
                lane.samples.push(s);
            }
        }
        Ok(())
    }

    /// The end of the simulation: the last IMU row, the last sample.
    fn finish(&mut self) -> Result<(), SinkError> {
        for lane in &mut self.lanes {
            if let Some(nav) = lane.nav.as_mut() {
                nav.finish(&mut lane.sink).map_err(|e| other(format!("{e:#}")))?;
            }
        }
        self.sample_epoch()
    }
}

/// `t` is a multiple of `every` (to a millisecond).
fn on_grid(t: f64, every: f64) -> bool {
    let k = (t / every).round();
    (t - k * every).abs() < 1e-3
}

/// The errors at the navigator's present time against the truth rows of that time
/// (`None` before the filter runs or if the times differ).
#[must_use]
pub fn sample(nav: &Navigator, tr: &NavRow, st: &SensorTruthRow) -> Option<Sample> {
    let integ = nav.integrator()?;
    let est = nav.estimator()?;
    if (integ.solution().t - tr.t_s).abs() > 1e-6 || (st.t_s - tr.t_s).abs() > 1e-6 {
        return None;
    }
    let att_c = integ.ship_attitude();
    let att_t = Attitude::from_degrees(tr.heading_deg, tr.pitch_deg, tr.roll_deg);
    let phi = report::nav_error::attitude_error_vector(&att_c.c_o_n(), &att_t.c_o_n());
    let c = att_c.to_degrees();
    let wrap = report::interp::wrap_deg_180;
    let hpr_err_deg = [wrap(c[0] - tr.heading_deg), c[1] - tr.pitch_deg, wrap(c[2] - tr.roll_deg)];
    let p = est.covariance();
    let x = est.state();
    let sg = est.sigma();
    let (drift, bias) = integ.sensor_compensation();
    let mut drift_err_dph = [0.0; 3];
    let mut drift_sigma_dph = [0.0; 3];
    let mut bias_err = [0.0; 3];
    let mut bias_sigma = [0.0; 3];
    for i in 0..3 {
        // The estimate is the integrator's compensation plus the filter's residual
        // (zero right after the feedback), as in estimates.csv.
        drift_err_dph[i] = (drift[i] + x[DRIFT.at(i)]) / DEG_PER_HOUR - st.gyro_drift_dph[i];
        drift_sigma_dph[i] = sg[DRIFT.at(i)] / DEG_PER_HOUR;
        bias_err[i] = bias[i] + x[BIAS.at(i)] - st.accel_bias_mps2[i];
        bias_sigma[i] = sg[BIAS.at(i)];
    }
    let p_att = p.fixed_view::<3, 3>(ATT.at(0), ATT.at(0)).into_owned();
    let p_drift_xy =
        p.fixed_view::<2, 2>(DRIFT.at(0), DRIFT.at(0)).into_owned() / (DEG_PER_HOUR * DEG_PER_HOUR);
    Some(Sample {
        t_s: tr.t_s,
        phi,
        hpr_err_deg,
        p_att,
        drift_err_dph,
        drift_sigma_dph,
        p_drift_xy,
        bias_err,
        bias_sigma,
    })
}

impl RecordSink for Harness<'_> {
    fn imu(&mut self, r: &ImuRow) -> Result<(), SinkError> {
        if self.truth.is_none() {
            self.before_start.push(*r);
            return Ok(());
        }
        self.push_imu(*r)
    }
    fn gnss(&mut self, r: &GnssRow) -> Result<(), SinkError> {
        for nav in self.lanes.iter_mut().filter_map(|l| l.nav.as_mut()) {
            nav.push_gnss(pipeline::convert::gnss_fix(r));
        }
        Ok(())
    }
    fn log(&mut self, r: &LogRow) -> Result<(), SinkError> {
        for nav in self.lanes.iter_mut().filter_map(|l| l.nav.as_mut()) {
            nav.push_log(pipeline::convert::log_speed(r));
        }
        Ok(())
    }
    fn truth(&mut self, r: &NavRow) -> Result<(), SinkError> {
        let first = self.truth.is_none();
        self.truth = Some(*r);
        self.epoch_open = true;
        if first { self.start(r) } else { Ok(()) }
    }
    fn sensor_truth(&mut self, r: &SensorTruthRow) -> Result<(), SinkError> {
        self.sensor_truth = Some(*r);
        Ok(())
    }
}

/// Simulate `scenario` once and run every variant on it, keeping a sample every
/// `every_s` seconds (a multiple of the 1 s truth interval). The navigators start
/// from the true state plus `start_error_deg` (heading, pitch, roll \[deg\]).
///
/// # Errors
/// The scenario is invalid, a configuration is rejected, or a navigator fails.
pub fn run_case(
    case: &str,
    scenario: &Scenario,
    variants: &[Variant],
    every_s: f64,
    start_error_deg: [f64; 3],
) -> Result<Vec<RunResult>, StudyError> {
    let mut h = Harness {
        scenario,
        every_s,
        lanes: variants
            .iter()
            .map(|v| Lane { variant: v.clone(), nav: None, sink: MemorySink::default(), samples: Vec::new() })
            .collect(),
        before_start: Vec::new(),
        truth: None,
        sensor_truth: None,
        epoch_open: false,
        start_error_deg,
    };
    sim::simulate(scenario, &mut h)
        .map_err(|source| StudyError::Sim { case: case.into(), source: Box::new(source) })?;
    h.finish().map_err(|e| StudyError::Config { case: case.into(), message: e.to_string() })?;
    if h.truth.is_none() {
        return Err(StudyError::Empty { case: case.into() });
    }
    Ok(h.lanes
        .into_iter()
        .map(|l| RunResult {
            variant: l.variant.name,
            counters: l.nav.as_ref().map(Navigator::counters).unwrap_or_default(),
            samples: l.samples,
            events: l.sink.events,
        })
        .collect())
}
