//! Monte Carlo validation of the predictor against the real filter
//! (docs/advisor.md "Validation"): the simulator streams a scenario into the
//! in-process navigator (`pipeline::Navigator`: a measurement goes in at the
//! first IMU sample at or after its time); at the decision time the filter's P and navigation state
//! are handed to the predictor; the simulated ship then performs the turn, and at
//! every sample time the filter's own σ and the true errors are recorded.

use advisor::{Candidate, NavPoint, PredictorConfig, SigmaCurve, WindowState, attitude_sigmas, predict};
use estimator::state::{BIAS, DRIFT};
use pipeline::Navigator;
use pipeline::config::RunConfig;
use pipeline::outputs::{EstimatesOutput, Event, NavOutput, NavSink};
use recording::{GnssRow, ImuRow, LogRow, NavRow, SensorTruthRow};
use shared_types::conventions::{Attitude, wrap_pi};
use shared_types::units::DEG_PER_HOUR;
use sim::{RecordSink, Scenario, SinkError};

/// Quantities compared, in this order.
pub const NAMES: [&str; 7] = ["heading", "pitch", "roll", "drift x", "drift y", "bias x", "bias y"];

/// One seed's record from the decision time on.
#[derive(Debug, Clone, Default)]
pub struct SeedRun {
    /// The prediction made at the decision time.
    pub predicted: SigmaCurve,
    /// Sample times \[s\].
    pub t_s: Vec<f64>,
    /// The filter's σ at each sample (NAMES order; rad, rad/s, m/s²).
    pub filter_sigma: Vec<[f64; 7]>,
    /// The true errors at each sample (same order and units).
    pub error: Vec<[f64; 7]>,
}

impl SeedRun {
    /// The predicted σ at the sample times (the prediction's grid is the same).
    pub fn predicted_at(&self, i: usize) -> [f64; 7] {
        let c = &self.predicted;
        [
            c.heading[i],
            c.pitch[i],
            c.roll[i],
            c.drift_xy[i][0],
            c.drift_xy[i][1],
            c.bias_xy[i][0],
            c.bias_xy[i][1],
        ]
    }
}

struct NullSink;
impl NavSink for NullSink {
    fn nav(&mut self, _: &NavOutput) -> anyhow::Result<()> {
        Ok(())
    }
    fn estimates(&mut self, _: &EstimatesOutput) -> anyhow::Result<()> {
        Ok(())
    }
    fn event(&mut self, _: &Event) -> anyhow::Result<()> {
        Ok(())
    }
}

/// The nav.toml of `sinsctl simulate`: the true state at the first truth row.
fn nav_toml(t: &NavRow, s: &Scenario) -> String {
    let m = &s.mounting;
    format!(
        "[initial]\nlat_deg = {}\nlon_deg = {}\nh_m = {}\nheading_deg = {}\npitch_deg = {}\nroll_deg = {}\n\
         ve_mps = {}\nvn_mps = {}\nvu_mps = {}\n\n[imu]\nmounting_yaw_deg = {}\nmounting_pitch_deg = {}\n\
         mounting_roll_deg = {}\n",
        t.lat_deg,
        t.lon_deg,
        t.h_m,
        t.heading_deg,
        t.pitch_deg,
        t.roll_deg,
        t.v_enu_mps[0],
        t.v_enu_mps[1],
        t.v_enu_mps[2],
        m.yaw_deg,
        m.pitch_deg,
        m.roll_deg
    )
}

struct Drive<'a> {
    scenario: &'a Scenario,
    decision_s: f64,
    candidate: Candidate,
    horizon_s: f64,
    sample_s: f64,
    nav: Option<Navigator>,
    /// IMU rows before the first truth row (the navigator starts from it).
    before_start: Vec<ImuRow>,
    truth: Option<NavRow>,
    st: Option<SensorTruthRow>,
    run: SeedRun,
    predicted: bool,
}

fn other(e: impl std::fmt::Display) -> SinkError {
    SinkError::Other(e.to_string().into())
}

