//! `docs/paper-reproduction.md`: tables of paper vs ours, the case grid, the
//! Monte Carlo consistency statistics, figures and the known deviations.

use std::fmt::Write as _;

use shared_types::units::HOUR;

use crate::figures::Figure;
use crate::harness::RunResult;
use crate::metrics::{self, Pick};
use crate::montecarlo::{self, KIND_NAMES, NeesSeries};
use crate::study::{CaseResult, StudyResults};

/// The "Paper vs ours" table of the tool before issue 17 (Gauss–Markov error
/// model), for the before/after comparison.
const BEFORE_ISSUE_17: &str = include_str!("before_issue17.md");

/// Threshold of the error-based transient \[deg/h\] (above the paper's 0.003–0.004 level).
pub const SETTLE_THRESHOLD_DPH: f64 = 0.005;
/// Factor of the σ-based transient: σ within 1.2× its value at the end of the window.
pub const SIGMA_SETTLE_FACTOR: f64 = 1.2;

fn f(x: f64, d: usize) -> String {
    if x.is_finite() { format!("{x:.d$}") } else { "–".into() }
}

fn hours(x: Option<f64>) -> String {
    x.map_or_else(|| "not within the window".into(), |s| format!("{:.2} h", s / HOUR))
}

/// A named time span of the main case.
#[derive(Debug, Clone, Copy)]
pub struct Phase {
    /// Name.
    pub name: &'static str,
    /// Start \[s\].
    pub t0: f64,
    /// End \[s\].
    pub t1: f64,
}

/// The NEES table's rows of one filter: per phase and for the whole run (to
/// `end`), the mean attitude and horizontal-drift NEES and the share of epochs
/// inside their 95 % bounds `(attitude, drift)`.
fn nees_rows(
    o: &mut String,
    name: &str,
    s: &montecarlo::NeesSeries,
    ph: &[Phase],
    end: f64,
    (b3, b2): ((f64, f64), (f64, f64)),
) {
    let row = |o: &mut String, phase: &str, t0: f64, t1: f64, bold: &str| {
        let _ = writeln!(
            o,
            "| {name} | {phase} | {} | {bold}{:.0} %{bold} | {} | {bold}{:.0} %{bold} |",
            f(montecarlo::window_mean(&s.t_s, &s.attitude, t0, t1), 2),
            100.0 * montecarlo::fraction_inside(&s.t_s, &s.attitude, t0, t1, b3),
            f(montecarlo::window_mean(&s.t_s, &s.drift_xy, t0, t1), 2),
            100.0 * montecarlo::fraction_inside(&s.t_s, &s.drift_xy, t0, t1, b2),
        );
    };
    for p in ph {
        row(o, p.name, p.t0, p.t1, "");
    }
    row(o, "**whole run**", 0.0, end, "**");
}
/// The phases of a case: observation, autonomous before the turn, turn + window, frozen after.
#[must_use]
pub fn phases(c: &CaseResult) -> [Phase; 4] {
    phases_of(&c.case)
}

/// The phases of a case (as [`phases`]).
#[must_use]
pub fn phases_of(c: &crate::cases::Case) -> [Phase; 4] {
    let g = c.scenario.gnss.available_until_s.unwrap_or(0.0);
    let (ts, te, end) = (c.turn_start(), c.turn_end(), c.end());
    [
        Phase { name: "observation (GNSS), 0–0.3 h", t0: 0.0, t1: g },
        Phase { name: "autonomous, straight, 0.3–2 h", t0: g + 1.0, t1: ts },
        Phase { name: "turn + 3 h window", t0: ts, t1: te + 3.0 * HOUR },
        Phase { name: "frozen after the window", t0: te + 3.0 * HOUR + 1.0, t1: end },
    ]
}

fn abs_at(r: &RunResult, t: f64, p: Pick) -> f64 {
    metrics::value_at(&r.samples, t, p).abs()
}

/// RMS over runs of `p` at `t`, and the largest |p|.
fn mc_at(runs: &[&RunResult], t: f64, p: Pick) -> (f64, f64) {
    let v: Vec<f64> =
        runs.iter().map(|r| metrics::value_at(&r.samples, t, p)).filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let rms = (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    (rms, v.iter().map(|x| x.abs()).fold(0.0, f64::max))
}

fn mc_mean(runs: &[&RunResult], g: impl Fn(&RunResult) -> f64) -> f64 {
    let v: Vec<f64> = runs.iter().map(|r| g(r)).filter(|x| x.is_finite()).collect();
    if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 }
}

