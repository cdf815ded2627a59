//! `sinsd-paper --diagnose CASE`: a reduced Monte Carlo of one case with a few
//! filter variants, printed as text (no figures, no document). It is the tool of
//! issue 17's consistency audit: per phase and per axis the NEES, the RMS error
//! against the RMS σ and the mean error over the seeds (a mean that is not small
//! against the RMS is a deterministic part of the truth, not a random one), and
//! the NIS per sensor.

use std::fmt::Write as _;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::cases::{self, Case};
use crate::doc::{Phase, phases_of};
use crate::harness::{RunResult, Sample, StudyError, Variant, run_case};
use crate::montecarlo::{self, KIND_NAMES};
use shared_types::units::HOUR;

/// The case a diagnosis runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DiagnoseCase {
    /// The paper's main case (90° at 1°/s, one-component log), seeds 1..N.
    Main,
    /// The second Monte Carlo case (port turn from 150°, other drifts), seeds 1001..
    Second,
    /// The bench test (moored turntable), seeds 2.. (seed 2 is the grid's run).
    Bench,
}

/// A change of the simulated truth, to find which part of it the filter's
/// model misses (`--truth`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TruthEdit {
    /// The case as it is.
    AsIs,
    /// No heave.
    NoHeave,
    /// No yaw, pitch, roll oscillation (heave kept).
    NoOscillation,
    /// No ship oscillation and no heave.
    Calm,
    /// A constant (zero) current.
    NoCurrent,
    /// No constant azimuth (z) gyro drift.
    NoDriftZ,
    /// No roll oscillation.
    NoRoll,
    /// No pitch oscillation.
    NoPitch,
    /// No yaw oscillation.
    NoYaw,
    /// The log's noise σ halved again (0.025 m/s).
    QuietLog,
}

fn case_of(which: DiagnoseCase, truth: TruthEdit, seed: u64) -> Result<Case, StudyError> {
    let mut c = match which {
        DiagnoseCase::Main => cases::main_case(seed),
        DiagnoseCase::Second => cases::second_case(seed),
        DiagnoseCase::Bench => cases::bench_case(seed + 1),
    }?;
    let m = &mut c.scenario.motion;
    match truth {
        TruthEdit::AsIs => {}
        TruthEdit::NoHeave => m.heave.amplitude_m = 0.0,
        TruthEdit::NoOscillation => {
            m.yaw.amplitude_deg = 0.0;
            m.pitch.amplitude_deg = 0.0;
            m.roll.amplitude_deg = 0.0;
        }
        TruthEdit::Calm => {
            m.yaw.amplitude_deg = 0.0;
            m.pitch.amplitude_deg = 0.0;
            m.roll.amplitude_deg = 0.0;
            m.heave.amplitude_m = 0.0;
        }
        TruthEdit::NoDriftZ => c.scenario.imu.gyro_drift_dph[2] = 0.0,
        TruthEdit::NoRoll => m.roll.amplitude_deg = 0.0,
        TruthEdit::NoPitch => m.pitch.amplitude_deg = 0.0,
        TruthEdit::NoYaw => m.yaw.amplitude_deg = 0.0,
        TruthEdit::NoCurrent => c.scenario.current.sigma_mps = 0.0,
        TruthEdit::QuietLog => c.scenario.log.sigma_mps = 0.025,
    }
    Ok(c)
}

/// One seed's runs, with the seed's index.
type Indexed = (usize, Result<Vec<RunResult>, StudyError>);

