//! Configuration of the turn detector (`[maneuver]` section).

use serde::{Deserialize, Serialize};
use shared_types::units::DEG_PER_S;

use crate::error::ConfigError;

/// Largest accepted `lag_count` (more lags only add delay; 16 is far beyond any use).
pub const MAX_LAG_COUNT: usize = 16;

/// Turn-detector settings. Units are in the key names.
///
/// # Defaults, for the paper's ship (method.md "Maneuver flag", "Simulation case")
///
/// * `lag_count = 5`, `lag_time_constant_s = 15`: the paper's N and T.
/// * `on_threshold_dps = 0.05`: half the slowest ship turn rate (0.1 °/s, Russian
///   Maritime Register). The cascade's DC gain is 1, so a steady 0.1 °/s turn settles
///   at twice the threshold and crosses it when the Erlang CDF `P(5, t/T)` reaches ½,
///   i.e. t = 4.67 T = 70 s after the start: any 0.1 °/s turn longer than that
///   (≥ 7° of heading) triggers; a 1 °/s turn crosses at `P = 0.05`, t = 1.97 T = 30 s.
///   A short turn acts as an impulse of area ΔK, whose smoothed peak is
///   `ΔK (N−1)^{N−1} e^{−(N−1)}/((N−1)! T) = 0.0130 ΔK /s`: a 10° turn at 1 °/s peaks
///   at ≈ 0.13 °/s (triggers), heading changes below ≈ 3.8° never trigger — they
///   would not make the drifts observable anyway (method.md: "a 10 deg turn
///   practically does not estimate the drifts").
/// * Yaw must never trigger: the paper's yaw 1°/15 s has a K̇ amplitude
///   `1° · 2π/15 s = 0.419 °/s`; at ω = 2π/15 s⁻¹, ωT = 2π and
///   `|W(jω)| = (1 + (ωT)²)^{−N/2} = 40.48^{−2.5} = 9.6e-5`, leaving 4.0e-5 °/s —
///   1250 times below the on-threshold. (Pitch 2°/12 s and roll 6°/6 s do not enter
///   an exactly computed K̇; were they to leak in fully, their smoothed rates would be
///   3.4e-5 and 6.5e-6 °/s.) Even a 1° yaw at a 120 s period leaves only 0.016 °/s.
/// * `off_threshold_dps = 0.025`: half the on-threshold. The gap (0.025 °/s) is 600
///   times the yaw residual, so the flag cannot chatter. A 1 °/s turn's smoothed rate
///   falls to it when the Erlang survival `Q(5, t/T) = 0.025`, 10.2 T = 154 s after
///   the turn ends; a 0.1 °/s turn at `Q = 0.25`, 6.3 T = 94 s after.
/// * `min_turn_duration_s = 1`, `min_straight_duration_s = 5`: the smoothed signal
///   cannot move on time scales much shorter than T, so these only guard against a
///   peak that grazes a threshold; they are small against the cascade delays (30–150 s)
///   so they add little delay.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DetectorConfig {
    /// N, the number of cascaded first-order lags (method.md eq. 2).
    pub lag_count: usize,
    /// T, the time constant of each lag, seconds.
    pub lag_time_constant_s: f64,
    /// The turn flag rises when |smoothed K̇| has stayed at or above this (°/s)…
    pub on_threshold_dps: f64,
    /// …and falls when it has stayed below this (°/s, ≤ on threshold).
    pub off_threshold_dps: f64,
    /// How long |smoothed K̇| must stay ≥ the on-threshold before the turn is declared (s).
    pub min_turn_duration_s: f64,
    /// How long |smoothed K̇| must stay < the off-threshold before the end is declared (s).
    pub min_straight_duration_s: f64,
}

impl Default for DetectorConfig {
    fn default() -> Self {
        Self {
            lag_count: 5,
            lag_time_constant_s: 15.0,
            on_threshold_dps: 0.05,
            off_threshold_dps: 0.025,
            min_turn_duration_s: 1.0,
            min_straight_duration_s: 5.0,
        }
    }
}

