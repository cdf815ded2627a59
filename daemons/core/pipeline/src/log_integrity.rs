//! Water-speed log integrity (docs/faults.md, "Log integrity"): each log sample is tested
//! against the filter's prediction before it may reach the filter.
//!
//! * **Frozen value**: the same reading (every component equal to the last one)
//!   `log_stuck_samples` times in a row. A log with noise above its resolution
//!   never repeats itself that long (the simulated one never repeats at all); a
//!   log whose resolution exceeds its noise at steady speed needs a larger count.
//! * **Windowed NIS**: Σ NIS over the last `log_window_samples` samples against
//!   χ²_{dof·W}(1 − `log_window_alpha`): increased noise, a stuck log while the
//!   speed changes, a large step.
//! * **CUSUM** on the normalized longitudinal innovation z = ν/√S, two-sided,
//!   `g⁺ = max(0, g⁺ + z − κ)`, `g⁻ = max(0, g⁻ − z − κ)`, alarm at `h` (Page 1954;
//!   Basseville & Nikiforov §2.2): a bias or scale step δ (in units of √S) is
//!   found after about `h/(δ − κ)` samples, as long as the current estimate has
//!   not absorbed it — on a straight leg a log bias and a change of current are the
//!   same observation, so only a step faster than the current's random walk is
//!   detectable (docs/faults.md gives the numbers).
//!
//! A detection **isolates** the log: no sample reaches the filter until samples
//! have passed every test (window and CUSUM restarted) for `log_recover_s`
//! seconds without a repeated value.

use std::collections::VecDeque;

use estimator::Estimator;
use estimator::measurement::{self, Linearized};
use estimator::nav::NavSnapshot;

use crate::chi2::chi2_upper_quantile;
use crate::config::IntegrityConfig;
use crate::gnss_integrity::{first_component, nis};

/// Why the log was isolated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LogFault {
    /// The same reading this many times in a row.
    Stuck {
        /// Identical readings in a row.
        repeats: u32,
    },
    /// Windowed NIS sum above its threshold.
    Window {
        /// Σ NIS.
        nis_sum: f64,
        /// Threshold.
        threshold: f64,
        /// Samples in the window.
        samples: usize,
    },
    /// CUSUM of the normalized innovation above `h`.
    Cusum {
        /// The statistic (the larger of g⁺, g⁻).
        g: f64,
        /// +1: the log reads less than predicted (ν > 0), −1: more.
        sign: i8,
    },
}

/// What changed at this sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LogChange {
    /// The log is isolated.
    Isolated(LogFault),
    /// The log is used again.
    Restored {
        /// Length of the consistent stretch [s].
        consistent_s: f64,
    },
}

/// The result for one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogCheck {
    /// Use it?
    pub accept: bool,
    /// A change at this sample.
    pub change: Option<LogChange>,
    /// NIS against the prediction (NaN if not computable).
    pub nis: f64,
}

/// The log integrity monitor.
#[derive(Debug, Clone)]
pub struct LogIntegrity {
    cfg: IntegrityConfig,
    window: VecDeque<f64>,
    window_dof: usize,
    g_pos: f64,
    g_neg: f64,
    last: Option<(f64, Option<f64>)>,
    repeats: u32,
    trusted: bool,
    consistent_since: Option<f64>,
    detections: u64,
}

impl LogIntegrity {
    /// A monitor for `cfg`.
    #[must_use]
    pub fn new(cfg: &IntegrityConfig) -> Self {
        Self {
            cfg: *cfg,
            window: VecDeque::with_capacity(cfg.log_window_samples.max(1)),
            window_dof: 1,
            g_pos: 0.0,
            g_neg: 0.0,
            last: None,
            repeats: 0,
            trusted: true,
            consistent_since: None,
            detections: 0,
        }
    }

    /// Is the log trusted (not isolated)?
    #[must_use]
    pub fn trusted(&self) -> bool {
        self.trusted
    }

    /// Times the log was isolated.
    #[must_use]
    pub fn detections(&self) -> u64 {
        self.detections
    }

