//! The report of a run without truth (`sinsctl report OUTDIR`, no `--truth`):
//! what a navigator looks at on real data — the attitude and its σ, the mode and
//! turn timeline, the GNSS-minus-INS position and velocity differences (the
//! GNSS innovations before the update, normalised by the fix σ as a NIS), the
//! measurements the filter or the integrity monitors rejected, and the events.
//! Written to `OUTDIR/report/{report.md, summary.json, *.png}`.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use crate::error::ReportError;
use crate::inputs::{Event, read_events, read_nav_file, turns_from_events};
use crate::interp::bracket;
use crate::plot::{Decorations, Panel, Series, draw_figure};
use crate::run::REPORT_DIR;
use crate::stats::{Stats, stats};
use crate::table::Table;
use crate::windows::{flag_intervals, mode_name, mode_segments};

/// Event kinds that are a measurement kept from the filter.
pub const REJECTION_KINDS: [&str; 6] =
    ["gate_rejected", "gnss_jump", "gnss_stale", "gnss_untrusted", "log_isolated", "measurement_skipped"];

/// summary.json of a report without truth.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunReportSummary {
    /// The nav.csv read.
    pub nav_file: String,
    /// Rows of nav.csv.
    pub nav_rows: usize,
    /// First and last nav time \[s\].
    pub t_start_s: f64,
    /// Last nav time \[s\].
    pub t_end_s: f64,
    /// Heading, pitch, roll at the last row \[deg\].
    pub final_attitude_deg: [f64; 3],
    /// Heading σ, level σ \[deg\] and horizontal position σ \[m\] at the last row (NaN: none).
    pub final_sigma: [f64; 3],
    /// Statistics per quantity (key → stats): attitude, σ, speed, and with GNSS
    /// the GNSS − INS differences and their NIS.
    pub quantities: BTreeMap<String, Stats>,
    /// Mode segments: (mode name, start, end) \[s\].
    pub modes: Vec<(String, f64, f64)>,
    /// Turn intervals \[s\].
    pub turns_s: Vec<[f64; 2]>,
    /// Events per kind.
    pub event_counts: BTreeMap<String, usize>,
    /// The gnss.csv compared, if any.
    pub gnss_file: Option<String>,
    /// Plot files written.
    pub plots: Vec<String>,
    /// Notes (what could not be shown, and why).
    pub notes: Vec<String>,
}

fn col(t: &Table, name: &str) -> Result<Option<Vec<f64>>, ReportError> {
    t.optional_column(name)
}

fn series(label: &str, t: &[f64], v: &[f64]) -> Series {
    Series {
        label: label.to_owned(),
        points: t.iter().zip(v).filter(|(_, v)| v.is_finite()).map(|(&t, &v)| (t, v)).collect(),
    }
}

fn panel(title: &str, y: &str, series: Vec<Series>) -> Panel {
    Panel { title: title.to_owned(), y_label: y.to_owned(), series, log_y: false }
}

/// GNSS − INS at the fix times: (t, dE, dN, dU, dvE, dvN, NIS of the position
/// with the fix's σ, or NaN without one).
type Diff = (f64, [f64; 5], f64);

fn gnss_minus_ins(gnss: &Table, nav_t: &[f64], nav: &[Vec<f64>]) -> Result<Vec<Diff>, ReportError> {
    let g: Vec<Vec<f64>> = ["lat_deg", "lon_deg", "h_m", "ve_mps", "vn_mps"]
        .iter()
        .map(|c| gnss.column(c))
        .collect::<Result<_, _>>()?;
    let sigma = gnss.optional_column("sigma_pos_m")?;
    let mut out = Vec::new();
    for (k, &t) in gnss.time().iter().enumerate() {
        let Some(b) = bracket(nav_t, t) else { continue };
        let at = |c: &Vec<f64>| b.linear(c);
        let (lat, lon, h, ve, vn) = (at(&nav[0]), at(&nav[1]), at(&nav[2]), at(&nav[3]), at(&nav[4]));
        let enu = shared_types::earth::delta_geodetic_to_enu(
            lat.to_radians(),
            h,
            (g[0][k] - lat).to_radians(),
            (g[1][k] - lon).to_radians(),
            g[2][k] - h,
        );
        let d = [enu.x, enu.y, enu.z, g[3][k] - ve, g[4][k] - vn];
        let nis = sigma.as_ref().map_or(f64::NAN, |s| (d[0].powi(2) + d[1].powi(2)) / s[k].powi(2));
        out.push((t, d, nis));
    }
    Ok(out)
}

