//! `sinsctl advise`: which turn, when, buys how much accuracy
//! (docs/advisor.md). From a `nav.toml` and a time: the filter's covariance the ship
//! would hold after GNSS for `--gnss-h` and the log since on a straight course
//! (`advisor::straight_course_prior`), then every candidate predicted over the
//! horizon and ranked by the RMS heading σ. Prints a table; `--plot DIR` writes the
//! predicted σ curves (the paper's Figs. 4–5 for the chosen candidates). With
//! `--state EST INTEG` the covariance and the decision point come from a running
//! (or stopped) system's state files instead.

use std::io::Write;
use std::path::{Path, PathBuf};

use advisor::{
    Aiding, Candidate, NavPoint, PredictorConfig, Ranking, WindowState, rank, standard_candidates,
    straight_course_prior,
};
use anyhow::Context;
use report::plot::{Decorations, Panel, Series, draw_figure};
use shared_types::units::{DEG_PER_HOUR, HOUR};

use pipeline::config::RunConfig;

/// What `sinsctl advise` was asked.
#[derive(Debug, Clone)]
pub struct AdviseArgs {
    /// `nav.toml`: the filter, detector and window configuration; `[initial]` gives
    /// the position, heading and speed unless overridden.
    pub config: PathBuf,
    /// Decision time \[h\] since the start of the run.
    pub time_h: f64,
    /// GNSS (observation mode) for this long from the start \[h\].
    pub gnss_h: f64,
    /// Heading at the decision \[deg\] (default `[initial] heading_deg`).
    pub heading_deg: Option<f64>,
    /// Speed through the water \[m/s\] (default the `[initial]` horizontal speed).
    pub speed_mps: Option<f64>,
    /// Turn rate of the candidates \[deg/s\].
    pub rate_dps: f64,
    /// Delays of the candidate turns \[min\].
    pub delays_min: Vec<f64>,
    /// Prediction and scoring horizon \[h\].
    pub horizon_h: f64,
    /// RMS of the yaw oscillation about the course \[deg\].
    pub yaw_rms_deg: f64,
    /// GNSS instead of the log over the horizon.
    pub gnss: bool,
    /// Write the σ curves as PNG into this directory.
    pub plot: Option<PathBuf>,
    /// A running system's state instead of config + time: the estimator's and the
    /// integrator's `state_file`s (docs/daemons.md, "Restart").
    pub state: Option<(PathBuf, PathBuf)>,
}

/// The decision point and covariance from the daemons' state files: P from the
/// estimator's (column-major 25 × 25 augmented, reduced to the 17 totals), position, velocity and attitude from the
/// integrator's (heading from `C_o^n = C_b^n (C_b^o)ᵀ`, conventions.rs), the time
/// from the estimator's. The schedule is not persisted: a restarted system starts
/// with the window closed (pipeline `EstimatorNode::restore`), so is the prediction.
fn from_state(
    cfg: &RunConfig,
    est: &Path,
    integ: &Path,
) -> anyhow::Result<(NavPoint, estimator::state::StateMatrix)> {
    // `read`, not `load`: a refused file is reported and left where it is (a
    // daemon's `load` would move it aside).
    let e: pipeline::persist::EstimatorState =
        sinsd::persist::read(est)?.with_context(|| format!("{}: no estimator state file", est.display()))?;
    let i: pipeline::persist::IntegratorState = sinsd::persist::read(integ)?
        .with_context(|| format!("{}: no integrator state file", integ.display()))?;
    // The file holds the augmented covariance (issue 17); the advisor takes the
    // reported (17-state) one, as the estimator's Covariance message carries it.
    let n = estimator::state::N_AUG;
    anyhow::ensure!(e.p.len() == n * n, "{}: {} covariance entries, not {}", est.display(), e.p.len(), n * n);
    let p = estimator::state::reduce_covariance(&estimator::state::AugMatrix::from_column_slice(&e.p));
    let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        i.q_b_n[0], i.q_b_n[1], i.q_b_n[2], i.q_b_n[3],
    ));
    let c_o_n = q.to_rotation_matrix().into_inner() * cfg.imu.mounting().c_b_o.transpose();
    let att = shared_types::conventions::Attitude::from_c_o_n(&c_o_n);
    let nav = NavPoint {
        t_s: e.t_s,
        lat: i.lat,
        lon: i.lon,
        h: i.h,
        speed_mps: i.v_n[0].hypot(i.v_n[1]),
        heading: att.heading,
    };
    Ok((nav, p))
}