    /// Test one sample at `t` (readings `v_long`, optional `v_trans`) with the
    /// measurement `m` the filter would get at R scale `r_scale`.
    #[allow(clippy::too_many_arguments)]
    pub fn check(
        &mut self,
        t: f64,
        v_long: f64,
        v_trans: Option<f64>,
        m: &estimator::Measurement,
        r_scale: f64,
        estimator: &Estimator,
        snap: &NavSnapshot,
    ) -> LogCheck {
        let reading = (v_long, v_trans.filter(|v| v.is_finite()));
        let repeat = self.last.is_some_and(|l| l == reading);
        self.repeats = if repeat { self.repeats.saturating_add(1) } else { 0 };
        self.last = Some(reading);
        let (nis_v, z, dof) = innovation(m, r_scale, estimator, snap);
        let mut fault = None;
        // Identical readings in a row: `repeats` counts the repetitions, so the
        // run is repeats + 1 samples long.
        let run = self.repeats.saturating_add(1);
        if self.cfg.log_stuck_samples > 0 && run >= self.cfg.log_stuck_samples {
            fault = Some(LogFault::Stuck { repeats: run });
        }
        if nis_v.is_finite() {
            if dof != self.window_dof {
                self.window.clear();
                self.window_dof = dof;
            }
            let w = self.cfg.log_window_samples.max(1);
            if self.window.len() == w {
                self.window.pop_front();
            }
            self.window.push_back(nis_v);
            let sum: f64 = self.window.iter().sum();
            let threshold = chi2_upper_quantile((dof * self.window.len()) as f64, self.cfg.log_window_alpha);
            // A partly filled window of fewer than 10 samples is not tested: the
            // Wilson–Hilferty quantile is poor for few degrees of freedom.
            if self.window.len() >= w.min(10) && sum > threshold && fault.is_none() {
                fault = Some(LogFault::Window { nis_sum: sum, threshold, samples: self.window.len() });
            }
            let k = self.cfg.log_cusum_k;
            self.g_pos = (self.g_pos + z - k).max(0.0);
            self.g_neg = (self.g_neg - z - k).max(0.0);
            let h = self.cfg.log_cusum_h;
            if h > 0.0 && fault.is_none() && self.g_pos.max(self.g_neg) > h {
                let sign = if self.g_pos >= self.g_neg { 1 } else { -1 };
                fault = Some(LogFault::Cusum { g: self.g_pos.max(self.g_neg), sign });
            }
        }
        if self.trusted {
            if let Some(f) = fault {
                self.trusted = false;
                self.detections += 1;
                self.restart_tests();
                return LogCheck { accept: false, change: Some(LogChange::Isolated(f)), nis: nis_v };
            }
            return LogCheck { accept: true, change: None, nis: nis_v };
        }
        // Isolated: a fault, a repeated value or an untestable sample restarts the stretch.
        if fault.is_some() || repeat || !nis_v.is_finite() {
            if fault.is_some() {
                self.restart_tests();
            }
            self.consistent_since = None;
            return LogCheck { accept: false, change: None, nis: nis_v };
        }
        let since = *self.consistent_since.get_or_insert(t);
        if t - since >= self.cfg.log_recover_s {
            self.trusted = true;
            self.consistent_since = None;
            return LogCheck {
                accept: true,
                change: Some(LogChange::Restored { consistent_s: t - since }),
                nis: nis_v,
            };
        }
        LogCheck { accept: false, change: None, nis: nis_v }
    }

    fn restart_tests(&mut self) {
        self.window.clear();
        self.g_pos = 0.0;
        self.g_neg = 0.0;
        self.consistent_since = None;
    }
}

/// (NIS, normalized longitudinal innovation, dof) of a log measurement.
fn innovation(
    m: &estimator::Measurement,
    r_scale: f64,
    est: &Estimator,
    snap: &NavSnapshot,
) -> (f64, f64, usize) {
    let x = est.state();
    let p = est.covariance();
    let cfg = est.config();
    fn parts<const M: usize>(l: &Linearized<M>, p: &estimator::state::StateMatrix) -> (f64, f64, usize) {
        let (nu, s) = first_component(l, p);
        (nis(l, p), if s > 0.0 { nu / s } else { f64::NAN }, M)
    }
    match *m {
        estimator::Measurement::LogOneComponent { v_long } => {
            measurement::log_one_component(snap, x, v_long, cfg, r_scale)
                .map_or((f64::NAN, f64::NAN, 1), |l| parts(&l, p))
        }
        estimator::Measurement::LogTwoComponent { v_long, v_trans } => {
            measurement::log_two_component(snap, x, (v_long, v_trans), cfg, r_scale)
                .map_or((f64::NAN, f64::NAN, 2), |l| parts(&l, p))
        }
        _ => (f64::NAN, f64::NAN, 1),
    }
}
