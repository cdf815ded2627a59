//! GNSS integrity (docs/faults.md, "GNSS integrity"): every fix is tested against the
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
//! 3. **Windowed innovation test**: Σ NIS (position + velocity, 6 dof a fix, 5
//!    when the receiver gives no vertical velocity) over the last
//!    `gnss_window_fixes` fixes against χ²_k(1 − `gnss_window_alpha`), k the
//!    window's degrees of freedom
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
    /// Σ NIS of each fix in the window and its degrees of freedom.
    window: VecDeque<(f64, u32)>,
    window_sum: f64,
    window_dof: u32,
    /// χ²_k threshold for the last k seen (k changes only when fixes with and
    /// without a vertical velocity mix).
    threshold_for: (u32, f64),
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
            window_dof: 0,
            threshold_for: (0, f64::NAN),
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

    /// The windowed test's threshold on Σ NIS for a full window of fixes with a
    /// vertical velocity (6 dof each).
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
        vel: Option<&estimator::Measurement>,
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
        // A fix without velocity (issue 16) tests its position only: NIS 0 over 0 dof.
        let nis = [nis_of(pos, estimator, snap), vel.map_or(0.0, |v| nis_of(v, estimator, snap))];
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
            && let Some((old, old_dof)) = self.window.pop_front()
        {
            self.window_sum -= old;
            self.window_dof -= old_dof;
        }
        let dof = (pos.dof() + vel.map_or(0, estimator::Measurement::dof)) as u32;
        self.window.push_back((nis[0] + nis[1], dof));
        self.window_dof += dof;
        // Re-summed once per window length: the running difference would drift.
        if self.window.len() == w {
            self.window_sum = self.window.iter().map(|(n, _)| n).sum();
        } else {
            self.window_sum += nis[0] + nis[1];
        }
        // The threshold of the window's dof (a partly filled window after start or
        // a detection, or fixes without a vertical velocity).
        let threshold = self.window_threshold_for(self.window_dof);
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
        self.window_dof = 0;
    }

    fn window_threshold_for(&mut self, dof: u32) -> f64 {
        if dof as usize == 6 * self.cfg.gnss_window_fixes.max(1) {
            return self.threshold;
        }
        if self.threshold_for.0 != dof {
            self.threshold_for = (dof, chi2_upper_quantile(f64::from(dof), self.cfg.gnss_window_alpha));
        }
        self.threshold_for.1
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
        estimator::Measurement::GnssPosition { lat, lon, h, sigma_m } if h.is_nan() => {
            measurement::gnss_position_horizontal(snap, x, (lat, lon), sigma_m, noise)
                .map_or(f64::NAN, |l| nis(&l, p))
        }
        estimator::Measurement::GnssPosition { lat, lon, h, sigma_m } => {
            measurement::gnss_position(snap, x, (lat, lon, h), sigma_m, noise)
                .map_or(f64::NAN, |l| nis(&l, p))
        }
        estimator::Measurement::GnssVelocity { v_n, sigma_mps } if v_n.z.is_nan() => {
            measurement::gnss_velocity_horizontal(snap, x, (v_n.x, v_n.y), sigma_mps, noise)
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
/// lag is 0.1 m), the per-fix σ when finite. A NaN vertical velocity (not given)
/// stays NaN in the velocity measurement (a horizontal-only update) and moves the
/// height by nothing.
#[must_use]
pub fn gnss_measurements(
    g: &GnssFix,
    fix_t: f64,
    t: f64,
    snap: &NavSnapshot,
) -> (estimator::Measurement, Option<estimator::Measurement>) {
    let lag = t - fix_t;
    let (mn, me) = estimator::nav::metres_per_radian(snap.lat, snap.h);
    let has_v = g.has_velocity();
    // Moved along the fix's own velocity, or the INS's when the fix has none
    // (issue 16: position-only fixes; the lag is at most one IMU interval).
    let v = if has_v { Vector3::from(g.v_n) } else { snap.v_n };
    let sigma = |s: f64| s.is_finite().then_some(s);
    let h = if g.has_height() { g.h + if v.z.is_nan() { 0.0 } else { v.z * lag } } else { f64::NAN };
    (
        estimator::Measurement::GnssPosition {
            lat: g.lat + v.y * lag / mn,
            lon: g.lon + v.x * lag / me,
            h,
            sigma_m: sigma(g.sigma_pos_n[0]),
        },
        has_v.then(|| estimator::Measurement::GnssVelocity {
            v_n: Vector3::from(g.v_n),
            sigma_mps: sigma(g.sigma_vel_n[0]),
        }),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use estimator::{EstimatorConfig, Measurement};
    use nalgebra::Matrix3;

    fn snapshot() -> NavSnapshot {
        NavSnapshot {
            t: 0.0,
            lat: 0.9,
            lon: 0.3,
            h: 0.0,
            v_n: Vector3::new(3.0, 4.0, 0.0),
            c_b_n: Matrix3::identity(),
            f_n: Vector3::new(0.0, 0.0, shared_types::earth::gravity(0.9, 0.0)),
            w_ib_b: Vector3::zeros(),
        }
    }

    /// Feeds fixes on the predicted position whose velocity is off by a constant
    /// giving a per-fix NIS of 20 (under the jump threshold 50) until the window
    /// test fires; returns (fixes, threshold) of the detection.
    fn detection(vu: f64) -> (usize, f64) {
        let snap = snapshot();
        let mut est = Estimator::new(EstimatorConfig::default()).expect("valid");
        est.predict(10.0, &snap).expect("valid");
        let pos = Measurement::GnssPosition { lat: snap.lat, lon: snap.lon, h: snap.h, sigma_m: None };
        let vel = |d: f64| Measurement::GnssVelocity { v_n: Vector3::new(3.0 + d, 4.0, vu), sigma_mps: None };
        let d = (20.0 / nis_of(&vel(1.0), &est, &snap)).sqrt();
        assert!((nis_of(&vel(d), &est, &snap) - 20.0).abs() < 1e-9);
        let mut m = GnssIntegrity::new(&IntegrityConfig::default());
        for k in 0..30 {
            let c = m.check(k as f64, k as f64, &pos, Some(&vel(d)), &est, &snap);
            if let Some(GnssTrustChange::Untrusted(UntrustReason::Window { threshold, fixes, .. })) = c.change
            {
                return (fixes, threshold);
            }
        }
        panic!("no detection");
    }

    #[test]
    fn the_window_counts_five_dof_for_a_fix_without_vertical_velocity() {
        // Expected thresholds: χ²_k(1 − 1e-8) of the window's dof, k = 5 per fix
        // without v_U (3 position + 2 velocity), 6 with it (chi2.rs).
        let alpha = IntegrityConfig::default().gnss_window_alpha;
        let (n5, t5) = detection(f64::NAN);
        assert_eq!(t5, chi2_upper_quantile(5.0 * n5 as f64, alpha));
        let (n6, t6) = detection(0.0);
        assert_eq!(t6, chi2_upper_quantile(6.0 * n6 as f64, alpha));
        // The same NIS per fix against a lower threshold: detected no later.
        assert!(n5 <= n6, "{n5} vs {n6}");
    }
}
