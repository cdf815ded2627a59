//! Sensor-state estimation errors (estimate − truth) and relative σ curves
//! √(P/P₀) for the 8 sensor/current states of the filter (method.md eq. 5,
//! states 10–17; Figs. 4–5 of the paper plot √(P/P₀)).

/// Which physical group a sensor state belongs to (decides the plot and the
/// fixed reference σ of [`SigmaReference::Fixed`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SensorGroup {
    /// Gyro drift \[deg/h\].
    GyroDrift,
    /// Accelerometer bias \[m/s²\].
    AccelBias,
    /// Sea current \[m/s\].
    Current,
}

/// One sensor state as named in `estimates.csv` and `truth_sensors.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SensorState {
    /// Column name (the σ column is this name + `_sigma`).
    pub column: &'static str,
    /// Short label for plots and tables.
    pub label: &'static str,
    /// Unit, as in the column name.
    pub unit: &'static str,
    /// Group.
    pub group: SensorGroup,
}

/// The sensor states, in file order (the public file contract).
pub const SENSOR_STATES: [SensorState; 8] = [
    SensorState { column: "gyro_drift_x_dph", label: "δω_x", unit: "deg/h", group: SensorGroup::GyroDrift },
    SensorState { column: "gyro_drift_y_dph", label: "δω_y", unit: "deg/h", group: SensorGroup::GyroDrift },
    SensorState { column: "gyro_drift_z_dph", label: "δω_z", unit: "deg/h", group: SensorGroup::GyroDrift },
    SensorState { column: "accel_bias_x_mps2", label: "δa_x", unit: "m/s²", group: SensorGroup::AccelBias },
    SensorState { column: "accel_bias_y_mps2", label: "δa_y", unit: "m/s²", group: SensorGroup::AccelBias },
    SensorState { column: "accel_bias_z_mps2", label: "δa_z", unit: "m/s²", group: SensorGroup::AccelBias },
    SensorState { column: "current_e_mps", label: "V_TE", unit: "m/s", group: SensorGroup::Current },
    SensorState { column: "current_n_mps", label: "V_TN", unit: "m/s", group: SensorGroup::Current },
];

/// Suffix of the 1σ columns of `estimates.csv`.
pub const SIGMA_SUFFIX: &str = "_sigma";

/// The reference σ₀ of the relative σ curves √(P/P₀) = σ(t)/σ₀.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SigmaReference {
    /// σ₀ = each state's σ on the first row of `estimates.csv` (P₀ = P(t₀)).
    Initial,
    /// σ₀ fixed per group, in file units — the paper's Figs. 4–5 use
    /// 0.003 deg/h for drifts and 0.0003 m/s² for biases (method.md).
    Fixed {
        /// Gyro drift σ₀ \[deg/h\].
        gyro_drift_dph: f64,
        /// Accelerometer bias σ₀ \[m/s²\].
        accel_bias_mps2: f64,
        /// Current σ₀ \[m/s\].
        current_mps: f64,
    },
}

impl SigmaReference {
    /// The paper's P₀ (method.md, "Results to reproduce"); current σ₀ = 0.2 m/s,
    /// the current's σ_T of the simulation case.
    pub const PAPER: Self = Self::Fixed { gyro_drift_dph: 0.003, accel_bias_mps2: 0.0003, current_mps: 0.2 };

    /// σ₀ of a state given its first-row σ.
    #[must_use]
    pub fn sigma0(&self, state: &SensorState, first_sigma: f64) -> f64 {
        match *self {
            Self::Initial => first_sigma,
            Self::Fixed { gyro_drift_dph, accel_bias_mps2, current_mps } => match state.group {
                SensorGroup::GyroDrift => gyro_drift_dph,
                SensorGroup::AccelBias => accel_bias_mps2,
                SensorGroup::Current => current_mps,
            },
        }
    }
}

/// Relative σ curve σ(t)/σ₀ (= √(P/P₀)). `None` when σ₀ is not a positive
/// finite number (the caller names the column in its error).
#[must_use]
pub fn relative_sigma(sigma: &[f64], sigma0: f64) -> Option<Vec<f64>> {
    if !(sigma0 > 0.0 && sigma0.is_finite()) {
        return None;
    }
    Some(sigma.iter().map(|s| s / sigma0).collect())
}

/// Estimation errors, estimate − truth, element by element (the truth already
/// interpolated to the estimate times).
#[must_use]
pub fn estimation_errors(estimate: &[f64], truth: &[f64]) -> Vec<f64> {
    estimate.iter().zip(truth).map(|(e, t)| e - t).collect()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;

    #[test]
    fn relative_sigma_is_the_ratio_to_the_reference() {
        // σ halves then quarters: √(P/P₀) = 1, 0.5, 0.25 against σ₀ = σ(t₀).
        let s = [0.004, 0.002, 0.001];
        let r = relative_sigma(&s, SigmaReference::Initial.sigma0(&SENSOR_STATES[0], s[0])).unwrap();
        assert_eq!(r, vec![1.0, 0.5, 0.25]);
        // Fixed paper reference for a bias state: 0.00015 / 0.0003 = 0.5.
        let s0 = SigmaReference::PAPER.sigma0(&SENSOR_STATES[4], 1.0);
        assert!((relative_sigma(&[0.00015], s0).unwrap()[0] - 0.5).abs() < 1e-12);
        assert!(relative_sigma(&s, 0.0).is_none());
        assert!(relative_sigma(&s, f64::NAN).is_none());
    }

    #[test]
    fn estimation_error_is_estimate_minus_truth() {
        assert_eq!(estimation_errors(&[0.025, 0.01], &[0.02, 0.015]), vec![0.025 - 0.02, 0.01 - 0.015]);
    }

    #[test]
    fn state_names_follow_the_file_contract() {
        for s in &SENSOR_STATES {
            let suffix = match s.group {
                SensorGroup::GyroDrift => "_dph",
                SensorGroup::AccelBias => "_mps2",
                SensorGroup::Current => "_mps",
            };
            assert!(s.column.ends_with(suffix), "{}", s.column);
        }
    }
}