/// Run `seeds` seeds of `which` with `variants` on `jobs` threads and return
/// the text report.
///
/// # Errors
/// A case fails.
pub fn diagnose(
    which: DiagnoseCase,
    truth: TruthEdit,
    seeds: u64,
    jobs: usize,
    variants: &[Variant],
    progress: &(dyn Fn(&str) + Sync),
) -> Result<String, StudyError> {
    let cases: Vec<Case> = (1..=seeds.max(1)).map(|s| case_of(which, truth, s)).collect::<Result<_, _>>()?;
    let next = AtomicUsize::new(0);
    let out: Mutex<Vec<Indexed>> = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..jobs.max(1) {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(c) = cases.get(i) else { break };
                    let t = std::time::Instant::now();
                    let r = run_case(&c.name, &c.scenario, variants, 10.0, c.start_error_deg);
                    progress(&format!("{} ({:.0} s)", c.name, t.elapsed().as_secs_f64()));
                    if let Ok(mut v) = out.lock() {
                        v.push((i, r));
                    }
                }
            });
        }
    });
    let mut out = out.into_inner().unwrap_or_default();
    out.sort_by_key(|(i, _)| *i);
    let runs: Vec<Vec<RunResult>> = out.into_iter().map(|(_, r)| r).collect::<Result<_, _>>()?;
    let ph = phases_of(&cases[0]);
    let mut o = String::new();
    let n = runs.len();
    let _ = writeln!(
        o,
        "case {} ({n} seeds); bounds of an average of {n}: 1 dof [{:.2}, {:.2}], 2 dof [{:.2}, {:.2}], 3 dof [{:.2}, {:.2}]",
        cases[0].label,
        montecarlo::nees_bounds(n, 1).0,
        montecarlo::nees_bounds(n, 1).1,
        montecarlo::nees_bounds(n, 2).0,
        montecarlo::nees_bounds(n, 2).1,
        montecarlo::nees_bounds(n, 3).0,
        montecarlo::nees_bounds(n, 3).1,
    );
    let te = cases[0].turn_end();
    for (k, v) in variants.iter().enumerate() {
        let vr: Vec<&RunResult> = runs.iter().map(|r| &r[k]).collect();
        report_variant(&mut o, &v.name, &vr, &ph, cases[0].end());
        // The bench-test reading of the paper (deviation 7) per seed: the largest
        // |drift error| x, y over t_e + 1 h … t_e + 3 h.
        let per_seed: Vec<(f64, f64)> = vr
            .iter()
            .map(|r| {
                let m = |p| crate::metrics::max_abs(&r.samples, te + HOUR, te + 3.0 * HOUR, p);
                (m(crate::metrics::DRIFT_XY_ERR[0]), m(crate::metrics::DRIFT_XY_ERR[1]))
            })
            .collect();
        let line: Vec<String> = per_seed.iter().map(|(x, y)| format!("{x:.4}/{y:.4}")).collect();
        let _ = writeln!(o, "max |drift error| x/y over t_e+1 h … t_e+3 h per seed, °/h: {}", line.join(" "));
        for dh in [1.0, 3.0] {
            let t = te + dh * HOUR;
            let rms = |p: crate::metrics::Pick| {
                let v: Vec<f64> = vr.iter().map(|r| crate::metrics::value_at(&r.samples, t, p)).collect();
                (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt()
            };
            let (ex, ey) = (rms(crate::metrics::DRIFT_XY_ERR[0]), rms(crate::metrics::DRIFT_XY_ERR[1]));
            let (sx, sy) = (rms(crate::metrics::DRIFT_XY_SIGMA[0]), rms(crate::metrics::DRIFT_XY_SIGMA[1]));
            let _ = writeln!(
                o,
                "t_e + {dh:.0} h: drift RMS error x/y {ex:.4}/{ey:.4}, RMS σ {sx:.4}/{sy:.4}, σ/RMS {:.2}/{:.2}",
                sx / ex,
                sy / ey
            );
        }
    }
    Ok(o)
}

/// Per-axis readings of a sample: error, σ (same unit).
pub type AxisPick = fn(&Sample) -> (f64, f64);

/// One axis over a span of the runs.
#[derive(Debug, Clone, Copy)]
pub struct AxisStats {
    /// RMS of the error over runs and epochs.
    pub rms_error: f64,
    /// RMS of the filter's σ over runs and epochs.
    pub rms_sigma: f64,
    /// Mean error over runs and epochs.
    pub mean_error: f64,
    /// The part common to every seed: the mean over the seeds at each epoch,
    /// RMS over the epochs (an error of the motion or of fixed truth values, not
    /// of the noise).
    pub common: f64,
}

/// [`AxisStats`] of `pick` over `t0 ≤ t ≤ t1`.
#[must_use]
pub fn axis_stats(runs: &[&RunResult], pick: AxisPick, t0: f64, t1: f64) -> AxisStats {
    let (mut e2, mut s2, mut m, mut nn) = (0.0, 0.0, 0.0, 0usize);
    for r in runs {
        for sm in r.samples.iter().filter(|x| x.t_s >= t0 && x.t_s <= t1) {
            let (e, sg) = pick(sm);
            e2 += e * e;
            s2 += sg * sg;
            m += e;
            nn += 1;
        }
    }
    let nf = nn.max(1) as f64;
    let n_ep = runs.iter().map(|r| r.samples.len()).min().unwrap_or(0);
    let (mut c2, mut nc) = (0.0, 0usize);
    for i in 0..n_ep {
        let t = runs[0].samples[i].t_s;
        if t < t0 || t > t1 {
            continue;
        }
        let mean = runs.iter().map(|r| pick(&r.samples[i]).0).sum::<f64>() / runs.len() as f64;
        c2 += mean * mean;
        nc += 1;
    }
    AxisStats {
        rms_error: (e2 / nf).sqrt(),
        rms_sigma: (s2 / nf).sqrt(),
        mean_error: m / nf,
        common: (c2 / nc.max(1) as f64).sqrt(),
    }
}