impl Drive<'_> {
    /// The navigator, from the true state of the first truth row (the first IMU
    /// row, held until then, has the same time).
    fn start(&mut self, t0: &NavRow) -> Result<(), SinkError> {
        let cfg = RunConfig::from_toml_str(&nav_toml(t0, self.scenario), "nav.toml").map_err(other)?;
        let mut nav =
            Navigator::new(cfg, self.scenario.gnss.enabled, self.scenario.log.enabled).map_err(other)?;
        for r in self.before_start.drain(..) {
            nav.push_imu(r, &mut NullSink).map_err(other)?;
        }
        self.nav = Some(nav);
        Ok(())
    }

    /// After each IMU sample the navigator has processed: predict at the decision
    /// time, then record the filter's σ and the true errors on the sample grid.
    fn after_sample(&mut self) -> Result<(), SinkError> {
        let Some(t_nav) = self.nav.as_ref().and_then(Navigator::time) else { return Ok(()) };
        let (Some(tr), Some(st)) = (self.truth, self.st) else { return Ok(()) };
        if (tr.t_s - t_nav).abs() > 1e-6 || (st.t_s - t_nav).abs() > 1e-6 {
            return Ok(());
        }
        let t = tr.t_s;
        if !self.predicted && (t - self.decision_s).abs() < 1e-6 {
            self.predict_now()?;
        }
        if self.predicted {
            let k = (t - self.decision_s) / self.sample_s;
            if (k - k.round()).abs() < 1e-6 && t <= self.decision_s + self.horizon_s + 1e-6 {
                self.sample(&tr, &st)?;
            }
        }
        Ok(())
    }

    fn predict_now(&mut self) -> Result<(), SinkError> {
        let nav = self.nav.as_ref().ok_or_else(|| other("no navigator"))?;
        let integ = nav.integrator().ok_or_else(|| other("no integrator"))?;
        let est = nav.estimator().ok_or_else(|| other("no filter"))?;
        let sol = integ.solution();
        let att = integ.ship_attitude();
        let point = NavPoint {
            t_s: sol.t,
            lat: sol.lat,
            lon: sol.lon,
            h: sol.h,
            speed_mps: sol.v_n.xy().norm(),
            heading: att.heading,
        };
        let plan = nav.plan().ok_or_else(|| other("no plan"))?;
        let window = match (plan.window_open, plan.window_end_s) {
            (false, _) => WindowState::Closed,
            (true, Some(end)) => WindowState::OpenUntil(end),
            (true, None) => return Err(other("decision inside a turn")),
        };
        let text = nav_toml(self.truth.as_ref().ok_or_else(|| other("no truth"))?, self.scenario);
        let rc = RunConfig::from_toml_str(&text, "nav.toml").map_err(other)?;
        let cfg = PredictorConfig {
            horizon_s: self.horizon_s,
            sample_s: self.sample_s,
            // The scenario's harmonic yaw, A sin(·): RMS A/√2 (the daemon measures it).
            yaw_rms_rad: self.scenario.motion.yaw.amplitude_deg.to_radians() / std::f64::consts::SQRT_2,
            ..advisor::from_run_config(&rc, self.scenario.log.two_component).map_err(other)?
        };
        let aiding = match plan.mode {
            supervisor::Mode::Observation => advisor::Aiding::Gnss,
            supervisor::Mode::Autonomous => advisor::Aiding::Log,
        };
        self.run.predicted =
            predict(&cfg, est.covariance(), point, aiding, window, &self.candidate).map_err(other)?;
        self.predicted = true;
        Ok(())
    }

    fn sample(&mut self, tr: &NavRow, st: &SensorTruthRow) -> Result<(), SinkError> {
        let nav = self.nav.as_ref().ok_or_else(|| other("no navigator"))?;
        let integ = nav.integrator().ok_or_else(|| other("no integrator"))?;
        let est = nav.estimator().ok_or_else(|| other("no filter"))?;
        let att = integ.ship_attitude();
        let truth = Attitude::from_degrees(tr.heading_deg, tr.pitch_deg, tr.roll_deg);
        let p = est.covariance();
        let x = est.state();
        let [sh, sp, sr] = attitude_sigmas(p, att.heading);
        let sd = |i: usize| p[(i, i)].max(0.0).sqrt();
        let (drift, bias) = integ.sensor_compensation();
        let de = |i: usize| drift[i] + x[DRIFT.at(i)] - st.gyro_drift_dph[i] * DEG_PER_HOUR;
        let be = |i: usize| bias[i] + x[BIAS.at(i)] - st.accel_bias_mps2[i];
        self.run.t_s.push(tr.t_s);
        self.run.filter_sigma.push([
            sh,
            sp,
            sr,
            sd(DRIFT.at(0)),
            sd(DRIFT.at(1)),
            sd(BIAS.at(0)),
            sd(BIAS.at(1)),
        ]);
        self.run.error.push([
            wrap_pi(att.heading - truth.heading),
            att.pitch - truth.pitch,
            wrap_pi(att.roll - truth.roll),
            de(0),
            de(1),
            be(0),
            be(1),
        ]);
        Ok(())
    }
}

