//! Physical bounds of an IMU increment (docs/formats.md, `imu.csv`).
//!
//! A parsed number can be finite and still impossible: `1e300` rad in 10 ms is
//! not a rotation any instrument measures, and integrating it would turn the
//! attitude into noise without any error. The reader therefore bounds each
//! increment component by a documented instrument limit times the row's
//! interval `t − t_prev` (the interval of a row after a gap includes the gap, so
//! an increment that spans a gap is accepted). The limits are far above any
//! navigation or MEMS IMU's measuring range (FOG and RLG navigation units:
//! ±300–1000 °/s, ±10–40 g; tactical MEMS: up to ±2000 °/s, ±200 g), so they only
//! reject values no sensor can produce, never a real violent motion.

use crate::kinds::Implausible;
use crate::records::ImuRow;

/// Largest angular rate an increment may represent \[rad/s\]: 2000 °/s.
pub const MAX_ANGULAR_RATE_RAD_S: f64 = 2000.0 * std::f64::consts::PI / 180.0;

/// Largest specific force an increment may represent \[m/s²\]: 200 g
/// (g = 9.806 65 m/s², the standard gravity).
pub const MAX_SPECIFIC_FORCE_MPS2: f64 = 200.0 * 9.806_65;

/// Interval assumed for the first row, which has no `t_prev` \[s\]: its
/// increments are not integrated (first-row rule), but a value no IMU can
/// produce in a second is still refused.
pub const FIRST_ROW_INTERVAL_S: f64 = 1.0;

/// Checks `row` against the limits; `previous_t` is the previous row's time.
/// A NaN increment (an unusable sample, docs/formats.md) is not checked here.
pub(crate) fn check(row: &ImuRow, previous_t: Option<f64>) -> Option<Implausible> {
    let dt = previous_t.map_or(FIRST_ROW_INTERVAL_S, |p| row.t_s - p);
    let axes = ["x", "y", "z"];
    for (i, &v) in row.dtheta_rad.iter().enumerate() {
        if v.abs() > MAX_ANGULAR_RATE_RAD_S * dt {
            return Some(Implausible {
                column: ["dtheta_x_rad", "dtheta_y_rad", "dtheta_z_rad"][i],
                value: v,
                reason: format!(
                    "{v:e} rad over {dt:e} s is a rate of {:e} rad/s about {}, beyond the IMU limit of \
                     2000 deg/s (docs/formats.md, imu.csv)",
                    v.abs() / dt,
                    axes[i]
                ),
            });
        }
    }
    for (i, &v) in row.dv_mps.iter().enumerate() {
        if v.abs() > MAX_SPECIFIC_FORCE_MPS2 * dt {
            return Some(Implausible {
                column: ["dv_x_mps", "dv_y_mps", "dv_z_mps"][i],
                value: v,
                reason: format!(
                    "{v:e} m/s over {dt:e} s is a specific force of {:e} m/s² along {}, beyond the IMU \
                     limit of 200 g (docs/formats.md, imu.csv)",
                    v.abs() / dt,
                    axes[i]
                ),
            });
        }
    }
    None
}
