//! The predictor's configuration from a navigation run's `nav.toml`, so that the
//! prediction uses exactly the noises, detector and window of the filter it predicts.

use pipeline::config::{OneComponentLog, RunConfig};

use crate::error::AdvisorError;
use crate::predict::{LogModel, PredictorConfig};

/// The predictor configuration of a run: `[estimator]` (with `[imu]`'s mounting),
/// `[maneuver]`, `[estimation]`, `[filter] log_in_observation`; the log model from
/// whether the log has a transverse component and `[filter] use_log_transverse`.
/// `[filter] one_component_log = "zero_transverse"` is refused: its turn de-weighting
/// follows the real sideslip detector, which the predictor does not model.
pub fn from_run_config(cfg: &RunConfig, log_has_transverse: bool) -> Result<PredictorConfig, AdvisorError> {
    let estimator = cfg.estimator_config().map_err(|e| AdvisorError::Schedule(format!("[estimator] {e}")))?;
    let log = if log_has_transverse && cfg.filter.use_log_transverse {
        LogModel::TwoComponent
    } else if cfg.filter.one_component_log == OneComponentLog::LongitudinalOnly {
        LogModel::OneComponent
    } else {
        return Err(AdvisorError::Config {
            key: "filter.one_component_log",
            value: f64::NAN,
            why: "\"zero_transverse\" is not modelled by the advisor (use \"longitudinal_only\")",
        });
    };
    Ok(PredictorConfig {
        estimator,
        detector: cfg.maneuver,
        estimation: cfg.estimation,
        log,
        log_in_observation: cfg.filter.log_in_observation,
        ..PredictorConfig::default()
    })
}
