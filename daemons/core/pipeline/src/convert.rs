//! Recording rows ↔ messages: the one conversion both paths use.
//!
//! `sinsctl run` turns each CSV/binary row into the message an ingest daemon would
//! publish for it, and the nodes only ever see messages; so the in-process run and
//! the daemons start from the same bits. Times become integer nanoseconds
//! (`units::seconds_to_ns`) and come back as `ns / 1e9`: exact for any time written
//! with at most 9 decimals (the correctly rounded quotient is the double nearest
//! the decimal, which is what parsing it gave).

use recording::{GnssRow, ImuRow, LogRow};
use shared_types::messages::{FixQuality, GnssFix, Header, ImuSample, LogSpeed};
use shared_types::units::{DEG, ns_to_seconds, seconds_to_ns};

fn header(t_s: f64) -> Header {
    Header { sensor_time_ns: seconds_to_ns(t_s), ..Header::default() }
}

/// The [`ImuSample`] of an IMU row; `dt_ns` from the previous row's time (0 for the first).
#[must_use]
pub fn imu_sample(row: &ImuRow, previous_t_s: Option<f64>) -> ImuSample {
    let h = header(row.t_s);
    let dt_ns = previous_t_s.map_or(0, |p| h.sensor_time_ns - seconds_to_ns(p));
    ImuSample::new(h, row.dtheta_rad, row.dv_mps, dt_ns)
}

/// The [`GnssFix`] of a GNSS row: angles to radians, the horizontal 1σ on E and N
/// (vertical unknown), quality "autonomous" (a recording row is a satellite fix).
#[must_use]
pub fn gnss_fix(row: &GnssRow) -> GnssFix {
    let s = row.sigma_pos_m.unwrap_or(f64::NAN);
    let sv = row.sigma_vel_mps.unwrap_or(f64::NAN);
    let mut g = GnssFix {
        header: header(row.t_s),
        lat: row.lat_deg * DEG,
        lon: row.lon_deg * DEG,
        h: row.h_m,
        v_n: row.v_enu_mps,
        sigma_pos_n: [s, s, f64::NAN],
        sigma_vel_n: [sv, sv, f64::NAN],
        ..GnssFix::default()
    };
    g.set_fix_quality(FixQuality::Autonomous);
    // A blank h_m / ve_mps,vn_mps (issue 16) → NO_HEIGHT / NO_VELOCITY.
    g.mark_missing();
    g
}

/// The [`LogSpeed`] of a log row (an absent transverse component is NaN).
#[must_use]
pub fn log_speed(row: &LogRow) -> LogSpeed {
    LogSpeed::new(header(row.t_s), row.v_long_mps, row.v_trans_mps.unwrap_or(f64::NAN))
}

/// Back to a row (for `sinsctl record` exports and checks).
#[must_use]
pub fn imu_row(s: &ImuSample) -> ImuRow {
    ImuRow {
        t_s: ns_to_seconds(s.header.sensor_time_ns),
        dtheta_rad: s.delta_angle_b,
        dv_mps: s.delta_velocity_b,
    }
}

/// Back to a row: the east 1σ is the horizontal one.
#[must_use]
pub fn gnss_row(g: &GnssFix) -> GnssRow {
    GnssRow {
        t_s: ns_to_seconds(g.header.sensor_time_ns),
        lat_deg: g.lat.to_degrees(),
        lon_deg: g.lon.to_degrees(),
        h_m: g.h,
        v_enu_mps: g.v_n,
        sigma_pos_m: g.sigma_pos_n[0].is_finite().then_some(g.sigma_pos_n[0]),
        sigma_vel_mps: g.sigma_vel_n[0].is_finite().then_some(g.sigma_vel_n[0]),
    }
}

/// Back to a row.
#[must_use]
pub fn log_row(l: &LogSpeed) -> LogRow {
    LogRow {
        t_s: ns_to_seconds(l.header.sensor_time_ns),
        v_long_mps: l.v_long,
        v_trans_mps: l.v_trans.is_finite().then_some(l.v_trans),
    }
}

/// Time of a message header in seconds (the nodes' time line).
#[must_use]
pub fn time_s(h: &Header) -> f64 {
    ns_to_seconds(h.sensor_time_ns)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimal_times_survive_the_nanosecond_round_trip() {
        // Every 100 Hz time over 80 h, and some odd ones: parse(decimal) == ns/1e9.
        for k in (0..28_800_000_u64).step_by(997) {
            let text = format!("{}.{:02}", k / 100, k % 100);
            let t: f64 = text.parse().expect("number");
            assert_eq!(time_s(&header(t)), t, "{text}");
        }
        for text in ["0.000000001", "123456.789012345", "3.3333", "0.1"] {
            let t: f64 = text.parse().expect("number");
            assert_eq!(time_s(&header(t)), t, "{text}");
        }
    }

    #[test]
    fn rows_round_trip_through_messages() {
        let g = GnssRow {
            t_s: 12.0,
            lat_deg: 59.9,
            lon_deg: 30.3,
            h_m: 1.5,
            v_enu_mps: [1.0, 2.0, 0.0],
            sigma_pos_m: Some(3.0),
            sigma_vel_mps: None,
        };
        let back = gnss_row(&gnss_fix(&g));
        assert_eq!((back.t_s, back.sigma_pos_m, back.sigma_vel_mps), (12.0, Some(3.0), None));
        assert!((back.lat_deg - 59.9).abs() < 1e-12 && gnss_fix(&g).has_position());
        let l = LogRow { t_s: 1.5, v_long_mps: 5.0, v_trans_mps: None };
        assert_eq!(log_row(&log_speed(&l)), l);
        let i = ImuRow { t_s: 0.02, dtheta_rad: [1e-6, 2e-6, 3e-6], dv_mps: [0.0, 0.0, 0.098] };
        let s = imu_sample(&i, Some(0.01));
        assert_eq!((imu_row(&s), s.dt_ns), (i, 10_000_000));
    }
}
