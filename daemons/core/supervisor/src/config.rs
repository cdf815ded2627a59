//! The supervisor's whole configuration, as one TOML document with the sections
//! `[maneuver]` (turn detector), `[schedule]` and `[estimation]`. Every section and
//! key is optional (defaults in each type's doc); unknown keys are errors.

use serde::{Deserialize, Serialize};

use crate::detector_config::DetectorConfig;
use crate::error::ConfigError;
use crate::schedule_config::{EstimationConfig, ScheduleConfig};

/// All supervisor settings.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SupervisorConfig {
    /// Turn detector.
    pub maneuver: DetectorConfig,
    /// Observation period.
    pub schedule: ScheduleConfig,
    /// Freezing policy and window length.
    pub estimation: EstimationConfig,
}

impl SupervisorConfig {
    /// Parse and validate TOML text; `origin` (a file name) goes into the error message.
    pub fn from_toml_str(text: &str, origin: Option<&str>) -> Result<Self, ConfigError> {
        let config: Self = toml::from_str(text)
            .map_err(|e| ConfigError::Parse { origin: origin.map(str::to_owned), message: e.to_string() })?;
        config.validate()?;
        Ok(config)
    }

    /// Validate every section; the error names the key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.maneuver.validate()?;
        self.schedule.validate()?;
        self.estimation.validate()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;
    use crate::schedule_config::Policy;

    #[test]
    fn empty_text_gives_the_defaults() {
        let c = SupervisorConfig::from_toml_str("", None).unwrap();
        assert_eq!(c, SupervisorConfig::default());
        assert_eq!(c.schedule.observation_until_s, 1080.0);
        assert_eq!(c.estimation.window_after_turn_s, 10800.0);
        assert!(c.estimation.maneuver_estimation);
        assert_eq!(c.estimation.policy(), Policy::Maneuver);
    }

    #[test]
    fn keys_are_read() {
        let text = "[schedule]\nobservation_until_s = 600.0\n[estimation]\nmaneuver_estimation = false\n\
                    window_after_turn_s = 7200.0\n[maneuver]\non_threshold_dps = 0.06\nlag_count = 4\n";
        let c = SupervisorConfig::from_toml_str(text, None).unwrap();
        assert_eq!(c.schedule.observation_until_s, 600.0);
        assert_eq!(c.estimation.policy(), Policy::AlwaysFrozen);
        assert_eq!(c.estimation.window_after_turn_s, 7200.0);
        assert_eq!(c.maneuver.on_threshold_dps, 0.06);
        assert_eq!(c.maneuver.lag_count, 4);
        let never = SupervisorConfig::from_toml_str("[estimation]\nfreeze = false\n", None).unwrap();
        assert_eq!(never.estimation.policy(), Policy::NeverFreeze);
    }

    #[test]
    fn errors_name_the_key() {
        let cases = [
            ("[schedule]\nobservation_until_s = -1.0\n", "schedule.observation_until_s"),
            ("[estimation]\nwindow_after_turn_s = -5.0\n", "estimation.window_after_turn_s"),
            ("[estimation]\nfreeze = false\nmaneuver_estimation = false\n", "estimation.freeze"),
            ("[maneuver]\noff_threshold_dps = 1.0\n", "maneuver.off_threshold_dps"),
            ("[estimation]\nwindow_after_turn_h = 3.0\n", "window_after_turn_h"),
            ("[estimation]\nmaneuver_estimation = \"yes\"\n", "maneuver_estimation"),
            ("[freezing]\nx = 1\n", "freezing"),
        ];
        for (text, key) in cases {
            let e = SupervisorConfig::from_toml_str(text, Some("sup.toml")).unwrap_err().to_string();
            assert!(e.contains(key), "`{e}` should name `{key}`");
        }
        let e = SupervisorConfig::from_toml_str(
            "[estimation]\nfreeze = false\nmaneuver_estimation = false\n",
            None,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("estimation.maneuver_estimation"), "{e}");
    }
}
