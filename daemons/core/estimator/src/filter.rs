//! The filter: propagation, gated Joseph-form (consider) update, feedback.

use crate::config::{ConfigError, EstimatorConfig};
use crate::error_model::{discretize_augmented, split_processes};
use crate::exact_product;
use crate::measurement::{self, InvalidMeasurement, Linearized, Measurement, MeasurementKind};
use crate::nav::{Correction, NavSnapshot, metres_per_radian};
use crate::state::{
    ATT, AugMatrix, AugVector, BIAS, BIAS_GM, CUR, DRIFT, DRIFT_GM, N, N_AUG, POS, ReportMatrix, SPLITS,
    StateMatrix, StateVector, VEL, reduce_vector, report_matrix, reported_index,
};
use nalgebra::{SMatrix, SVector};

/// Which sensor-error states may be corrected now. `false` = frozen: a consider
/// (Schmidt–Kalman) state whose estimate does not move while its covariance keeps
/// running. Navigation-error and current states are always estimated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EstimationMask {
    /// Gyro drift, IMU x, y, z.
    pub gyro_drift: [bool; 3],
    /// Accelerometer bias, IMU x, y, z.
    pub accel_bias: [bool; 3],
    /// Sea current (both components).
    pub current: bool,
}

impl EstimationMask {
    /// Everything estimated.
    pub const ALL: Self = Self { gyro_drift: [true; 3], accel_bias: [true; 3], current: true };
    /// Sensor errors frozen, current estimated (the paper's straight legs).
    pub const FROZEN: Self = Self { gyro_drift: [false; 3], accel_bias: [false; 3], current: true };

    /// Whether state `i` may be corrected: `i` in the reported layout (0..17) or
    /// in the augmented one (a Gauss–Markov part follows its group's axis).
    #[must_use]
    pub fn estimates(&self, i: usize) -> bool {
        let i = reported_index(i);
        if (DRIFT.idx..DRIFT.end()).contains(&i) {
            self.gyro_drift[i - DRIFT.idx]
        } else if (BIAS.idx..BIAS.end()).contains(&i) {
            self.accel_bias[i - BIAS.idx]
        } else if (CUR.idx..CUR.end()).contains(&i) {
            self.current
        } else {
            true
        }
    }
}

impl Default for EstimationMask {
    fn default() -> Self {
        Self::ALL
    }
}

/// Why the covariance is unusable.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum CovarianceError {
    /// The innovation covariance S = HPHᵀ + R is not positive definite.
    #[error("innovation covariance S is not positive definite (Cholesky failed)")]
    InnovationNotPositiveDefinite,
    /// A diagonal element of P is ≤ 0 or not finite after a step.
    #[error("covariance diagonal P[{index},{index}] = {value} is not a finite positive number")]
    NonPositiveDiagonal {
        /// The state index.
        index: usize,
        /// The value.
        value: f64,
    },
}

/// Why an update was not attempted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SkipReason {
    /// The measurement itself is invalid.
    Invalid(InvalidMeasurement),
    /// The R scale is not a finite number > 0.
    BadNoiseScale,
}

/// Result of [`Estimator::update`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum UpdateOutcome {
    /// Applied.
    Accepted {
        /// Normalized innovation squared νᵀS⁻¹ν.
        nis: f64,
        /// Its number of degrees of freedom.
        dof: usize,
    },
    /// Gated out; x and P are untouched.
    Rejected {
        /// Normalized innovation squared.
        nis: f64,
        /// The threshold it exceeded.
        threshold: f64,
    },
    /// Not attempted; x and P are untouched.
    Skipped(SkipReason),
    /// Numerical failure; x and P are left as before the update.
    Failed(CovarianceError),
}

/// Why a prediction was refused (x and P untouched).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum PredictError {
    /// dt is not a finite number ≥ 0.
    #[error("predict dt = {0} s is not a finite number >= 0")]
    BadDt(f64),
    /// The snapshot has a non-finite number.
    #[error("navigation snapshot has a non-finite value")]
    NonFiniteNav,
    /// The propagated covariance is unusable.
    #[error(transparent)]
    Covariance(#[from] CovarianceError),
}

/// Outcome counters of one measurement kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct KindCounters {
    /// Updates applied.
    pub accepted: u64,
    /// Updates gated out.
    pub rejected: u64,
    /// Updates skipped (invalid input).
    pub skipped: u64,
    /// Updates failed (numerics).
    pub failed: u64,
}

