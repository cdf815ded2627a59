//! One struct per CSV row kind, in the units of the file.

/// A row of `imu.csv`: increments over `(t_prev, t]` in IMU axes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ImuRow {
    /// Time of the end of the interval \[s\].
    pub t_s: f64,
    /// Integral of the angular rate relative to inertial space \[rad\].
    pub dtheta_rad: [f64; 3],
    /// Integral of the specific force \[m/s\].
    pub dv_mps: [f64; 3],
}

/// A row of `gnss.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GnssRow {
    /// Time of validity \[s\].
    pub t_s: f64,
    /// Geodetic latitude \[deg\].
    pub lat_deg: f64,
    /// Longitude \[deg\].
    pub lon_deg: f64,
    /// Ellipsoidal height \[m\].
    pub h_m: f64,
    /// Velocity east, north, up \[m/s\]; up is NaN when not given (`vu_mps`
    /// blank or absent, as from NMEA).
    pub v_enu_mps: [f64; 3],
    /// Optional 1σ horizontal position accuracy \[m\].
    pub sigma_pos_m: Option<f64>,
    /// Optional 1σ velocity accuracy \[m/s\].
    pub sigma_vel_mps: Option<f64>,
}

/// A row of `log.csv` (relative, water-speed log).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LogRow {
    /// Time of validity \[s\].
    pub t_s: f64,
    /// Speed through the water along the bow \[m/s\].
    pub v_long_mps: f64,
    /// Optional speed through the water to starboard \[m/s\].
    pub v_trans_mps: Option<f64>,
}

/// A row of `truth.csv` and the first ten columns of `nav.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NavRow {
    /// Time \[s\].
    pub t_s: f64,
    /// Geodetic latitude \[deg\].
    pub lat_deg: f64,
    /// Longitude \[deg\].
    pub lon_deg: f64,
    /// Ellipsoidal height \[m\].
    pub h_m: f64,
    /// Velocity east, north, up \[m/s\].
    pub v_enu_mps: [f64; 3],
    /// Heading, clockwise from true north, [0, 360) \[deg\].
    pub heading_deg: f64,
    /// Pitch, bow up positive \[deg\].
    pub pitch_deg: f64,
    /// Roll, starboard down positive \[deg\].
    pub roll_deg: f64,
}

/// A row of `truth_sensors.csv` (1 Hz): the true sensor errors and current.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorTruthRow {
    /// Time \[s\].
    pub t_s: f64,
    /// Gyro drift in IMU axes \[deg/h\].
    pub gyro_drift_dph: [f64; 3],
    /// Accelerometer bias in IMU axes \[m/s²\].
    pub accel_bias_mps2: [f64; 3],
    /// Current (water over ground) east, north \[m/s\].
    pub current_en_mps: [f64; 2],
}
