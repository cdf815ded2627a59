//! `report.md`: the summary as markdown tables with units, each window said
//! in words.

use std::fmt::Write as _;

use shared_types::units::HOUR;

use crate::sensors::SigmaReference;
use crate::summary::ReportSummary;

/// A number with about four significant digits, plain or in exponent form.
#[must_use]
pub fn fmt_num(x: f64) -> String {
    if x == 0.0 {
        return "0".to_owned();
    }
    // The decimal exponent after rounding to four digits (0.0999999 → 1.000e-1),
    // so that rounding never adds a fifth digit.
    let sci = format!("{x:.3e}");
    let exp: i32 = sci.rsplit_once('e').and_then(|(_, e)| e.parse().ok()).unwrap_or(0);
    if (-3..5).contains(&exp) {
        let decimals = (3 - exp).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        sci
    }
}

/// The whole report.md text. Table rows follow `order` (quantity keys; keys
/// not listed come after, alphabetically).
#[must_use]
pub fn render(s: &ReportSummary, order: &[&str]) -> String {
    let mut md = String::new();
    let h = |t: f64| t / HOUR;
    // Writing to a String cannot fail; the results are ignored on purpose.
    let _ = writeln!(md, "# Accuracy report\n");
    let _ = writeln!(
        md,
        "Run `{}`: {} rows, t = {:.4}–{:.4} h, compared with truth `{}` (interpolated linearly to the \
         run's times; heading, roll and longitude along the shorter arc).\n",
        s.nav_file,
        s.nav_rows,
        h(s.t_start_s),
        h(s.t_end_s),
        s.truth_file
    );
    for n in &s.notes {
        let _ = writeln!(md, "**Note:** {n}.\n");
    }
    match (&s.estimates_file, &s.truth_sensors_file) {
        (Some(e), Some(t)) => {
            let _ = writeln!(md, "Sensor estimates `{e}`: {} rows, compared with `{t}`.\n", s.estimate_rows);
        }
        _ => {
            let _ = writeln!(md, "No sensor estimates (no estimates.csv in the run directory).\n");
        }
    }
    let _ = writeln!(md, "All errors are **computed − true** (estimate − truth for sensor states):\n");
    let _ = writeln!(
        md,
        "- heading, pitch, roll errors and the small-angle attitude error vector φ = [φ_E, φ_N, φ_U] \
         (the paper's [β, γ, α], φ_U = heading error for small errors) in **arcmin**;"
    );
    let _ = writeln!(
        md,
        "- position error east/north in **m** at the true position (WGS-84 radii of curvature), height in m; \
         velocity errors in **m/s**;"
    );
    let _ = writeln!(
        md,
        "- gyro drift errors in **deg/h**, accelerometer bias errors in **m/s²**, current errors in **m/s**;"
    );
    let sigma0 = match s.sigma_reference {
        SigmaReference::Initial => "σ₀ = each state's σ on the first row of estimates.csv".to_owned(),
        SigmaReference::Fixed { gyro_drift_dph, accel_bias_mps2, current_mps } => format!(
            "σ₀ fixed: {} deg/h (drifts), {} m/s² (biases), {} m/s (current)",
            fmt_num(gyro_drift_dph),
            fmt_num(accel_bias_mps2),
            fmt_num(current_mps)
        ),
    };
    let _ = writeln!(md, "- relative σ = √(P/P₀) = σ(t)/σ₀, dimensionless, {sigma0}.\n");
    let _ = writeln!(
        md,
        "Statistics per window: RMS, largest absolute value (and when), mean, and the value on the \
         window's last sample.\n"
    );
    if s.turns_s.is_empty() {
        let _ = writeln!(md, "Turns: none recorded.\n");
    } else {
        let list: Vec<String> =
            s.turns_s.iter().map(|[a, b]| format!("{:.4}–{:.4} h", h(*a), h(*b))).collect();
        let _ = writeln!(md, "Turns (shaded on the plots): {}.\n", list.join(", "));
    }
    for w in &s.windows {
        let win = &w.window;
        let _ = writeln!(md, "## Window `{}`\n", win.name);
        let _ = writeln!(
            md,
            "{} — t = {:.4}–{:.4} h ({:.1}–{:.1} s).\n",
            win.description,
            h(win.t0_s),
            h(win.t1_s),
            win.t0_s,
            win.t1_s
        );
        if w.quantities.is_empty() {
            let _ = writeln!(md, "No samples in this window.\n");
            continue;
        }
        let _ = writeln!(md, "| quantity | key | unit | n | RMS | max abs | at t, h | mean | final |");
        let _ = writeln!(md, "|---|---|---|---:|---:|---:|---:|---:|---:|");
        let mut rows: Vec<_> = w.quantities.iter().collect();
        rows.sort_by_key(|(k, _)| order.iter().position(|o| o == k).unwrap_or(usize::MAX));
        for (key, q) in rows {
            let st = &q.stats;
            let _ = writeln!(
                md,
                "| {} | `{key}` | {} | {} | {} | {} | {:.4} | {} | {} |",
                q.label,
                q.unit,
                st.n,
                fmt_num(st.rms),
                fmt_num(st.max_abs),
                h(st.t_max_abs_s),
                fmt_num(st.mean),
                fmt_num(st.final_value)
            );
        }
        let _ = writeln!(md);
    }
    if !s.plots.is_empty() {
        let _ = writeln!(md, "## Plots\n");
        let _ = writeln!(
            md,
            "Time axis in hours; turn intervals shaded grey; mode changes and events as thin vertical lines.\n"
        );
        for p in &s.plots {
            let _ = writeln!(md, "![{p}]({p})\n");
        }
    }
    md
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;

    #[test]
    fn numbers_keep_four_significant_digits() {
        assert_eq!(fmt_num(0.0), "0");
        assert_eq!(fmt_num(1.23456), "1.235");
        assert_eq!(fmt_num(-123.456), "-123.5");
        assert_eq!(fmt_num(0.0034567), "0.003457");
        assert_eq!(fmt_num(0.0001234), "1.234e-4");
        assert_eq!(fmt_num(123456.0), "1.235e5");
        assert_eq!(fmt_num(0.09999999999999964), "0.1000");
        assert_eq!(fmt_num(99999.9), "1.000e5");
    }
}
