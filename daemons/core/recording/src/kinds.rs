//! The column layout of each row kind: header names, which are required, and
//! the mapping between a row struct and its numbers ("slots", in column order).
//! Optional values travel as NaN in slots (NaN is never accepted from a file).

use crate::records::{GnssRow, ImuRow, LogRow, NavRow, SensorTruthRow};
use crate::table::Column;

/// A row struct with a fixed set of named CSV columns.
pub trait RowKind: Sized {
    /// The columns in writing order; slot `i` holds `COLUMNS[i]`.
    const COLUMNS: &'static [Column];
    /// Builds a row from its slots (NaN in an optional slot = `None`).
    fn from_slots(slots: &[f64]) -> Self;
    /// Writes the row into `out` (length `COLUMNS.len()`), NaN for `None`.
    fn to_slots(&self, out: &mut [f64]);
    /// Columns that must be in the header although a row may leave them blank.
    const IN_HEADER: &'static [&'static str] = &[];
    /// A value outside its physical bounds: `(column, value, bounds)`.
    fn out_of_bounds(&self) -> Option<(&'static str, f64, &'static str)> {
        None
    }
    /// A row of valid numbers that is physically impossible (e.g. an IMU
    /// increment beyond any instrument's range, `imu_limits.rs`); `previous_t` is
    /// the previous row's time. The CSV reader reports it as
    /// [`crate::RecordingError::Implausible`]. Default: no check.
    fn implausible(&self, previous_t: Option<f64>) -> Option<Implausible> {
        let _ = previous_t;
        None
    }
    /// The stream is a long sensor log whose last line, without a line break,
    /// may have been cut by a recorder stopping mid-row: the reader drops and
    /// reports such a line instead of reading a possibly shortened number
    /// (docs/formats.md). Default: the last line may lack its line break.
    const DROP_UNTERMINATED_LAST_LINE: bool = false;
}

/// Why a row is physically impossible ([`RowKind::implausible`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Implausible {
    /// The column at fault.
    pub column: &'static str,
    /// Its value.
    pub value: f64,
    /// Why, with the limit and where it is documented.
    pub reason: String,
}

/// Height limits of `gnss.csv` `h_m` \[m\] (docs/formats.md): below the deepest
/// ocean floor is no antenna, above 20 km no ship.
pub const GNSS_H_LIMITS_M: (f64, f64) = (-11_000.0, 20_000.0);

/// `None` for the NaN that marks an absent optional value.
fn opt(v: f64) -> Option<f64> {
    if v.is_nan() { None } else { Some(v) }
}

/// `f64::NAN` for `None`.
fn slot(v: Option<f64>) -> f64 {
    v.unwrap_or(f64::NAN)
}

const fn req(name: &'static str) -> Column {
    Column::required(name)
}

impl RowKind for ImuRow {
    // Increments: a literal NaN marks a sample the IMU or logger flagged
    // unusable (the integrator holds the state and reports it; docs/faults-imu.md).
    const COLUMNS: &'static [Column] = &[
        req("t_s"),
        Column::required_nan_fault("dtheta_x_rad"),
        Column::required_nan_fault("dtheta_y_rad"),
        Column::required_nan_fault("dtheta_z_rad"),
        Column::required_nan_fault("dv_x_mps"),
        Column::required_nan_fault("dv_y_mps"),
        Column::required_nan_fault("dv_z_mps"),
    ];
    const DROP_UNTERMINATED_LAST_LINE: bool = true;
    fn from_slots(s: &[f64]) -> Self {
        Self { t_s: s[0], dtheta_rad: [s[1], s[2], s[3]], dv_mps: [s[4], s[5], s[6]] }
    }
    fn implausible(&self, previous_t: Option<f64>) -> Option<Implausible> {
        crate::imu_limits::check(self, previous_t)
    }
    fn to_slots(&self, out: &mut [f64]) {
        out[0] = self.t_s;
        out[1..4].copy_from_slice(&self.dtheta_rad);
        out[4..7].copy_from_slice(&self.dv_mps);
    }
}