fn settle_both(r: &RunResult, te: f64) -> Option<f64> {
    let w = te + 3.0 * HOUR;
    let a = metrics::settle_time(&r.samples, te, w, SETTLE_THRESHOLD_DPH, metrics::DRIFT_XY_ERR[0])?;
    let b = metrics::settle_time(&r.samples, te, w, SETTLE_THRESHOLD_DPH, metrics::DRIFT_XY_ERR[1])?;
    Some(a.max(b))
}

fn sigma_settle_both(r: &RunResult, te: f64) -> Option<f64> {
    let w = te + 3.0 * HOUR;
    let a = metrics::sigma_settle_time(&r.samples, te, w, SIGMA_SETTLE_FACTOR, metrics::DRIFT_XY_SIGMA[0])?;
    let b = metrics::sigma_settle_time(&r.samples, te, w, SIGMA_SETTLE_FACTOR, metrics::DRIFT_XY_SIGMA[1])?;
    Some(a.max(b))
}

/// Write the whole document.
#[must_use]
#[allow(clippy::too_many_lines)] // one linear document; splitting it would scatter the text
pub fn document(
    res: &StudyResults,
    figs: &[Figure],
    nees: &[(String, NeesSeries)],
    fig_dir_rel: &str,
) -> String {
    let mut o = String::new();
    let n_mc = res.mc_runs("maneuver").len();
    let fig = |o: &mut String, name: &str| {
        if let Some(fg) = figs.iter().find(|x| x.file == name) {
            let _ = writeln!(o, "\n![{}]({fig_dir_rel}/{})\n\n*{}*\n", fg.file, fg.file, fg.caption);
        }
    };
    let _ = writeln!(
        o,
        "# Paper reproduction and filter consistency\n\n\
         Generated by `tools/paper` — do not edit by hand. Regenerate (text and figures) with\n\n\
         ```sh\ncargo run --release -p paper -- --out docs\n```\n\n\
         Options: `--seeds N` (Monte Carlo runs of the main case, default 24), `--jobs J` (threads, default 2), \
         `--quick` (4 seeds, no alternative settings: a smoke run of about 1.5 minutes; the full run with `--no-alternatives` took 9 minutes on two shared cores), `--no-alternatives`, `--no-second-case` (the second Monte Carlo case of issue 17); `--diagnose main|second|bench` with `--seeds`, `--variants` and `--truth` prints a reduced Monte Carlo of one case to stdout (per phase and axis: NEES, σ against RMS, the part common to the seeds, NIS) and writes nothing. \
         This version: {} Monte Carlo seeds, {} threads, {:.0} s wall time, alternative settings {}, second Monte Carlo \
         case {} (command: `cargo run --release -p paper -- --out docs{}`).\n\n\
         Target: the \"Results to reproduce\" of `docs/method.md` (Emel'yantsev, Stepanov, Blazhnov 2020). \
         Everything runs in process: `sim` → `pipeline::Navigator`, fed the simulator's records as they come (the driver and merge rule `sinsctl run` uses, `pipeline::merge`) → \
         errors against the simulator's truth, sampled every {:.0} s after that epoch's filter update and feedback.\n\n\
         **Single run vs Monte Carlo.** The case grid (all turn cases, both logs, maneuver estimation on/off, bench test) \
         is one run each, seed 1. The Monte Carlo statistics are over seeds 1..{} of the main case (90° at 1°/s, one-component \
         log); the scenario `seed` changes every random stream (sensor noise, Markov drifts/biases, current, GNSS and log noise). \
         Every table says which it is.",
        res.options.seeds,
        res.options.jobs,
        res.wall_s,
        if res.options.alternatives { "run" } else { "not run" },
        if res.options.second_case { "run" } else { "not run" },
        match (res.options.alternatives, res.options.second_case) {
            (true, true) => "",
            (false, true) => " --no-alternatives",
            (true, false) => " --no-second-case",
            (false, false) => " --no-alternatives --no-second-case",
        },
        res.options.every_s,
        res.options.seeds
    );
    let _ = writeln!(
        o,
        "\n## Definitions\n\n\
         * **Turn start / end** t_s, t_e: the scenario's turn (start, start + ramp + |Δ|/rate); the estimation window is \
         t_e … t_e + 3 h (the supervisor opens it at the detected turn; detection lags by about a minute).\n\
         * **Drift error**: (integrator compensation + filter residual) − true drift (Markov part included), IMU axes, deg/h.\n\
         * **Relative σ** √(P/P0): the filter's σ(t) divided by σ at the turn start, P0 = P(t_s). The paper normalises by \
         fixed σ0 (0.003 °/h, 0.0003 m/s²); with the filter's own initial σ (0.02 °/h, 0.01 m/s²) and the GNSS phase, \
         σ(t_s) is the natural \"before the turn\" reference.\n\
         * **Transient time** (two readings): (a) error-based: time after t_e from which |error| of both horizontal drifts \
         stays below {SETTLE_THRESHOLD_DPH} °/h up to t_e + 3 h; (b) σ-based: time after t_e at which both horizontal σ \
         first reach {SIGMA_SETTLE_FACTOR}× their value at t_e + 3 h.\n\
         * **NEES** at an epoch: attitude εᵀP⁻¹ε with ε = φ from the true vs computed C_o^n (report::nav_error, \
         conventions.rs) and P the filter's 3×3 ATT block (3 dof); horizontal drift, ε = drift error x, y, P the DRIFT \
         block's x, y 2×2 (2 dof). The average of N NEES of d dof lies with 95 % probability in \
         [χ²₀.₀₂₅(Nd)/N, χ²₀.₉₇₅(Nd)/N] (Bar-Shalom et al. §5.4.2; Wilson–Hilferty quantiles, `pipeline::chi2`).\n\
         * **NIS**: the navigator's normalized innovation squared with the prior covariance per measurement kind \
         (`RunCounters.nis`), averaged over each run then over runs; bounds as for NEES with N = all updates (valid only \
         for white innovations).\n\
         * Heading/pitch/roll RMS: over the last 4 h of the run (t = 4–8 h), arcmin."
    );

    // ---------------- paper vs ours
    let main = res.case("90deg-1dps-1c");
    let mc = res.mc_runs("maneuver");
    let mc_off = res.mc_runs("no-maneuver");
    let _ = writeln!(o, "\n## Paper vs ours\n");
    let _ = writeln!(o, "| quantity | paper | ours | single run or Monte Carlo |\n|---|---|---|---|");
    if let Some(c) = main
        && let (Some(on), Some(off)) = (c.run("maneuver"), c.run("no-maneuver"))
    {
        let te = c.case.turn_end();
        let ts = c.case.turn_start();
        for dh in [1.0, 2.0, 3.0] {
            let t = te + dh * HOUR;
            let (x, y) = (abs_at(on, t, metrics::DRIFT_XY_ERR[0]), abs_at(on, t, metrics::DRIFT_XY_ERR[1]));
            let (mx, _) = mc_at(&mc, t, metrics::DRIFT_XY_ERR[0]);
            let (my, _) = mc_at(&mc, t, metrics::DRIFT_XY_ERR[1]);
            let _ = writeln!(
                o,
                "| horizontal drift error x, y at t_e + {dh:.0} h, °/h (90°, 1°/s) | 0.003–0.004 | {} , {} | single run (seed 1) |",
                f(x, 4),
                f(y, 4)
            );
            let _ = writeln!(
                o,
                "| same, RMS over seeds | 0.003–0.004 | {} , {} | Monte Carlo, {n_mc} runs |",
                f(mx, 4),
                f(my, 4)
            );
        }
        let w = te + 3.0 * HOUR;
        let rx = metrics::rms(&on.samples, te, w, metrics::DRIFT_XY_ERR[0]);
        let ry = metrics::rms(&on.samples, te, w, metrics::DRIFT_XY_ERR[1]);
        let _ = writeln!(
            o,
            "| horizontal drift error x, y, RMS over t_e … t_e + 3 h, °/h | 0.003–0.004 | {} , {} | single run |",
            f(rx, 4),
            f(ry, 4)
        );
        let mrx = mc_mean(&mc, |r| metrics::rms(&r.samples, te, w, metrics::DRIFT_XY_ERR[0]).powi(2)).sqrt();
        let mry = mc_mean(&mc, |r| metrics::rms(&r.samples, te, w, metrics::DRIFT_XY_ERR[1]).powi(2)).sqrt();
        let _ = writeln!(
            o,
            "| same, RMS over seeds and window | 0.003–0.004 | {} , {} | Monte Carlo, {n_mc} runs |",
            f(mrx, 4),
            f(mry, 4)
        );
        let _ = writeln!(
            o,
            "| transient of the horizontal drift estimates (a) error < {SETTLE_THRESHOLD_DPH} °/h | 1.5–2.0 h | {} | single run |",
            hours(settle_both(on, te))
        );
        let settled: Vec<f64> = mc.iter().filter_map(|r| settle_both(r, te)).collect();
        let _ = writeln!(
            o,
            "| same: median over seeds (runs that settle / all) | 1.5–2.0 h | {} ({}/{n_mc}) | Monte Carlo |",
            median(&settled).map_or("–".into(), |m| format!("{:.2} h", m / HOUR)),
            settled.len()
        );
        let _ = writeln!(
            o,
            "| transient (b) σ within {SIGMA_SETTLE_FACTOR}× its window-end value | 1.5–2.0 h | {} | single run |",
            hours(sigma_settle_both(on, te))
        );
        let sr = |r: &RunResult, p: Pick| metrics::sigma_ratio(&r.samples, w, ts, p);
        let _ = writeln!(
            o,
            "| relative σ of drift x, y at t_e + 3 h, 90° turn | sharp drop | {} , {} | single run |",
            f(sr(on, metrics::DRIFT_XY_SIGMA[0]), 3),
            f(sr(on, metrics::DRIFT_XY_SIGMA[1]), 3)
        );
        if let Some(c10) = res.case("10deg-1dps-1c")
            && let Some(r10) = c10.run("maneuver")
        {
            let w10 = c10.case.turn_end() + 3.0 * HOUR;
            let s = |p: Pick| metrics::sigma_ratio(&r10.samples, w10, c10.case.turn_start(), p);
            let _ = writeln!(
                o,
                "| relative σ of drift x, y at t_e + 3 h, 10° turn | practically no estimation (≈ 1) | {} , {} | single run |",
                f(s(metrics::DRIFT_XY_SIGMA[0]), 3),
                f(s(metrics::DRIFT_XY_SIGMA[1]), 3)
            );
            let e = |p: Pick| abs_at(r10, c10.case.turn_end() + 2.0 * HOUR, p);
            let _ = writeln!(
                o,
                "| drift error x, y at t_e + 2 h, 10° turn, °/h | not estimated | {} , {} | single run |",
                f(e(metrics::DRIFT_XY_ERR[0]), 4),
                f(e(metrics::DRIFT_XY_ERR[1]), 4)
            );
        }
        let g = c.case.scenario.gnss.available_until_s.unwrap_or(0.0);
        let _ = writeln!(
            o,
            "| bias σ x, y at turn start / at end of GNSS (straight course) | unobservable (no shrink) | {} , {} | single run |",
            f(metrics::sigma_ratio(&on.samples, ts, g, metrics::BIAS_XY_SIGMA[0]), 3),
            f(metrics::sigma_ratio(&on.samples, ts, g, metrics::BIAS_XY_SIGMA[1]), 3)
        );
        let _ = writeln!(
            o,
            "| relative σ of bias x, y at t_e + 3 h, 90° turn | sharp drop | {} , {} | single run |",
            f(sr(on, metrics::BIAS_XY_SIGMA[0]), 3),
            f(sr(on, metrics::BIAS_XY_SIGMA[1]), 3)
        );
        let (bx, _) = mc_at(&mc, te + 2.0 * HOUR, metrics::BIAS_XY_ERR[0]);
        let (by, _) = mc_at(&mc, te + 2.0 * HOUR, metrics::BIAS_XY_ERR[1]);
        let _ = writeln!(
            o,
            "| bias error x, y at t_e + 2 h, m/s² | ≈ 0.001 | {} , {} (seed 1); {} , {} (RMS over seeds) | single run; Monte Carlo {n_mc} |",
            f(abs_at(on, te + 2.0 * HOUR, metrics::BIAS_XY_ERR[0]), 5),
            f(abs_at(on, te + 2.0 * HOUR, metrics::BIAS_XY_ERR[1]), 5),
            f(bx, 5),
            f(by, 5)
        );
        let end = c.case.end();
        let hpr = |r: &RunResult| {
            metrics::HPR_ERR.map(|p| metrics::rms(&r.samples, end - 4.0 * HOUR, end, p) * 60.0)
        };
        let (a, b) = (hpr(on), hpr(off));
        let _ = writeln!(
            o,
            "| heading, pitch, roll RMS (t = 4–8 h), arcmin: maneuver vs frozen | maneuver estimation reduces them | {} / {} / {} vs {} / {} / {} | single run |",
            f(a[0], 2),
            f(a[1], 2),
            f(a[2], 2),
            f(b[0], 2),
            f(b[1], 2),
            f(b[2], 2)
        );
        let m_on = metrics::HPR_ERR.map(|p| {
            mc_mean(&mc, |r| metrics::rms(&r.samples, end - 4.0 * HOUR, end, p).powi(2)).sqrt() * 60.0
        });
        let m_off = metrics::HPR_ERR.map(|p| {
            mc_mean(&mc_off, |r| metrics::rms(&r.samples, end - 4.0 * HOUR, end, p).powi(2)).sqrt() * 60.0
        });
        let _ = writeln!(
            o,
            "| same, RMS over seeds | | {} / {} / {} vs {} / {} / {} | Monte Carlo, {n_mc} runs |",
            f(m_on[0], 2),
            f(m_on[1], 2),
            f(m_on[2], 2),
            f(m_off[0], 2),
            f(m_off[1], 2),
            f(m_off[2], 2)
        );
    }
    if let Some(c) = res.case("90deg-0.15dps-1c")
        && let Some(r) = c.run("maneuver")
    {
        let te = c.case.turn_end();
        let _ = writeln!(
            o,
            "| drift error x, y RMS over t_e … t_e + 3 h, 90° at 0.15°/s, °/h | somewhat worse than 1°/s | {} , {} | single run |",
            f(metrics::rms(&r.samples, te, te + 3.0 * HOUR, metrics::DRIFT_XY_ERR[0]), 4),
            f(metrics::rms(&r.samples, te, te + 3.0 * HOUR, metrics::DRIFT_XY_ERR[1]), 4)
        );
    }
    if let Some(c) = res.case("90deg-1dps-2c")
        && let Some(r) = c.run("maneuver")
    {
        let te = c.case.turn_end();
        let _ = writeln!(
            o,
            "| drift error x, y RMS over t_e … t_e + 3 h, two-component log, °/h | no significant gain | {} , {} | single run |",
            f(metrics::rms(&r.samples, te, te + 3.0 * HOUR, metrics::DRIFT_XY_ERR[0]), 4),
            f(metrics::rms(&r.samples, te, te + 3.0 * HOUR, metrics::DRIFT_XY_ERR[1]), 4)
        );
    }
    if let Some(c) = res.case("bench")
        && let Some(r) = c.run("maneuver")
    {
        let te = c.case.turn_end();
        let w = te + 3.0 * HOUR;
        // One row: the max |error| of the x and y columns over t_e + 1 h … t_e + 3 h.
        let row = |o: &mut String,
                   what: &str,
                   paper: &str,
                   samples: &[crate::harness::Sample],
                   cols: [Pick; 2],
                   decimals: usize| {
            let _ = writeln!(
                o,
                "| {what} | {paper} | {} , {} | single run |",
                f(metrics::max_abs(samples, te + HOUR, w, cols[0]), decimals),
                f(metrics::max_abs(samples, te + HOUR, w, cols[1]), decimals)
            );
        };
        let drift = metrics::DRIFT_XY_ERR;
        let bias = metrics::BIAS_XY_ERR;
        row(
            &mut o,
            "bench test: max |drift error| x, y over t_e + 1 h … t_e + 3 h, °/h",
            "≈ 0.003",
            &r.samples,
            drift,
            4,
        );
        row(
            &mut o,
            "bench test: max |bias error| x, y over the same span, m/s²",
            "≈ 0.001",
            &r.samples,
            bias,
            5,
        );
        if let Some(z) = c.run("zero-transverse log") {
            row(
                &mut o,
                "bench test with the paper's eq. 3 log (zero transverse speed): max |drift error| x, y, °/h",
                "≈ 0.003",
                &z.samples,
                drift,
                4,
            );
            row(&mut o, "same, max |bias error| x, y, m/s²", "≈ 0.001", &z.samples, bias, 5);
        }
    }

    let _ = writeln!(
        o,
        "\n### The same table before issue 17 (random-walk drift, bias and current)\n\n\
         Output of this tool built at commit da40c9e (the filter with random-walk sensor errors and current), same \
         scenarios and seeds (`before_issue17.md` in tools/paper/src, copied from that run):\n\n{BEFORE_ISSUE_17}"
    );

    // ---------------- grid
    let _ = writeln!(
        o,
        "\n## All cases (single runs, seed 1)\n\n\
         Drift errors |est − true| in °/h at t_e + 1/2/3 h (x; y), RMS over the window t_e … t_e + 3 h, the relative σ at \
         t_e + 3 h, and the two transient times.\n\n\
         | case | estimation | err +1 h | err +2 h | err +3 h | RMS window | σ ratio x; y | transient (a) | transient (b) |\n\
         |---|---|---|---|---|---|---|---|---|"
    );
    for c in &res.grid {
        let (ts, te) = (c.case.turn_start(), c.case.turn_end());
        let w = te + 3.0 * HOUR;
        for r in &c.runs {
            if r.variant != "maneuver" && r.variant != "no-maneuver" {
                continue;
            }
            let e = |t: f64| {
                format!(
                    "{}; {}",
                    f(abs_at(r, t, metrics::DRIFT_XY_ERR[0]), 4),
                    f(abs_at(r, t, metrics::DRIFT_XY_ERR[1]), 4)
                )
            };
            let _ = writeln!(
                o,
                "| {} | {} | {} | {} | {} | {}; {} | {}; {} | {} | {} |",
                c.case.label,
                r.variant,
                e(te + HOUR),
                e(te + 2.0 * HOUR),
                e(w),
                f(metrics::rms(&r.samples, te, w, metrics::DRIFT_XY_ERR[0]), 4),
                f(metrics::rms(&r.samples, te, w, metrics::DRIFT_XY_ERR[1]), 4),
                f(metrics::sigma_ratio(&r.samples, w, ts, metrics::DRIFT_XY_SIGMA[0]), 3),
                f(metrics::sigma_ratio(&r.samples, w, ts, metrics::DRIFT_XY_SIGMA[1]), 3),
                hours(settle_both(r, te)),
                hours(sigma_settle_both(r, te)),
            );
        }
    }
    let _ = writeln!(
        o,
        "\nAccelerometer biases and attitude (single runs): bias error x; y at t_e + 2 h (m/s²), relative bias σ at t_e + 3 h, \
         bias σ at the turn start relative to the end of GNSS (straight-course observability), and heading / pitch / roll RMS \
         over t = 4–8 h (arcmin).\n\n\
         | case | estimation | bias err +2 h | bias σ ratio | σ(t_s)/σ(0.3 h) | heading | pitch | roll |\n|---|---|---|---|---|---|---|---|"
    );
    for c in &res.grid {
        let (ts, te, end) = (c.case.turn_start(), c.case.turn_end(), c.case.end());
        let g = c.case.scenario.gnss.available_until_s.unwrap_or(0.0);
        for r in &c.runs {
            if r.variant != "maneuver" && r.variant != "no-maneuver" {
                continue;
            }
            let hpr = metrics::HPR_ERR.map(|p| metrics::rms(&r.samples, end - 4.0 * HOUR, end, p) * 60.0);
            let _ = writeln!(
                o,
                "| {} | {} | {}; {} | {}; {} | {}; {} | {} | {} | {} |",
                c.case.label,
                r.variant,
                f(abs_at(r, te + 2.0 * HOUR, metrics::BIAS_XY_ERR[0]), 5),
                f(abs_at(r, te + 2.0 * HOUR, metrics::BIAS_XY_ERR[1]), 5),
                f(metrics::sigma_ratio(&r.samples, te + 3.0 * HOUR, ts, metrics::BIAS_XY_SIGMA[0]), 3),
                f(metrics::sigma_ratio(&r.samples, te + 3.0 * HOUR, ts, metrics::BIAS_XY_SIGMA[1]), 3),
                f(metrics::sigma_ratio(&r.samples, ts, g, metrics::BIAS_XY_SIGMA[0]), 3),
                f(metrics::sigma_ratio(&r.samples, ts, g, metrics::BIAS_XY_SIGMA[1]), 3),
                f(hpr[0], 2),
                f(hpr[1], 2),
                f(hpr[2], 2),
            );
        }
    }
    for name in [
        "sigma-ratio-drift.png",
        "sigma-ratio-bias.png",
        "drift-error.png",
        "bias-error.png",
        "attitude-90deg.png",
        "attitude-bench.png",
    ] {
        fig(&mut o, name);
    }

    // ---------------- Monte Carlo
    if let Some(c) = main {
        let _ = writeln!(
            o,
            "\n## Model audit: the simulated truth against the filter's model (issue 17)\n\n\
             A consistency study must run the filter with the statistics of the truth it is fed. The shipped defaults are \
             settings for real sensors (a real log, a real sea state); the variant \"matched statistics\" \
             (`paper::cases::matched`) is the default filter with every σ that differs from the simulator's set to the \
             simulator's value, and it is the filter the consistency verdict below is about. Values from the main \
             case's scenario and the two configurations themselves (`paper::audit`):\n\n{}",
            crate::audit::audit_table(
                &c.case.scenario,
                &crate::audit::variant_config(&crate::cases::maneuver_on()),
                &crate::audit::variant_config(&crate::cases::matched()),
            )
        );
    }
    let _ = writeln!(o, "\n## Monte Carlo consistency ({n_mc} seeds of the main case)\n");
    if let Some(c) = main {
        let ph = phases(c);
        let b3 = montecarlo::nees_bounds(n_mc, 3);
        let b2 = montecarlo::nees_bounds(n_mc, 2);
        let _ = writeln!(
            o,
            "95 % bounds of the average of {n_mc} NEES: attitude (3 dof) [{:.2}, {:.2}], horizontal drift (2 dof) [{:.2}, {:.2}].\n\n\
             | filter | phase | mean attitude NEES | inside bounds | mean drift NEES | inside bounds |\n|---|---|---|---|---|---|",
            b3.0, b3.1, b2.0, b2.1
        );
        for (name, s) in nees {
            nees_rows(&mut o, name, s, &ph, c.case.end(), (b3, b2));
        }
        let _ = writeln!(
            o,
            "\nWhich attitude axis makes the NEES: φ_i²/P_ii averaged over the runs and the phase (1 dof each; 95 % bounds \
             of an average of {n_mc}: [{:.2}, {:.2}]).\n\n| filter | phase | φ_E (level) | φ_N (level) | φ_U (heading) |\n|---|---|---|---|---|",
            montecarlo::nees_bounds(n_mc, 1).0,
            montecarlo::nees_bounds(n_mc, 1).1
        );
        for (name, s) in nees {
            for p in &ph {
                let m = |k: usize| {
                    let v: Vec<f64> = s.attitude_axes.iter().map(|a| a[k]).collect();
                    f(montecarlo::window_mean(&s.t_s, &v, p.t0, p.t1), 2)
                };
                let _ = writeln!(o, "| {name} | {} | {} | {} | {} |", p.name, m(0), m(1), m(2));
            }
        }
        let _ = writeln!(
            o,
            "\nAttitude error against the filter's σ per axis and phase (arcmin): RMS over the runs and epochs of the error / of \
             σ, their ratio σ/RMS (1 = consistent, > 1 conservative), and the part of the error common to every seed (the \
             mean over the seeds at each epoch, RMS over the epochs: fixed truth values and the motion, not noise).\n\n\
             | filter | phase | φ_E RMS / σ (σ/RMS) | common | φ_N RMS / σ (σ/RMS) | common | φ_U RMS / σ (σ/RMS) | common |\n\
             |---|---|---|---|---|---|---|---|"
        );
        for v in ["maneuver", "matched statistics"] {
            let runs = res.mc_runs(v);
            if runs.is_empty() {
                continue;
            }
            for p in &ph {
                let mut line = format!("| {v} | {} |", p.name);
                for (_, pick) in &crate::diagnose::AXES[..3] {
                    let a = crate::diagnose::axis_stats(&runs, *pick, p.t0, p.t1);
                    let _ = write!(
                        line,
                        " {} / {} ({}) | {} |",
                        f(a.rms_error, 2),
                        f(a.rms_sigma, 2),
                        f(a.rms_sigma / a.rms_error, 2),
                        f(a.common, 2)
                    );
                }
                let _ = writeln!(o, "{line}");
            }
        }
        let _ = writeln!(
            o,
            "\nNormalized innovations (mean over each run, then over the {n_mc} runs; min–max of the per-run means; 95 % bounds for \
             white innovations; expected: Σ σ_true²/σ_cfg² over the components, from the simulator's σ and the σ this filter is \
             configured with, `paper::audit::expected_nis`, valid while HPHᵀ ≪ R):\n\n\
             | filter | measurement | dof | mean NIS | expected | per-run range | bounds | updates |\n|---|---|---|---|---|---|---|---|"
        );
        let all = crate::cases::all_variants();
        for v in &res.mc_variants {
            let runs = res.mc_runs(v);
            let cfg = all.iter().find(|x| &x.name == v).map(crate::audit::variant_config);
            for (k, st) in montecarlo::nis_stats(&runs).iter().enumerate() {
                if let Some(st) = st {
                    let expected = cfg
                        .as_ref()
                        .and_then(|fc| crate::audit::expected_nis(k, &c.case.scenario, fc))
                        .map_or_else(|| "–".into(), |x| f(x, 3));
                    let _ = writeln!(
                        o,
                        "| {v} | {} | {} | {} | {expected} | {}–{} | [{:.3}, {:.3}] | {} |",
                        KIND_NAMES[k],
                        st.dof,
                        f(st.mean, 3),
                        f(st.run_range.0, 3),
                        f(st.run_range.1, 3),
                        st.bounds.0,
                        st.bounds.1,
                        st.count
                    );
                }
            }
        }
        let te = c.case.turn_end();
        let _ = writeln!(
            o,
            "\nHorizontal drift errors over the seeds (°/h): RMS over runs of the error vs RMS of the filter's σ, and the largest |error|.\n\n\
             | filter | time | RMS error x; y | RMS σ x; y | max |error| x; y |\n|---|---|---|---|---|"
        );
        for v in &res.mc_variants {
            let runs = res.mc_runs(v);
            for dh in [1.0, 2.0, 3.0, 5.0] {
                let t = te + dh * HOUR;
                if t > c.case.end() {
                    continue;
                }
                let (ex, mx) = mc_at(&runs, t, metrics::DRIFT_XY_ERR[0]);
                let (ey, my) = mc_at(&runs, t, metrics::DRIFT_XY_ERR[1]);
                let (sx, _) = mc_at(&runs, t, metrics::DRIFT_XY_SIGMA[0]);
                let (sy, _) = mc_at(&runs, t, metrics::DRIFT_XY_SIGMA[1]);
                let _ = writeln!(
                    o,
                    "| {v} | t_e + {dh:.0} h | {}; {} | {}; {} | {}; {} |",
                    f(ex, 4),
                    f(ey, 4),
                    f(sx, 4),
                    f(sy, 4),
                    f(mx, 4),
                    f(my, 4)
                );
            }
        }
    }
    for name in ["nees.png", "mc-drift.png", "nees-alternatives.png"] {
        fig(&mut o, name);
    }
    second_case_section(&mut o, res);
    o.push_str(&crate::discussion::discussion(res, nees));
    o
}

