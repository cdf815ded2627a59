//! Unit conversions. Files and configs use the units a navigator reads (degrees,
//! degrees per hour, knots); the libraries use SI radians, seconds and metres only.
//! Convert once, at the boundary, with these constants.

use std::f64::consts::PI;

/// Radians per degree.
pub const DEG: f64 = PI / 180.0;
/// Radians per arc-second.
pub const ARCSEC: f64 = DEG / 3600.0;
/// Radians per second in one degree per hour (gyro drift unit).
pub const DEG_PER_HOUR: f64 = DEG / 3600.0;
/// Radians per second in one degree per second (turn-rate unit).
pub const DEG_PER_S: f64 = DEG;
/// Seconds per hour.
pub const HOUR: f64 = 3600.0;
/// Metres per second in one knot (1852 m per hour).
pub const KNOT: f64 = 1852.0 / 3600.0;
/// Nanoseconds per second, for message timestamps.
pub const NS_PER_S: f64 = 1e9;

/// Seconds (f64, as in files) to integer nanoseconds (as in messages), rounded to nearest.
#[must_use]
pub fn seconds_to_ns(t_s: f64) -> i64 {
    (t_s * NS_PER_S).round() as i64
}

/// Integer nanoseconds (messages) to seconds (files).
#[must_use]
pub fn ns_to_seconds(t_ns: i64) -> f64 {
    t_ns as f64 / NS_PER_S
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drift_unit_is_degree_per_hour() {
        // 15.041 deg/h is the sidereal Earth rate 7.292115e-5 rad/s (IERS).
        assert!((15.041_067 * DEG_PER_HOUR - 7.292_115e-5).abs() < 1e-10);
    }

    #[test]
    fn ns_round_trip_at_one_week() {
        let t = 604_800.123_456_789;
        assert!((ns_to_seconds(seconds_to_ns(t)) - t).abs() < 1e-9);
    }
}
