//! The state a daemon keeps across a restart (`state_file` of its config): what
//! the estimator must not forget (its estimate and covariance: hours of a turn's
//! information) and what the integrator resumes from (its last solution and the
//! sensor compensation). Written by the daemons atomically once per second.

use serde::{Deserialize, Serialize};

/// The estimator's persisted state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EstimatorState {
    /// Epoch time the state refers to [s].
    pub t_s: f64,
    /// The 25 augmented error states (filter order, `estimator::state`: the 17
    /// with the constant parts of drift, bias and current, then their
    /// Gauss–Markov parts).
    pub x: Vec<f64>,
    /// The 25 × 25 augmented covariance, column-major.
    pub p: Vec<f64>,
    /// The Gauss–Markov parts of drift and bias already fed back to the
    /// integrator (25 entries, augmented order; `Estimator::markov_feedback`):
    /// their compensation keeps decaying after a restart.
    pub markov_feedback: Vec<f64>,
    /// Time of the last GNSS fix used [s].
    pub last_gnss_t_s: Option<f64>,
}

/// The integrator's persisted state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IntegratorState {
    /// Time of the solution [s].
    pub t_s: f64,
    /// Latitude, longitude [rad], height [m].
    pub lat: f64,
    /// See `lat`.
    pub lon: f64,
    /// See `lat`.
    pub h: f64,
    /// Velocity ENU [m/s].
    pub v_n: [f64; 3],
    /// Attitude quaternion IMU → ENU, scalar first.
    pub q_b_n: [f64; 4],
    /// Gyro drift compensation [rad/s].
    pub gyro_drift_b: [f64; 3],
    /// Accelerometer bias compensation [m/s²].
    pub accel_bias_b: [f64; 3],
    /// The last 1σ published: heading, level E/N, position E/N/U.
    pub sigma: [f64; 6],
    /// Time of the last filter epoch requested [s] (the next epoch's interval
    /// starts there).
    pub last_epoch_t_s: f64,
    /// The IMU's nominal sample interval [s] (0: not learnt yet), so that the
    /// first sample after a restart is classified as a regular one or a gap.
    pub nominal_dt_s: f64,
    /// Sequence of the next `NavState` (a consumer sees no jump after a restart).
    pub nav_sequence: u64,
    /// Sequence of the next `FilterEpoch`.
    pub epoch_sequence: u64,
    /// Corrections received (`FilterEpoch::corrections_applied`).
    pub corrections: u64,
    /// `Header::reset_counter` of the published states.
    pub reset_counter: u32,
    /// Epoch time [ns] and `nav_sequence` of the last correction applied: the
    /// correction service's history hands it to a restarted integrator again.
    pub last_correction: Option<(i64, u64)>,
}

/// What a state file says about the struct it holds (`sinsd::persist`): its kind
/// (so an estimator's file given to the integrator is refused, not decoded into
/// wrong numbers) and the version of its layout. Change `VERSION` whenever a field
/// is added, removed, reordered or changes meaning: postcard has no field names,
/// so a file of another layout would decode silently into other numbers.
pub trait Persisted {
    /// Four ASCII bytes naming the struct in the file header.
    const KIND: [u8; 4];
    /// The layout version written and the only one accepted.
    const VERSION: u16;
}

impl Persisted for EstimatorState {
    const KIND: [u8; 4] = *b"ESTM";
    /// 2: the augmented 25-state layout and `markov_feedback` (issue 17).
    const VERSION: u16 = 2;
}

impl Persisted for IntegratorState {
    const KIND: [u8; 4] = *b"INTG";
    const VERSION: u16 = 1;
}
