//! The paper's case (method.md "Simulation case", Figs. 4–5): at t = 2 h, after
//! 0.3 h of GNSS and 1.7 h of log on a straight course, the advisor must rank a 90°
//! turn above a 10° turn and a 1°/s turn above a 0.15°/s one, and its relative σ of
//! the horizontal drifts must show the paper's contrast (90°: sharp drop; 10°:
//! "practically does not estimate the drifts").

use crate::common;

use advisor::{Aiding, Candidate, PredictorConfig, WindowState, rank};
use shared_types::units::HOUR;

#[test]
fn paper_case_ranks_90_above_10_and_fast_above_slow() {
    let t0 = 2.0 * HOUR;
    let p0 = common::paper_prior(t0);
    let nav = common::paper_nav(t0);
    let cfg = PredictorConfig { yaw_rms_rad: common::paper_yaw_rms(), ..PredictorConfig::default() };
    let c90 = Candidate { angle_deg: 90.0, rate_dps: 1.0, delay_s: 0.0 };
    let c10 = Candidate { angle_deg: 10.0, rate_dps: 1.0, delay_s: 0.0 };
    let c90s = Candidate { angle_deg: 90.0, rate_dps: 0.15, delay_s: 0.0 };
    let cands = [Candidate::STRAIGHT, c10, c90, c90s];
    let r = rank(&cfg, &p0, nav, Aiding::Log, WindowState::Closed, &cands, 6.0 * HOUR).expect("rank");
    for a in &r.ranked {
        eprintln!(
            "{:<22} heading RMS {:.3}′  drift σ x,y at +6 h {:.4} {:.4} °/h  bias σ {:.2e} {:.2e}",
            a.candidate.label(),
            a.heading_rms.to_degrees() * 60.0,
            a.drift_end[0].to_degrees() * 3600.0,
            a.drift_end[1].to_degrees() * 3600.0,
            a.bias_end[0],
            a.bias_end[1]
        );
    }
    let pos = |c: &Candidate| r.rank_of(c).expect("ranked");
    assert!(pos(&c90) < pos(&c10), "90° must rank above 10°");
    assert!(pos(&c90) < pos(&c90s), "1°/s must rank above 0.15°/s");
    assert!(pos(&c10) < pos(&Candidate::STRAIGHT), "any turn beats no turn");

    // Relative σ √(P/P0) of the horizontal drifts 3 h after the turn end, P0 at the
    // turn start (the normalisation of docs/paper-reproduction.md). Independent
    // reference: the filter's own values in the simulated runs of that document
    // (seed 1, Gauss–Markov error model of issue 17): 90° at 1°/s 0.257 / 0.366,
    // 10° 0.841 / 0.899, 90° at 0.15°/s 0.260 / 0.361 (before issue 17, random
    // walks: 0.358 / 0.506, 0.908 / 0.976, 0.369 / 0.513). The predictor must
    // reproduce them within 10 %.
    let sd0 = |i: usize| p0[(9 + i, 9 + i)].sqrt();
    let ratio = |c: &Candidate| {
        let a = &r.ranked[pos(c)];
        let t = a.curve.turn_span.1 + 3.0 * HOUR;
        let k = a.curve.t_s.iter().position(|&ti| ti >= t - 1e-6).expect("sample after the window");
        [a.curve.drift_xy[k][0] / sd0(0), a.curve.drift_xy[k][1] / sd0(1)]
    };
    for (c, want) in [(c90, [0.257, 0.366]), (c10, [0.841, 0.899]), (c90s, [0.260, 0.361])] {
        let got = ratio(&c);
        eprintln!(
            "{}: relative drift σ at t_e + 3 h {:.3} {:.3} (filter in simulation {want:?})",
            c.label(),
            got[0],
            got[1]
        );
        for k in 0..2 {
            assert!(
                (got[k] / want[k] - 1.0).abs() < 0.10,
                "{} axis {k}: {} vs {}",
                c.label(),
                got[k],
                want[k]
            );
        }
    }
}
