//! Configuration of the estimation schedule (`[schedule]` and `[estimation]` sections).

use serde::{Deserialize, Serialize};
use shared_types::units::HOUR;

use crate::detector_config::non_negative;
use crate::error::ConfigError;

/// `[schedule]`: when the GNSS (observation) phase ends.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScheduleConfig {
    /// Observation mode (GNSS) is used while GNSS is present and until this long
    /// after the navigation start (s, [`crate::Schedule::set_origin`]);
    /// autonomous mode (log) after it. Default 1080 s = 0.3 h (method.md
    /// "Estimation schedule": "first 0.3 h after start: observation mode").
    pub observation_until_s: f64,
}

impl Default for ScheduleConfig {
    fn default() -> Self {
        Self { observation_until_s: 0.3 * HOUR }
    }
}

impl ScheduleConfig {
    /// Section name in the TOML file.
    pub const SECTION: &'static str = "schedule";

    /// Check every key; the error names the offending one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let v = self.observation_until_s;
        if v.is_nan() || v < 0.0 {
            return Err(ConfigError::Invalid {
                key: format!("{}.observation_until_s", Self::SECTION),
                reason: format!("must be ≥ 0 (or inf for GNSS throughout), got {v}"),
            });
        }
        Ok(())
    }
}

/// `[estimation]`: which sensor-error states the filter may correct in autonomous mode.
///
/// Two switches, each with one meaning:
///
/// * `freeze` (default true): in autonomous mode the drift/bias estimates are frozen
///   outside maneuver windows (method.md). `freeze = false` never freezes them: the
///   log-mode mask (horizontal drifts, all biases) applies throughout — the paper's
///   "no freezing" baseline.
/// * `maneuver_estimation` (default true): a detected turn opens an estimation window
///   lasting until `window_after_turn_s` after the turn's end. `false`: always frozen
///   in autonomous mode.
///
/// `freeze = false` with `maneuver_estimation = false` asks for "never frozen" and
/// "always frozen" at once and is rejected. The resolved behaviour is [`Policy`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EstimationConfig {
    /// Open an estimation window at each detected turn.
    pub maneuver_estimation: bool,
    /// Length of the window after the (estimated) end of the turn, s. Default 3 h
    /// (method.md: "estimate them during the turn and for 3 h after the turn ends";
    /// the current varies by well under 0.6 kn in a few hours, so the current model
    /// stays valid over the window).
    pub window_after_turn_s: f64,
    /// Freeze the drift/bias estimates in autonomous mode outside windows.
    pub freeze: bool,
}

impl Default for EstimationConfig {
    fn default() -> Self {
        Self { maneuver_estimation: true, window_after_turn_s: 3.0 * HOUR, freeze: true }
    }
}

/// What the schedule does in autonomous mode, resolved from [`EstimationConfig`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Policy {
    /// Frozen except during turns and `window_after_turn_s` after them (the paper's method).
    Maneuver,
    /// Always frozen (`maneuver_estimation = false`).
    AlwaysFrozen,
    /// Never frozen (`freeze = false`).
    NeverFreeze,
}

impl EstimationConfig {
    /// Section name in the TOML file.
    pub const SECTION: &'static str = "estimation";

    /// Check every key; the error names the offending one(s).
    pub fn validate(&self) -> Result<(), ConfigError> {
        non_negative(&format!("{}.window_after_turn_s", Self::SECTION), self.window_after_turn_s)?;
        if !self.freeze && !self.maneuver_estimation {
            return Err(ConfigError::Contradiction {
                key: format!("{}.freeze", Self::SECTION),
                other: format!("{}.maneuver_estimation", Self::SECTION),
                reason: "freeze = false means never frozen, maneuver_estimation = false means always frozen"
                    .to_owned(),
            });
        }
        Ok(())
    }

    /// The resolved policy.
    #[must_use]
    pub fn policy(&self) -> Policy {
        match (self.freeze, self.maneuver_estimation) {
            (false, _) => Policy::NeverFreeze,
            (true, true) => Policy::Maneuver,
            (true, false) => Policy::AlwaysFrozen,
        }
    }
}
