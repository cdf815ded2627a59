//! GNSS integrity (issue 8, docs/faults.md): every fix is tested against the
//! filter's prediction *before* it may reach the filter, so that a fix the
//! monitor rejects never moves the solution.
//!
//! Three tests, in this order:
//!
//! 1. **Stale or repeated fix**: its time is not after the previous fix's
//!    (a receiver repeating its last solution, a replayed stream), or it is older
//!    than `gnss_max_age_s` at the epoch it is paired with. Rejected and reported.
//! 2. **Jump**: the normalized innovation squared (NIS) of its position or of its
//!    velocity against the predicted state exceeds `gnss_jump_nis` (default 50:
//!    P(χ²₃ > 50) = 8e-11 for a consistent fix). Rejected at once; this many
//!    consecutive rejections (`gnss_jump_count`) make GNSS untrusted.
//! 3. **Windowed innovation test**: Σ NIS (position + velocity, 6 dof a fix) over
//!    the last `gnss_window_fixes` fixes against χ²_{6W}(1 − `gnss_window_alpha`)
//!    (Bar-Shalom, Li & Kirubarajan §5.4.2, the time-average NIS test). A slow
//!    spoofing ramp that each fix passes at the single-epoch gate builds up here.
//!    Failing it makes GNSS untrusted.
//!
//! **Untrusted** means: no fix reaches the filter until fixes have passed tests
//! 1–3 (the window restarted at the detection) without interruption for
//! `gnss_recover_s` seconds of fix time. While untrusted the prediction is
//! log-aided or free inertial, so its covariance grows and an honest receiver is
//! consistent again within the recovery time; a spoofer that keeps dragging is not.

use std::collections::VecDeque;

use estimator::Estimator;
use estimator::measurement::{self, Linearized};
use estimator::nav::NavSnapshot;
use estimator::state::{N, StateMatrix};
use nalgebra::{SMatrix, SVector, Vector3};
use shared_types::messages::GnssFix;

use crate::chi2::chi2_upper_quantile;
use crate::config::IntegrityConfig;

/// The monitor's verdict on one fix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GnssVerdict {
    /// Use it.
    Accept,
    /// Do not use it; the filter is not told.
    Reject(GnssRejection),
}

/// Why a fix was not used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GnssRejection {
    /// Time not after the previous fix, or too old.
    Stale {
        /// Fix time minus previous fix time [s] (≤ 0 for a repeat).
        since_previous_s: f64,
        /// Epoch time minus fix time [s].
        age_s: f64,
    },
    /// Position or velocity NIS above the jump threshold.
    Jump {
        /// Position NIS.
        nis_pos: f64,
        /// Velocity NIS.
        nis_vel: f64,
    },
    /// GNSS is untrusted (a detection or a run of rejections); the fix is being
    /// checked for recovery.
    Untrusted,
}

/// What changed at this fix (for events).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GnssTrustChange {
    /// GNSS declared untrusted.
    Untrusted(UntrustReason),
    /// Trusted again after `gnss_recover_s` of consistent fixes.
    Trusted {
        /// Length of the consistent stretch [s].
        consistent_s: f64,
    },
}

/// Why GNSS was declared untrusted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum UntrustReason {
    /// The windowed NIS sum exceeded its threshold.
    Window {
        /// The sum.
        nis_sum: f64,
        /// Its threshold.
        threshold: f64,
        /// Fixes in the window.
        fixes: usize,
    },
    /// `gnss_jump_count` consecutive jump rejections.
    Jumps {
        /// Their number.
        count: u32,
    },
    /// `gnss_jump_count` consecutive stale fixes.
    Stale {
        /// Their number.
        count: u32,
    },
}

/// The result for one fix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GnssCheck {
    /// Use or not.
    pub verdict: GnssVerdict,
    /// A change of trust at this fix.
    pub change: Option<GnssTrustChange>,
    /// Position and velocity NIS against the prediction (NaN when not computed).
    pub nis: [f64; 2],
}

/// The GNSS integrity monitor.
#[derive(Debug, Clone)]
pub struct GnssIntegrity {
    cfg: IntegrityConfig,
    threshold: f64,
    window: VecDeque<f64>,
    window_sum: f64,
    last_fix_t: Option<f64>,
    trusted: bool,
    /// Start of the current consistent stretch while untrusted (fix time).
    consistent_since: Option<f64>,
    jump_run: u32,
    stale_run: u32,
    detections: u64,
}

