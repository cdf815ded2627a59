//! The rows of `nav.csv` and `estimates.csv` from the messages: the navigation
//! state of a sample, the maneuver state of the same sample and the latest
//! estimates before it, decimated by the output clocks of `[output]`.
//!
//! `sinsctl run` feeds it in process; the daemons' recorder (`sinsctl demo`,
//! `sinsctl record`) feeds it from iceoryx2. Either way a row at sample t shows the
//! state at t before the filter epoch of t (if any), with the 1σ and the estimates
//! of the previous epoch.

use shared_types::messages::{AidingMode, Estimates, ManeuverState, NavState};
use shared_types::units::{DEG_PER_HOUR, ns_to_seconds};

use crate::config::OutputConfig;
use crate::convert::time_s;
use crate::output_clock::OutputClock;
use crate::outputs::{EstimatesOutput, NavMode, NavOutput};
use recording::NavRow;

/// Decimation and assembly of the output rows.
#[derive(Debug, Clone)]
pub struct OutputJoin {
    cfg: OutputConfig,
    nav_clock: Option<OutputClock>,
    est_clock: Option<OutputClock>,
    estimates: Option<Estimates>,
}

impl OutputJoin {
    /// Rows at the rates of `cfg`; `initial`: the estimates before the first epoch
    /// (`None` in a free-inertial run: no `estimates.csv` rows).
    #[must_use]
    pub fn new(cfg: OutputConfig, initial: Option<Estimates>) -> Self {
        Self { cfg, nav_clock: None, est_clock: None, estimates: initial }
    }

    /// The estimates of an epoch (they show from the next sample on).
    pub fn on_estimates(&mut self, e: &Estimates) {
        self.estimates = Some(*e);
    }

    /// The rows due at the sample of `nav` (whose maneuver state is `man`).
    pub fn on_sample(
        &mut self,
        nav: &NavState,
        man: &ManeuverState,
    ) -> (Option<NavOutput>, Option<EstimatesOutput>) {
        self.on_sample_with(nav.header.sensor_time_ns, || *nav, man)
    }

    /// [`OutputJoin::on_sample`] for the sample at `sensor_time_ns` whose state
    /// `nav` gives, called only when a `nav.csv` row is due (the in-process
    /// chain builds the state then only).
    pub fn on_sample_with(
        &mut self,
        sensor_time_ns: i64,
        nav: impl FnOnce() -> NavState,
        man: &ManeuverState,
    ) -> (Option<NavOutput>, Option<EstimatesOutput>) {
        let t = ns_to_seconds(sensor_time_ns);
        let cfg = self.cfg;
        let nav_due = self.nav_clock.get_or_insert_with(|| OutputClock::new(cfg.nav_rate_hz, t)).due(t);
        let est_due = self.est_clock.get_or_insert_with(|| OutputClock::new(cfg.estimates_rate_hz, t)).due(t);
        let nav_out = nav_due.then(|| nav_output(&nav(), man));
        let est_out = match (est_due, self.estimates.as_ref()) {
            (true, Some(e)) => Some(estimates_output(t, e)),
            _ => None,
        };
        (nav_out, est_out)
    }
}

/// The `nav.csv` row of a navigation sample.
#[must_use]
pub fn nav_output(nav: &NavState, man: &ManeuverState) -> NavOutput {
    let mode = match nav.aiding() {
        Ok(AidingMode::Observation) => NavMode::Observation,
        Ok(AidingMode::Autonomous) => NavMode::Autonomous,
        Ok(AidingMode::Moored) => NavMode::Moored,
        _ => NavMode::FreeInertial,
    };
    let [se, sn] = nav.sigma_level_n;
    let level = ((se.powi(2) + sn.powi(2)) / 2.0).sqrt();
    let pos = (nav.sigma_pos_n[0].powi(2) + nav.sigma_pos_n[1].powi(2)).sqrt();
    NavOutput {
        row: NavRow {
            t_s: time_s(&nav.header),
            lat_deg: nav.lat.to_degrees(),
            lon_deg: nav.lon.to_degrees(),
            h_m: nav.h,
            v_enu_mps: nav.v_n,
            heading_deg: nav.heading.to_degrees(),
            pitch_deg: nav.pitch.to_degrees(),
            roll_deg: nav.roll.to_degrees(),
        },
        mode,
        turn: man.in_turn(),
        smoothed_heading_rate_dps: man.heading_rate_smoothed.to_degrees(),
        heading_sigma_deg: nav.sigma_heading.to_degrees(),
        level_sigma_deg: level.to_degrees(),
        position_sigma_m: pos,
        rates_dps: nav.attitude_rates.map(f64::to_degrees),
        valid_flags: nav.header.flags & (NavState::VALID_MASK | NavState::DEGRADED),
    }
}

/// The `estimates.csv` row (file units: deg/h, m/s², m/s) at time `t`.
#[must_use]
pub fn estimates_output(t: f64, e: &Estimates) -> EstimatesOutput {
    let mut values = [0.0; 8];
    let mut sigmas = [0.0; 8];
    for i in 0..3 {
        values[i] = e.x[Estimates::GYRO + i] / DEG_PER_HOUR;
        sigmas[i] = e.sigma[Estimates::GYRO + i] / DEG_PER_HOUR;
        values[3 + i] = e.x[Estimates::ACCEL + i];
        sigmas[3 + i] = e.sigma[Estimates::ACCEL + i];
    }
    for i in 0..2 {
        values[6 + i] = e.x[Estimates::CURRENT + i];
        sigmas[6 + i] = e.sigma[Estimates::CURRENT + i];
    }
    EstimatesOutput { t_s: t, values, sigmas }
}