/// The second Monte Carlo case: NEES per phase, drift σ against the RMS error,
/// and the σ ratio end of window / turn start, default filter and old model.
fn second_case_section(o: &mut String, res: &StudyResults) {
    let Some(c) = res.second_mc.first() else { return };
    let n = res.second_mc.len();
    let ph = phases(c);
    let (b3, b2) = (montecarlo::nees_bounds(n, 3), montecarlo::nees_bounds(n, 2));
    let _ = writeln!(
        o,
        "\n## Second Monte Carlo case ({n} seeds): {}\n\n\
         Scenario `scenarios/paper-90deg-1dps.toml` with `heading_deg = 150` and the turn `angle_deg = −90` (port); in \
         every seed the constant gyro drifts and accelerometer biases are drawn from N(0, σ₀²) with the filter's initial \
         σ (0.02 °/h, 0.01 m/s²) and the navigator starts with pitch and roll errors drawn from its initial level σ \
         (0.05°), the heading true; seeds 1001…{} (`paper::cases::second_case`; until issue 17's fourth session this \
         case had the fixed drifts [−0.012, 0.018, 0.02] °/h and biases [0.002, −0.004, −0.001] m/s²: a Monte Carlo \
         of one fixed value measures that value against σ, not the filter). σ / RMS error: the RMS of 24 errors is \
         itself uncertain by about ±14 % (1/√(2·24)); on 48 seeds (`sinsd-paper --diagnose second --seeds 48 --variants matched`) the matched filter's σ / RMS error at t_e + 3 h is 1.07 / 1.12, attitude NEES inside its bounds in 97 % of the epochs, drift NEES in 96 %. 95 % bounds: attitude [{:.2}, {:.2}], drift [{:.2}, {:.2}].\n\n\
         | filter | phase | mean attitude NEES | inside bounds | mean drift NEES | inside bounds |\n|---|---|---|---|---|---|",
        c.case.label,
        1000 + n,
        b3.0,
        b3.1,
        b2.0,
        b2.1
    );
    let te = c.case.turn_end();
    let ts = c.case.turn_start();
    for v in [
        crate::cases::maneuver_on().name,
        crate::cases::random_walk_model().name,
        crate::cases::matched().name,
    ] {
        let runs = res.second_runs(&v);
        let s = montecarlo::average_nees(&runs);
        nees_rows(o, &v, &s, &ph, c.case.end(), (b3, b2));
    }
    let _ = writeln!(
        o,
        "\nDrift σ against the error over the seeds (°/h) and the σ ratio of the x, y drift, end of the window / turn start \
         (mean over seeds):\n\n| filter | time | RMS error x; y | RMS σ x; y | σ / RMS error x; y | σ ratio x; y |\n|---|---|---|---|---|---|"
    );
    for v in [
        crate::cases::maneuver_on().name,
        crate::cases::random_walk_model().name,
        crate::cases::matched().name,
    ] {
        let runs = res.second_runs(&v);
        let ratio = |k: usize| {
            let r: Vec<f64> = runs
                .iter()
                .map(|r| metrics::sigma_ratio(&r.samples, te + 3.0 * HOUR, ts, metrics::DRIFT_XY_SIGMA[k]))
                .filter(|x| x.is_finite())
                .collect();
            r.iter().sum::<f64>() / r.len().max(1) as f64
        };
        for dh in [1.0, 3.0, 5.0] {
            let t = te + dh * HOUR;
            let (ex, _) = mc_at(&runs, t, metrics::DRIFT_XY_ERR[0]);
            let (ey, _) = mc_at(&runs, t, metrics::DRIFT_XY_ERR[1]);
            let (sx, _) = mc_at(&runs, t, metrics::DRIFT_XY_SIGMA[0]);
            let (sy, _) = mc_at(&runs, t, metrics::DRIFT_XY_SIGMA[1]);
            let rr =
                if dh == 3.0 { format!("{}; {}", f(ratio(0), 3), f(ratio(1), 3)) } else { String::new() };
            let _ = writeln!(
                o,
                "| {v} | t_e + {dh:.0} h | {}; {} | {}; {} | {}; {} | {rr} |",
                f(ex, 4),
                f(ey, 4),
                f(sx, 4),
                f(sy, 4),
                f(sx / ex, 2),
                f(sy / ey, 2)
            );
        }
    }
}

fn median(v: &[f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    Some(if s.len() % 2 == 1 { s[s.len() / 2] } else { (s[s.len() / 2 - 1] + s[s.len() / 2]) / 2.0 })
}
