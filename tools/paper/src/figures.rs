//! The document's PNG figures, drawn with the report crate's plotting helpers
//! (time in hours, turn shaded, bundled font).

use std::path::Path;

use report::plot::{Decorations, Panel, Series, decimate, draw_figure};
use shared_types::units::HOUR;

use crate::harness::{RunResult, Sample, StudyError};
use crate::metrics::{self, Pick};
use crate::montecarlo::NeesSeries;
use crate::study::{CaseResult, StudyResults};

/// A written figure: file name (relative to the figure directory) and caption.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File name.
    pub file: String,
    /// Caption (Markdown).
    pub caption: String,
}

/// Most points per drawn series: min/max pairs per bucket keep the envelope, and
/// fewer line segments keep each PNG under ~150 KB (they are committed).
const MAX_POINTS: usize = 600;

fn series(label: &str, samples: &[Sample], pick: impl Fn(&Sample) -> f64) -> Series {
    let pts: Vec<(f64, f64)> = samples.iter().map(|s| (s.t_s, pick(s))).collect();
    Series { label: label.into(), points: decimate(&pts, MAX_POINTS) }
}

fn deco(c: &CaseResult) -> Decorations {
    Decorations {
        t_range_s: (c.case.scenario.start_time_s, c.case.end()),
        shaded_s: vec![(c.case.turn_start(), c.case.turn_end())],
        markers_s: [
            c.case.scenario.gnss.available_until_s.unwrap_or(f64::NAN),
            c.case.turn_end() + 3.0 * HOUR,
        ]
        .into_iter()
        .filter(|t| t.is_finite() && *t < c.case.end())
        .collect(),
    }
}

fn draw(dir: &Path, file: &str, title: &str, panels: &[Panel], d: &Decorations) -> Result<(), StudyError> {
    let path = dir.join(file);
    draw_figure(&path, title, panels, d)
        .map_err(|e| StudyError::Output { what: path.display().to_string(), message: e.to_string() })?;
    crate::palette::to_palette(&path)
        .map_err(|e| StudyError::Output { what: path.display().to_string(), message: e.to_string() })
}

/// σ(t)/σ(turn start) for each listed case, one panel per axis.
fn sigma_ratio_figure(
    dir: &Path,
    res: &StudyResults,
    file: &str,
    what: &str,
    whats: &str,
    picks: [Pick; 2],
) -> Result<Option<Figure>, StudyError> {
    let names = ["10deg-1dps-1c", "90deg-1dps-1c", "180deg-1dps-1c", "90deg-0.15dps-1c"];
    let labels = ["10° at 1°/s", "90° at 1°/s", "180° at 1°/s", "90° at 0.15°/s"];
    let mut panels = Vec::new();
    let Some(main) = res.case("90deg-1dps-1c") else { return Ok(None) };
    for (axis, pick) in ["x", "y"].iter().zip(picks) {
        let mut ss = Vec::new();
        for (n, l) in names.iter().zip(labels) {
            if let Some(c) = res.case(n)
                && let Some(r) = c.run("maneuver")
            {
                let s0 = metrics::value_at(&r.samples, c.case.turn_start(), pick);
                ss.push(series(l, &r.samples, |s| pick(s) / s0));
            }
        }
        panels.push(Panel {
            title: format!("{what} {axis}: σ(t) / σ(turn start)"),
            y_label: "relative σ".into(),
            series: ss,
            log_y: false,
        });
    }
    draw(
        dir,
        file,
        &format!("Relative σ of the {whats} (single runs, seed 1, one-component log)"),
        &panels,
        &deco(main),
    )?;
    Ok(Some(Figure {
        file: file.into(),
        caption: format!(
            "Relative σ √(P/P0) of the {whats} x, y with P0 = P at the start of the turn (t = 2 h), for 10°, 90°, 180° at 1°/s \
             and 90° at 0.15°/s (method.md Figs. 4–5). Grey: the 90° turn; thin lines: end of GNSS (0.3 h) and end of the \
             estimation window (turn end + 3 h)."
        ),
    }))
}