/// The report of the run in `out_dir` without truth; `recording` is the
/// recording directory whose `gnss.csv` is compared with the solution (none:
/// that section is a note).
///
/// # Errors
/// nav.csv missing or malformed, an output that cannot be written.
pub fn run_report_without_truth(
    out_dir: &Path,
    recording: Option<&Path>,
    plots: bool,
) -> Result<RunReportSummary, ReportError> {
    let nav = read_nav_file(&out_dir.join("nav.csv"))?;
    let t = nav.table.time().to_vec();
    let (t_start, t_end) = (t[0], t[t.len() - 1]);
    let mut notes = Vec::new();
    let att: Vec<Vec<f64>> = ["heading_deg", "pitch_deg", "roll_deg"]
        .iter()
        .map(|c| nav.table.column(c))
        .collect::<Result<_, _>>()?;
    let sig: Vec<Option<Vec<f64>>> = ["heading_sigma_deg", "level_sigma_deg", "position_sigma_m"]
        .iter()
        .map(|c| col(&nav.table, c))
        .collect::<Result<_, _>>()?;
    let posvel: Vec<Vec<f64>> = ["lat_deg", "lon_deg", "h_m", "ve_mps", "vn_mps"]
        .iter()
        .map(|c| nav.table.column(c))
        .collect::<Result<_, _>>()?;
    let speed: Vec<f64> = posvel[3].iter().zip(&posvel[4]).map(|(e, n)| e.hypot(*n)).collect();

    let mut quantities = BTreeMap::new();
    let mut put = |key: &str, v: &[f64]| {
        if let Some(s) = stats(t.iter().copied().zip(v.iter().copied()).filter(|(_, v)| v.is_finite())) {
            quantities.insert(key.to_owned(), s);
        }
    };
    put("heading_deg", &att[0]);
    put("pitch_deg", &att[1]);
    put("roll_deg", &att[2]);
    put("speed_over_ground_mps", &speed);
    put("height_m", &posvel[2]);
    for (k, s) in ["heading_sigma_deg", "level_sigma_deg", "position_sigma_m"].iter().zip(&sig) {
        match s {
            Some(v) => put(k, v),
            None => {}
        }
    }
    if sig.iter().all(Option::is_none) {
        notes.push("nav.csv has no σ columns (a run without the filter): no σ plot".into());
    }

    let events_path = out_dir.join("events.csv");
    let events = if events_path.exists() { read_events(&events_path)? } else { Vec::new() };
    let turns = match &nav.turn {
        Some(flag) => flag_intervals(&t, flag),
        None => turns_from_events(&events, t_end),
    };
    let modes: Vec<(String, f64, f64)> = nav
        .mode
        .as_ref()
        .map(|m| mode_segments(&t, m))
        .unwrap_or_default()
        .iter()
        .map(|w| (mode_name(w.mode.unwrap_or(-1)).to_owned(), w.t0_s, w.t1_s))
        .collect();
    let mut event_counts = BTreeMap::new();
    for e in &events {
        *event_counts.entry(e.kind.clone()).or_insert(0) += 1;
    }

    let gnss_path = recording.map(|r| r.join("gnss.csv")).filter(|p| p.exists());
    let diffs = match &gnss_path {
        Some(p) => {
            let g = Table::read(p, &["lat_deg", "lon_deg", "h_m", "ve_mps", "vn_mps"])?;
            let d = gnss_minus_ins(&g, &t, &posvel)?;
            for (i, key) in [
                "gnss_minus_ins_east_m",
                "gnss_minus_ins_north_m",
                "gnss_minus_ins_up_m",
                "gnss_minus_ins_ve_mps",
                "gnss_minus_ins_vn_mps",
            ]
            .iter()
            .enumerate()
            {
                if let Some(s) = stats(d.iter().map(|(t, v, _)| (*t, v[i]))) {
                    quantities.insert((*key).to_owned(), s);
                }
            }
            if let Some(s) = stats(d.iter().filter(|x| x.2.is_finite()).map(|(t, _, n)| (*t, *n))) {
                quantities.insert("gnss_position_nis_2dof".into(), s);
            }
            Some(d)
        }
        None => {
            notes.push(match recording {
                Some(r) => format!("no gnss.csv in {}: no GNSS − INS comparison", r.display()),
                None => "no recording given (--recording DIR): no GNSS − INS comparison".into(),
            });
            None
        }
    };

    let report_dir = out_dir.join(REPORT_DIR);
    std::fs::create_dir_all(&report_dir)
        .map_err(|source| ReportError::Write { file: report_dir.clone(), source })?;
    let mut written = Vec::new();
    if plots {
        let markers: Vec<f64> = events.iter().filter(|e| !e.kind.contains("turn")).map(|e| e.t_s).collect();
        let deco = Decorations { t_range_s: (t_start, t_end), shaded_s: turns.clone(), markers_s: markers };
        let mut figure = |name: &str, title: &str, panels: Vec<Panel>| -> Result<(), ReportError> {
            if panels.iter().all(|p| p.series.iter().all(|s| s.points.is_empty())) {
                return Ok(());
            }
            draw_figure(&report_dir.join(name), title, &panels, &deco)?;
            written.push(name.to_owned());
            Ok(())
        };
        figure(
            "attitude.png",
            "Heading, pitch and roll (turns shaded, events marked)",
            vec![
                panel("Heading", "heading, deg", vec![series("heading", &t, &att[0])]),
                panel("Pitch", "pitch, deg", vec![series("pitch", &t, &att[1])]),
                panel("Roll", "roll, deg", vec![series("roll", &t, &att[2])]),
            ],
        )?;
        let sp: Vec<Panel> = [
            ("Heading σ", "σ, deg"),
            ("Level σ (RMS of φ_E, φ_N)", "σ, deg"),
            ("Horizontal position σ (DRMS)", "σ, m"),
        ]
        .iter()
        .zip(&sig)
        .filter_map(|((title, y), s)| s.as_ref().map(|v| panel(title, y, vec![series(title, &t, v)])))
        .collect();
        figure("sigma.png", "Filter 1σ", sp)?;
        let mut mp = vec![];
        if let Some(m) = &nav.mode {
            mp.push(panel(
                "Mode (0 free inertial, 1 GNSS, 2 log, 3 moored)",
                "mode",
                vec![series("mode", &t, m)],
            ));
        }
        if let Some(f) = &nav.turn {
            mp.push(panel("Turn flag", "turn", vec![series("turn", &t, f)]));
        }
        mp.push(panel("Speed over ground", "speed, m/s", vec![series("speed", &t, &speed)]));
        figure("mode_timeline.png", "Mode, turns and speed", mp)?;
        if let Some(d) = &diffs {
            let tt: Vec<f64> = d.iter().map(|x| x.0).collect();
            let c = |i: usize| -> Vec<f64> { d.iter().map(|x| x.1[i]).collect() };
            let nis: Vec<f64> = d.iter().map(|x| x.2).collect();
            figure(
                "gnss_minus_ins.png",
                "GNSS − INS at the fix times (the GNSS innovations)",
                vec![
                    panel(
                        "Position east / north / up",
                        "GNSS − INS, m",
                        vec![
                            series("east", &tt, &c(0)),
                            series("north", &tt, &c(1)),
                            series("up", &tt, &c(2)),
                        ],
                    ),
                    panel(
                        "Velocity east / north",
                        "GNSS − INS, m/s",
                        vec![series("east", &tt, &c(3)), series("north", &tt, &c(4))],
                    ),
                    panel("Horizontal position NIS (fix σ)", "NIS (2 dof)", vec![series("NIS", &tt, &nis)]),
                ],
            )?;
        }
    }
    let last = t.len() - 1;
    let summary = RunReportSummary {
        nav_file: nav.table.file().display().to_string(),
        nav_rows: t.len(),
        t_start_s: t_start,
        t_end_s: t_end,
        final_attitude_deg: [att[0][last], att[1][last], att[2][last]],
        final_sigma: [0, 1, 2].map(|i| sig[i].as_ref().map_or(f64::NAN, |v| v[last])),
        quantities,
        modes,
        turns_s: turns.iter().map(|&(a, b)| [a, b]).collect(),
        event_counts,
        gnss_file: gnss_path.map(|p| p.display().to_string()),
        plots: written,
        notes,
    };
    crate::summary::write_report_files(&report_dir, &summary, render(&summary, &events))?;
    Ok(summary)
}

