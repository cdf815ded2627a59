//! Where the simulator's records go: a streaming [`RecordSink`], plus two sinks for
//! tests and tools ([`VecSink`] keeps everything, [`CountingSink`] keeps nothing).

use recording::{GnssRow, ImuRow, LogRow, NavRow, SensorTruthRow};

use crate::error::SinkError;

/// Receives the records as they are produced, in time order. At one epoch the order
/// is: IMU, truth, sensor truth, GNSS, log.
pub trait RecordSink {
    /// One IMU row.
    fn imu(&mut self, r: &ImuRow) -> Result<(), SinkError>;
    /// One GNSS row.
    fn gnss(&mut self, r: &GnssRow) -> Result<(), SinkError>;
    /// One log row.
    fn log(&mut self, r: &LogRow) -> Result<(), SinkError>;
    /// One truth (navigation) row.
    fn truth(&mut self, r: &NavRow) -> Result<(), SinkError>;
    /// One sensor-truth row.
    fn sensor_truth(&mut self, r: &SensorTruthRow) -> Result<(), SinkError>;
}

/// Keeps every record in memory (tests, short runs).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VecSink {
    /// IMU rows.
    pub imu: Vec<ImuRow>,
    /// GNSS rows.
    pub gnss: Vec<GnssRow>,
    /// Log rows.
    pub log: Vec<LogRow>,
    /// Truth rows.
    pub truth: Vec<NavRow>,
    /// Sensor-truth rows.
    pub sensor_truth: Vec<SensorTruthRow>,
}

impl RecordSink for VecSink {
    fn imu(&mut self, r: &ImuRow) -> Result<(), SinkError> {
        self.imu.push(*r);
        Ok(())
    }
    fn gnss(&mut self, r: &GnssRow) -> Result<(), SinkError> {
        self.gnss.push(*r);
        Ok(())
    }
    fn log(&mut self, r: &LogRow) -> Result<(), SinkError> {
        self.log.push(*r);
        Ok(())
    }
    fn truth(&mut self, r: &NavRow) -> Result<(), SinkError> {
        self.truth.push(*r);
        Ok(())
    }
    fn sensor_truth(&mut self, r: &SensorTruthRow) -> Result<(), SinkError> {
        self.sensor_truth.push(*r);
        Ok(())
    }
}

/// Counts the records and keeps only the last of each kind (long runs, benches).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CountingSink {
    /// Number of IMU rows.
    pub imu: u64,
    /// Number of GNSS rows.
    pub gnss: u64,
    /// Number of log rows.
    pub log: u64,
    /// Number of truth rows.
    pub truth: u64,
    /// Number of sensor-truth rows.
    pub sensor_truth: u64,
    /// The last IMU row.
    pub last_imu: Option<ImuRow>,
    /// The last truth row.
    pub last_truth: Option<NavRow>,
}

impl RecordSink for CountingSink {
    fn imu(&mut self, r: &ImuRow) -> Result<(), SinkError> {
        self.imu += 1;
        self.last_imu = Some(*r);
        Ok(())
    }
    fn gnss(&mut self, _: &GnssRow) -> Result<(), SinkError> {
        self.gnss += 1;
        Ok(())
    }
    fn log(&mut self, _: &LogRow) -> Result<(), SinkError> {
        self.log += 1;
        Ok(())
    }
    fn truth(&mut self, r: &NavRow) -> Result<(), SinkError> {
        self.truth += 1;
        self.last_truth = Some(*r);
        Ok(())
    }
    fn sensor_truth(&mut self, _: &SensorTruthRow) -> Result<(), SinkError> {
        self.sensor_truth += 1;
        Ok(())
    }
}
