//! Range and consistency checks of a [`Scenario`]; every error names its key.

use crate::error::ScenarioError;
use crate::scenario::{Harmonic, Scenario};

type R = Result<(), ScenarioError>;

fn finite(key: &str, v: f64) -> R {
    if v.is_finite() { Ok(()) } else { Err(ScenarioError::invalid(key, format!("{v} is not finite"))) }
}

fn positive(key: &str, v: f64) -> R {
    finite(key, v)?;
    if v > 0.0 { Ok(()) } else { Err(ScenarioError::invalid(key, format!("{v} must be > 0"))) }
}

fn non_negative(key: &str, v: f64) -> R {
    finite(key, v)?;
    if v >= 0.0 { Ok(()) } else { Err(ScenarioError::invalid(key, format!("{v} must be ≥ 0"))) }
}

fn non_negative3(key: &str, v: &[f64; 3]) -> R {
    v.iter().try_for_each(|&x| non_negative(key, x))
}

fn finite3(key: &str, v: &[f64; 3]) -> R {
    v.iter().try_for_each(|&x| finite(key, x))
}

/// Every output stream is produced at IMU epochs, so its rate must divide the IMU rate.
fn divides_imu_rate(key: &str, rate: f64, imu_rate: f64) -> R {
    positive(key, rate)?;
    if rate > imu_rate * (1.0 + 1e-12) {
        return Err(ScenarioError::invalid(key, format!("{rate} Hz exceeds imu_rate_hz = {imu_rate}")));
    }
    let ratio = imu_rate / rate;
    if (ratio - ratio.round()).abs() > 1e-9 * ratio {
        return Err(ScenarioError::invalid(
            key,
            format!("imu_rate_hz / {rate} = {ratio} is not an integer (outputs fall on IMU epochs)"),
        ));
    }
    Ok(())
}

fn harmonic(key: &str, h: &Harmonic, max_amp_deg: f64) -> R {
    finite(&format!("{key}.amplitude_deg"), h.amplitude_deg)?;
    if h.amplitude_deg.abs() > max_amp_deg {
        return Err(ScenarioError::invalid(
            format!("{key}.amplitude_deg"),
            format!("|{}| exceeds {max_amp_deg}°", h.amplitude_deg),
        ));
    }
    positive(&format!("{key}.period_s"), h.period_s)?;
    finite(&format!("{key}.phase_deg"), h.phase_deg)
}

