//! The covariance-only predictor: the filter's own `Estimator` run along a planned
//! motion with measurements that equal their predictions.
//!
//! With x = 0 and every synthetic measurement equal to its prediction h(nav), the
//! innovation is zero, the χ² gate always passes, x stays zero and P evolves
//! exactly as in the filter: the same F, Q (error_model.rs), the same H and R
//! (measurement.rs) and the same masked Joseph update (filter.rs). Nothing of the
//! filter is re-implemented, so a change to the filter changes the prediction.
//!
//! # Cadence
//!
//! * [`Cadence::Filter`]: what the navigator does — one epoch per second: predict 1 s
//!   with the interval-mean snapshot, then the updates with the end-point snapshot.
//! * [`Cadence::Coarse`]: steps of n seconds: predict n/2, ONE update per measurement
//!   kind with R/n (the information of n independent updates with nearly the same H,
//!   Σ Hᵀ R⁻¹ H ≈ n Hᵀ R⁻¹ H, taken at the step's centre), predict n/2 — a symmetric
//!   (Strang) splitting, second order in n. The error dynamics' fastest rates are
//!   the Schuler and Earth rates and the velocity-damping transient of 1–2 min
//!   (method.md), so steps of a few seconds in a turn (H turns with the heading) and
//!   tens of seconds on a straight leg keep the σ curves within 1 % of the 1 Hz
//!   cadence (test `coarse_cadence_matches_the_filter_cadence`, docs/advisor.md).

use estimator::state::{ATT, AugMatrix, AugVector, BIAS, DRIFT, StateMatrix, StateVector};
use estimator::{EstimationMask, Estimator, EstimatorConfig, Measurement, NavSnapshot, UpdateOutcome};
use nalgebra::Vector3;
use supervisor::{DetectorConfig, EstimationConfig, Mask};

use crate::error::AdvisorError;
use crate::motion::{Candidate, NavPoint, PlannedMotion};
use crate::timeline::{Aiding, MaskTimeline, WindowState};

/// How the log is used (the navigator's `[filter]` choice for the recording's log).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogModel {
    /// Bow component only (`one_component_log = "longitudinal_only"`, the default).
    OneComponent,
    /// Bow and starboard components (a two-component log, `use_log_transverse`).
    TwoComponent,
}

/// Time stepping of the prediction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cadence {
    /// 1 Hz epochs exactly as the navigator runs them (the reference).
    Filter,
    /// The filter's 1 Hz epochs from the turn start to `settle_s` after its end,
    /// coarse steps of `straight_s` (a whole number ≥ 1) elsewhere.
    Coarse {
        /// Step on straight legs \[s\].
        straight_s: u32,
        /// How long after the turn end the 1 Hz epochs are kept \[s\].
        settle_s: u32,
    },
}

impl Cadence {
    /// The default coarse cadence (docs/advisor.md, "Step size": measured against
    /// [`Cadence::Filter`]).
    pub const DEFAULT: Self = Self::Coarse { straight_s: 30, settle_s: 600 };
}

/// Everything the predictor needs besides the state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredictorConfig {
    /// The filter's configuration (noises, mounting).
    pub estimator: EstimatorConfig,
    /// The supervisor's turn detector.
    pub detector: DetectorConfig,
    /// The freezing policy and window length.
    pub estimation: EstimationConfig,
    /// Log model.
    pub log: LogModel,
    /// In GNSS mode the log is used too (`[filter] log_in_observation`).
    pub log_in_observation: bool,
    /// Duration of each rate ramp of a planned turn \[s\] (the simulator's default).
    pub ramp_s: f64,
    /// Drift angle at the full turn rate \[deg\] (method.md: 6°).
    pub drift_angle_deg: f64,
    /// Prediction horizon \[s\].
    pub horizon_s: f64,
    /// RMS of the ship's yaw oscillation about its course through the water \[rad\]
    /// (measured on the recent motion; the paper's 1°/15 s yaw is 1°/√2). It matters:
    /// with the bow off the water velocity by ε the one-component log senses the
    /// heading error with gain V sin ε, so the filter gains heading/level/bias
    /// information of mean V²⟨ε²⟩ per update (docs/advisor.md, "Yaw oscillation").
    /// Modelled by splitting each log update into two at ε = ±yaw_rms, each with
    /// twice the R: the same mean and second moment of H as the oscillation.
    pub yaw_rms_rad: f64,
    /// Output every this many seconds (a multiple of the coarse straight step).
    pub sample_s: f64,
    /// Time stepping.
    pub cadence: Cadence,
}