/// report.md of a run without truth.
#[must_use]
pub fn render(s: &RunReportSummary, events: &[Event]) -> String {
    let f = crate::markdown::fmt_num;
    let mut md = String::new();
    let _ = writeln!(md, "# Run report (no truth)\n");
    let _ = writeln!(
        md,
        "Run `{}`: {} rows, t = {}–{} s. Without a truth file this report shows the solution, \
         its σ, the modes, the GNSS − INS differences and what was rejected; `--truth DIR` adds the errors.\n",
        s.nav_file,
        s.nav_rows,
        f(s.t_start_s),
        f(s.t_end_s)
    );
    for n in &s.notes {
        let _ = writeln!(md, "**Note:** {n}.\n");
    }
    let [k, p, r] = s.final_attitude_deg;
    let [sk, sl, sp] = s.final_sigma;
    let _ = writeln!(md, "## At the last row\n");
    let _ = writeln!(
        md,
        "| heading | pitch | roll | σ heading | σ level | σ position |\n|---|---|---|---|---|---|"
    );
    let _ = writeln!(md, "| {}° | {}° | {}° | {}° | {}° | {} m |\n", f(k), f(p), f(r), f(sk), f(sl), f(sp));
    let _ = writeln!(
        md,
        "## Statistics\n\n| quantity | n | mean | RMS | max abs | final |\n|---|---|---|---|---|---|"
    );
    for (key, st) in &s.quantities {
        let _ = writeln!(
            md,
            "| `{key}` | {} | {} | {} | {} | {} |",
            st.n,
            f(st.mean),
            f(st.rms),
            f(st.max_abs),
            f(st.final_value)
        );
    }
    let _ = writeln!(md, "\n## Modes\n\n| mode | from [s] | to [s] |\n|---|---|---|");
    for (m, a, b) in &s.modes {
        let _ = writeln!(md, "| {m} | {} | {} |", f(*a), f(*b));
    }
    let _ = writeln!(
        md,
        "\nTurns: {}.\n",
        if s.turns_s.is_empty() { "none".into() } else { format!("{:?}", s.turns_s) }
    );
    let _ = writeln!(md, "## Rejected measurements\n");
    let rejected: Vec<&Event> =
        events.iter().filter(|e| REJECTION_KINDS.contains(&e.kind.as_str())).collect();
    if rejected.is_empty() {
        let _ = writeln!(md, "None (no χ² gate rejection, no GNSS or log integrity event).\n");
    } else {
        let _ = writeln!(md, "| t [s] | kind | detail |\n|---|---|---|");
        for e in rejected.iter().take(200) {
            let _ = writeln!(md, "| {} | {} | {} |", f(e.t_s), e.kind, e.detail);
        }
        if rejected.len() > 200 {
            let _ = writeln!(md, "\n… {} more in events.csv.", rejected.len() - 200);
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(md, "## Events\n\n| kind | count |\n|---|---|");
    for (kind, n) in &s.event_counts {
        let _ = writeln!(md, "| {kind} | {n} |");
    }
    let _ = writeln!(md, "\n| t [s] | kind | detail |\n|---|---|---|");
    for e in events.iter().filter(|e| !REJECTION_KINDS.contains(&e.kind.as_str())).take(200) {
        let _ = writeln!(md, "| {} | {} | {} |", f(e.t_s), e.kind, e.detail);
    }
    if !s.plots.is_empty() {
        let _ = writeln!(md, "\n## Plots\n");
        for p in &s.plots {
            let _ = writeln!(md, "![{p}]({p})\n");
        }
    }
    md
}