/// Counters per measurement kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GateCounters {
    /// GNSS position.
    pub gnss_position: KindCounters,
    /// GNSS velocity.
    pub gnss_velocity: KindCounters,
    /// One-component log.
    pub log_one_component: KindCounters,
    /// Two-component log.
    pub log_two_component: KindCounters,
    /// Height.
    pub height: KindCounters,
}

impl GateCounters {
    /// The counters of one kind.
    #[must_use]
    pub fn of(&self, kind: MeasurementKind) -> &KindCounters {
        match kind {
            MeasurementKind::GnssPosition => &self.gnss_position,
            MeasurementKind::GnssVelocity => &self.gnss_velocity,
            MeasurementKind::LogOneComponent => &self.log_one_component,
            MeasurementKind::LogTwoComponent => &self.log_two_component,
            MeasurementKind::Height => &self.height,
        }
    }

    fn of_mut(&mut self, kind: MeasurementKind) -> &mut KindCounters {
        match kind {
            MeasurementKind::GnssPosition => &mut self.gnss_position,
            MeasurementKind::GnssVelocity => &mut self.gnss_velocity,
            MeasurementKind::LogOneComponent => &mut self.log_one_component,
            MeasurementKind::LogTwoComponent => &mut self.log_two_component,
            MeasurementKind::Height => &mut self.height,
        }
    }
}

/// The error-state Kalman filter: 25 augmented states propagated and updated, the
/// 17-state reported layout as its face (state.rs, docs/error-model.md §5).
#[derive(Debug, Clone)]
pub struct Estimator {
    config: EstimatorConfig,
    x: AugVector,
    p: AugMatrix,
    /// The Gauss–Markov parts of drift and bias already fed back (the share of the
    /// integrator's compensation that must decay with e^{−t/τ}); nonzero only in
    /// the DRIFT_GM and BIAS_GM rows.
    fed_back: AugVector,
    /// `T` of state.rs.
    report: ReportMatrix,
    /// The reported x and P (`T x`, `T P Tᵀ`), refreshed after every change.
    x_rep: StateVector,
    p_rep: StateMatrix,
    counters: GateCounters,
    /// `(lat, h)` of the last snapshot, for converting δr \[m\] to δlat, δlon \[rad\]
    /// in [`Estimator::take_correction`].
    last_metric_point: Option<(f64, f64)>,
    health: Option<CovarianceError>,
}

fn symmetrize<const D: usize>(p: &mut SMatrix<f64, D, D>) {
    *p = 0.5 * (*p + p.transpose());
}

/// The states whose variance may be exactly 0: the parts of the sensor groups and
/// the current (a zero constant part or a random walk at its start, state.rs).
fn may_be_zero(i: usize) -> bool {
    i >= DRIFT.idx
}

fn check_diagonal<const D: usize>(p: &SMatrix<f64, D, D>) -> Result<(), CovarianceError> {
    for i in 0..D {
        let v = p[(i, i)];
        let ok = v.is_finite() && (v > 0.0 || (v == 0.0 && may_be_zero(i)));
        if !ok {
            return Err(CovarianceError::NonPositiveDiagonal { index: i, value: v });
        }
    }
    Ok(())
}

impl Estimator {
    /// A filter with x = 0 and P = diag(σ₀²); validates the configuration.
    pub fn new(config: EstimatorConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let mut est = Self {
            x_rep: StateVector::zeros(),
            p_rep: StateMatrix::zeros(),
            p: AugMatrix::from_diagonal(&prior_variance(&config)),
            config,
            x: AugVector::zeros(),
            fed_back: AugVector::zeros(),
            report: report_matrix(),
            counters: GateCounters::default(),
            last_metric_point: None,
            health: None,
        };
        est.refresh();
        Ok(est)
    }

    /// The configuration in use.
    #[must_use]
    pub fn config(&self) -> &EstimatorConfig {
        &self.config
    }