impl Default for PredictorConfig {
    fn default() -> Self {
        Self {
            estimator: EstimatorConfig::default(),
            detector: DetectorConfig::default(),
            estimation: EstimationConfig::default(),
            log: LogModel::OneComponent,
            log_in_observation: true,
            ramp_s: 10.0,
            drift_angle_deg: 6.0,
            horizon_s: 6.0 * 3600.0,
            yaw_rms_rad: 0.0,
            sample_s: 60.0,
            cadence: Cadence::DEFAULT,
        }
    }
}

impl PredictorConfig {
    /// Check the values; errors name the field.
    pub fn validate(&self) -> Result<(), AdvisorError> {
        let bad = |key, value, why| Err(AdvisorError::Config { key, value, why });
        if !(self.horizon_s > 0.0 && self.horizon_s <= 48.0 * 3600.0) {
            return bad("horizon_s", self.horizon_s, "must be in (0, 48 h]");
        }
        if !(self.sample_s >= 1.0 && self.sample_s.fract() == 0.0) {
            return bad("sample_s", self.sample_s, "must be a whole number of seconds ≥ 1");
        }
        if !(self.ramp_s > 0.0 && self.ramp_s.is_finite()) {
            return bad("ramp_s", self.ramp_s, "must be positive");
        }
        if !(self.yaw_rms_rad >= 0.0 && self.yaw_rms_rad < 0.2) {
            return bad("yaw_rms_rad", self.yaw_rms_rad, "must be in [0, 0.2) rad");
        }
        if !(self.drift_angle_deg >= 0.0 && self.drift_angle_deg < 45.0) {
            return bad("drift_angle_deg", self.drift_angle_deg, "must be in [0, 45)");
        }
        if let Cadence::Coarse { straight_s, .. } = self.cadence {
            if straight_s == 0 {
                return bad("cadence", 0.0, "the coarse step must be ≥ 1 s");
            }
            if self.sample_s % f64::from(straight_s) != 0.0 {
                return bad("sample_s", self.sample_s, "must be a multiple of the coarse step");
            }
        }
        self.estimator.validate().map_err(|e| AdvisorError::Schedule(format!("estimator config: {e}")))?;
        Ok(())
    }
}

/// Predicted 1σ along the horizon, sampled every `sample_s` from the decision time
/// (the first sample is the decision time itself).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SigmaCurve {
    /// Times \[s\].
    pub t_s: Vec<f64>,
    /// Heading error σ (φ_U) \[rad\].
    pub heading: Vec<f64>,
    /// Pitch error σ (about the starboard axis) \[rad\].
    pub pitch: Vec<f64>,
    /// Roll error σ (about the bow axis) \[rad\].
    pub roll: Vec<f64>,
    /// Gyro drift σ, IMU x, y \[rad/s\].
    pub drift_xy: Vec<[f64; 2]>,
    /// Accelerometer bias σ, IMU x, y \[m/s²\].
    pub bias_xy: Vec<[f64; 2]>,
    /// Whether the estimation window is open at each sample.
    pub window_open: Vec<bool>,
    /// The turn's start and end \[s\] (equal for no turn).
    pub turn_span: (f64, f64),
    /// The whole covariance at the end of the horizon (reported 17-state layout).
    pub p_end: StateMatrix,
    /// The augmented covariance at the end (constant and Gauss–Markov parts,
    /// `estimator::state`): chain predictions with [`predict_augmented`] to keep the
    /// split of the parts exact.
    pub p_end_augmented: AugMatrix,
}

