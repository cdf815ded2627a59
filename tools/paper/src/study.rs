//! The whole study: which runs, in what order, on how many threads; then the
//! reductions the document needs.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use crate::cases::{self, Case};
use crate::harness::{RunResult, StudyError, Variant, run_case};

/// Options of the study (command line).
#[derive(Debug, Clone)]
pub struct Options {
    /// Monte Carlo seeds of the main case (1..=seeds; seed 1 is the grid's run).
    pub seeds: u64,
    /// Worker threads.
    pub jobs: usize,
    /// Also run the alternative filter settings in the Monte Carlo.
    pub alternatives: bool,
    /// Sample interval of the runs \[s\].
    pub every_s: f64,
    /// Also run the second Monte Carlo case (`cases::second_case`, same seeds).
    pub second_case: bool,
}

impl Default for Options {
    fn default() -> Self {
        Self { seeds: 24, jobs: 2, alternatives: true, every_s: 10.0, second_case: true }
    }
}

/// One simulated case and what every variant made of it.
#[derive(Debug, Clone)]
pub struct CaseResult {
    /// The case.
    pub case: Case,
    /// Seed of the run.
    pub seed: u64,
    /// One result per variant, in variant order.
    pub runs: Vec<RunResult>,
}

/// Everything the document is written from.
#[derive(Debug, Clone)]
pub struct StudyResults {
    /// The options used.
    pub options: Options,
    /// The grid of paper cases (seed 1), each with maneuver estimation on and off.
    pub grid: Vec<CaseResult>,
    /// The main case over seeds 1..=N (all variants).
    pub monte_carlo: Vec<CaseResult>,
    /// The second Monte Carlo case over seeds 1..=N (default filter and the old
    /// random-walk model).
    pub second_mc: Vec<CaseResult>,
    /// Variant names of the Monte Carlo runs, in order.
    pub mc_variants: Vec<String>,
    /// Wall time of the whole study \[s\].
    pub wall_s: f64,
}

struct Job {
    case: Case,
    seed: u64,
    variants: Vec<Variant>,
    in_grid: bool,
    in_mc: bool,
    in_second: bool,
}

/// Run the study.
///
/// # Errors
/// Any case fails (the error names it).
pub fn run_study(opts: &Options, progress: &(dyn Fn(&str) + Sync)) -> Result<StudyResults, StudyError> {
    let start = Instant::now();
    let mut mc_variants =
        vec![cases::maneuver_on(), cases::maneuver_off(), cases::random_walk_model(), cases::matched()];
    if opts.alternatives {
        mc_variants.extend(cases::alternatives());
    }
    let mut jobs = Vec::new();
    for case in cases::paper_cases(1)? {
        let main = case.name == "90deg-1dps-1c";
        let variants = if main {
            mc_variants.clone()
        } else if case.name == "bench" {
            // Deviation 7: the paper's eq. 3 log (zero transverse speed, both E and N
            // observed) is exact on a turntable, which has no sideslip.
            vec![cases::maneuver_on(), cases::maneuver_off(), cases::zero_transverse_log()]
        } else {
            vec![cases::maneuver_on(), cases::maneuver_off()]
        };
        jobs.push(Job {
            seed: case.scenario.seed,
            case,
            variants,
            in_grid: true,
            in_mc: main,
            in_second: false,
        });
    }
    for seed in 2..=opts.seeds.max(1) {
        jobs.push(Job {
            case: cases::main_case(seed)?,
            seed,
            variants: mc_variants.clone(),
            in_grid: false,
            in_mc: true,
            in_second: false,
        });
    }
    if opts.second_case {
        for seed in 1..=opts.seeds.max(1) {
            jobs.push(Job {
                case: cases::second_case(seed)?,
                seed,
                variants: vec![cases::maneuver_on(), cases::random_walk_model(), cases::matched()],
                in_grid: false,
                in_mc: false,
                in_second: true,
            });
        }
    }
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<(usize, Result<CaseResult, StudyError>)>> = Mutex::new(Vec::new());
    let n_jobs = jobs.len();
    std::thread::scope(|s| {
        for _ in 0..opts.jobs.max(1) {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(job) = jobs.get(i) else { break };
                    let t = Instant::now();
                    let r = run_case(
                        &job.case.name,
                        &job.case.scenario,
                        &job.variants,
                        opts.every_s,
                        job.case.start_error_deg,
                    )
                    .map(|runs| CaseResult {
                        case: job.case.clone(),
                        seed: job.seed,
                        runs,
                    });
                    progress(&format!(
                        "[{}/{n_jobs}] {} (seed {}): {:.1} s",
                        i + 1,
                        job.case.name,
                        job.seed,
                        t.elapsed().as_secs_f64()
                    ));
                    if let Ok(mut v) = results.lock() {
                        v.push((i, r));
                    }
                }
            });
        }
    });
    let mut results = results.into_inner().unwrap_or_default();
    results.sort_by_key(|(i, _)| *i);
    let mut grid = Vec::new();
    let mut monte_carlo = Vec::new();
    let mut second_mc = Vec::new();
    for (i, r) in results {
        let r = r?;
        let job = &jobs[i];
        if job.in_mc {
            monte_carlo.push(r.clone());
        }
        if job.in_second {
            second_mc.push(r.clone());
        }
        if job.in_grid {
            grid.push(r);
        }
    }
    Ok(StudyResults {
        options: opts.clone(),
        grid,
        monte_carlo,
        second_mc,
        mc_variants: mc_variants.into_iter().map(|v| v.name).collect(),
        wall_s: start.elapsed().as_secs_f64(),
    })
}

impl StudyResults {
    /// The grid case named `name` (e.g. `90deg-1dps-1c`).
    #[must_use]
    pub fn case(&self, name: &str) -> Option<&CaseResult> {
        self.grid.iter().find(|c| c.case.name == name)
    }

    /// The second case's Monte Carlo runs of variant `v`.
    #[must_use]
    pub fn second_runs(&self, v: &str) -> Vec<&RunResult> {
        self.second_mc.iter().filter_map(|c| c.runs.iter().find(|r| r.variant == v)).collect()
    }

    /// The Monte Carlo runs of variant `v`.
    #[must_use]
    pub fn mc_runs(&self, v: &str) -> Vec<&RunResult> {
        self.monte_carlo.iter().filter_map(|c| c.runs.iter().find(|r| r.variant == v)).collect()
    }
}

impl CaseResult {
    /// The run of variant `v`.
    #[must_use]
    pub fn run(&self, v: &str) -> Option<&RunResult> {
        self.runs.iter().find(|r| r.variant == v)
    }
}