    /// Propagate x and P over `dt` with the error model at `nav`
    /// (docs/error-model.md §4); steps longer than `max_substep_s` are split into
    /// equal sub-steps. On error x and P are untouched.
    pub fn predict(&mut self, dt: f64, nav: &NavSnapshot) -> Result<(), PredictError> {
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(PredictError::BadDt(dt));
        }
        if !nav.is_finite() {
            return Err(PredictError::NonFiniteNav);
        }
        self.last_metric_point = Some((nav.lat, nav.h));
        if dt == 0.0 {
            return Ok(());
        }
        let n_sub = (dt / self.config.max_substep_s).ceil().max(1.0) as usize;
        let h = dt / n_sub as f64;
        let (phi, q) = discretize_augmented(nav, &self.config.process_noise, h);
        let g = self.markov_input(&phi, h);
        let mut x = self.x;
        let mut p = self.p;
        for _ in 0..n_sub {
            x = phi * x + g;
            // Φ P Φᵀ with Φ's diagonal rows below the navigation errors taken
            // as one term each, nalgebra's bits (exact_product.rs).
            p = exact_product::top_rows_congruence::<{ POS.end() }, N_AUG>(&phi, &p) + q;
            symmetrize(&mut p);
        }
        if let Err(e) = check_diagonal(&p) {
            self.health = Some(e);
            return Err(e.into());
        }
        self.x = x;
        self.p = p;
        self.refresh();
        Ok(())
    }

    /// The known input of one sub-step `h` from the fed-back Gauss–Markov parts k
    /// (docs/error-model.md §5, "feedback"): the residual `e = m − k` of a part
    /// whose compensation k is held obeys `ė = −(e + k)/τ + w`, so over h it gets
    /// `−(1 − e^{−h/τ}) k` (exact) and the navigation errors it drives get
    /// `∫Φ(s)ds·u ≈ ½h(Φ − I)u` with `u = −k/τ` (second order, like Φ).
    fn markov_input(&self, phi: &AugMatrix, h: f64) -> AugVector {
        let mut u = AugVector::zeros();
        let procs = split_processes(&self.config.process_noise);
        for (gm, proc) in [(DRIFT_GM, procs[0]), (BIAS_GM, procs[1])] {
            for k in 0..gm.dof {
                u[gm.at(k)] = -self.fed_back[gm.at(k)] * -proc.rate();
            }
        }
        if u.iter().all(|v| *v == 0.0) {
            return u;
        }
        let mut g = 0.5 * h * (phi - AugMatrix::identity()) * u;
        for (gm, proc) in [(DRIFT_GM, procs[0]), (BIAS_GM, procs[1])] {
            for k in 0..gm.dof {
                g[gm.at(k)] = -(1.0 - proc.transition(h)) * self.fed_back[gm.at(k)];
            }
        }
        g
    }

    /// Update with one measurement (R as configured / per fix).
    pub fn update(&mut self, meas: &Measurement, nav: &NavSnapshot, mask: &EstimationMask) -> UpdateOutcome {
        self.update_scaled(meas, nav, mask, 1.0)
    }

    /// Update with R multiplied by `r_scale` (> 0): the caller's way to de-weight
    /// the log during a turn (docs/error-model.md §5.4) or any measurement it trusts
    /// less for a known reason.
    pub fn update_scaled(
        &mut self,
        meas: &Measurement,
        nav: &NavSnapshot,
        mask: &EstimationMask,
        r_scale: f64,
    ) -> UpdateOutcome {
        let kind = meas.kind();
        let outcome = self.try_update(meas, nav, mask, r_scale);
        let c = self.counters.of_mut(kind);
        match outcome {
            UpdateOutcome::Accepted { .. } => c.accepted += 1,
            UpdateOutcome::Rejected { .. } => c.rejected += 1,
            UpdateOutcome::Skipped(_) => c.skipped += 1,
            UpdateOutcome::Failed(e) => {
                c.failed += 1;
                self.health = Some(e);
            }
        }
        outcome
    }

    fn try_update(
        &mut self,
        meas: &Measurement,
        nav: &NavSnapshot,
        mask: &EstimationMask,
        r_scale: f64,
    ) -> UpdateOutcome {
        if !(r_scale.is_finite() && r_scale > 0.0) {
            return UpdateOutcome::Skipped(SkipReason::BadNoiseScale);
        }
        if !nav.is_finite() {
            return UpdateOutcome::Skipped(SkipReason::Invalid(InvalidMeasurement::NonFiniteNav));
        }
        self.last_metric_point = Some((nav.lat, nav.h));
        // Copies: the closures below borrow self mutably.
        let cfg = &{ self.config };
        let g = &cfg.gates;
        let noise = &cfg.measurement_noise;
        let x = &{ self.x_rep };
        let scale3 = |mut l: Linearized<3>| {
            l.R *= r_scale;
            l
        };
        let scale1 = |mut l: Linearized<1>| {
            l.R *= r_scale;
            l
        };
        let result = match *meas {
            Measurement::GnssPosition { lat, lon, h, sigma_m } if h.is_nan() => {
                measurement::gnss_position_horizontal(nav, x, (lat, lon), sigma_m, noise).map(|mut l| {
                    l.R *= r_scale;
                    self.apply(&l, mask, g.gnss_position_horizontal)
                })
            }
            Measurement::GnssPosition { lat, lon, h, sigma_m } => {
                measurement::gnss_position(nav, x, (lat, lon, h), sigma_m, noise)
                    .map(|l| self.apply(&scale3(l), mask, g.gnss_position))
            }
            Measurement::GnssVelocity { v_n, sigma_mps } if v_n.z.is_nan() => {
                measurement::gnss_velocity_horizontal(nav, x, (v_n.x, v_n.y), sigma_mps, noise).map(
                    |mut l| {
                        l.R *= r_scale;
                        self.apply(&l, mask, g.gnss_velocity_horizontal)
                    },
                )
            }
            Measurement::GnssVelocity { v_n, sigma_mps } => {
                measurement::gnss_velocity(nav, x, &v_n, sigma_mps, noise)
                    .map(|l| self.apply(&scale3(l), mask, g.gnss_velocity))
            }
            Measurement::LogOneComponent { v_long } => {
                measurement::log_one_component(nav, x, v_long, cfg, r_scale)
                    .map(|l| self.apply(&l, mask, g.log_one_component))
            }
            Measurement::LogTwoComponent { v_long, v_trans } => {
                measurement::log_two_component(nav, x, (v_long, v_trans), cfg, r_scale)
                    .map(|l| self.apply(&l, mask, g.log_two_component))
            }
            Measurement::Height { h_ref } => {
                measurement::height(nav, x, h_ref, noise).map(|l| self.apply(&scale1(l), mask, g.height))
            }
        };
        result.unwrap_or_else(|e| UpdateOutcome::Skipped(SkipReason::Invalid(e)))
    }

    /// A linearized measurement formed outside this module (the moored
    /// measurements, `crate::moored`) through the same gated Joseph update.
    pub(crate) fn apply_linearized<const M: usize>(
        &mut self,
        nav: &NavSnapshot,
        lin: &Linearized<M>,
        mask: &EstimationMask,
        threshold: f64,
    ) -> UpdateOutcome {
        self.last_metric_point = Some((nav.lat, nav.h));
        let outcome = self.apply(lin, mask, threshold);
        if let UpdateOutcome::Failed(e) = outcome {
            self.health = Some(e);
        }
        outcome
    }

    /// The gated consider update in Joseph form.
    ///
    /// `K = P Hᵀ S⁻¹` via the Cholesky factor of S; rows of frozen states are
    /// zeroed (Schmidt–Kalman: the remaining rows are already the optimal gain for
    /// the estimated states in the presence of the consider states), and
    /// `P ← (I−KH) P (I−KH)ᵀ + K R Kᵀ`, valid for any K, keeps P the true error
    /// covariance of the gain actually used (Simon, "Optimal State Estimation",
    /// eq. 5.19; Brown & Hwang §7.x on the Schmidt–Kalman filter).
    #[allow(non_snake_case)]
    fn apply<const M: usize>(
        &mut self,
        lin: &Linearized<M>,
        mask: &EstimationMask,
        threshold: f64,
    ) -> UpdateOutcome {
        // The measurement sees the totals (reported layout): H_aug = H T.
        let H: &SMatrix<f64, M, N_AUG> = &(lin.H * self.report);
        let P = &self.p;
        let S: SMatrix<f64, M, M> = H * P * H.transpose() + lin.R;
        let S = 0.5 * (S + S.transpose());
        let Some(chol) = S.cholesky() else {
            return UpdateOutcome::Failed(CovarianceError::InnovationNotPositiveDefinite);
        };
        let s_inv_nu: SVector<f64, M> = chol.solve(&lin.nu);
        let nis = lin.nu.dot(&s_inv_nu);
        if !nis.is_finite() {
            return UpdateOutcome::Failed(CovarianceError::InnovationNotPositiveDefinite);
        }
        if nis > threshold {
            return UpdateOutcome::Rejected { nis, threshold };
        }
        // Kᵀ = S⁻¹ H P (P symmetric).
        let kt: SMatrix<f64, M, N_AUG> = chol.solve(&(H * P));
        let mut K: SMatrix<f64, N_AUG, M> = kt.transpose();
        for i in 0..N_AUG {
            if !mask.estimates(i) {
                K.row_mut(i).fill(0.0);
            }
        }
        let ikh = AugMatrix::identity() - K * H;
        let mut p_new = ikh * P * ikh.transpose() + K * lin.R * K.transpose();
        symmetrize(&mut p_new);
        if let Err(e) = check_diagonal(&p_new) {
            return UpdateOutcome::Failed(e);
        }
        self.x += K * lin.nu;
        self.p = p_new;
        self.refresh();
        UpdateOutcome::Accepted { nis, dof: M }
    }

    /// Full-state feedback: return the estimated navigation errors, drifts and
    /// biases (each the sum of its constant and Gauss–Markov parts) and zero them
    /// in x (P is unchanged: the feedback is deterministic); the Gauss–Markov
    /// parts fed back are remembered so that their compensation decays
    /// ([`Estimator::markov_feedback`]). The current stays in the state. δr \[m\] is converted to δlat, δlon \[rad\] with
    /// the radii at the last snapshot seen (metres of the state, state.rs).
    pub fn take_correction(&mut self) -> Correction {
        let (lat, h) = self.last_metric_point.unwrap_or((0.0, 0.0));
        let (m_lat, m_lon) = metres_per_radian(lat, h);
        let x = &self.x;
        let c = Correction {
            phi_n: x.fixed_rows::<3>(ATT.idx).into_owned(),
            dv_n: x.fixed_rows::<3>(VEL.idx).into_owned(),
            d_lat: x[POS.at(1)] / m_lat,
            d_lon: x[POS.at(0)] / m_lon,
            d_h: x[POS.at(2)],
            gyro_drift_b: x.fixed_rows::<3>(DRIFT.idx) + x.fixed_rows::<3>(DRIFT_GM.idx),
            accel_bias_b: x.fixed_rows::<3>(BIAS.idx) + x.fixed_rows::<3>(BIAS_GM.idx),
        };
        for gm in [DRIFT_GM, BIAS_GM] {
            for k in 0..gm.dof {
                self.fed_back[gm.at(k)] += self.x[gm.at(k)];
                self.x[gm.at(k)] = 0.0;
            }
        }
        self.x.rows_mut(0, CUR.idx).fill(0.0);
        self.refresh();
        c
    }

    /// Recompute the reported x and P after a change of the augmented ones.
    fn refresh(&mut self) {
        self.x_rep = reduce_vector(&self.x);
        // `reduce_covariance` (T P Tᵀ) from T's ones, the same bits
        // (exact_product.rs; 2.5× faster, issue 22).
        let mut p = exact_product::report_covariance(&self.p);
        // T P Tᵀ sums in different orders above and below the diagonal.
        symmetrize(&mut p);
        self.p_rep = p;
    }

    /// The error-state estimate in the reported (17-state) layout: each sensor
    /// group and the current as the total of its parts.
    #[must_use]
    pub fn state(&self) -> &StateVector {
        &self.x_rep
    }

    /// The error-state covariance in the reported layout, `T P_aug Tᵀ`.
    #[must_use]
    pub fn covariance(&self) -> &StateMatrix {
        &self.p_rep
    }

    /// 1σ of every reported state, √diag(T P_aug Tᵀ).
    #[must_use]
    pub fn sigma(&self) -> StateVector {
        self.p_rep.diagonal().map(|v| v.max(0.0).sqrt())
    }

    /// The augmented estimate (state.rs: constant parts at DRIFT, BIAS, CUR, the
    /// Gauss–Markov parts at DRIFT_GM, BIAS_GM, CUR_GM).
    #[must_use]
    pub fn augmented_state(&self) -> &AugVector {
        &self.x
    }

    /// The augmented covariance.
    #[must_use]
    pub fn augmented_covariance(&self) -> &AugMatrix {
        &self.p
    }

    /// The Gauss–Markov parts of drift and bias fed back so far (augmented layout,
    /// nonzero only in DRIFT_GM and BIAS_GM): persisted with the state.
    #[must_use]
    pub fn markov_feedback(&self) -> &AugVector {
        &self.fed_back
    }

    /// Outcome counters per measurement kind.
    #[must_use]
    pub fn gate_counters(&self) -> &GateCounters {
        &self.counters
    }

    /// The last covariance failure seen, if any (a health flag for the supervisor).
    #[must_use]
    pub fn health(&self) -> Option<CovarianceError> {
        self.health
    }

    /// Replace x and P from the reported (17-state) layout: a hand-over, the
    /// advisor's prediction, tests. The totals are split into constant and
    /// Gauss–Markov parts by the prior (docs/error-model.md §5, "lifting"), exactly:
    /// afterwards [`Estimator::state`] and [`Estimator::covariance`] return x and P.
    /// The fed-back Gauss–Markov compensation is kept (the integrator still holds
    /// it; 0 for a new filter). Rejects a P with a non-positive diagonal (nav
    /// states) or a negative one.
    pub fn set_state(&mut self, x: StateVector, p: StateMatrix) -> Result<(), CovarianceError> {
        check_diagonal(&p)?;
        let (xa, pa) = lift(&self.config, &x, &p);
        let k = self.fed_back;
        self.set_augmented_state(xa, pa, k)
    }

    /// Replace the augmented x, P and fed-back Gauss–Markov compensation (the
    /// state file). P is symmetrized.
    pub fn set_augmented_state(
        &mut self,
        x: AugVector,
        p: AugMatrix,
        fed_back: AugVector,
    ) -> Result<(), CovarianceError> {
        check_diagonal(&p)?;
        let mut p = p;
        symmetrize(&mut p);
        self.x = x;
        self.p = p;
        let mut k = AugVector::zeros();
        for gm in [DRIFT_GM, BIAS_GM] {
            for i in gm.idx..gm.end() {
                k[i] = fed_back[i];
            }
        }
        self.fed_back = k;
        self.refresh();
        Ok(())
    }
}

