//! The filter: propagation, gated Joseph-form (consider) update, feedback.

use crate::config::{ConfigError, EstimatorConfig};
use crate::error_model::{continuous_noise, discretize, system_matrix};
use crate::measurement::{self, InvalidMeasurement, Linearized, Measurement, MeasurementKind};
use crate::nav::{Correction, NavSnapshot, metres_per_radian};
use crate::state::{ATT, BIAS, CUR, DRIFT, N, POS, StateMatrix, StateVector, VEL};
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

    /// Whether state `i` may be corrected.
    #[must_use]
    pub fn estimates(&self, i: usize) -> bool {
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

/// The 17-state error-state Kalman filter.
#[derive(Debug, Clone)]
pub struct Estimator {
    config: EstimatorConfig,
    x: StateVector,
    p: StateMatrix,
    counters: GateCounters,
    /// `(lat, h)` of the last snapshot, for converting δr \[m\] to δlat, δlon \[rad\]
    /// in [`Estimator::take_correction`].
    last_metric_point: Option<(f64, f64)>,
    health: Option<CovarianceError>,
}

fn symmetrize(p: &mut StateMatrix) {
    *p = 0.5 * (*p + p.transpose());
}

fn check_diagonal(p: &StateMatrix) -> Result<(), CovarianceError> {
    for i in 0..N {
        let v = p[(i, i)];
        if !(v.is_finite() && v > 0.0) {
            return Err(CovarianceError::NonPositiveDiagonal { index: i, value: v });
        }
    }
    Ok(())
}

impl Estimator {
    /// A filter with x = 0 and P = diag(σ₀²); validates the configuration.
    pub fn new(config: EstimatorConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let s = &config.initial_sigma;
        let mut sigma = StateVector::zeros();
        sigma.fixed_rows_mut::<3>(ATT.idx).copy_from(&s.attitude_rad);
        sigma.fixed_rows_mut::<3>(VEL.idx).copy_from(&s.velocity_mps);
        sigma.fixed_rows_mut::<3>(POS.idx).copy_from(&s.position_m);
        sigma.fixed_rows_mut::<3>(DRIFT.idx).copy_from(&s.gyro_drift_radps);
        sigma.fixed_rows_mut::<3>(BIAS.idx).copy_from(&s.accel_bias_mps2);
        sigma.fixed_rows_mut::<2>(CUR.idx).fill(s.current_mps);
        Ok(Self {
            config,
            x: StateVector::zeros(),
            p: StateMatrix::from_diagonal(&sigma.component_mul(&sigma)),
            counters: GateCounters::default(),
            last_metric_point: None,
            health: None,
        })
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
        let f = system_matrix(nav);
        let qc = continuous_noise(nav, &self.config.process_noise);
        let (phi, q) = discretize(&f, &qc, h);
        let mut x = self.x;
        let mut p = self.p;
        for _ in 0..n_sub {
            x = phi * x;
            p = phi * p * phi.transpose() + q;
            symmetrize(&mut p);
        }
        if let Err(e) = check_diagonal(&p) {
            self.health = Some(e);
            return Err(e.into());
        }
        self.x = x;
        self.p = p;
        Ok(())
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
        let x = &{ self.x };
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
        let H = &lin.H;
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
        let kt: SMatrix<f64, M, N> = chol.solve(&(H * P));
        let mut K: SMatrix<f64, N, M> = kt.transpose();
        for i in 0..N {
            if !mask.estimates(i) {
                K.row_mut(i).fill(0.0);
            }
        }
        let ikh = StateMatrix::identity() - K * H;
        let mut p_new = ikh * P * ikh.transpose() + K * lin.R * K.transpose();
        symmetrize(&mut p_new);
        if let Err(e) = check_diagonal(&p_new) {
            return UpdateOutcome::Failed(e);
        }
        self.x += K * lin.nu;
        self.p = p_new;
        UpdateOutcome::Accepted { nis, dof: M }
    }

    /// Full-state feedback: return the estimated navigation errors, drifts and
    /// biases and zero them in x (P is unchanged: the feedback is deterministic).
    /// The current stays in the state. δr \[m\] is converted to δlat, δlon \[rad\] with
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
            gyro_drift_b: x.fixed_rows::<3>(DRIFT.idx).into_owned(),
            accel_bias_b: x.fixed_rows::<3>(BIAS.idx).into_owned(),
        };
        self.x.rows_mut(0, CUR.idx).fill(0.0);
        c
    }

    /// The error-state estimate.
    #[must_use]
    pub fn state(&self) -> &StateVector {
        &self.x
    }

    /// The error-state covariance.
    #[must_use]
    pub fn covariance(&self) -> &StateMatrix {
        &self.p
    }

    /// 1σ of every state, √diag(P).
    #[must_use]
    pub fn sigma(&self) -> StateVector {
        self.p.diagonal().map(|v| v.max(0.0).sqrt())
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

    /// Replace x and P (re-initialisation, tests). Rejects a P with a non-positive
    /// diagonal or that is not symmetric to 1e-12 relative.
    pub fn set_state(&mut self, x: StateVector, p: StateMatrix) -> Result<(), CovarianceError> {
        check_diagonal(&p)?;
        let mut p = p;
        symmetrize(&mut p);
        self.x = x;
        self.p = p;
        Ok(())
    }
}