const ARCMIN: f64 = 180.0 * 60.0 / std::f64::consts::PI;

/// The axes the diagnosis reports: attitude (arcmin), drift (°/h), bias (mm/s²).
pub const AXES: [(&str, AxisPick); 9] = [
    ("φ_E ′", |s| (s.phi[0] * ARCMIN, s.p_att[(0, 0)].sqrt() * ARCMIN)),
    ("φ_N ′", |s| (s.phi[1] * ARCMIN, s.p_att[(1, 1)].sqrt() * ARCMIN)),
    ("φ_U ′", |s| (s.phi[2] * ARCMIN, s.p_att[(2, 2)].sqrt() * ARCMIN)),
    ("drift x °/h", |s| (s.drift_err_dph[0], s.drift_sigma_dph[0])),
    ("drift y °/h", |s| (s.drift_err_dph[1], s.drift_sigma_dph[1])),
    ("drift z °/h", |s| (s.drift_err_dph[2], s.drift_sigma_dph[2])),
    ("bias x mm/s²", |s| (s.bias_err[0] * 1e3, s.bias_sigma[0] * 1e3)),
    ("bias y mm/s²", |s| (s.bias_err[1] * 1e3, s.bias_sigma[1] * 1e3)),
    ("bias z mm/s²", |s| (s.bias_err[2] * 1e3, s.bias_sigma[2] * 1e3)),
];

fn report_variant(o: &mut String, name: &str, runs: &[&RunResult], ph: &[Phase; 4], end: f64) {
    let s = montecarlo::average_nees(runs);
    let _ = writeln!(o, "\n== {name}");
    let _ = writeln!(o, "phase | att NEES | φ_E | φ_N | φ_U | drift NEES | att in | drift in");
    let b3 = montecarlo::nees_bounds(runs.len(), 3);
    let b2 = montecarlo::nees_bounds(runs.len(), 2);
    let all = Phase { name: "whole run", t0: 0.0, t1: end };
    for p in ph.iter().chain(std::iter::once(&all)) {
        let ax = |k: usize| {
            let v: Vec<f64> = s.attitude_axes.iter().map(|a| a[k]).collect();
            montecarlo::window_mean(&s.t_s, &v, p.t0, p.t1)
        };
        let _ = writeln!(
            o,
            "{} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.0} % | {:.0} %",
            p.name,
            montecarlo::window_mean(&s.t_s, &s.attitude, p.t0, p.t1),
            ax(0),
            ax(1),
            ax(2),
            montecarlo::window_mean(&s.t_s, &s.drift_xy, p.t0, p.t1),
            100.0 * montecarlo::fraction_inside(&s.t_s, &s.attitude, p.t0, p.t1, b3),
            100.0 * montecarlo::fraction_inside(&s.t_s, &s.drift_xy, p.t0, p.t1, b2),
        );
    }
    let _ = writeln!(
        o,
        "per axis and phase: RMS error / RMS σ (ratio σ/RMS) [mean error over seeds, c: RMS over epochs of the mean over seeds]"
    );
    for (axis, pick) in AXES {
        let mut line = format!("{axis}:");
        for p in ph {
            let a = axis_stats(runs, pick, p.t0, p.t1);
            let _ = write!(
                line,
                "  {:.4}/{:.4} ({:.2}) [{:+.4} c {:.4}]",
                a.rms_error,
                a.rms_sigma,
                a.rms_sigma / a.rms_error,
                a.mean_error,
                a.common
            );
        }
        let _ = writeln!(o, "{line}");
    }
    for (k, st) in montecarlo::nis_stats(runs).iter().enumerate() {
        if let Some(st) = st {
            let _ = writeln!(
                o,
                "NIS {}: {:.3} (dof {}, {} updates, bounds [{:.3}, {:.3}])",
                KIND_NAMES[k], st.mean, st.dof, st.count, st.bounds.0, st.bounds.1
            );
        }
    }
}