impl RecordSink for Drive<'_> {
    fn imu(&mut self, r: &ImuRow) -> Result<(), SinkError> {
        let Some(nav) = self.nav.as_mut() else {
            self.before_start.push(*r);
            return Ok(());
        };
        nav.push_imu(*r, &mut NullSink).map_err(other)?;
        self.after_sample()
    }
    fn gnss(&mut self, r: &GnssRow) -> Result<(), SinkError> {
        if let Some(nav) = self.nav.as_mut() {
            nav.push_gnss(pipeline::convert::gnss_fix(r));
        }
        Ok(())
    }
    fn log(&mut self, r: &LogRow) -> Result<(), SinkError> {
        if let Some(nav) = self.nav.as_mut() {
            nav.push_log(pipeline::convert::log_speed(r));
        }
        Ok(())
    }
    fn truth(&mut self, r: &NavRow) -> Result<(), SinkError> {
        let first = self.truth.is_none();
        self.truth = Some(*r);
        if first { self.start(r) } else { Ok(()) }
    }
    fn sensor_truth(&mut self, r: &SensorTruthRow) -> Result<(), SinkError> {
        self.st = Some(*r);
        Ok(())
    }
}

/// The validation case: the paper's scenario (tools/sim defaults: 59.9° N, 10 m/s,
/// heading 30°, yaw/pitch/roll 1°/15 s, 2°/12 s, 6°/6 s, 6° drift angle, Markov
/// current 0.2 m/s, the paper's IMU errors, GNSS for 0.3 h, then the log) with one
/// turn `angle_deg` at `rate_dps` starting at `turn_start_s`, the decision
/// `lead_s` before it, `horizon_s` of prediction after it.
pub fn scenario(
    seed: u64,
    imu_rate_hz: f64,
    angle_deg: f64,
    rate_dps: f64,
    turn_start_s: f64,
    lead_s: f64,
    horizon_s: f64,
) -> Scenario {
    let mut s = Scenario { seed, imu_rate_hz, ..Scenario::default() };
    s.turns = vec![sim::Turn { start_s: turn_start_s, angle_deg, rate_dps, ..sim::Turn::default() }];
    s.duration_s = turn_start_s - lead_s + horizon_s + 2.0;
    s
}

/// Run one seed: simulate, navigate, predict at `decision_s` for `candidate`.
pub fn run_seed(
    scenario: &Scenario,
    decision_s: f64,
    candidate: Candidate,
    horizon_s: f64,
    sample_s: f64,
) -> anyhow::Result<SeedRun> {
    let mut d = Drive {
        scenario,
        decision_s,
        candidate,
        horizon_s,
        sample_s,
        nav: None,
        before_start: Vec::new(),
        truth: None,
        st: None,
        run: SeedRun::default(),
        predicted: false,
    };
    sim::simulate(scenario, &mut d)?;
    if let Some(nav) = d.nav.as_mut() {
        nav.finish(&mut NullSink)?;
    }
    d.after_sample()?;
    anyhow::ensure!(d.predicted, "the decision time {decision_s} s was never reached");
    Ok(d.run)
}

/// Per quantity, over seeds and the samples with `t0 ≤ t ≤ t1`: the ratio of the
/// RMS predicted σ to the RMS filter σ, and of the RMS predicted σ to the RMS true
/// error (RMS over seeds and samples of each).
pub fn ratios(runs: &[SeedRun], t0: f64, t1: f64) -> ([f64; 7], [f64; 7]) {
    let mut sp = [0.0; 7];
    let mut sf = [0.0; 7];
    let mut se = [0.0; 7];
    for r in runs {
        for (i, t) in r.t_s.iter().enumerate() {
            if *t < t0 - 1e-6 || *t > t1 + 1e-6 {
                continue;
            }
            let p = r.predicted_at(i);
            for k in 0..7 {
                sp[k] += p[k] * p[k];
                sf[k] += r.filter_sigma[i][k].powi(2);
                se[k] += r.error[i][k].powi(2);
            }
        }
    }
    let mut a = [0.0; 7];
    let mut b = [0.0; 7];
    for k in 0..7 {
        a[k] = (sp[k] / sf[k]).sqrt();
        b[k] = (sp[k] / se[k]).sqrt();
    }
    (a, b)
}

/// Largest |predicted/filter − 1| of any single sample of any seed, per quantity.
pub fn worst_pointwise(runs: &[SeedRun], t0: f64, t1: f64) -> [(f64, f64); 7] {
    let mut w = [(0.0, 0.0); 7];
    for r in runs {
        for (i, t) in r.t_s.iter().enumerate() {
            if *t < t0 - 1e-6 || *t > t1 + 1e-6 {
                continue;
            }
            let p = r.predicted_at(i);
            for k in 0..7 {
                let d = (p[k] / r.filter_sigma[i][k] - 1.0).abs();
                if d > w[k].0 {
                    w[k] = (d, *t);
                }
            }
        }
    }
    w
}
