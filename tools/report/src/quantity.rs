//! Error series in display units (arcmin, m, m/s, deg/h, m/s²), each with the
//! key it has in summary.json: the one place where SI turns into report units.

use shared_types::units::DEG;

use crate::nav_error::NavError;

/// Radians per arc-minute (attitude errors are shown in arcmin, as in the
/// paper's figures).
pub const ARCMIN: f64 = DEG / 60.0;

/// Metres per international nautical mile.
pub const NMI: f64 = 1852.0;

/// One error series in display units.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    /// Key in summary.json, unit last (e.g. `heading_error_arcmin`).
    pub key: String,
    /// Human label for tables and plot legends.
    pub label: String,
    /// Display unit.
    pub unit: &'static str,
    /// Sample times \[s\].
    pub t_s: Vec<f64>,
    /// Values in `unit`.
    pub values: Vec<f64>,
}

impl Quantity {
    /// `(t, value)` pairs.
    pub fn samples(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.t_s.iter().copied().zip(self.values.iter().copied())
    }
}

/// Builds one nav quantity from a per-row accessor.
fn nav_quantity(
    errors: &[NavError],
    key: &str,
    label: &str,
    unit: &'static str,
    f: impl Fn(&NavError) -> f64,
) -> Quantity {
    Quantity {
        key: key.to_owned(),
        label: label.to_owned(),
        unit,
        t_s: errors.iter().map(|e| e.t_s).collect(),
        values: errors.iter().map(f).collect(),
    }
}

/// The navigation error quantities, in this order: heading, pitch, roll
/// (arcmin); φ_E, φ_N, φ_U (arcmin); east, north, horizontal, height (m);
/// v_E, v_N, v_U (m/s).
#[must_use]
pub fn nav_quantities(errors: &[NavError]) -> Vec<Quantity> {
    let q = |key, label, unit, f: fn(&NavError) -> f64| nav_quantity(errors, key, label, unit, f);
    vec![
        q("heading_error_arcmin", "heading error δK", "arcmin", |e| e.heading_rad / ARCMIN),
        q("pitch_error_arcmin", "pitch error δψ", "arcmin", |e| e.pitch_rad / ARCMIN),
        q("roll_error_arcmin", "roll error δθ", "arcmin", |e| e.roll_rad / ARCMIN),
        q("phi_e_arcmin", "attitude error φ_E (β)", "arcmin", |e| e.phi_enu_rad[0] / ARCMIN),
        q("phi_n_arcmin", "attitude error φ_N (γ)", "arcmin", |e| e.phi_enu_rad[1] / ARCMIN),
        q("phi_u_arcmin", "attitude error φ_U (α)", "arcmin", |e| e.phi_enu_rad[2] / ARCMIN),
        q("east_error_m", "position error east", "m", |e| e.east_m),
        q("north_error_m", "position error north", "m", |e| e.north_m),
        q("horizontal_error_m", "horizontal position error", "m", |e| e.east_m.hypot(e.north_m)),
        q("height_error_m", "height error", "m", |e| e.height_m),
        q("ve_error_mps", "velocity error east", "m/s", |e| e.vel_enu_mps[0]),
        q("vn_error_mps", "velocity error north", "m/s", |e| e.vel_enu_mps[1]),
        q("vu_error_mps", "velocity error up", "m/s", |e| e.vel_enu_mps[2]),
    ]
}

/// Summary key of a sensor column's estimation error: the unit suffix moves
/// last (`gyro_drift_x_dph` → `gyro_drift_x_error_dph`).
#[must_use]
pub fn sensor_error_key(column: &str) -> String {
    match column.rsplit_once('_') {
        Some((base, unit)) => format!("{base}_error_{unit}"),
        None => format!("{column}_error"),
    }
}

/// Summary key of a sensor column's relative σ (`gyro_drift_x_dph` →
/// `gyro_drift_x_rel_sigma`, dimensionless).
#[must_use]
pub fn sensor_rel_sigma_key(column: &str) -> String {
    match column.rsplit_once('_') {
        Some((base, _unit)) => format!("{base}_rel_sigma"),
        None => format!("{column}_rel_sigma"),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;

    #[test]
    fn keys_put_the_unit_last() {
        assert_eq!(sensor_error_key("gyro_drift_x_dph"), "gyro_drift_x_error_dph");
        assert_eq!(sensor_error_key("accel_bias_y_mps2"), "accel_bias_y_error_mps2");
        assert_eq!(sensor_rel_sigma_key("current_n_mps"), "current_n_rel_sigma");
    }

    #[test]
    fn arcmin_conversion() {
        // One degree is 60 arcmin.
        let e = NavError { heading_rad: 1f64.to_radians(), east_m: 3.0, north_m: 4.0, ..NavError::default() };
        let q = nav_quantities(&[e]);
        assert!((q[0].values[0] - 60.0).abs() < 1e-12);
        assert!((q[8].values[0] - 5.0).abs() < 1e-12, "horizontal = hypot(3, 4)");
    }
}