impl RowKind for GnssRow {
    const COLUMNS: &'static [Column] = &[
        req("t_s"),
        req("lat_deg"),
        req("lon_deg"),
        // In every header, blank on a row when the receiver gave none (issue 16:
        // NMEA fixes without height, or without speed and course): NaN, and the
        // filter then uses its height reference / makes a position-only update.
        Column::optional("h_m"),
        Column::optional("ve_mps"),
        Column::optional("vn_mps"),
        // Optional: NMEA gives no vertical velocity; blank or absent = NaN, "not
        // given", and the filter's velocity update is then horizontal only.
        Column::optional("vu_mps"),
        Column::optional("sigma_pos_m"),
        Column::optional("sigma_vel_mps"),
    ];
    fn from_slots(s: &[f64]) -> Self {
        Self {
            t_s: s[0],
            lat_deg: s[1],
            lon_deg: s[2],
            h_m: s[3],
            v_enu_mps: [s[4], s[5], s[6]],
            sigma_pos_m: opt(s[7]),
            sigma_vel_mps: opt(s[8]),
        }
    }
    fn to_slots(&self, out: &mut [f64]) {
        out[..4].copy_from_slice(&[self.t_s, self.lat_deg, self.lon_deg, self.h_m]);
        out[4..7].copy_from_slice(&self.v_enu_mps);
        out[7] = slot(self.sigma_pos_m);
        out[8] = slot(self.sigma_vel_mps);
    }
    const IN_HEADER: &'static [&'static str] = &["h_m", "ve_mps", "vn_mps"];
    fn out_of_bounds(&self) -> Option<(&'static str, f64, &'static str)> {
        let (h_lo, h_hi) = GNSS_H_LIMITS_M;
        if self.lat_deg.abs() > 90.0 {
            Some(("lat_deg", self.lat_deg, "|lat| <= 90 deg"))
        } else if self.lon_deg.abs() > 180.0 {
            Some(("lon_deg", self.lon_deg, "|lon| <= 180 deg"))
        } else if !self.h_m.is_nan() && !(h_lo..=h_hi).contains(&self.h_m) {
            Some(("h_m", self.h_m, "-11000 <= h <= 20000 m"))
        } else if self.v_enu_mps[0].is_nan() != self.v_enu_mps[1].is_nan() {
            let (c, v) = if self.v_enu_mps[0].is_nan() {
                ("ve_mps", self.v_enu_mps[0])
            } else {
                ("vn_mps", self.v_enu_mps[1])
            };
            Some((c, v, "ve_mps and vn_mps both given or both blank"))
        } else {
            None
        }
    }
}

impl RowKind for LogRow {
    const COLUMNS: &'static [Column] = &[req("t_s"), req("v_long_mps"), Column::optional("v_trans_mps")];
    fn from_slots(s: &[f64]) -> Self {
        Self { t_s: s[0], v_long_mps: s[1], v_trans_mps: opt(s[2]) }
    }
    fn to_slots(&self, out: &mut [f64]) {
        out[0] = self.t_s;
        out[1] = self.v_long_mps;
        out[2] = slot(self.v_trans_mps);
    }
}

impl RowKind for NavRow {
    const COLUMNS: &'static [Column] = &[
        req("t_s"),
        req("lat_deg"),
        req("lon_deg"),
        req("h_m"),
        req("ve_mps"),
        req("vn_mps"),
        req("vu_mps"),
        req("heading_deg"),
        req("pitch_deg"),
        req("roll_deg"),
    ];
    fn from_slots(s: &[f64]) -> Self {
        Self {
            t_s: s[0],
            lat_deg: s[1],
            lon_deg: s[2],
            h_m: s[3],
            v_enu_mps: [s[4], s[5], s[6]],
            heading_deg: s[7],
            pitch_deg: s[8],
            roll_deg: s[9],
        }
    }
    fn to_slots(&self, out: &mut [f64]) {
        out[..4].copy_from_slice(&[self.t_s, self.lat_deg, self.lon_deg, self.h_m]);
        out[4..7].copy_from_slice(&self.v_enu_mps);
        out[7..10].copy_from_slice(&[self.heading_deg, self.pitch_deg, self.roll_deg]);
    }
}

/// The columns of `truth_sensors.csv` after `t_s`, which `estimates.csv` repeats.
pub const SENSOR_COLUMNS: [&str; 8] = [
    "gyro_drift_x_dph",
    "gyro_drift_y_dph",
    "gyro_drift_z_dph",
    "accel_bias_x_mps2",
    "accel_bias_y_mps2",
    "accel_bias_z_mps2",
    "current_e_mps",
    "current_n_mps",
];

/// The header of `estimates.csv`: `t_s`, the 8 [`SENSOR_COLUMNS`], then the
/// same 8 with `_sigma` appended (1σ of each estimate, same unit).
#[must_use]
pub fn estimates_columns() -> Vec<String> {
    std::iter::once(crate::table::TIME_COLUMN.to_owned())
        .chain(SENSOR_COLUMNS.iter().map(|&c| c.to_owned()))
        .chain(SENSOR_COLUMNS.iter().map(|c| format!("{c}_sigma")))
        .collect()
}

impl RowKind for SensorTruthRow {
    const COLUMNS: &'static [Column] = &[
        req("t_s"),
        req(SENSOR_COLUMNS[0]),
        req(SENSOR_COLUMNS[1]),
        req(SENSOR_COLUMNS[2]),
        req(SENSOR_COLUMNS[3]),
        req(SENSOR_COLUMNS[4]),
        req(SENSOR_COLUMNS[5]),
        req(SENSOR_COLUMNS[6]),
        req(SENSOR_COLUMNS[7]),
    ];
    fn from_slots(s: &[f64]) -> Self {
        Self {
            t_s: s[0],
            gyro_drift_dph: [s[1], s[2], s[3]],
            accel_bias_mps2: [s[4], s[5], s[6]],
            current_en_mps: [s[7], s[8]],
        }
    }
    fn to_slots(&self, out: &mut [f64]) {
        out[0] = self.t_s;
        out[1..4].copy_from_slice(&self.gyro_drift_dph);
        out[4..7].copy_from_slice(&self.accel_bias_mps2);
        out[7..9].copy_from_slice(&self.current_en_mps);
    }
}
