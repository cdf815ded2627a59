//! `sinsctl simulate --scenario FILE.toml --out DIR`: a recording directory from a
//! scenario, plus the `nav.toml` that starts a run from the true initial state.

use anyhow::Context;
use recording::{GnssRow, GnssWriter, ImuRow, ImuWriter, LogRow, LogWriter, NavRow, NavWriter};
use recording::{SensorTruthRow, SensorTruthWriter};
use sim::{RecordSink, Scenario, SimSummary, SinkError};
use std::path::Path;

/// Writes the simulator's records as the recording files of docs/formats.md.
struct FileSink {
    imu: ImuWriter,
    gnss: Option<GnssWriter>,
    log: Option<LogWriter>,
    truth: NavWriter,
    sensor_truth: SensorTruthWriter,
    first_truth: Option<NavRow>,
}

fn sink_err(e: recording::RecordingError) -> SinkError {
    SinkError::Other(Box::new(e))
}

impl RecordSink for FileSink {
    fn imu(&mut self, r: &ImuRow) -> Result<(), SinkError> {
        self.imu.write(r).map_err(sink_err)
    }
    fn gnss(&mut self, r: &GnssRow) -> Result<(), SinkError> {
        match self.gnss.as_mut() {
            Some(w) => w.write(r).map_err(sink_err),
            None => Ok(()),
        }
    }
    fn log(&mut self, r: &LogRow) -> Result<(), SinkError> {
        match self.log.as_mut() {
            Some(w) => w.write(r).map_err(sink_err),
            None => Ok(()),
        }
    }
    fn truth(&mut self, r: &NavRow) -> Result<(), SinkError> {
        if self.first_truth.is_none() {
            self.first_truth = Some(*r);
        }
        self.truth.write(r).map_err(sink_err)
    }
    fn sensor_truth(&mut self, r: &SensorTruthRow) -> Result<(), SinkError> {
        self.sensor_truth.write(r).map_err(sink_err)
    }
}

impl FileSink {
    fn finish(mut self) -> anyhow::Result<Option<NavRow>> {
        self.imu.flush()?;
        if let Some(w) = self.gnss.as_mut() {
            w.flush()?;
        }
        if let Some(w) = self.log.as_mut() {
            w.flush()?;
        }
        self.truth.flush()?;
        self.sensor_truth.flush()?;
        Ok(self.first_truth)
    }
}

/// Simulate `scenario` into `out` (created if needed). Returns the simulator's summary.
pub fn simulate(scenario: &Scenario, out: &Path) -> anyhow::Result<SimSummary> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let none: &[&str] = &[];
    let mut sink = FileSink {
        imu: ImuWriter::create(out.join("imu.csv"), none)?,
        gnss: if scenario.gnss.enabled {
            Some(GnssWriter::create(out.join("gnss.csv"), none)?)
        } else {
            None
        },
        log: if scenario.log.enabled { Some(LogWriter::create(out.join("log.csv"), none)?) } else { None },
        truth: NavWriter::create(out.join("truth.csv"), none)?,
        sensor_truth: SensorTruthWriter::create(out.join("truth_sensors.csv"), none)?,
        first_truth: None,
    };
    let summary = sim::simulate(scenario, &mut sink).context("simulation failed")?;
    let first = sink.finish()?;
    if let Some(t) = first {
        write_nav_toml(&out.join("nav.toml"), &t, scenario)?;
    }
    Ok(summary)
}

/// A `nav.toml` with the true state at the first IMU row (the "given" alignment)
/// and the scenario's mounting.
fn write_nav_toml(path: &Path, t: &NavRow, scenario: &Scenario) -> anyhow::Result<()> {
    std::fs::write(path, nav_toml_text(t, scenario)).with_context(|| format!("writing {}", path.display()))
}

/// The text of the `nav.toml` that `sinsctl simulate` writes: `[initial]` from the
/// first truth row `t`, `[imu]` from the scenario's mounting.
#[must_use]
pub fn nav_toml_text(t: &NavRow, scenario: &Scenario) -> String {
    let m = &scenario.mounting;
    format!(
        "# Written by `sinsctl simulate`: the true state at the first IMU row.\n\
         # Every key is documented in docs/nav-toml.md.\n\
         [initial]\nlat_deg = {}\nlon_deg = {}\nh_m = {}\nheading_deg = {}\npitch_deg = {}\nroll_deg = {}\n\
         ve_mps = {}\nvn_mps = {}\nvu_mps = {}\n\n\
         [imu]\nmounting_yaw_deg = {}\nmounting_pitch_deg = {}\nmounting_roll_deg = {}\n\n\
         # The scenario's schedule (scenario key nav_schedule; \"trial\" = the paper's).\n\
         [schedule]\nmode = \"{}\"\n",
        t.lat_deg,
        t.lon_deg,
        t.h_m,
        t.heading_deg,
        t.pitch_deg,
        t.roll_deg,
        t.v_enu_mps[0],
        t.v_enu_mps[1],
        t.v_enu_mps[2],
        m.yaw_deg,
        m.pitch_deg,
        m.roll_deg,
        match scenario.nav_schedule {
            sim::NavSchedule::Trial => "trial",
            sim::NavSchedule::Automatic => "automatic",
        }
    )
}
