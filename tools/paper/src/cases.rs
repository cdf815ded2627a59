//! The paper's cases (method.md "Simulation case", "Bench test") as scenarios
//! and the navigator variants run on them.

use pipeline::config::{OneComponentLog, RunConfig};
use sim::Scenario;

use crate::harness::{StudyError, Variant};

/// The scenario files this study starts from (embedded, so the tool runs from
/// any directory; they are the repository's `scenarios/*.toml`).
const PAPER_90_1: &str = include_str!("../../../scenarios/paper-90deg-1dps.toml");
const PAPER_10_1: &str = include_str!("../../../scenarios/paper-10deg-1dps.toml");
const PAPER_180_1: &str = include_str!("../../../scenarios/paper-180deg-1dps.toml");
const PAPER_90_015: &str = include_str!("../../../scenarios/paper-90deg-0p15dps.toml");
const BENCH: &str = include_str!("../../../scenarios/bench-test.toml");

/// One simulated case.
#[derive(Debug, Clone)]
pub struct Case {
    /// Short name, e.g. `90deg-1dps-1c`.
    pub name: String,
    /// Human description for tables.
    pub label: String,
    /// The scenario.
    pub scenario: Scenario,
}

impl Case {
    /// Start of the (first) turn \[s after start\].
    #[must_use]
    pub fn turn_start(&self) -> f64 {
        self.scenario.turns.first().map_or(f64::NAN, |t| t.start_s + self.scenario.start_time_s)
    }

    /// End of the (first) turn: start + ramp + |Δ|/rate (tools/sim turns.rs:
    /// two ramps of τ plus a hold of |Δ|/r − τ).
    #[must_use]
    pub fn turn_end(&self) -> f64 {
        self.scenario.turns.first().map_or(f64::NAN, |t| {
            t.start_s + self.scenario.start_time_s + t.ramp_s + t.angle_deg.abs() / t.rate_dps.abs()
        })
    }

    /// End of the run \[s\].
    #[must_use]
    pub fn end(&self) -> f64 {
        self.scenario.start_time_s + self.scenario.duration_s
    }
}

fn parse(name: &str, text: &str) -> Result<Scenario, StudyError> {
    Scenario::from_toml_str(text)
        .map_err(|e| StudyError::Config { case: name.into(), message: format!("scenario: {e}") })
}

/// The turn cases: 10°, 90°, 180° at 1°/s and 90° at 0.15°/s, each with a one- and
/// a two-component log (6° drift angle in the turn), plus the bench test.
///
/// # Errors
/// An embedded scenario does not parse (a repository inconsistency).
pub fn paper_cases(seed: u64) -> Result<Vec<Case>, StudyError> {
    let turns = [
        ("10deg-1dps", "10° at 1°/s", PAPER_10_1),
        ("90deg-1dps", "90° at 1°/s", PAPER_90_1),
        ("180deg-1dps", "180° at 1°/s", PAPER_180_1),
        ("90deg-0.15dps", "90° at 0.15°/s", PAPER_90_015),
    ];
    let mut out = Vec::new();
    for (name, label, text) in turns {
        for two in [false, true] {
            let mut sc = parse(name, text)?;
            sc.seed = seed;
            sc.log.two_component = two;
            let (suffix, what) = if two { ("2c", "two-component log") } else { ("1c", "one-component log") };
            out.push(Case {
                name: format!("{name}-{suffix}"),
                label: format!("{label}, {what}"),
                scenario: sc,
            });
        }
    }
    let bench = parse("bench", BENCH)?;
    out.push(Case {
        name: "bench".into(),
        label: "bench test (90° at 0.1°/s, moored)".into(),
        scenario: bench,
    });
    Ok(out)
}