impl DetectorConfig {
    /// Section name in the supervisor's TOML file, used in error messages.
    pub const SECTION: &'static str = "maneuver";

    /// Check every key; the error names the offending one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let key = |k: &str| format!("{}.{k}", Self::SECTION);
        if self.lag_count == 0 || self.lag_count > MAX_LAG_COUNT {
            return Err(ConfigError::Invalid {
                key: key("lag_count"),
                reason: format!("must be 1..={MAX_LAG_COUNT}, got {}", self.lag_count),
            });
        }
        positive(&key("lag_time_constant_s"), self.lag_time_constant_s)?;
        positive(&key("on_threshold_dps"), self.on_threshold_dps)?;
        positive(&key("off_threshold_dps"), self.off_threshold_dps)?;
        if self.off_threshold_dps > self.on_threshold_dps {
            return Err(ConfigError::Invalid {
                key: key("off_threshold_dps"),
                reason: format!(
                    "must not exceed on_threshold_dps ({}), got {}",
                    self.on_threshold_dps, self.off_threshold_dps
                ),
            });
        }
        non_negative(&key("min_turn_duration_s"), self.min_turn_duration_s)?;
        non_negative(&key("min_straight_duration_s"), self.min_straight_duration_s)?;
        Ok(())
    }

    /// On-threshold in rad/s.
    #[must_use]
    pub fn on_threshold(&self) -> f64 {
        self.on_threshold_dps * DEG_PER_S
    }

    /// Off-threshold in rad/s.
    #[must_use]
    pub fn off_threshold(&self) -> f64 {
        self.off_threshold_dps * DEG_PER_S
    }
}

/// `value` must be finite and > 0.
pub(crate) fn positive(key: &str, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::Invalid {
            key: key.to_owned(),
            reason: format!("must be finite and > 0, got {value}"),
        })
    }
}

/// `value` must be finite and ≥ 0.
pub(crate) fn non_negative(key: &str, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::Invalid {
            key: key.to_owned(),
            reason: format!("must be finite and ≥ 0, got {value}"),
        })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;
    use crate::lag_cascade::gain_at;
    use std::f64::consts::TAU;

    #[test]
    fn defaults_are_valid_and_the_yaw_margin_holds() {
        let c = DetectorConfig::default();
        c.validate().unwrap();
        // The doc's numbers, recomputed from |W(jω)| = (1+(ωT)²)^(−N/2).
        let omega = TAU / 15.0;
        let residual_dps = 1.0 * omega * gain_at(c.lag_count, c.lag_time_constant_s, omega);
        assert!((residual_dps - 4.018e-5).abs() < 1e-8, "{residual_dps}");
        assert!(c.on_threshold_dps / residual_dps > 1000.0);
        // The slowest turn (0.1 °/s) settles above the on-threshold (DC gain 1).
        assert!(0.1 > c.on_threshold_dps);
    }

    #[test]
    fn errors_name_the_key() {
        let cases: [(DetectorConfig, &str); 6] = [
            (DetectorConfig { lag_count: 0, ..Default::default() }, "maneuver.lag_count"),
            (
                DetectorConfig { lag_time_constant_s: -1.0, ..Default::default() },
                "maneuver.lag_time_constant_s",
            ),
            (
                DetectorConfig { on_threshold_dps: f64::NAN, ..Default::default() },
                "maneuver.on_threshold_dps",
            ),
            (DetectorConfig { off_threshold_dps: 0.2, ..Default::default() }, "maneuver.off_threshold_dps"),
            (
                DetectorConfig { min_turn_duration_s: -0.5, ..Default::default() },
                "maneuver.min_turn_duration_s",
            ),
            (
                DetectorConfig { min_straight_duration_s: f64::INFINITY, ..Default::default() },
                "maneuver.min_straight_duration_s",
            ),
        ];
        for (c, key) in cases {
            let e = c.validate().unwrap_err();
            assert!(e.to_string().contains(key), "{e} should name {key}");
        }
    }
}
