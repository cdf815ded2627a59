//! A covariance to start from when no filter is running ("config + time"): the
//! filter's initial P, GNSS for the first `gnss_s`, then the log, on a straight
//! course — the filter's own recursion on that path ([`Cadence::Filter`]), i.e. the
//! P the navigator would hold at `t_s` had the ship kept its course.

use estimator::Estimator;
use estimator::state::StateMatrix;

use crate::error::AdvisorError;
use crate::motion::{Candidate, NavPoint};
use crate::predict::{Cadence, PredictorConfig, predict_augmented};
use crate::timeline::{Aiding, WindowState};

/// The P at `nav.t_s` (the point's time) after `gnss_s` of GNSS from t = 0 and the
/// log since, straight on `nav`'s heading and speed.
pub fn straight_course_prior(
    cfg: &PredictorConfig,
    nav: NavPoint,
    gnss_s: f64,
) -> Result<StateMatrix, AdvisorError> {
    if !(nav.t_s > 0.0 && nav.t_s.is_finite()) {
        return Err(AdvisorError::NavPoint { what: "t_s", value: nav.t_s });
    }
    if !(gnss_s >= 0.0 && gnss_s.is_finite()) {
        return Err(AdvisorError::Config { key: "gnss_s", value: gnss_s, why: "must be ≥ 0" });
    }
    let p0 = *Estimator::new(cfg.estimator)
        .map_err(|e| AdvisorError::Schedule(format!("estimator config: {e}")))?
        .augmented_covariance();
    // Chained in the augmented layout (the split of constant and Gauss–Markov parts
    // follows the path), reported at the end.
    let mut c = PredictorConfig { cadence: Cadence::Filter, sample_s: 1.0, ..*cfg };
    let at = |t_s| NavPoint { t_s, ..nav };
    let mut p = p0;
    let mut reported = estimator::state::reduce_covariance(&p0);
    let gnss_end = gnss_s.min(nav.t_s).floor();
    if gnss_end >= 1.0 {
        c.horizon_s = gnss_end;
        let r = predict_augmented(&c, &p, at(0.0), Aiding::Gnss, WindowState::Closed, &Candidate::STRAIGHT)?;
        (p, reported) = (r.p_end_augmented, r.p_end);
    }
    let rest = (nav.t_s - gnss_end).floor();
    if rest >= 1.0 {
        c.horizon_s = rest;
        let r =
            predict_augmented(&c, &p, at(gnss_end), Aiding::Log, WindowState::Closed, &Candidate::STRAIGHT)?;
        (p, reported) = (r.p_end_augmented, r.p_end);
    }
    let _ = p;
    Ok(reported)
}
