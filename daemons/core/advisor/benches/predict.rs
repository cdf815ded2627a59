//! Cost of one advice: every standard candidate (no turn, ±30/60/90/135/180° at
//! 1°/s now) predicted over 6 h on the paper's case at t = 2 h with the default
//! coarse cadence, and one candidate alone. `cargo bench -p advisor --bench predict`.

use advisor::{
    Aiding, Candidate, NavPoint, PredictorConfig, WindowState, predict, rank, standard_candidates,
};
use criterion::{Criterion, criterion_group, criterion_main};
use estimator::{Estimator, EstimatorConfig};
use std::hint::black_box;

fn paper_nav(t_s: f64) -> NavPoint {
    NavPoint {
        t_s,
        lat: 59.9f64.to_radians(),
        lon: 30.3f64.to_radians(),
        h: 0.0,
        speed_mps: 10.0,
        heading: 30f64.to_radians(),
    }
}

fn bench(c: &mut Criterion) {
    let mut cfg = PredictorConfig::default();
    let p_init = *Estimator::new(EstimatorConfig::default()).expect("config").covariance();
    cfg.horizon_s = 1080.0;
    let g = predict(&cfg, &p_init, paper_nav(0.0), Aiding::Gnss, WindowState::Closed, &Candidate::STRAIGHT)
        .expect("gnss");
    cfg.horizon_s = 7200.0 - 1080.0;
    let l =
        predict(&cfg, &g.p_end, paper_nav(1080.0), Aiding::Log, WindowState::Closed, &Candidate::STRAIGHT)
            .expect("log");
    let p0 = l.p_end;
    let cfg = PredictorConfig::default();
    let nav = paper_nav(7200.0);
    let cands = standard_candidates(1.0, &[0.0]);
    let mut grp = c.benchmark_group("advisor");
    grp.sample_size(10);
    grp.bench_function("one_candidate_90deg_6h", |b| {
        let c90 = Candidate { angle_deg: 90.0, rate_dps: 1.0, delay_s: 0.0 };
        b.iter(|| {
            black_box(predict(&cfg, &p0, nav, Aiding::Log, WindowState::Closed, &c90).expect("predict"))
        });
    });
    grp.bench_function("advice_11_candidates_6h", |b| {
        b.iter(|| {
            black_box(
                rank(&cfg, &p0, nav, Aiding::Log, WindowState::Closed, &cands, 6.0 * 3600.0).expect("rank"),
            )
        });
    });
    grp.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