impl SigmaCurve {
    fn push(&mut self, t: f64, p: &StateMatrix, heading: f64, window: bool) {
        let [h, pi, r] = attitude_sigmas(p, heading);
        self.t_s.push(t);
        self.heading.push(h);
        self.pitch.push(pi);
        self.roll.push(r);
        let sd = |i: usize| p[(i, i)].max(0.0).sqrt();
        self.drift_xy.push([sd(DRIFT.at(0)), sd(DRIFT.at(1))]);
        self.bias_xy.push([sd(BIAS.at(0)), sd(BIAS.at(1))]);
        self.window_open.push(window);
    }

    /// RMS of the heading σ over the samples with `t ≤ t_end` (the advisor's score:
    /// the expected heading error over the horizon).
    #[must_use]
    pub fn heading_rms(&self, t_end: f64) -> f64 {
        let v: Vec<f64> =
            self.t_s.iter().zip(&self.heading).filter(|(t, _)| **t <= t_end).map(|(_, h)| h * h).collect();
        if v.is_empty() { f64::NAN } else { (v.iter().sum::<f64>() / v.len() as f64).sqrt() }
    }

    /// The last sample's values.
    #[must_use]
    pub fn last_drift_xy(&self) -> [f64; 2] {
        self.drift_xy.last().copied().unwrap_or([f64::NAN; 2])
    }
}

/// σ of heading, pitch and roll \[rad\] from the attitude block of P for a level
/// ship on `heading`: heading error = φ_U; starboard axis `[cos K, −sin K, 0]` and
/// bow `[sin K, cos K, 0]` in ENU (conventions.rs C_o^n columns); pitch is a rotation
/// about starboard, roll about the bow, so their variances are the quadratic forms
/// of φ's covariance.
#[must_use]
pub fn attitude_sigmas(p: &StateMatrix, heading: f64) -> [f64; 3] {
    let att = p.fixed_view::<3, 3>(ATT.idx, ATT.idx).into_owned();
    let (s, c) = heading.sin_cos();
    let stbd = Vector3::new(c, -s, 0.0);
    let bow = Vector3::new(s, c, 0.0);
    [
        p[(ATT.at(2), ATT.at(2))].max(0.0).sqrt(),
        (stbd.transpose() * att * stbd)[0].max(0.0).sqrt(),
        (bow.transpose() * att * bow)[0].max(0.0).sqrt(),
    ]
}

fn mask_of(m: Mask) -> EstimationMask {
    EstimationMask { gyro_drift: m.gyro_drift, accel_bias: m.accel_bias, current: m.current }
}