/// Run the advisor and print the table to `out`; returns the ranking.
pub fn advise(a: &AdviseArgs, out: &mut impl Write) -> anyhow::Result<Ranking> {
    let cfg = RunConfig::from_file(&a.config)?;
    for (name, v, lo, hi) in [
        ("--time-h", a.time_h, 1.0 / 3600.0, 240.0),
        ("--gnss-h", a.gnss_h, 0.0, 240.0),
        ("--rate-dps", a.rate_dps, 1e-3, 10.0),
        ("--horizon-h", a.horizon_h, 0.1, 48.0),
        ("--yaw-rms-deg", a.yaw_rms_deg, 0.0, 10.0),
    ] {
        anyhow::ensure!(v.is_finite() && v >= lo && v <= hi, "{name} {v} is outside [{lo}, {hi}]");
    }
    let i = &cfg.initial;
    // With an alignment `[initial]` holds no attitude or speed, and perhaps no
    // position: the ship's state must come from the options then.
    if i.align != pipeline::config::AlignMode::Given {
        anyhow::ensure!(
            i.position_known() && a.heading_deg.is_some() && a.speed_mps.is_some(),
            "nav.toml aligns itself ([initial] align = \"{}\"): give --heading-deg and --speed-mps, \
             and the position in [initial] (lat_deg, lon_deg, h_m)",
            i.align.name()
        );
    }
    let nav = NavPoint {
        t_s: (a.time_h * HOUR).round(),
        lat: i.lat_deg.to_radians(),
        lon: i.lon_deg.to_radians(),
        h: i.h_m,
        speed_mps: a.speed_mps.unwrap_or(i.ve_mps.hypot(i.vn_mps)),
        heading: a.heading_deg.unwrap_or(i.heading_deg).to_radians(),
    };
    let pc = PredictorConfig {
        horizon_s: (a.horizon_h * HOUR / 60.0).round() * 60.0,
        yaw_rms_rad: a.yaw_rms_deg.to_radians(),
        ..advisor::from_run_config(&cfg, false)?
    };
    let start = std::time::Instant::now();
    let (nav, p0) = match &a.state {
        Some((est, integ)) => from_state(&cfg, est, integ)?,
        None => (
            nav,
            straight_course_prior(&pc, nav, a.gnss_h * HOUR).context("covariance at the decision time")?,
        ),
    };
    let prior_s = start.elapsed().as_secs_f64();
    let delays: Vec<f64> = a.delays_min.iter().map(|m| m * 60.0).collect();
    let cands = standard_candidates(a.rate_dps, &delays);
    let aiding = if a.gnss { Aiding::Gnss } else { Aiding::Log };
    let start = std::time::Instant::now();
    let r = rank(&pc, &p0, nav, aiding, WindowState::Closed, &cands, pc.horizon_s)?;
    let rank_s = start.elapsed().as_secs_f64();
    write_table(&r, a, out)?;
    writeln!(
        out,
        "\n{} candidates predicted in {:.3} s ({:.1} ms each); the covariance at the decision time took {:.2} s",
        cands.len(),
        rank_s,
        1e3 * rank_s / cands.len() as f64,
        prior_s
    )?;
    if let Some(dir) = &a.plot {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let path = dir.join("advisor-sigma.png");
        plot(&r, &path, a)?;
        writeln!(out, "plot: {}", path.display())?;
    }
    Ok(r)
}

fn arcmin(rad: f64) -> f64 {
    rad.to_degrees() * 60.0
}

