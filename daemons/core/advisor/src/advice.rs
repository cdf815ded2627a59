//! The [`Advice`] message of a ranking: what the supervisor publishes
//! (shared-types `sinsd.Advice.v1`). Pure, so the daemon only adds the plumbing.

use shared_types::messages::{Advice, Header, TIME_NONE_NS};
use shared_types::units::seconds_to_ns;

use crate::rank::Ranking;
use crate::timeline::{Aiding, WindowState};

/// What the message says besides the ranking.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdviceContext {
    /// Decision time (the covariance's epoch) \[s\], sensor clock.
    pub t_s: f64,
    /// Heading σ of the filter at the decision \[rad\].
    pub heading_sigma_now: f64,
    /// The window state at the decision.
    pub window: WindowState,
    /// The mode assumed.
    pub aiding: Aiding,
    /// Estimated end of the last completed turn \[s\], if any.
    pub last_turn_end_s: Option<f64>,
    /// Wall-clock time the ranking took \[ns\].
    pub compute_ns: u64,
}

/// The message of `r` (best candidate vs the straight course).
#[must_use]
pub fn advice_message(r: &Ranking, ctx: &AdviceContext) -> Advice {
    let mut m = Advice {
        header: Header { sensor_time_ns: seconds_to_ns(ctx.t_s), ..Header::default() },
        heading_sigma_now: ctx.heading_sigma_now,
        horizon_ns: seconds_to_ns(r.score_horizon_s),
        last_turn_end_ns: ctx.last_turn_end_s.map_or(TIME_NONE_NS, seconds_to_ns),
        window_end_ns: match ctx.window {
            WindowState::OpenUntil(end) => seconds_to_ns(end),
            WindowState::Closed => TIME_NONE_NS,
        },
        compute_ns: ctx.compute_ns,
        candidates: u32::try_from(r.ranked.len()).unwrap_or(u32::MAX),
        ..Advice::default()
    };
    m.header.set(Advice::WINDOW_OPEN, matches!(ctx.window, WindowState::OpenUntil(_)));
    m.header.set(Advice::GNSS_MODE, ctx.aiding == Aiding::Gnss);
    if let Some(b) = r.best() {
        m.best_angle = b.candidate.angle_deg.to_radians();
        m.best_rate = if b.candidate.turns() { b.candidate.rate_dps.to_radians() } else { 0.0 };
        m.best_delay_ns = seconds_to_ns(b.candidate.delay_s);
        m.heading_sigma_rms_best = b.heading_rms;
        m.drift_sigma_best = b.drift_end;
        m.bias_sigma_best = b.bias_end;
    }
    if let Some(s) = &r.baseline {
        m.heading_sigma_rms_straight = s.heading_rms;
        m.drift_sigma_straight = s.drift_end;
        m.bias_sigma_straight = s.bias_end;
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Candidate, NavPoint, PredictorConfig, rank};
    use estimator::{Estimator, EstimatorConfig};

    #[test]
    fn the_message_carries_the_best_candidate_and_the_baseline() {
        // A short horizon (10 min) from the filter's initial P in log mode: enough
        // for the turn to beat the straight course on heading (the turn's
        // centripetal acceleration makes the heading observable, error-model.md §6).
        let cfg = PredictorConfig { horizon_s: 600.0, ..PredictorConfig::default() };
        let p0 = *Estimator::new(EstimatorConfig::default()).expect("config").covariance();
        let nav = NavPoint { t_s: 100.0, lat: 1.0, lon: 0.5, h: 0.0, speed_mps: 10.0, heading: 0.5 };
        let cands = [Candidate::STRAIGHT, Candidate { angle_deg: -90.0, rate_dps: 1.0, delay_s: 0.0 }];
        let r = rank(&cfg, &p0, nav, Aiding::Log, WindowState::Closed, &cands, 600.0).expect("rank");
        let ctx = AdviceContext {
            t_s: 100.0,
            heading_sigma_now: 0.01,
            window: WindowState::OpenUntil(5000.0),
            aiding: Aiding::Log,
            last_turn_end_s: None,
            compute_ns: 1234,
        };
        let m = advice_message(&r, &ctx);
        let best = r.best().expect("best");
        assert_eq!(m.best_angle, best.candidate.angle_deg.to_radians());
        assert_eq!(m.heading_sigma_rms_best, best.heading_rms);
        let base = r.baseline.as_ref().expect("baseline");
        assert_eq!(m.heading_sigma_rms_straight, base.heading_rms);
        assert!(m.heading_sigma_rms_best <= m.heading_sigma_rms_straight);
        assert_eq!((m.candidates, m.compute_ns), (2, 1234));
        assert_eq!(m.header.sensor_time_ns, 100_000_000_000);
        assert_eq!(m.window_end_ns, 5_000_000_000_000);
        assert!(m.window_open() && !m.header.has(Advice::GNSS_MODE));
        assert_eq!(m.last_turn_end_ns, TIME_NONE_NS);
    }
}