/// The synthetic measurements of one epoch at `t`, each equal to its prediction,
/// with the snapshot it is linearized at and its R multiplier.
fn measurements(
    cfg: &PredictorConfig,
    aiding: Aiding,
    motion: &PlannedMotion,
    t: f64,
) -> Vec<(Measurement, NavSnapshot, f64)> {
    let snap = motion.snapshot(t);
    let log_at = |yaw: f64| {
        let s = motion.snapshot_yawed(t, yaw);
        let c_o_n = s.c_b_n * cfg.estimator.c_b_o.transpose();
        let v_long = (c_o_n * Vector3::y()).dot(&s.v_n);
        let v_trans = (c_o_n * Vector3::x()).dot(&s.v_n);
        let m = match cfg.log {
            LogModel::OneComponent => Measurement::LogOneComponent { v_long },
            LogModel::TwoComponent => Measurement::LogTwoComponent { v_long, v_trans },
        };
        (m, s)
    };
    let mut out = Vec::with_capacity(4);
    let use_log = aiding == Aiding::Log || cfg.log_in_observation;
    if use_log {
        if cfg.yaw_rms_rad > 0.0 {
            for yaw in [cfg.yaw_rms_rad, -cfg.yaw_rms_rad] {
                let (m, s) = log_at(yaw);
                out.push((m, s, 2.0));
            }
        } else {
            let (m, s) = log_at(0.0);
            out.push((m, s, 1.0));
        }
    }
    match aiding {
        Aiding::Gnss => {
            out.insert(0, (Measurement::GnssVelocity { v_n: snap.v_n, sigma_mps: None }, snap, 1.0));
            out.insert(
                0,
                (
                    Measurement::GnssPosition { lat: snap.lat, lon: snap.lon, h: snap.h, sigma_m: None },
                    snap,
                    1.0,
                ),
            );
        }
        Aiding::Log => out.push((Measurement::Height { h_ref: snap.h }, snap, 1.0)),
    }
    out
}

/// Predict the σ curves of one candidate from the filter's covariance `p0` at the
/// decision point `nav`, in the reported (17-state) layout the `Covariance`
/// message carries: the totals are split into constant and Gauss–Markov parts by
/// the prior (`estimator::filter::lift`, docs/error-model.md §5), exact for the
/// totals.
pub fn predict(
    cfg: &PredictorConfig,
    p0: &StateMatrix,
    nav: NavPoint,
    aiding: Aiding,
    window: WindowState,
    candidate: &Candidate,
) -> Result<SigmaCurve, AdvisorError> {
    predict_from(cfg, Prior::Reported(p0), nav, aiding, window, candidate)
}

/// As [`predict`], from the filter's augmented covariance (the state file, a
/// chained prediction's [`SigmaCurve::p_end_augmented`]).
pub fn predict_augmented(
    cfg: &PredictorConfig,
    p0: &AugMatrix,
    nav: NavPoint,
    aiding: Aiding,
    window: WindowState,
    candidate: &Candidate,
) -> Result<SigmaCurve, AdvisorError> {
    predict_from(cfg, Prior::Augmented(p0), nav, aiding, window, candidate)
}

