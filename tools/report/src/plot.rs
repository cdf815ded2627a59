//! PNG plots in the style of the paper's figures: time in hours, one panel per
//! component, turn intervals shaded, events as thin vertical lines. Text is
//! drawn with the bundled DejaVu Sans (no system font at run time).

use std::error::Error;
use std::path::Path;
use std::sync::OnceLock;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use shared_types::units::HOUR;

use crate::error::ReportError;

/// DejaVu Sans, bundled (license: assets/DejaVuSans-LICENSE.txt).
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
/// The family name the font is registered under and drawn with.
const FAMILY: &str = "sans-serif";
/// Most points drawn per series: longer series are reduced to per-bucket
/// min/max pairs, which keeps every peak visible.
const MAX_POINTS: usize = 4000;
/// Pixel width of every plot, and height of one panel.
const WIDTH: u32 = 1100;
const PANEL_HEIGHT: u32 = 300;

/// Series colours (distinguishable and print-safe).
const COLORS: [RGBColor; 4] =
    [RGBColor(0, 90, 181), RGBColor(220, 50, 32), RGBColor(0, 140, 70), RGBColor(120, 60, 160)];

/// One curve.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// `(t [s], value)` points.
    pub points: Vec<(f64, f64)>,
}

/// One panel: several curves over the same time axis.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Caption above the panel.
    pub title: String,
    /// Y axis description, with unit.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Logarithmic y axis (values ≤ 0 are left out).
    pub log_y: bool,
}

/// What every panel of a figure shares.
#[derive(Debug, Clone, Default)]
pub struct Decorations {
    /// Time span of the x axis \[s\].
    pub t_range_s: (f64, f64),
    /// Intervals shaded grey (turns) \[s\].
    pub shaded_s: Vec<(f64, f64)>,
    /// Times of thin vertical lines (mode changes, events) \[s\].
    pub markers_s: Vec<f64>,
}

/// Registers the bundled font once per process.
fn ensure_font() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        register_font(FAMILY, FontStyle::Normal, FONT)
            .map_err(|_| "the bundled DejaVu Sans is not a valid font".to_owned())
    })
    .clone()
}

/// Reduces a series to at most about `max_points` points, keeping the
/// minimum and maximum of each bucket in time order.
#[must_use]
pub fn decimate(points: &[(f64, f64)], max_points: usize) -> Vec<(f64, f64)> {
    if points.len() <= max_points || max_points < 2 {
        return points.to_vec();
    }
    let buckets = max_points / 2;
    let size = points.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets);
    for chunk in points.chunks(size) {
        let (mut lo, mut hi) = (chunk[0], chunk[0]);
        for &p in chunk {
            if p.1 < lo.1 {
                lo = p;
            }
            if p.1 > hi.1 {
                hi = p;
            }
        }
        if lo.0 <= hi.0 {
            out.extend([lo, hi]);
        } else {
            out.extend([hi, lo]);
        }
    }
    out
}

/// Decimals that tell apart the ~10 ticks plotters puts on an axis of `span`
/// (tick step ≈ span/10), so that labels do not repeat.
fn tick_decimals(span: f64) -> usize {
    if !(span > 0.0 && span.is_finite()) {
        return 3;
    }
    let step = span / 10.0;
    (-(step.log10().floor())).clamp(0.0, 20.0) as usize
}

/// Y range of the panel's values (log10 of them on a log axis), padded 5 %.
fn y_range(panel: &Panel) -> (f64, f64) {
    let vals = panel.series.iter().flat_map(|s| s.points.iter().map(|p| p.1)).filter_map(|v| {
        if panel.log_y { (v > 0.0 && v.is_finite()).then(|| v.log10()) } else { v.is_finite().then_some(v) }
    });
    let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        // A flat series: ±10 % of its value, or ±1 around zero (nothing to resolve).
        let pad = if panel.log_y {
            0.5
        } else if lo.abs() > 0.0 {
            lo.abs() * 0.1
        } else {
            1.0
        };
        return (lo - pad, hi + pad);
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}

/// Draws `panels` stacked vertically into the PNG `path`.
///
/// # Errors
/// The font cannot be registered or the file cannot be drawn or written.
pub fn draw_figure(
    path: &Path,
    title: &str,
    panels: &[Panel],
    deco: &Decorations,
) -> Result<(), ReportError> {
    let plot_err = |message: String| ReportError::Plot { file: path.to_path_buf(), message };
    ensure_font().map_err(plot_err)?;
    draw(path, title, panels, deco).map_err(|e| plot_err(e.to_string()))
}

