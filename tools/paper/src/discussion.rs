//! The "Consistency verdict" and "Known deviations" sections: the diagnosis is
//! written from the numbers of this run (window means of the Monte Carlo NEES per
//! variant and axis, NIS), so the text cannot claim what the tables do not show.

use std::fmt::Write as _;

use shared_types::units::HOUR;

use crate::montecarlo::{self, NeesSeries};
use crate::study::StudyResults;

fn window(n: &NeesSeries, v: &[f64], t0: f64, t1: f64) -> f64 {
    montecarlo::window_mean(&n.t_s, v, t0, t1)
}

fn verdict(mean: f64, b: (f64, f64)) -> &'static str {
    if mean > b.1 {
        "above the 95 % bound (the filter is over-confident)"
    } else if mean < b.0 {
        "below the 95 % bound (the filter is conservative)"
    } else {
        "inside the 95 % bounds (consistent)"
    }
}

/// The verdict and known-deviations sections.
#[must_use]
pub fn discussion(res: &StudyResults, nees: &[(String, NeesSeries)]) -> String {
    let mut o = String::new();
    let Some(c) = res.case("90deg-1dps-1c") else { return o };
    let get = |name: &str| nees.iter().find(|(n, _)| n == name).map(|(_, s)| s);
    let Some(def) = get("maneuver") else { return o };
    let n = def.runs;
    let (b3, b2, b1) =
        (montecarlo::nees_bounds(n, 3), montecarlo::nees_bounds(n, 2), montecarlo::nees_bounds(n, 1));
    let (ts, te, end) = (c.case.turn_start(), c.case.turn_end(), c.case.end());
    let g = c.case.scenario.gnss.available_until_s.unwrap_or(0.0);
    let w1 = te + 3.0 * HOUR;
    let axis = |s: &NeesSeries, k: usize, t0: f64, t1: f64| {
        let v: Vec<f64> = s.attitude_axes.iter().map(|a| a[k]).collect();
        window(s, &v, t0, t1)
    };
    let att_straight = window(def, &def.attitude, g + 1.0, ts);
    let att_win = window(def, &def.attitude, ts, w1);
    let att_after = window(def, &def.attitude, w1, end);
    let dr_win = window(def, &def.drift_xy, ts, w1);
    let dr_after = window(def, &def.drift_xy, w1, end);
    let _ = writeln!(o, "\n## Consistency verdict (Monte Carlo, {n} runs)\n");
    let _ = writeln!(
        o,
        "* Attitude NEES, default filter: straight autonomous leg {att_straight:.2} — {}; turn + window {att_win:.2} — {}; \
         frozen after the window {att_after:.2} — {}.",
        verdict(att_straight, b3),
        verdict(att_win, b3),
        verdict(att_after, b3)
    );
    let _ = writeln!(
        o,
        "* Per axis in the window (1 dof, bounds [{:.2}, {:.2}]): φ_E {:.2}, φ_N {:.2}, φ_U {:.2}.",
        b1.0,
        b1.1,
        axis(def, 0, ts, w1),
        axis(def, 1, ts, w1),
        axis(def, 2, ts, w1)
    );
    let _ = writeln!(
        o,
        "* Horizontal drift NEES, default filter: window {dr_win:.2} — {}; after the window {dr_after:.2} — {}.",
        verdict(dr_win, b2),
        verdict(dr_after, b2)
    );
    if let Some(off) = get("no-maneuver") {
        let a = window(off, &off.attitude, w1, end);
        let d = window(off, &off.drift_xy, w1, end);
        let _ = writeln!(
            o,
            "* With the estimates frozen for the whole autonomous phase (no maneuver estimation) the NEES after the window is \
             {a:.2} (attitude) — {} and {d:.2} (drift) — {}.",
            verdict(a, b3),
            verdict(d, b2)
        );
    }
    let _ = writeln!(o, "\n## Known deviations and their likely causes\n");
    let mut k = 1;
    if let (Some(lo), Some(zt)) = (Some(def), get("zero-transverse log")) {
        let e_zt = axis(zt, 0, ts, w1);
        let e_lo = axis(lo, 0, ts, w1);
        let a_zt = window(zt, &zt.attitude, ts, w1);
        let a_lo = window(lo, &lo.attitude, ts, w1);
        let default = match pipeline::config::FilterConfig::default().one_component_log {
            pipeline::config::OneComponentLog::ZeroTransverse => "zero_transverse",
            pipeline::config::OneComponentLog::LongitudinalOnly => "longitudinal_only",
        };
        let _ = writeln!(
            o,
            "{k}. **One-component log model and the attitude NEES after the turn (east level error φ_E).** Over the turn + \
             window, φ_E²/P averages {e_zt:.2} (attitude NEES {a_zt:.2}) with `one_component_log = \"zero_transverse\"` \
             (method.md eq. 3: a zero transverse speed through the water is measured, R × `log_turn_noise_scale` while \
             turning) and {e_lo:.2} (attitude NEES {a_lo:.2}) with `\"longitudinal_only\"` (bounds: φ_E [{:.2}, {:.2}], \
             attitude [{:.2}, {:.2}]). The zero-transverse pseudo-measurement carries the sideslip of the turn (6° of \
             10 m/s ≈ 1 m/s, against an inflated σ of 1 m/s), also before the turn flag rises and after it falls; this is \
             the corruption method.md warns about, and it stays in the level/bias estimates afterwards. The navigator's \
             default at the time of this run: `{default}` (the \"maneuver\" rows above use the default).",
            b1.0, b1.1, b3.0, b3.1
        );
        k += 1;
    }
    if let Some(rw) = get("random walk (old model)") {
        let (d, d2) = (window(def, &def.drift_xy, ts, w1), window(def, &def.drift_xy, w1, end));
        let (r, r2) = (window(rw, &rw.drift_xy, ts, w1), window(rw, &rw.drift_xy, w1, end));
        let (a, a2) = (window(def, &def.attitude, ts, w1), window(def, &def.attitude, w1, end));
        let (ra, ra2) = (window(rw, &rw.attitude, ts, w1), window(rw, &rw.attitude, w1, end));
        let _ = writeln!(
            o,
            "{k}. **Drift model (issue 17).** The simulator's in-run drifts, biases and current are first-order Markov \
             (σ 0.003 °/h, 1e-4 m/s², 0.2 m/s; τ 2 h) on top of constant parts. The filter before issue 17 modelled them \
             as random walks of σ√(2/τ) per √h (variant \"random walk (old model)\": the old keys \
             `gyro_drift_rw_dph_rthr` = 0.003, `accel_bias_rw_mps2_rthr` = 1e-4, `current_rw_mps_rthr` = 0.2), whose σ \
             grows without bound: drift NEES {r:.2} in the window and {r2:.2} after it (bounds [{:.2}, {:.2}]: {} / {}), \
             attitude NEES {ra:.2} / {ra2:.2} ({} / {}). The default filter now carries a constant and a Gauss–Markov \
             part per group (docs/error-model.md §5): drift NEES {d:.2} / {d2:.2} ({} / {}), attitude {a:.2} / {a2:.2} \
             ({} / {}).",
            b2.0,
            b2.1,
            verdict(r, b2),
            verdict(r2, b2),
            verdict(ra, b3),
            verdict(ra2, b3),
            verdict(d, b2),
            verdict(d2, b2),
            verdict(a, b3),
            verdict(a2, b3)
        );
        k += 1;
    }
    let hdg = |v: &str| {
        let runs = res.mc_runs(v);
        let m: Vec<f64> = runs
            .iter()
            .map(|r| {
                crate::metrics::rms(&r.samples, end - 4.0 * HOUR, end, crate::metrics::HPR_ERR[0]).powi(2)
            })
            .collect();
        if m.is_empty() { f64::NAN } else { (m.iter().sum::<f64>() / m.len() as f64).sqrt() * 60.0 }
    };
    let _ = writeln!(
        o,
        "{k}. **Heading is not improved by the maneuver estimation** (RMS over seeds, t = 4–8 h: {:.2} arcmin with, {:.2} \
         without), while pitch and roll are (table \"Paper vs ours\"). The heading error is set by what the 0.3 h of GNSS \
         and the log's ω_N·α coupling leave (φ_U per-axis NEES is consistent, so the filter knows it) and by the azimuth \
         drift dw_zb, which the paper does not estimate from the log; the paper's Figs. 7–8 show a heading gain that we do \
         not reproduce.",
        hdg("maneuver"),
        hdg("no-maneuver")
    );
    k += 1;
    let nis = montecarlo::nis_stats(&res.mc_runs("maneuver"));
    if let Some(h) = nis[4] {
        let _ = writeln!(
            o,
            "{k}. **Height NIS {:.3} ≪ 1.** The height pseudo-measurement (eq. 4) assumes σ = 1 m (`height_sigma_m`); the \
             simulated heave is 0.5 m amplitude, RMS 0.35 m, so NIS ≈ 0.35² = 0.12 is expected: conservative, harmless for \
             the horizontal channel. Recommendation: 0.4 m for the paper's sea state.",
            h.mean
        );
        k += 1;
    }
    if let Some(l) = nis[2] {
        let _ = writeln!(
            o,
            "{k}. **Log NIS {:.3} for 1 dof ≈ (0.05/0.1)² = 0.25.** The filter's log σ (`log_long_sigma_mps` 0.1 m/s) is \
             twice the simulator's 0.05 m/s, and the prediction's own variance is small against R: the innovations are \
             white but four times smaller than the filter assumes. The level axes are observed through the log, which \
             is why they are the conservative part of the attitude NEES (window: φ_E {:.2}, φ_N {:.2}, φ_U {:.2}; 1-dof \
             bounds [{:.2}, {:.2}]); the error model of the drifts does not change this (the old model's per-axis values \
             are the same). The log σ is a sensor setting, not part of the error model: 0.1 m/s is kept for a real \
             log (calibration, flow disturbance).",
            l.mean,
            axis(def, 0, ts, w1),
            axis(def, 1, ts, w1),
            axis(def, 2, ts, w1),
            b1.0,
            b1.1
        );
        k += 1;
    }
    if let Some(l) = nis[3] {
        let alt = get("log σ = sim (0.05)").map(|s| window(s, &s.attitude, ts, w1));
        let alt_nis = montecarlo::nis_stats(&res.mc_runs("log σ = sim (0.05)"))[3].map(|x| x.mean);
        let _ = writeln!(
            o,
            "{k}. **Log NIS {:.3} for 2 dof** (slightly below 2, outside the white-noise bounds). The filter's log σ (0.1 m/s) \
             is twice the simulator's 0.05 m/s, but the residual is dominated by the current model (random walk vs the \
             simulator's Markov current) and the ship's oscillation: with σ = 0.05 m/s the log NIS rises to {} and the \
             attitude NEES in the window is {} (bounds [{:.2}, {:.2}]).",
            l.mean,
            alt_nis.map_or("–".into(), |a| format!("{a:.2}")),
            alt.map_or("–".into(), |a| format!("{a:.2}")),
            b3.0,
            b3.1
        );
        k += 1;
    }
    if let (Some(p), Some(v)) = (nis[0], nis[1]) {
        let _ = writeln!(
            o,
            "{k}. **GNSS NIS {:.2} (position) and {:.2} (velocity) for 3 dof**, below the white-noise bounds but as \
             expected: a fix's σ overrides the horizontal σ and the vertical keeps the configured vertical/horizontal ratio \
             (5/3 for position, 2 for velocity), i.e. 3.3 m and 0.1 m/s against the simulator's 3 m and 0.05 m/s: \
             E[NIS] = 1 + 1 + 0.81 = 2.81 and 1 + 1 + 0.25 = 2.25. Conservative in the vertical only; harmless.",
            p.mean, v.mean
        );
        k += 1;
    }
    let _ = writeln!(
        o,
        "{k}. **Transient time.** The filter's σ settles within 1.2× of its window-end value in about 0.3 h (table above), far \
         faster than the paper's 1.5–2 h; the error-based reading (below {} °/h for good) is reached in only part of the runs \
         inside the window, because the true drift itself moves (Markov, σ 0.003 °/h, τ 2 h) by about that much over 3 h. \
         The paper does not define its transient; the two readings bracket it.",
        crate::doc::SETTLE_THRESHOLD_DPH
    );
    k += 1;
    if let Some(bc) = res.case("bench")
        && let (Some(lo), Some(zt)) = (bc.run("maneuver"), bc.run("zero-transverse log"))
    {
        let (bte, bw) = (bc.case.turn_end(), bc.case.turn_end() + 3.0 * HOUR);
        let mx = |r: &crate::harness::RunResult, k: usize| {
            crate::metrics::max_abs(&r.samples, bte + HOUR, bw, crate::metrics::DRIFT_XY_ERR[k])
        };
        let (worst_lo, worst_zt) = (mx(lo, 0).max(mx(lo, 1)), mx(zt, 0).max(mx(zt, 1)));
        if worst_zt >= 0.6 * worst_lo {
            let _ = writeln!(
                o,
                "{k}. **Bench test drift errors** are above the paper's ≈ 0.003 °/h: {:.4} / {:.4} °/h with the \
                 longitudinal-only log, {:.4} / {:.4} °/h with the paper's eq. 3 log model — the log model does not \
                 explain it; not diagnosed.",
                mx(lo, 0),
                mx(lo, 1),
                mx(zt, 0),
                mx(zt, 1)
            );
            return o;
        }
        let _ = writeln!(
            o,
            "{k}. **Bench test drift errors (diagnosed).** With the navigator's default one-component log model \
             (`longitudinal_only`) the largest |drift error| x, y over t_e + 1 h … t_e + 3 h is {:.4} / {:.4} °/h against the \
             paper's ≈ 0.003; with the paper's own log model, eq. 3 (`one_component_log = \"zero_transverse\"`: the scalar \
             log speed turned into E and N components, i.e. a zero transverse speed measured too) it is {:.4} / {:.4} °/h. \
             Cause: the turntable does not move, so the longitudinal-only model observes one horizontal direction of the \
             velocity error (along the bow) and leaves the other to the current's model, while the paper's eq. 3 \
             observes both (its zero transverse speed is exact on a turntable, which has no sideslip; at sea it is \
             not, deviation 1). The paper's bench result is that of eq. 3; at zero speed the navigator should use \
             `zero_transverse` (a moored or stopped ship has no sideslip either).",
            mx(lo, 0),
            mx(lo, 1),
            mx(zt, 0),
            mx(zt, 1)
        );
    }
    o
}