/// The paper's main case (90° at 1°/s, one-component log) with another seed.
///
/// # Errors
/// The embedded scenario does not parse.
pub fn main_case(seed: u64) -> Result<Case, StudyError> {
    let mut sc = parse("90deg-1dps", PAPER_90_1)?;
    sc.seed = seed;
    Ok(Case {
        name: format!("90deg-1dps-1c-seed{seed}"),
        label: "90° at 1°/s, one-component log".into(),
        scenario: sc,
    })
}

/// The default navigator (maneuver estimation on, every other key default).
#[must_use]
pub fn maneuver_on() -> Variant {
    Variant { name: "maneuver".into(), edit: |_| {} }
}

/// Maneuver estimation off: drifts and biases frozen for the whole autonomous
/// phase (`[estimation] maneuver_estimation = false`).
#[must_use]
pub fn maneuver_off() -> Variant {
    Variant { name: "no-maneuver".into(), edit: |c: &mut RunConfig| c.estimation.maneuver_estimation = false }
}

/// The filter of before issue 17: the in-run drift, bias and current as random
/// walks (the old keys and their old defaults, docs/error-model.md §5 "old
/// keys") and the old initial current σ. Run beside the default on the same
/// seeds, it is the "before" of every Monte Carlo table.
#[must_use]
pub fn random_walk_model() -> Variant {
    Variant {
        name: "random walk (old model)".into(),
        edit: |c: &mut RunConfig| {
            c.estimator.gyro_drift_rw_dph_rthr = Some(3e-3);
            c.estimator.accel_bias_rw_mps2_rthr = Some(1e-4);
            c.estimator.current_rw_mps_rthr = Some(0.2);
            c.estimator.initial_current_sigma_mps = 0.3;
        },
    }
}

/// method.md eq. 3: the zero transverse speed through the water measured too
/// (`[filter] one_component_log = "zero_transverse"`).
#[must_use]
pub fn zero_transverse_log() -> Variant {
    Variant {
        name: "zero-transverse log".into(),
        edit: |c: &mut RunConfig| c.filter.one_component_log = OneComponentLog::ZeroTransverse,
    }
}

/// Alternative filter settings for the consistency comparison (documented
/// nav.toml keys only; see docs/paper-reproduction.md "Alternative settings").
#[must_use]
pub fn alternatives() -> Vec<Variant> {
    vec![
        zero_transverse_log(),
        Variant {
            // The paper's upper end of the current's σ (method.md: 0.2–0.3 m/s).
            name: "current σ 0.3".into(),
            edit: |c: &mut RunConfig| c.estimator.current_sigma_mps = Some(0.3),
        },
        Variant {
            // The simulator's log noise is 0.05 m/s; the default filter assumes 0.1.
            name: "log σ = sim (0.05)".into(),
            edit: |c: &mut RunConfig| {
                c.estimator.log_long_sigma_mps = 0.05;
                c.estimator.log_trans_sigma_mps = 0.05;
            },
        },
    ]
}

/// The second Monte Carlo case (issue 17): the main case with other drift and
/// bias values, another heading and a turn to port — the filter is not tuned to
/// one geometry. Initial heading 150°, 90° to port at 1°/s at t = 2 h, drifts
/// [−0.012, 0.018, 0.02] °/h, biases [0.002, −0.004, −0.001] m/s², in-run Markov
/// parts as in the main case.
///
/// # Errors
/// The embedded scenario does not parse.
pub fn second_case(seed: u64) -> Result<Case, StudyError> {
    let mut sc = parse("90deg-1dps", PAPER_90_1)?;
    sc.seed = 1000 + seed;
    sc.motion.heading_deg = 150.0;
    if let Some(t) = sc.turns.first_mut() {
        t.angle_deg = -90.0;
    }
    sc.imu.gyro_drift_dph = [-0.012, 0.018, 0.02];
    sc.imu.accel_bias_mps2 = [0.002, -0.004, -0.001];
    Ok(Case {
        name: format!("port-90deg-1dps-1c-seed{seed}"),
        label: "90° to port at 1°/s from 150°, other drifts and biases, one-component log".into(),
        scenario: sc,
    })
}
