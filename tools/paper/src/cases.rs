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
    /// Error of the navigator's initial attitude, heading/pitch/roll \[deg\] (0:
    /// it starts from the true state, as `sinsctl simulate` writes nav.toml).
    pub start_error_deg: [f64; 3],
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
                start_error_deg: [0.0; 3],
            });
        }
    }
    let bench = parse("bench", BENCH)?;
    out.push(Case {
        name: "bench".into(),
        label: "bench test (90° at 0.1°/s, moored)".into(),
        scenario: bench,
        start_error_deg: [0.0; 3],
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
        start_error_deg: [0.0; 3],
    })
}

/// The bench test (method.md "Bench test") with another seed (the grid's run is seed 2).
///
/// # Errors
/// The embedded scenario does not parse.
pub fn bench_case(seed: u64) -> Result<Case, StudyError> {
    let mut sc = parse("bench", BENCH)?;
    sc.seed = seed;
    Ok(Case {
        name: format!("bench-seed{seed}"),
        label: "bench test (90° at 0.1°/s, moored)".into(),
        scenario: sc,
        start_error_deg: [0.0; 3],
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

/// The filter configured with the simulator's own statistics (issue 17's
/// mismatch audit, docs/paper-reproduction.md "Model audit"): a consistency
/// study must run the filter with the truth's statistics. Every other key
/// (ARW/VRW, the Gauss–Markov σ and τ of drift, bias and current, the initial
/// drift and bias σ) already equals the simulator's value (`tools/sim/README.md`
/// defaults vs `estimator::config` defaults). Changed here:
/// * log σ 0.05 m/s (sim `[log] sigma_mps`; default 0.1 for a real log);
/// * height σ 0.354 m: the RMS of the 0.5 m sinusoidal heave (0.5/√2), which the
///   height pseudo-measurement (eq. 4) sees as its noise (default 1 m);
/// * GNSS σ: horizontal 2 m (the fixes carry it), vertical 3 m (sim
///   `sigma_h_m`), velocity 0.05 m/s on all three axes (default 3/5 m, 0.05/0.1);
/// * constant current σ 0: the simulator's current is Markov about a zero mean
///   (`mean_en_mps = [0, 0]`; default 0.1 m/s for a sea area's mean current).
pub fn matched_edit(c: &mut RunConfig) {
    let e = &mut c.estimator;
    e.log_long_sigma_mps = 0.05;
    e.log_trans_sigma_mps = 0.05;
    e.height_sigma_m = 0.5 / std::f64::consts::SQRT_2;
    e.gnss_position_sigma_horizontal_m = 2.0;
    e.gnss_position_sigma_vertical_m = 3.0;
    e.gnss_velocity_sigma_horizontal_mps = 0.05;
    e.gnss_velocity_sigma_vertical_mps = 0.05;
    e.initial_current_sigma_mps = 0.0;
}

/// The default navigator with [`matched_edit`]: the consistency study's filter.
#[must_use]
pub fn matched() -> Variant {
    Variant { name: "matched statistics".into(), edit: matched_edit }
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

/// Standard normal draws from a seed (splitmix64 and Box–Muller): the
/// study's own stream, apart from the simulator's (which it never touches).
#[derive(Debug, Clone)]
pub struct Normals(u64);

impl Normals {
    /// A stream for `seed`.
    #[must_use]
    pub fn new(seed: u64) -> Self {
        Self(seed ^ 0x5EED_0F17_0000_0000)
    }

    fn next_u64(&mut self) -> u64 {
        // splitmix64 (Steele, Lea, Flood 2014).
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn uniform(&mut self) -> f64 {
        // (0, 1]: 53 random bits, never 0 (ln below).
        ((self.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    /// One N(0, 1) draw (Box–Muller, the cosine branch).
    pub fn draw(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// The second Monte Carlo case (issue 17): another heading, a turn to port, and
/// the run's constant errors **drawn from the filter's prior** in every seed —
/// the gyro drifts from N(0, σ²) with the filter's initial drift σ, the
/// accelerometer biases likewise, and the navigator's initial pitch and roll
/// errors from its initial level σ (the default `[estimator]` values,
/// the same in the default and the "matched statistics" filter). A Monte Carlo
/// over seeds of *one* fixed drift and bias (the paper's values, or the fixed
/// ones this case had before) measures that value against σ, not the filter:
/// with the paper's bias (y at 1 σ, x and z at 0.1 σ) the level NEES of the
/// straight leg is set by where the bias happens to lie. Initial heading 150°,
/// 90° to port at 1°/s at t = 2 h, in-run Markov parts, noise, current, GNSS and
/// log as in the main case; seeds 1001….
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
    let prior = estimator::FileConfig::default();
    let mut n = Normals::new(sc.seed);
    for k in 0..3 {
        sc.imu.gyro_drift_dph[k] = prior.initial_gyro_drift_sigma_dph[k] * n.draw();
        sc.imu.accel_bias_mps2[k] = prior.initial_accel_bias_sigma_mps2[k] * n.draw();
    }
    // The level errors φ_E, φ_N of the prior as pitch and roll errors (their σ are
    // equal, so the mapping of the two does not matter). The heading starts true,
    // as in the main case: the 1° heading σ is a start-up setting that 0.3 h of
    // GNSS on a straight course cannot gyrocompass away, and the case is about
    // the turn, not about that.
    let a = prior.initial_attitude_sigma_deg;
    let start_error_deg = [0.0, a[0] * n.draw(), a[1] * n.draw()];
    Ok(Case {
        name: format!("port-90deg-1dps-1c-seed{seed}"),
        label: "90° to port at 1°/s from 150°, constant drifts, biases and initial level error drawn from the filter's \
                prior, one-component log"
            .into(),
        scenario: sc,
        start_error_deg,
    })
}

/// A variant by its short command-line name (`sinsd-paper --variants`):
/// `maneuver`, `no-maneuver`, `random-walk`, `matched`, `zero-transverse`.
#[must_use]
pub fn by_name(name: &str) -> Option<Variant> {
    Some(match name {
        "maneuver" => maneuver_on(),
        "no-maneuver" => maneuver_off(),
        "random-walk" => random_walk_model(),
        "matched" => matched(),
        "zero-transverse" => zero_transverse_log(),
        // Single parts of `matched_edit`, for the audit (which mismatch does what).
        "log-only" => Variant {
            name: "log σ 0.05 only".into(),
            edit: |c: &mut RunConfig| {
                c.estimator.log_long_sigma_mps = 0.05;
                c.estimator.log_trans_sigma_mps = 0.05;
            },
        },
        "drift-prior-0.04" => Variant {
            name: "initial drift σ 0.04 °/h".into(),
            edit: |c: &mut RunConfig| c.estimator.initial_gyro_drift_sigma_dph = [0.04; 3],
        },
        "zt-drift-prior-0.04" => Variant {
            name: "zero-transverse log, initial drift σ 0.04 °/h".into(),
            edit: |c: &mut RunConfig| {
                c.filter.one_component_log = OneComponentLog::ZeroTransverse;
                c.estimator.initial_gyro_drift_sigma_dph = [0.04; 3];
            },
        },
        "matched-cc" => Variant {
            name: "matched, constant current σ 0.1 kept".into(),
            edit: |c: &mut RunConfig| {
                matched_edit(c);
                c.estimator.initial_current_sigma_mps = 0.1;
            },
        },
        _ => return None,
    })
}

/// Every variant the study may run, for looking one up by its display name.
#[must_use]
pub fn all_variants() -> Vec<Variant> {
    let mut v = vec![maneuver_on(), maneuver_off(), random_walk_model(), matched()];
    v.extend(alternatives());
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_draws_have_unit_variance() {
        // 20 000 draws: the sample mean is within 4σ/√n = 0.028 of 0 and the
        // variance within 4·√(2/n) = 0.04 of 1 (standard errors of a normal sample).
        let mut n = Normals::new(7);
        let v: Vec<f64> = (0..20_000).map(|_| n.draw()).collect();
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64;
        assert!(mean.abs() < 0.028, "mean {mean}");
        assert!((var - 1.0).abs() < 0.04, "variance {var}");
    }

    #[test]
    fn second_case_draws_differ_per_seed_and_repeat_per_seed() {
        let a = second_case(1).expect("case");
        let b = second_case(2).expect("case");
        let a2 = second_case(1).expect("case");
        assert_ne!(a.scenario.imu.gyro_drift_dph, b.scenario.imu.gyro_drift_dph);
        assert_eq!(a.scenario.imu.gyro_drift_dph, a2.scenario.imu.gyro_drift_dph);
        assert_eq!(a.start_error_deg, a2.start_error_deg);
        assert_eq!(a.start_error_deg[0], 0.0);
    }
}
