//! Candidate maneuvers, their predictions and the ranking.
//!
//! Score: the RMS of the predicted heading σ over the scoring horizon (default the
//! next 6 h) — the heading is what the bridge uses, and on a log the heading error
//! is set by the east drift through gyrocompassing (α ≈ −dw_E/(Ω cos φ), method.md
//! "Kalman filter"), so it carries the drift observability the turn buys. Ties
//! (equal to 1e-6 relative) go to the smaller, then the earlier, turn.

use estimator::state::StateMatrix;

use crate::error::AdvisorError;
use crate::motion::{Candidate, NavPoint};
use crate::predict::{PredictorConfig, SigmaCurve, predict};
use crate::timeline::{Aiding, WindowState};

/// The heading changes the issue asks for, each to both sides (deg).
pub const ANGLES_DEG: [f64; 5] = [30.0, 60.0, 90.0, 135.0, 180.0];

/// No turn, then ±30/60/90/135/180° at `rate_dps`, for each delay in `delays_s`.
#[must_use]
pub fn standard_candidates(rate_dps: f64, delays_s: &[f64]) -> Vec<Candidate> {
    let mut v = vec![Candidate::STRAIGHT];
    for &delay_s in delays_s {
        for a in ANGLES_DEG {
            for sign in [1.0, -1.0] {
                v.push(Candidate { angle_deg: sign * a, rate_dps, delay_s });
            }
        }
    }
    v
}

/// One candidate's prediction and score.
#[derive(Debug, Clone, PartialEq)]
pub struct Assessment {
    /// The candidate.
    pub candidate: Candidate,
    /// Its σ curves.
    pub curve: SigmaCurve,
    /// RMS heading σ over the scoring horizon \[rad\].
    pub heading_rms: f64,
    /// Drift σ x, y at the end of the scoring horizon \[rad/s\].
    pub drift_end: [f64; 2],
    /// Bias σ x, y at the end of the scoring horizon \[m/s²\].
    pub bias_end: [f64; 2],
}

/// All candidates, best first, and the straight-course baseline.
#[derive(Debug, Clone, PartialEq)]
pub struct Ranking {
    /// Best first.
    pub ranked: Vec<Assessment>,
    /// The no-turn prediction (also inside `ranked` if it was a candidate).
    pub baseline: Option<Assessment>,
    /// The scoring horizon \[s\].
    pub score_horizon_s: f64,
}

impl Ranking {
    /// The best candidate.
    #[must_use]
    pub fn best(&self) -> Option<&Assessment> {
        self.ranked.first()
    }

    /// Rank of the candidate equal to `c` (0 = best).
    #[must_use]
    pub fn rank_of(&self, c: &Candidate) -> Option<usize> {
        self.ranked.iter().position(|a| a.candidate == *c)
    }
}

fn value_at_or_before<T: Copy>(t: &[f64], v: &[T], t_end: f64) -> Option<T> {
    t.iter().zip(v).filter(|(ti, _)| **ti <= t_end + 1e-9).map(|(_, x)| *x).last()
}

/// Predict and score every candidate.
pub fn rank(
    cfg: &PredictorConfig,
    p0: &StateMatrix,
    nav: NavPoint,
    aiding: Aiding,
    window: WindowState,
    candidates: &[Candidate],
    score_horizon_s: f64,
) -> Result<Ranking, AdvisorError> {
    if !(score_horizon_s > 0.0 && score_horizon_s <= cfg.horizon_s) {
        return Err(AdvisorError::Config {
            key: "score_horizon_s",
            value: score_horizon_s,
            why: "must be in (0, horizon_s]",
        });
    }
    for (index, c) in candidates.iter().enumerate() {
        let bad = |what, value, why| Err(AdvisorError::Candidate { index, what, value, why });
        if !c.angle_deg.is_finite() || c.angle_deg.abs() > 360.0 {
            return bad("angle_deg", c.angle_deg, "must be within ±360°");
        }
        if c.turns() && !(c.rate_dps > 0.0 && c.rate_dps <= 10.0) {
            return bad("rate_dps", c.rate_dps, "must be in (0, 10] °/s");
        }
        if !(c.delay_s >= 0.0 && c.delay_s < cfg.horizon_s) {
            return bad("delay_s", c.delay_s, "must be in [0, horizon_s)");
        }
    }
    let t_end = nav.t_s + score_horizon_s;
    let assess = |c: &Candidate| -> Result<Assessment, AdvisorError> {
        let curve = predict(cfg, p0, nav, aiding, window, c)?;
        Ok(Assessment {
            candidate: *c,
            heading_rms: curve.heading_rms(t_end),
            drift_end: value_at_or_before(&curve.t_s, &curve.drift_xy, t_end).unwrap_or([f64::NAN; 2]),
            bias_end: value_at_or_before(&curve.t_s, &curve.bias_xy, t_end).unwrap_or([f64::NAN; 2]),
            curve,
        })
    };
    let mut ranked = candidates.iter().map(assess).collect::<Result<Vec<_>, _>>()?;
    ranked.sort_by(|a, b| {
        let rel = (a.heading_rms - b.heading_rms) / a.heading_rms.max(b.heading_rms);
        if rel.abs() > 1e-6 {
            a.heading_rms.total_cmp(&b.heading_rms)
        } else {
            a.candidate
                .angle_deg
                .abs()
                .total_cmp(&b.candidate.angle_deg.abs())
                .then(a.candidate.delay_s.total_cmp(&b.candidate.delay_s))
        }
    });
    let baseline = match ranked.iter().find(|a| !a.candidate.turns()) {
        Some(a) => Some(a.clone()),
        None => Some(assess(&Candidate::STRAIGHT)?),
    };
    Ok(Ranking { ranked, baseline, score_horizon_s })
}