/// Validate a scenario (see [`Scenario::validate`]).
pub(crate) fn validate(s: &Scenario) -> R {
    positive("duration_s", s.duration_s)?;
    finite("start_time_s", s.start_time_s)?;
    positive("imu_rate_hz", s.imu_rate_hz)?;
    if s.imu_periods() == 0 {
        return Err(ScenarioError::invalid("duration_s", "shorter than one IMU period"));
    }
    divides_imu_rate("truth_rate_hz", s.truth_rate_hz, s.imu_rate_hz)?;
    divides_imu_rate("sensor_truth_rate_hz", s.sensor_truth_rate_hz, s.imu_rate_hz)?;

    finite("start.lat_deg", s.start.lat_deg)?;
    if s.start.lat_deg.abs() > 85.0 {
        // The ENU transport rate (v_E tanφ / R) is singular at the poles.
        return Err(ScenarioError::invalid("start.lat_deg", "|lat| must be ≤ 85°"));
    }
    finite("start.lon_deg", s.start.lon_deg)?;
    finite("start.h_m", s.start.h_m)?;

    let m = &s.motion;
    finite("motion.heading_deg", m.heading_deg)?;
    non_negative("motion.speed_mps", m.speed_mps)?;
    if m.hold_position && m.speed_mps != 0.0 {
        return Err(ScenarioError::invalid("motion.speed_mps", "must be 0 with motion.hold_position = true"));
    }
    non_negative("motion.drift_angle_deg", m.drift_angle_deg)?;
    if m.drift_angle_deg > 45.0 {
        return Err(ScenarioError::invalid("motion.drift_angle_deg", "must be ≤ 45°"));
    }
    harmonic("motion.yaw", &m.yaw, 90.0)?;
    // Pitch near ±90° makes the Euler angles singular; no ship gets close.
    harmonic("motion.pitch", &m.pitch, 45.0)?;
    harmonic("motion.roll", &m.roll, 60.0)?;
    finite("motion.heave.amplitude_m", m.heave.amplitude_m)?;
    positive("motion.heave.period_s", m.heave.period_s)?;
    finite("motion.heave.phase_deg", m.heave.phase_deg)?;

    let mut prev_end = f64::NEG_INFINITY;
    for (i, t) in s.turns.iter().enumerate() {
        let k = |f: &str| format!("turn[{i}].{f}");
        non_negative(&k("start_s"), t.start_s)?;
        finite(&k("angle_deg"), t.angle_deg)?;
        if t.angle_deg == 0.0 {
            return Err(ScenarioError::invalid(k("angle_deg"), "must not be 0"));
        }
        positive(&k("rate_dps"), t.rate_dps)?;
        positive(&k("ramp_s"), t.ramp_s)?;
        let turn_time = t.angle_deg.abs() / t.rate_dps;
        if t.ramp_s > turn_time {
            return Err(ScenarioError::invalid(
                k("ramp_s"),
                format!("{} s exceeds |angle|/rate = {turn_time} s (no room for the ramps)", t.ramp_s),
            ));
        }
        if let Some(d) = t.drift_angle_deg {
            non_negative(&k("drift_angle_deg"), d)?;
            if d > 45.0 {
                return Err(ScenarioError::invalid(k("drift_angle_deg"), "must be ≤ 45°"));
            }
        }
        if t.start_s < prev_end {
            return Err(ScenarioError::invalid(
                k("start_s"),
                format!("{} s is before the end of the previous turn at {prev_end} s", t.start_s),
            ));
        }
        prev_end = t.start_s + turn_time + t.ramp_s;
    }

    let c = &s.current;
    finite("current.mean_en_mps", c.mean_en_mps[0])?;
    finite("current.mean_en_mps", c.mean_en_mps[1])?;
    non_negative("current.sigma_mps", c.sigma_mps)?;
    positive("current.tau_s", c.tau_s)?;
    positive("current.knot_spacing_s", c.knot_spacing_s)?;
    if c.knot_spacing_s > c.tau_s / 10.0 {
        return Err(ScenarioError::invalid(
            "current.knot_spacing_s",
            "must be ≤ tau_s/10 (the spline smooths the Markov samples)",
        ));
    }

    finite("mounting.yaw_deg", s.mounting.yaw_deg)?;
    finite("mounting.pitch_deg", s.mounting.pitch_deg)?;
    finite("mounting.roll_deg", s.mounting.roll_deg)?;

    let e = &s.imu;
    finite3("imu.gyro_drift_dph", &e.gyro_drift_dph)?;
    finite3("imu.accel_bias_mps2", &e.accel_bias_mps2)?;
    non_negative3("imu.gyro_markov_sigma_dph", &e.gyro_markov_sigma_dph)?;
    positive("imu.gyro_markov_tau_s", e.gyro_markov_tau_s)?;
    non_negative3("imu.accel_markov_sigma_mps2", &e.accel_markov_sigma_mps2)?;
    positive("imu.accel_markov_tau_s", e.accel_markov_tau_s)?;
    non_negative("imu.gyro_noise_dph_per_sqrt_hz", e.gyro_noise_dph_per_sqrt_hz)?;
    non_negative("imu.accel_noise_mps2_per_sqrt_hz", e.accel_noise_mps2_per_sqrt_hz)?;
    finite3("imu.gyro_scale_factor_ppm", &e.gyro_scale_factor_ppm)?;
    finite3("imu.accel_scale_factor_ppm", &e.accel_scale_factor_ppm)?;

    let g = &s.gnss;
    divides_imu_rate("gnss.rate_hz", g.rate_hz, s.imu_rate_hz)?;
    non_negative("gnss.sigma_pos_m", g.sigma_pos_m)?;
    non_negative("gnss.sigma_h_m", g.sigma_h_m)?;
    non_negative("gnss.sigma_vel_mps", g.sigma_vel_mps)?;
    if let Some(u) = g.available_until_s {
        finite("gnss.available_until_s", u)?;
    }
    for (i, o) in g.outages.iter().enumerate() {
        let key = format!("gnss.outages[{i}]");
        finite(&key, o[0])?;
        finite(&key, o[1])?;
        if o[1] <= o[0] {
            return Err(ScenarioError::invalid(key, format!("end {} must be after start {}", o[1], o[0])));
        }
    }

    divides_imu_rate("log.rate_hz", s.log.rate_hz, s.imu_rate_hz)?;
    non_negative("log.sigma_mps", s.log.sigma_mps)?;
    s.faults.validate().map_err(|(key, reason)| ScenarioError::invalid(key, reason))?;
    Ok(())
}