/// Estimation errors of 90° vs 10° with the 90° run's ±σ.
fn error_figure(
    dir: &Path,
    res: &StudyResults,
    file: &str,
    what: &str,
    unit: &str,
    err: [Pick; 2],
    sig: [Pick; 2],
) -> Result<Option<Figure>, StudyError> {
    let (Some(c90), Some(c10)) = (res.case("90deg-1dps-1c"), res.case("10deg-1dps-1c")) else {
        return Ok(None);
    };
    let (Some(r90), Some(r10)) = (c90.run("maneuver"), c10.run("maneuver")) else { return Ok(None) };
    let panels: Vec<Panel> = ["x", "y"]
        .iter()
        .zip(err.into_iter().zip(sig))
        .map(|(axis, (e, s))| Panel {
            title: format!("{what} {axis}: estimate − truth"),
            y_label: unit.into(),
            series: vec![
                series("90° turn", &r90.samples, e),
                series("10° turn", &r10.samples, e),
                series("+σ (90°)", &r90.samples, s),
                series("−σ (90°)", &r90.samples, |x| -s(x)),
            ],
            log_y: false,
        })
        .collect();
    draw(dir, file, &format!("{what} estimation errors (single runs, seed 1)"), &panels, &deco(c90))?;
    Ok(Some(Figure {
        file: file.into(),
        caption: format!(
            "{what} estimation error (estimate − truth, IMU axes) after a 90° and a 10° turn at 1°/s at t = 2 h, with the \
             filter's ±1σ of the 90° run; maneuver estimation on, one-component log."
        ),
    }))
}

fn attitude_figure(dir: &Path, c: &CaseResult, file: &str, what: &str) -> Result<Option<Figure>, StudyError> {
    let (Some(on), Some(off)) = (c.run("maneuver"), c.run("no-maneuver")) else { return Ok(None) };
    let names = ["heading", "pitch", "roll"];
    let panels: Vec<Panel> = metrics::HPR_ERR
        .iter()
        .zip(names)
        .map(|(p, n)| Panel {
            title: format!("{n} error, computed − true"),
            y_label: "arcmin".into(),
            series: vec![
                series("maneuver estimation", &on.samples, |s| p(s) * 60.0),
                series("frozen (no maneuver estimation)", &off.samples, |s| p(s) * 60.0),
            ],
            log_y: false,
        })
        .collect();
    draw(dir, file, &format!("Attitude errors, {what} (single run, seed {})", c.seed), &panels, &deco(c))?;
    Ok(Some(Figure {
        file: file.into(),
        caption: format!(
            "Heading, pitch and roll errors of the {what} with maneuver estimation and with the drift/bias estimates frozen \
             for the whole autonomous phase (method.md Figs. 7, 8, 12)."
        ),
    }))
}

fn nees_panels(series_of: &[(&str, &NeesSeries)], bounds: [(f64, f64); 2], with_bounds: bool) -> Vec<Panel> {
    let mut out = Vec::new();
    for (k, (title, dof)) in
        [("attitude NEES (3 dof)", 3.0), ("horizontal drift NEES (2 dof)", 2.0)].iter().enumerate()
    {
        let mut ss: Vec<Series> = series_of
            .iter()
            .map(|(l, n)| Series {
                label: (*l).into(),
                points: decimate(
                    &n.t_s
                        .iter()
                        .zip(if k == 0 { &n.attitude } else { &n.drift_xy })
                        .map(|(t, v)| (*t, *v))
                        .collect::<Vec<_>>(),
                    MAX_POINTS,
                ),
            })
            .collect();
        if with_bounds && let Some((_, n)) = series_of.first() {
            let (lo, hi) = bounds[k];
            let t: Vec<f64> =
                vec![n.t_s.first().copied().unwrap_or(0.0), n.t_s.last().copied().unwrap_or(1.0)];
            ss.push(Series {
                label: format!("95 % upper bound {hi:.2}"),
                points: t.iter().map(|t| (*t, hi)).collect(),
            });
            ss.push(Series { label: format!("dof = {dof}"), points: t.iter().map(|t| (*t, *dof)).collect() });
            ss.push(Series {
                label: format!("95 % lower bound {lo:.2}"),
                points: t.iter().map(|t| (*t, lo)).collect(),
            });
        }
        out.push(Panel { title: (*title).into(), y_label: "average NEES".into(), series: ss, log_y: true });
    }
    out
}