fn draw(path: &Path, title: &str, panels: &[Panel], deco: &Decorations) -> Result<(), Box<dyn Error>> {
    let n = u32::try_from(panels.len().max(1))?;
    let root = BitMapBackend::new(path, (WIDTH, PANEL_HEIGHT * n + 40)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, (FAMILY, 24))?;
    let (x0, x1) = (deco.t_range_s.0 / HOUR, deco.t_range_s.1 / HOUR);
    let x1 = if x1 > x0 { x1 } else { x0 + 1e-3 };
    for (area, panel) in root.split_evenly((panels.len().max(1), 1)).iter().zip(panels) {
        let (y0, y1) = y_range(panel);
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .caption(&panel.title, (FAMILY, 17))
            .x_label_area_size(40)
            .y_label_area_size(85)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        let log_y = panel.log_y;
        let y_dec = tick_decimals(y1 - y0);
        let x_dec = tick_decimals(x1 - x0);
        let y_fmt = move |v: &f64| {
            if log_y {
                let p = 10f64.powf(*v);
                format!("{:.*}", tick_decimals(p).min(12), p)
            } else if y_dec > 6 {
                format!("{v:.2e}")
            } else {
                // A value that rounds to zero is labelled 0, never "-0.0".
                let r = format!("{v:.y_dec$}");
                if r.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
                    format!("{:.y_dec$}", 0.0)
                } else {
                    r
                }
            }
        };
        chart
            .configure_mesh()
            .x_desc("t, h")
            .y_desc(panel.y_label.as_str())
            .label_style((FAMILY, 14))
            .axis_desc_style((FAMILY, 15))
            .y_label_formatter(&y_fmt)
            .x_label_formatter(&|v| format!("{v:.x_dec$}"))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        let shade = RGBColor(150, 150, 150).mix(0.25).filled();
        chart.draw_series(
            deco.shaded_s.iter().map(|&(a, b)| Rectangle::new([(a / HOUR, y0), (b / HOUR, y1)], shade)),
        )?;
        for &m in &deco.markers_s {
            chart.draw_series(LineSeries::new([(m / HOUR, y0), (m / HOUR, y1)], BLACK.mix(0.35)))?;
        }
        for (k, s) in panel.series.iter().enumerate() {
            let color = COLORS[k % COLORS.len()];
            let pts = decimate(&s.points, MAX_POINTS).into_iter().filter_map(|(t, v)| {
                let y = if log_y { (v > 0.0).then(|| v.log10())? } else { v };
                y.is_finite().then_some((t / HOUR, y))
            });
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))?
                .label(s.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(2)));
        }
        if !panel.series.is_empty() {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.4))
                .label_font((FAMILY, 14))
                .draw()?;
        }
    }
    root.present()?;
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_extremes_and_order() {
        // A spike of 10 at index 5000 among zeros must survive a 100-fold reduction.
        let pts: Vec<(f64, f64)> =
            (0..10_000).map(|i| (f64::from(i), if i == 5000 { 10.0 } else { 0.0 })).collect();
        let d = decimate(&pts, 200);
        assert!(d.len() <= 200);
        assert!(d.iter().any(|p| p.1 == 10.0));
        assert!(d.windows(2).all(|w| w[0].0 <= w[1].0));
        assert_eq!(decimate(&pts[..10], 200).len(), 10);
    }

    #[test]
    fn tick_decimals_follow_the_step() {
        // Span 0.05 h → step 0.005 → 3 decimals; span 100 → step 10 → 0; span 9 → step 0.9 → 1.
        assert_eq!(tick_decimals(0.05), 3);
        assert_eq!(tick_decimals(100.0), 0);
        assert_eq!(tick_decimals(9.0), 1);
        assert_eq!(tick_decimals(0.0), 3);
    }

    #[test]
    fn y_range_pads_and_handles_flat_and_log() {
        let p = |v: Vec<f64>, log_y| Panel {
            title: String::new(),
            y_label: String::new(),
            series: vec![Series { label: String::new(), points: v.into_iter().map(|v| (0.0, v)).collect() }],
            log_y,
        };
        assert_eq!(y_range(&p(vec![0.0, 10.0], false)), (-0.5, 10.5));
        let (a, b) = y_range(&p(vec![2.0, 2.0], false));
        assert!(a < 2.0 && b > 2.0);
        let (a, b) = y_range(&p(vec![0.01, 1.0, -1.0], true));
        assert!((a + 2.1).abs() < 1e-12 && (b - 0.1).abs() < 1e-12, "{a} {b}");
    }
}