/// The prior variances of the augmented state: σ₀² of the configuration for the
/// navigation errors and the constant parts, [`crate::config::GaussMarkov::initial_variance`]
/// for the Gauss–Markov parts.
#[must_use]
pub fn prior_variance(config: &EstimatorConfig) -> AugVector {
    let s = &config.initial_sigma;
    let mut v = AugVector::zeros();
    v.fixed_rows_mut::<3>(ATT.idx).copy_from(&s.attitude_rad.component_mul(&s.attitude_rad));
    v.fixed_rows_mut::<3>(VEL.idx).copy_from(&s.velocity_mps.component_mul(&s.velocity_mps));
    v.fixed_rows_mut::<3>(POS.idx).copy_from(&s.position_m.component_mul(&s.position_m));
    v.fixed_rows_mut::<3>(DRIFT.idx).copy_from(&s.gyro_drift_radps.component_mul(&s.gyro_drift_radps));
    v.fixed_rows_mut::<3>(BIAS.idx).copy_from(&s.accel_bias_mps2.component_mul(&s.accel_bias_mps2));
    v.fixed_rows_mut::<2>(CUR.idx).fill(s.current_mps * s.current_mps);
    for ((_, gm), proc) in SPLITS.into_iter().zip(split_processes(&config.process_noise)) {
        for k in 0..gm.dof {
            v[gm.at(k)] = proc.initial_variance();
        }
    }
    v
}