/// Every figure of the document, written into `dir`.
///
/// # Errors
/// A figure cannot be written.
pub fn all_figures(
    dir: &Path,
    res: &StudyResults,
    nees: &[(String, NeesSeries)],
) -> Result<Vec<Figure>, StudyError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| StudyError::Output { what: dir.display().to_string(), message: e.to_string() })?;
    let mut figs = Vec::new();
    figs.extend(sigma_ratio_figure(
        dir,
        res,
        "sigma-ratio-drift.png",
        "gyro drift",
        "gyro drifts",
        metrics::DRIFT_XY_SIGMA,
    )?);
    figs.extend(sigma_ratio_figure(
        dir,
        res,
        "sigma-ratio-bias.png",
        "accelerometer bias",
        "accelerometer biases",
        metrics::BIAS_XY_SIGMA,
    )?);
    figs.extend(error_figure(
        dir,
        res,
        "drift-error.png",
        "Gyro drift",
        "deg/h",
        metrics::DRIFT_XY_ERR,
        metrics::DRIFT_XY_SIGMA,
    )?);
    figs.extend(error_figure(
        dir,
        res,
        "bias-error.png",
        "Accelerometer bias",
        "m/s²",
        metrics::BIAS_XY_ERR,
        metrics::BIAS_XY_SIGMA,
    )?);
    if let Some(c) = res.case("90deg-1dps-1c") {
        figs.extend(attitude_figure(dir, c, "attitude-90deg.png", "90° turn at 1°/s")?);
    }
    if let Some(c) = res.case("bench") {
        figs.extend(attitude_figure(dir, c, "attitude-bench.png", "bench test")?);
    }
    let n_runs = res.mc_runs("maneuver").len();
    let bounds = [crate::montecarlo::nees_bounds(n_runs, 3), crate::montecarlo::nees_bounds(n_runs, 2)];
    if let Some(c) = res.case("90deg-1dps-1c") {
        let d = deco(c);
        let main: Vec<(&str, &NeesSeries)> =
            nees.iter().filter(|(n, _)| n == "maneuver").map(|(n, s)| (n.as_str(), s)).collect();
        if !main.is_empty() {
            draw(
                dir,
                "nees.png",
                &format!("Average NEES over {n_runs} Monte Carlo runs (90° at 1°/s, default filter)"),
                &nees_panels(&main, bounds, true),
                &d,
            )?;
            figs.push(Figure {
                file: "nees.png".into(),
                caption: format!(
                    "Average NEES over {n_runs} seeds of the main case with the default filter, against the two-sided 95 % \
                     χ² bounds of an average of {n_runs} runs (log scale)."
                ),
            });
        }
        let alts: Vec<(&str, &NeesSeries)> =
            ["maneuver", "random walk (old model)", "zero-transverse log", "log σ = sim (0.05)"]
                .iter()
                .filter_map(|w| nees.iter().find(|(n, _)| n == w))
                .map(|(n, s)| (n.as_str(), s))
                .collect();
        if alts.len() > 1 {
            draw(
                dir,
                "nees-alternatives.png",
                &format!("Average NEES over {n_runs} runs: default and alternative filter settings"),
                &nees_panels(&alts, bounds, false),
                &d,
            )?;
            figs.push(Figure {
                file: "nees-alternatives.png".into(),
                caption: format!(
                    "Average NEES of the default filter and the alternative settings (same {n_runs} seeds). 95 % bounds: \
                     attitude [{:.2}, {:.2}], drift [{:.2}, {:.2}].",
                    bounds[0].0, bounds[0].1, bounds[1].0, bounds[1].1
                ),
            });
        }
        let runs = res.mc_runs("maneuver");
        if let Some(fig) = mc_drift_figure(dir, &runs, &d)? {
            figs.push(fig);
        }
    }
    Ok(figs)
}

/// RMS over seeds of the drift error against the RMS of the filter's σ.
fn mc_drift_figure(dir: &Path, runs: &[&RunResult], d: &Decorations) -> Result<Option<Figure>, StudyError> {
    let Some(first) = runs.first() else { return Ok(None) };
    let n = runs.iter().map(|r| r.samples.len()).min().unwrap_or(0);
    let mut panels = Vec::new();
    for (axis, (e, s)) in
        ["x", "y"].iter().zip(metrics::DRIFT_XY_ERR.into_iter().zip(metrics::DRIFT_XY_SIGMA))
    {
        let rms_of = |p: Pick| -> Vec<(f64, f64)> {
            let v: Vec<(f64, f64)> = (0..n)
                .map(|i| {
                    let m = runs.iter().map(|r| p(&r.samples[i]).powi(2)).sum::<f64>() / runs.len() as f64;
                    (first.samples[i].t_s, m.sqrt())
                })
                .collect();
            decimate(&v, MAX_POINTS)
        };
        panels.push(Panel {
            title: format!("gyro drift {axis}"),
            y_label: "deg/h".into(),
            series: vec![
                Series { label: "RMS over seeds of the error".into(), points: rms_of(e) },
                Series { label: "RMS of the filter σ".into(), points: rms_of(s) },
            ],
            log_y: false,
        });
    }
    let file = "mc-drift.png";
    draw(
        dir,
        file,
        &format!("Horizontal drift errors over {} Monte Carlo runs (90° at 1°/s)", runs.len()),
        &panels,
        d,
    )?;
    Ok(Some(Figure {
        file: file.into(),
        caption: format!(
            "Ensemble RMS of the horizontal drift estimation errors over {} seeds against the RMS of the filter's σ \
             (a consistent filter has the two curves together).",
            runs.len()
        ),
    }))
}