impl GnssIntegrity {
    /// A monitor for `cfg` (validated by `RunConfig`).
    #[must_use]
    pub fn new(cfg: &IntegrityConfig) -> Self {
        let w = cfg.gnss_window_fixes.max(1);
        Self {
            cfg: *cfg,
            threshold: chi2_upper_quantile(6.0 * w as f64, cfg.gnss_window_alpha),
            window: VecDeque::with_capacity(w),
            window_sum: 0.0,
            last_fix_t: None,
            trusted: true,
            consistent_since: None,
            jump_run: 0,
            stale_run: 0,
            detections: 0,
        }
    }

    /// Is GNSS trusted now?
    #[must_use]
    pub fn trusted(&self) -> bool {
        self.trusted
    }

    /// The windowed test's threshold on Σ NIS.
    #[must_use]
    pub fn window_threshold(&self) -> f64 {
        self.threshold
    }

    /// Times GNSS was declared untrusted.
    #[must_use]
    pub fn detections(&self) -> u64 {
        self.detections
    }

    /// Test one fix at epoch time `t` against the filter's predicted state and
    /// covariance. `fix_t` is the fix's own time, `pos`/`vel` the measurements the
    /// filter would get (position already moved to `t`).
    pub fn check(
        &mut self,
        t: f64,
        fix_t: f64,
        pos: &estimator::Measurement,
        vel: &estimator::Measurement,
        estimator: &Estimator,
        snap: &NavSnapshot,
    ) -> GnssCheck {
        let since_previous_s = self.last_fix_t.map_or(f64::INFINITY, |p| fix_t - p);
        let age_s = t - fix_t;
        if since_previous_s <= 0.0 || age_s > self.cfg.gnss_max_age_s {
            self.stale_run = self.stale_run.saturating_add(1);
            let mut change = None;
            if self.trusted && self.stale_run >= self.cfg.gnss_jump_count {
                change = Some(self.untrust(UntrustReason::Stale { count: self.stale_run }));
            }
            self.consistent_since = None;
            return GnssCheck {
                verdict: GnssVerdict::Reject(GnssRejection::Stale { since_previous_s, age_s }),
                change,
                nis: [f64::NAN; 2],
            };
        }
        self.stale_run = 0;
        self.last_fix_t = Some(fix_t);
        let nis = [nis_of(pos, estimator, snap), nis_of(vel, estimator, snap)];
        let jump = nis.iter().any(|n| !(*n <= self.cfg.gnss_jump_nis));
        if jump {
            self.jump_run = self.jump_run.saturating_add(1);
            self.consistent_since = None;
            let mut change = None;
            if self.trusted && self.jump_run >= self.cfg.gnss_jump_count {
                change = Some(self.untrust(UntrustReason::Jumps { count: self.jump_run }));
            }
            return GnssCheck {
                verdict: GnssVerdict::Reject(GnssRejection::Jump { nis_pos: nis[0], nis_vel: nis[1] }),
                change,
                nis,
            };
        }
        self.jump_run = 0;
        let w = self.cfg.gnss_window_fixes.max(1);
        if self.window.len() == w
            && let Some(old) = self.window.pop_front()
        {
            self.window_sum -= old;
        }
        self.window.push_back(nis[0] + nis[1]);
        // Re-summed once per window length: the running difference would drift.
        if self.window.len() == w {
            self.window_sum = self.window.iter().sum();
        } else {
            self.window_sum += nis[0] + nis[1];
        }
        // The threshold of a partly filled window (after start or a detection).
        let threshold = if self.window.len() == w {
            self.threshold
        } else {
            chi2_upper_quantile(6.0 * self.window.len() as f64, self.cfg.gnss_window_alpha)
        };
        let window_fails = self.window_sum > threshold;
        if self.trusted {
            if window_fails {
                let reason =
                    UntrustReason::Window { nis_sum: self.window_sum, threshold, fixes: self.window.len() };
                let change = self.untrust(reason);
                return GnssCheck {
                    verdict: GnssVerdict::Reject(GnssRejection::Untrusted),
                    change: Some(change),
                    nis,
                };
            }
            return GnssCheck { verdict: GnssVerdict::Accept, change: None, nis };
        }
        // Untrusted: count the consistent stretch.
        if window_fails {
            self.clear_window();
            self.consistent_since = None;
            return GnssCheck { verdict: GnssVerdict::Reject(GnssRejection::Untrusted), change: None, nis };
        }
        let since = *self.consistent_since.get_or_insert(fix_t);
        let consistent_s = fix_t - since;
        if consistent_s >= self.cfg.gnss_recover_s {
            self.trusted = true;
            self.consistent_since = None;
            return GnssCheck {
                verdict: GnssVerdict::Accept,
                change: Some(GnssTrustChange::Trusted { consistent_s }),
                nis,
            };
        }
        GnssCheck { verdict: GnssVerdict::Reject(GnssRejection::Untrusted), change: None, nis }
    }