#[derive(Clone, Copy)]
enum Prior<'a> {
    Reported(&'a StateMatrix),
    Augmented(&'a AugMatrix),
}

fn predict_from(
    cfg: &PredictorConfig,
    p0: Prior<'_>,
    nav: NavPoint,
    aiding: Aiding,
    window: WindowState,
    candidate: &Candidate,
) -> Result<SigmaCurve, AdvisorError> {
    cfg.validate()?;
    for (what, value) in
        [("t_s", nav.t_s), ("lat", nav.lat), ("lon", nav.lon), ("h", nav.h), ("heading", nav.heading)]
    {
        if !value.is_finite() {
            return Err(AdvisorError::NavPoint { what, value });
        }
    }
    if nav.lat.abs() > 89f64.to_radians() {
        return Err(AdvisorError::NavPoint { what: "lat", value: nav.lat });
    }
    if !(nav.speed_mps.is_finite() && nav.speed_mps >= 0.0) {
        return Err(AdvisorError::NavPoint { what: "speed_mps", value: nav.speed_mps });
    }
    let motion = PlannedMotion::new(nav, candidate, cfg.ramp_s, cfg.drift_angle_deg, cfg.estimator.c_b_o);
    let timeline =
        MaskTimeline::build(&motion, nav.t_s, cfg.horizon_s, aiding, window, cfg.detector, cfg.estimation)?;
    let mut est_cfg = cfg.estimator;
    // One sub-step per call: the coarse cadence chooses the step itself (≤ 30 s:
    // the second-order Φ's truncation (ω_s Δt)³/6 ≤ 8e-6, error-model.md §8).
    est_cfg.max_substep_s = est_cfg.max_substep_s.max(3600.0);
    let mut est =
        Estimator::new(est_cfg).map_err(|e| AdvisorError::Schedule(format!("estimator config: {e}")))?;
    match p0 {
        Prior::Reported(p) => est.set_state(StateVector::zeros(), *p),
        Prior::Augmented(p) => est.set_augmented_state(AugVector::zeros(), *p, AugVector::zeros()),
    }
    .map_err(|e| AdvisorError::Covariance(e.to_string()))?;

    let (ts, te) = motion.turn_span();
    let t0 = nav.t_s;
    let t_end = t0 + cfg.horizon_s;
    let mut curve = SigmaCurve { turn_span: (ts, te), ..SigmaCurve::default() };
    curve.push(t0, est.covariance(), motion.at(t0).heading, timeline.window_open_at(t0));
    // Step ends: whole seconds; breaks at the mask changes, the turn phases and the samples.
    let changes = timeline.changes();
    let mut next_change = changes.iter().copied().peekable();
    let mut t = t0;
    let mut next_sample = t0 + cfg.sample_s;
    let fail = |t_s: f64, e: &dyn std::fmt::Display| AdvisorError::Filter { t_s, message: e.to_string() };
    while t < t_end - 1e-9 {
        // In the turn (and `settle_s` after it) the epochs are the filter's own, 1 s:
        // the pitch/bias-y pair that a turn separates is sensitive to where in the
        // turn the information lands (a 2 s lumped step moved σ(da_y) by 8 %).
        let (exact, step) = match cfg.cadence {
            Cadence::Filter => (true, 1.0),
            Cadence::Coarse { straight_s, settle_s } => {
                let in_turn = candidate.turns() && t + 1e-9 >= ts.floor() && t < te + f64::from(settle_s);
                if in_turn { (true, 1.0) } else { (false, f64::from(straight_s)) }
            }
        };
        let mut b = (t + step).min(next_sample).min(t_end);
        // Snap a step that would straddle the (whole-second) turn start onto it.
        if candidate.turns() && t < ts.floor() && b > ts.floor() {
            b = ts.floor();
        }
        while let Some(&c) = next_change.peek() {
            if c <= t + 1e-9 {
                next_change.next();
            } else {
                if c < b {
                    b = c;
                }
                break;
            }
        }
        let n = (b - t).round();
        let mask = mask_of(timeline.mask_at(b));
        if exact {
            est.predict(n, &motion.snapshot(t + 0.5 * n)).map_err(|e| fail(b, &e))?;
            for (m, snap, r) in measurements(cfg, aiding, &motion, b) {
                check(est.update_scaled(&m, &snap, &mask, r), b)?;
            }
        } else {
            let mid = t + 0.5 * n;
            est.predict(0.5 * n, &motion.snapshot(t + 0.25 * n)).map_err(|e| fail(b, &e))?;
            // Centroid of the epochs t+1 … t+n.
            for (m, snap, r) in measurements(cfg, aiding, &motion, t + 0.5 * (n + 1.0)) {
                check(est.update_scaled(&m, &snap, &mask, r / n), b)?;
            }
            est.predict(0.5 * n, &motion.snapshot(mid + 0.25 * n)).map_err(|e| fail(b, &e))?;
        }
        t = b;
        if t >= next_sample - 1e-9 {
            curve.push(t, est.covariance(), motion.at(t).heading, timeline.window_open_at(t));
            next_sample += cfg.sample_s;
        }
    }
    curve.p_end = *est.covariance();
    curve.p_end_augmented = *est.augmented_covariance();
    Ok(curve)
}

fn check(outcome: UpdateOutcome, t_s: f64) -> Result<(), AdvisorError> {
    match outcome {
        UpdateOutcome::Accepted { .. } => Ok(()),
        other => {
            Err(AdvisorError::Filter { t_s, message: format!("synthetic update not accepted: {other:?}") })
        }
    }
}
