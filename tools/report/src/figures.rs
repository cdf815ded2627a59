//! Which figures a report draws and what goes in each (the paper's figures:
//! attitude errors in arcmin, drift and bias estimation errors, relative σ
//! √(P/P₀), position errors).

use std::path::Path;

use crate::error::ReportError;
use crate::plot::{Decorations, Panel, Series, draw_figure};
use crate::quantity::{NMI, Quantity};

/// Everything the figures are drawn from.
#[derive(Debug)]
pub(crate) struct FigureData<'a> {
    /// Nav error quantities (see [`crate::quantity::nav_quantities`]).
    pub(crate) nav: &'a [Quantity],
    /// Sensor estimation errors, one per sensor state.
    pub(crate) sensor_errors: &'a [Quantity],
    /// Relative σ curves (only the states with a σ column).
    pub(crate) rel_sigma: &'a [Quantity],
    /// Log y axis for relative σ.
    pub(crate) log_sigma: bool,
}

fn find<'q>(qs: &'q [Quantity], key: &str) -> Option<&'q Quantity> {
    qs.iter().find(|q| q.key == key)
}

fn series(q: &Quantity, scale: f64) -> Series {
    Series { label: q.label.clone(), points: q.samples().map(|(t, v)| (t, v * scale)).collect() }
}

/// One panel per quantity key present.
fn panels_per_key(qs: &[Quantity], keys: &[&str], unit: &str) -> Vec<Panel> {
    keys.iter()
        .filter_map(|k| find(qs, k))
        .map(|q| Panel {
            title: q.label.clone(),
            y_label: format!("{}, {unit}", q.label),
            series: vec![series(q, 1.0)],
            log_y: false,
        })
        .collect()
}

/// Draws every figure that has data into `dir`; returns the file names.
pub(crate) fn draw_all(
    dir: &Path,
    data: &FigureData<'_>,
    deco: &Decorations,
) -> Result<Vec<String>, ReportError> {
    let mut written = Vec::new();
    let mut figure = |name: &str, title: &str, panels: Vec<Panel>| -> Result<(), ReportError> {
        if panels.is_empty() {
            return Ok(());
        }
        draw_figure(&dir.join(name), title, &panels, deco)?;
        written.push(name.to_owned());
        Ok(())
    };
    figure(
        "attitude_errors.png",
        "Heading, pitch and roll errors (computed − true)",
        panels_per_key(
            data.nav,
            &["heading_error_arcmin", "pitch_error_arcmin", "roll_error_arcmin"],
            "arcmin",
        ),
    )?;
    // Position in nautical miles once errors exceed a few miles (long autonomous runs).
    let max_pos = ["east_error_m", "north_error_m"]
        .iter()
        .filter_map(|k| find(data.nav, k))
        .flat_map(|q| q.values.iter().map(|v| v.abs()))
        .fold(0.0, f64::max);
    let (scale, unit) = if max_pos > 2.0 * NMI { (1.0 / NMI, "nmi") } else { (1.0, "m") };
    let pos: Vec<Series> = ["north_error_m", "east_error_m"]
        .iter()
        .filter_map(|k| find(data.nav, k))
        .map(|q| series(q, scale))
        .collect();
    let vel: Vec<Series> = ["vn_error_mps", "ve_error_mps"]
        .iter()
        .filter_map(|k| find(data.nav, k))
        .map(|q| series(q, 1.0))
        .collect();
    figure(
        "position_errors.png",
        "Position and velocity errors (computed − true)",
        vec![
            Panel {
                title: "Position error north / east".into(),
                y_label: format!("error, {unit}"),
                series: pos,
                log_y: false,
            },
            Panel {
                title: "Velocity error north / east".into(),
                y_label: "error, m/s".into(),
                series: vel,
                log_y: false,
            },
        ],
    )?;
    let sensor_keys = |prefix: &str| -> Vec<&str> {
        data.sensor_errors.iter().filter(|q| q.key.starts_with(prefix)).map(|q| q.key.as_str()).collect()
    };
    figure(
        "drift_errors.png",
        "Gyro drift estimation errors (estimate − truth)",
        panels_per_key(data.sensor_errors, &sensor_keys("gyro_drift"), "deg/h"),
    )?;
    figure(
        "accel_bias_errors.png",
        "Accelerometer bias estimation errors (estimate − truth)",
        panels_per_key(data.sensor_errors, &sensor_keys("accel_bias"), "m/s²"),
    )?;
    let cur: Vec<Series> =
        data.sensor_errors.iter().filter(|q| q.key.starts_with("current")).map(|q| series(q, 1.0)).collect();
    figure(
        "current_errors.png",
        "Sea current estimation errors (estimate − truth)",
        if cur.is_empty() {
            Vec::new()
        } else {
            vec![Panel {
                title: "Current error east / north".into(),
                y_label: "error, m/s".into(),
                series: cur,
                log_y: false,
            }]
        },
    )?;
    let rel = |prefix: &str| -> Vec<Series> {
        data.rel_sigma.iter().filter(|q| q.key.starts_with(prefix)).map(|q| series(q, 1.0)).collect()
    };
    let rel_panels: Vec<Panel> = [("gyro_drift", "Gyro drifts"), ("accel_bias", "Accelerometer biases")]
        .iter()
        .map(|(p, t)| Panel {
            title: format!("{t}: relative σ √(P/P₀)"),
            y_label: "√(P/P₀)".into(),
            series: rel(p),
            log_y: data.log_sigma,
        })
        .filter(|p| !p.series.is_empty())
        .collect();
    figure("relative_sigma.png", "Relative standard deviation of the sensor estimates", rel_panels)?;
    Ok(written)
}