fn write_table(r: &Ranking, a: &AdviseArgs, out: &mut impl Write) -> anyhow::Result<()> {
    let base = r.baseline.as_ref().context("no straight-course baseline")?;
    writeln!(
        out,
        "Decision at t = {:.2} h ({} mode, GNSS for the first {:.2} h); score: RMS heading σ over the next {:.1} h",
        a.time_h,
        if a.gnss { "GNSS" } else { "log" },
        a.gnss_h,
        r.score_horizon_s / HOUR
    )?;
    writeln!(
        out,
        "\n| rank | candidate | heading σ RMS, ′ | vs straight | drift σ x, y at end, °/h | bias σ x, y at end, m/s² |"
    )?;
    writeln!(out, "|---|---|---|---|---|---|")?;
    for (k, s) in r.ranked.iter().enumerate() {
        writeln!(
            out,
            "| {} | {} | {:.2} | {:+.1} % | {:.4}, {:.4} | {:.1e}, {:.1e} |",
            k + 1,
            s.candidate.label(),
            arcmin(s.heading_rms),
            100.0 * (s.heading_rms / base.heading_rms - 1.0),
            s.drift_end[0] / DEG_PER_HOUR,
            s.drift_end[1] / DEG_PER_HOUR,
            s.bias_end[0],
            s.bias_end[1]
        )?;
    }
    Ok(())
}

/// The curves plotted: the straight course, the best candidate, and the starboard
/// 30° and 90° turns without delay (each once).
fn plotted(r: &Ranking, rate_dps: f64) -> Vec<&advisor::Assessment> {
    let mut want: Vec<Candidate> = vec![Candidate::STRAIGHT];
    if let Some(b) = r.best() {
        want.push(b.candidate);
    }
    for angle_deg in [30.0, 90.0] {
        want.push(Candidate { angle_deg, rate_dps, delay_s: 0.0 });
    }
    let mut v: Vec<&advisor::Assessment> = Vec::new();
    for c in want {
        if let Some(a) = r.ranked.iter().find(|a| a.candidate == c)
            && !v.iter().any(|x| x.candidate == c)
        {
            v.push(a);
        }
    }
    v
}

fn plot(r: &Ranking, path: &Path, a: &AdviseArgs) -> anyhow::Result<()> {
    let chosen = plotted(r, a.rate_dps);
    let series = |f: &dyn Fn(&advisor::SigmaCurve) -> Vec<f64>| -> Vec<Series> {
        chosen
            .iter()
            .map(|s| Series {
                label: s.candidate.label(),
                points: s.curve.t_s.iter().copied().zip(f(&s.curve)).collect(),
            })
            .collect()
    };
    let panels = vec![
        Panel {
            title: "heading error σ".into(),
            y_label: "arcmin".into(),
            series: series(&|c| c.heading.iter().map(|v| arcmin(*v)).collect()),
            log_y: false,
        },
        Panel {
            title: "gyro drift σ, IMU x".into(),
            y_label: "deg/h".into(),
            series: series(&|c| c.drift_xy.iter().map(|v| v[0] / DEG_PER_HOUR).collect()),
            log_y: false,
        },
        Panel {
            title: "gyro drift σ, IMU y".into(),
            y_label: "deg/h".into(),
            series: series(&|c| c.drift_xy.iter().map(|v| v[1] / DEG_PER_HOUR).collect()),
            log_y: false,
        },
        Panel {
            title: "accelerometer bias σ, IMU x and y, straight and best (log scale)".into(),
            y_label: "m/s²".into(),
            series: chosen
                .iter()
                .take(2)
                .flat_map(|s| {
                    [0, 1].map(|k| Series {
                        label: format!("{} {}", s.candidate.label(), ["x", "y"][k]),
                        points: s
                            .curve
                            .t_s
                            .iter()
                            .copied()
                            .zip(s.curve.bias_xy.iter().map(|v| v[k]))
                            .collect(),
                    })
                })
                .collect(),
            log_y: true,
        },
    ];
    let t0 = chosen.first().and_then(|s| s.curve.t_s.first().copied()).unwrap_or(0.0);
    let t1 = chosen.first().and_then(|s| s.curve.t_s.last().copied()).unwrap_or(t0 + 1.0);
    let shaded: Vec<(f64, f64)> = chosen.iter().map(|s| s.curve.turn_span).filter(|(s, e)| e > s).collect();
    let deco = Decorations { t_range_s: (t0, t1), shaded_s: shaded, markers_s: Vec::new() };
    draw_figure(path, "sinsctl advise: predicted 1σ after each candidate maneuver", &panels, &deco)?;
    Ok(())
}