    fn untrust(&mut self, reason: UntrustReason) -> GnssTrustChange {
        self.trusted = false;
        self.detections += 1;
        self.consistent_since = None;
        self.clear_window();
        GnssTrustChange::Untrusted(reason)
    }

    fn clear_window(&mut self) {
        self.window.clear();
        self.window_sum = 0.0;
    }
}

/// NIS νᵀS⁻¹ν of a measurement against the estimator's predicted state, without
/// updating it (S = H P Hᵀ + R, the filter's own model). NaN when the measurement
/// is invalid or S is not positive definite (the caller rejects a NaN).
#[must_use]
pub fn nis_of(m: &estimator::Measurement, est: &Estimator, snap: &NavSnapshot) -> f64 {
    let x = est.state();
    let p = est.covariance();
    let cfg = est.config();
    let noise = &cfg.measurement_noise;
    match *m {
        estimator::Measurement::GnssPosition { lat, lon, h, sigma_m } => {
            measurement::gnss_position(snap, x, (lat, lon, h), sigma_m, noise)
                .map_or(f64::NAN, |l| nis(&l, p))
        }
        estimator::Measurement::GnssVelocity { v_n, sigma_mps } => {
            measurement::gnss_velocity(snap, x, &v_n, sigma_mps, noise).map_or(f64::NAN, |l| nis(&l, p))
        }
        estimator::Measurement::LogOneComponent { v_long } => {
            measurement::log_one_component(snap, x, v_long, cfg, 1.0).map_or(f64::NAN, |l| nis(&l, p))
        }
        estimator::Measurement::LogTwoComponent { v_long, v_trans } => {
            measurement::log_two_component(snap, x, (v_long, v_trans), cfg, 1.0)
                .map_or(f64::NAN, |l| nis(&l, p))
        }
        estimator::Measurement::Height { h_ref } => {
            measurement::height(snap, x, h_ref, noise).map_or(f64::NAN, |l| nis(&l, p))
        }
    }
}

/// νᵀ (H P Hᵀ + R)⁻¹ ν, NaN if S is not positive definite.
#[allow(non_snake_case)]
#[must_use]
pub fn nis<const M: usize>(lin: &Linearized<M>, p: &StateMatrix) -> f64 {
    let S: SMatrix<f64, M, M> = lin.H * p * lin.H.transpose() + lin.R;
    let S = 0.5 * (S + S.transpose());
    S.cholesky().map_or(f64::NAN, |c| {
        let s: SVector<f64, M> = c.solve(&lin.nu);
        lin.nu.dot(&s)
    })
}

/// The (innovation, √S) of the first component of a linearized measurement.
#[allow(non_snake_case)]
#[must_use]
pub fn first_component<const M: usize>(lin: &Linearized<M>, p: &StateMatrix) -> (f64, f64) {
    let h: SMatrix<f64, 1, N> = lin.H.row(0).into_owned();
    let s = (h * p * h.transpose())[(0, 0)] + lin.R[(0, 0)];
    (lin.nu[0], s.max(0.0).sqrt())
}

/// The GNSS measurements of a fix as the filter takes them: the position moved
/// forward to the epoch time `t` along the fix's velocity (at 10 m/s, 10 ms of
/// lag is 0.1 m), the per-fix σ when finite.
#[must_use]
pub fn gnss_measurements(
    g: &GnssFix,
    fix_t: f64,
    t: f64,
    snap: &NavSnapshot,
) -> (estimator::Measurement, estimator::Measurement) {
    let lag = t - fix_t;
    let (mn, me) = estimator::nav::metres_per_radian(snap.lat, snap.h);
    let v = Vector3::from(g.v_n);
    let sigma = |s: f64| s.is_finite().then_some(s);
    (
        estimator::Measurement::GnssPosition {
            lat: g.lat + v.y * lag / mn,
            lon: g.lon + v.x * lag / me,
            h: g.h + v.z * lag,
            sigma_m: sigma(g.sigma_pos_n[0]),
        },
        estimator::Measurement::GnssVelocity { v_n: v, sigma_mps: sigma(g.sigma_vel_n[0]) },
    )
}