/// Lift a reported (x, P) to the augmented layout (docs/error-model.md §5): with
/// the prior P₀ of the parts (independent constant and Gauss–Markov parts), the
/// parts given their total s are `A s + r`, `A = P₀Tᵀ(TP₀Tᵀ)⁻¹` (per axis: weights
/// P₀c/(P₀c+P₀m) and P₀m/(P₀c+P₀m)), r independent of s with covariance
/// `P₀ − A T P₀` (per axis `P₀cP₀m/(P₀c+P₀m)·[[1, −1], [−1, 1]]`). Then
/// `x_aug = A x`, `P_aug = A P Aᵀ + (P₀ − A T P₀)`, and `T x_aug = x`,
/// `T P_aug Tᵀ = P` exactly (T A = I, T(P₀ − A T P₀)Tᵀ = 0).
#[must_use]
pub fn lift(config: &EstimatorConfig, x: &StateVector, p: &StateMatrix) -> (AugVector, AugMatrix) {
    let prior = prior_variance(config);
    let mut a = SMatrix::<f64, N_AUG, N>::zeros();
    for i in 0..N {
        a[(i, i)] = 1.0;
    }
    let mut d = AugMatrix::zeros();
    for (base, gm) in SPLITS {
        for k in 0..base.dof {
            let (b, m) = (base.at(k), gm.at(k));
            let (pc, pm) = (prior[b], prior[m]);
            let s = pc + pm;
            let (wc, wm) = if s > 0.0 { (pc / s, pm / s) } else { (1.0, 0.0) };
            a[(b, b)] = wc;
            a[(m, b)] = wm;
            let r = if s > 0.0 { pc * pm / s } else { 0.0 };
            d[(b, b)] = r;
            d[(m, m)] = r;
            d[(b, m)] = -r;
            d[(m, b)] = -r;
        }
    }
    (a * x, a * p * a.transpose() + d)
}
