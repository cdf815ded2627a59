//! The Gauss–Markov error model (docs/error-model.md §5): exact discretisation
//! against the closed forms, the series it replaces, the random-walk limit, the
//! augmented layout and its reported (17-state) face, the decay of the fed-back
//! Markov compensation and the constant part that does not decay while frozen.

use crate::common::north_nav;
use estimator::config::GaussMarkov;
use estimator::error_model::{augmented_system_matrix, system_matrix};
use estimator::state::{
    AugMatrix, AugVector, BIAS, BIAS_GM, CUR, CUR_GM, DRIFT, DRIFT_GM, N, N_AUG, SPLITS, StateMatrix,
    StateVector,
};
use estimator::{EstimationMask, Estimator, EstimatorConfig, FileConfig, Measurement};
use shared_types::units::{DEG_PER_HOUR, HOUR};
use std::path::Path;

#[test]
fn exact_discretisation_composes_to_the_closed_form_variance_after_t() {
    // Expected (closed form): a Gauss–Markov state started at 0 has
    // Var(t) = σ²(1 − e^{−2t/τ}); the exact one-step (φ = e^{−h/τ},
    // q_d = σ²(1 − e^{−2h/τ})) composes to it exactly (up to rounding).
    let sigma = 0.003 * DEG_PER_HOUR;
    let gm = GaussMarkov::from_sigma_tau(sigma, 2.0 * HOUR);
    assert!((gm.stationary_variance() / (sigma * sigma) - 1.0).abs() < 1e-15);
    let h = 1.0;
    let (phi, qd) = (gm.transition(h), gm.discrete_variance(h));
    let mut p = 0.0;
    for k in 1..=(4 * 3600) {
        p = phi * phi * p + qd;
        if k % 3600 == 0 {
            let t = f64::from(k) * h;
            let want = sigma * sigma * (1.0 - (-2.0 * t / gm.tau_s).exp());
            assert!((p / want - 1.0).abs() < 1e-10, "t = {t}: {p:e} vs closed form {want:e}");
        }
    }
}

#[test]
fn exact_discretisation_differs_from_the_trapezoid_series_by_its_third_order_term() {
    // Expected (Taylor of both in h/τ): exact q_d = qh(1 − h/τ + ⅔(h/τ)² − …),
    // trapezoid ½(φ_s² q + q)h with φ_s = 1 − h/τ + ½(h/τ)² is qh(1 − h/τ + (h/τ)² − …):
    // the difference is qh(h/τ)²/3 to leading order; φ differs by (h/τ)³/6.
    let gm = GaussMarkov::from_sigma_tau(1e-4, 600.0);
    for h in [1.0, 5.0, 20.0] {
        let a = h / gm.tau_s;
        let phi_series = 1.0 - a + 0.5 * a * a;
        let trapezoid = 0.5 * (phi_series * phi_series * gm.psd + gm.psd) * h;
        let diff = trapezoid - gm.discrete_variance(h);
        let lead = gm.psd * h * a * a / 3.0;
        assert!((diff / lead - 1.0).abs() < 3.0 * a, "h = {h}: diff {diff:e} vs leading term {lead:e}");
        let dphi = phi_series - gm.transition(h);
        assert!((dphi / (a * a * a / 6.0) - 1.0).abs() < 2.0 * a, "h = {h}: Δφ {dphi:e}");
    }
}

#[test]
fn the_random_walk_is_the_long_tau_limit_at_fixed_psd() {
    // Expected: φ → 1 and q_d → q h as τ → ∞ with q fixed (relative error ~ h/τ).
    let q = 1e-12;
    let rw = GaussMarkov::random_walk(q);
    assert_eq!(rw.transition(1.0), 1.0);
    assert_eq!(rw.discrete_variance(3.0), 3.0 * q);
    assert_eq!(rw.initial_variance(), 0.0);
    let long = GaussMarkov { psd: q, tau_s: 1e9 };
    assert!((long.discrete_variance(1.0) / rw.discrete_variance(1.0) - 1.0).abs() < 2e-9);
    assert!((long.transition(1.0) - 1.0).abs() < 2e-9);
}

#[test]
fn markov_parts_enter_the_error_dynamics_like_their_constant_parts() {
    // Expected (docs/error-model.md §5): only the sum drives E1/E5, so each
    // Gauss–Markov column of the augmented F equals its constant part's column
    // on the 17 navigation/sensor rows, and its diagonal is −1/τ.
    let cfg = EstimatorConfig::default();
    let mut nav = north_nav();
    nav.c_b_n = shared_types::conventions::Attitude { heading: 0.7, pitch: 0.03, roll: -0.1 }.c_o_n();
    let f = system_matrix(&nav);
    let fa = augmented_system_matrix(&nav, &cfg.process_noise);
    let taus = [
        cfg.process_noise.gyro_drift.tau_s,
        cfg.process_noise.accel_bias.tau_s,
        cfg.process_noise.current.tau_s,
    ];
    for ((base, gm), tau) in SPLITS.into_iter().zip(taus) {
        for k in 0..base.dof {
            for r in 0..N {
                assert_eq!(fa[(r, gm.at(k))], f[(r, base.at(k))], "row {r}, column {}", gm.at(k));
                assert_eq!(fa[(r, base.at(k))], f[(r, base.at(k))]);
            }
            assert!((fa[(gm.at(k), gm.at(k))] + 1.0 / tau).abs() < 1e-18);
        }
    }
    // Nothing drives the constant parts.
    for (base, _) in SPLITS {
        for k in 0..base.dof {
            assert!(fa.row(base.at(k)).iter().all(|v| *v == 0.0));
        }
    }
}

#[test]
fn a_markov_drift_started_at_zero_reaches_the_closed_form_variance_in_the_filter() {
    // Expected: σ²(1 − e^{−2t/τ}) for the DRIFT_GM states after t = 2 h of
    // predictions (nothing couples back into the sensor states); the constant
    // part keeps its σ₀² (no dynamics, no noise).
    let cfg = EstimatorConfig::default();
    let mut est = Estimator::new(cfg).expect("valid");
    let mut p = *est.augmented_covariance();
    for i in DRIFT_GM.idx..DRIFT_GM.end() {
        p[(i, i)] = 0.0;
    }
    est.set_augmented_state(AugVector::zeros(), p, AugVector::zeros()).expect("valid");
    let nav = north_nav();
    for _ in 0..720 {
        est.predict(10.0, &nav).expect("predict");
    }
    let gm = cfg.process_noise.gyro_drift;
    let t = 2.0 * HOUR;
    let want = gm.stationary_variance() * (1.0 - (-2.0 * t / gm.tau_s).exp());
    let pa = est.augmented_covariance();
    for k in 0..3 {
        let got = pa[(DRIFT_GM.at(k), DRIFT_GM.at(k))];
        assert!((got / want - 1.0).abs() < 1e-10, "axis {k}: {got:e} vs {want:e}");
        let c = pa[(DRIFT.at(k), DRIFT.at(k))];
        assert!(
            (c / cfg.initial_sigma.gyro_drift_radps[k].powi(2) - 1.0).abs() < 1e-12,
            "constant part moved"
        );
    }
}

#[test]
fn fed_back_markov_compensation_decays_and_the_constant_part_stays_while_frozen() {
    // Expected (closed form): a Gauss–Markov estimate a fed back to the
    // integrator is withdrawn by further corrections that add up to
    // −(1 − e^{−t/τ}) a after t, whatever the feedback cadence; the constant part b
    // fed back at the same time is never withdrawn. Frozen mask, log updates.
    let cfg = EstimatorConfig::default();
    let mut est = Estimator::new(cfg).expect("valid");
    let (a, b) = (0.004 * DEG_PER_HOUR, 0.015 * DEG_PER_HOUR);
    let (ab, bb) = (2e-4, 3e-3);
    let mut x = AugVector::zeros();
    x[DRIFT_GM.at(0)] = a;
    x[DRIFT.at(0)] = b;
    x[BIAS_GM.at(1)] = ab;
    x[BIAS.at(1)] = bb;
    let p = *est.augmented_covariance();
    est.set_augmented_state(x, p, AugVector::zeros()).expect("valid");
    let nav = north_nav();
    est.predict(0.0, &nav).expect("predict");
    let first = est.take_correction();
    assert!((first.gyro_drift_b.x - (a + b)).abs() < 1e-20);
    assert!((est.markov_feedback()[DRIFT_GM.at(0)] - a).abs() < 1e-20);
    let t = HOUR;
    let (mut sum_g, mut sum_a) = (0.0, 0.0);
    for k in 0..3600 {
        est.predict(1.0, &nav).expect("predict");
        if k % 3 == 0 {
            let out =
                est.update(&Measurement::LogOneComponent { v_long: 10.0 }, &nav, &EstimationMask::FROZEN);
            assert!(matches!(out, estimator::UpdateOutcome::Accepted { .. }), "{out:?}");
        }
        if k % 7 == 0 || k == 3599 {
            let c = est.take_correction();
            sum_g += c.gyro_drift_b.x;
            sum_a += c.accel_bias_b.y;
        }
    }
    let decay = 1.0 - (-t / cfg.process_noise.gyro_drift.tau_s).exp();
    assert!((sum_g / (-decay * a) - 1.0).abs() < 1e-9, "gyro: {sum_g:e} vs {:e}", -decay * a);
    let decay_a = 1.0 - (-t / cfg.process_noise.accel_bias.tau_s).exp();
    assert!((sum_a / (-decay_a * ab) - 1.0).abs() < 1e-9, "accel: {sum_a:e} vs {:e}", -decay_a * ab);
    // What is left fed back: b + a e^{−t/τ}.
    let left = est.markov_feedback()[DRIFT_GM.at(0)];
    assert!((left / (a * (1.0 - decay)) - 1.0).abs() < 1e-9);
    // The constant part's variance did not move either (frozen, no dynamics).
    let pc = est.augmented_covariance()[(DRIFT.at(0), DRIFT.at(0))];
    assert!((pc / p[(DRIFT.at(0), DRIFT.at(0))] - 1.0).abs() < 1e-12);
}

#[test]
fn old_random_walk_keys_reproduce_the_random_walk_model_of_the_totals() {
    // Expected (docs/error-model.md §5, "old keys"): with `*_rw_*` keys the
    // Gauss–Markov part is the τ → ∞ limit started at 0, so the reported (total)
    // drift variance without measurements is σ₀² + q t (the old 17-state model).
    let text = "gyro_drift_rw_dph_rthr = 0.003\naccel_bias_rw_mps2_rthr = 1e-4\ncurrent_rw_mps_rthr = 0.2\n\
                initial_current_sigma_mps = 0.3";
    let cfg = EstimatorConfig::from_toml_str(text, Path::new("old.toml")).expect("old keys");
    let mut est = Estimator::new(cfg).expect("valid");
    let nav = north_nav();
    for _ in 0..360 {
        est.predict(10.0, &nav).expect("predict");
    }
    let t = HOUR;
    let p = est.covariance();
    let q_g = (0.003 * DEG_PER_HOUR).powi(2) / HOUR;
    let want = cfg.initial_sigma.gyro_drift_radps.x.powi(2) + q_g * t;
    assert!(
        (p[(DRIFT.at(0), DRIFT.at(0))] / want - 1.0).abs() < 1e-12,
        "{:e} vs {want:e}",
        p[(DRIFT.at(0), DRIFT.at(0))]
    );
    let want_c = 0.09 + 0.04 / HOUR * t;
    assert!((p[(CUR.at(1), CUR.at(1))] / want_c - 1.0).abs() < 1e-12);
    let want_b = cfg.initial_sigma.accel_bias_mps2.z.powi(2) + 1e-8 / HOUR * t;
    assert!((p[(BIAS.at(2), BIAS.at(2))] / want_b - 1.0).abs() < 1e-12);
}

#[test]
fn two_forms_of_one_parameter_are_refused_with_both_keys_named() {
    let err = EstimatorConfig::from_toml_str(
        "gyro_drift_rw_dph_rthr = 0.003\ngyro_bias_tau_h = 1.0",
        Path::new("x.toml"),
    )
    .expect_err("conflict");
    let msg = err.to_string();
    assert!(msg.contains("gyro_drift_rw_dph_rthr") && msg.contains("gyro_bias_tau_h"), "{msg}");
    let err = EstimatorConfig::from_toml_str(
        "gyro_noise_dph_rthz = 0.02\ngyro_arw_deg_rthr = 3e-4",
        Path::new("x.toml"),
    )
    .expect_err("conflict");
    assert!(err.to_string().contains("gyro_arw_deg_rthr"));
    let err = EstimatorConfig::from_toml_str("current_tau_h = 0.0", Path::new("x.toml")).expect_err("τ = 0");
    assert!(err.to_string().contains("current_tau_h"), "{err}");
}

#[test]
fn datasheet_keys_convert_to_the_same_psds() {
    // Expected by hand: ARW N °/√h = 60 N °/h/√Hz; VRW V m/s/√h = V/60 m/s²/√Hz;
    // σ, τ → q = 2σ²/τ.
    let a = EstimatorConfig::from_toml_str(
        "gyro_arw_deg_rthr = 0.0005\naccel_vrw_mps_rthr = 0.018\ngyro_bias_instability_dph = 0.005\n\
         gyro_bias_tau_h = 1.5\ncurrent_sigma_mps = 0.3\ncurrent_tau_h = 3.0",
        Path::new("ds.toml"),
    )
    .expect("valid");
    let b = EstimatorConfig::from_toml_str(
        "gyro_noise_dph_rthz = 0.03\naccel_noise_mps2_rthz = 3e-4",
        Path::new("n.toml"),
    )
    .expect("valid");
    assert!((a.process_noise.gyro_arw_psd.x / b.process_noise.gyro_arw_psd.x - 1.0).abs() < 1e-12);
    assert!((a.process_noise.accel_vrw_psd.y / b.process_noise.accel_vrw_psd.y - 1.0).abs() < 1e-12);
    let g = a.process_noise.gyro_drift;
    assert!((g.tau_s - 5400.0).abs() < 1e-9);
    assert!((g.psd - 2.0 * (0.005 * DEG_PER_HOUR).powi(2) / 5400.0).abs() < 1e-35);
    let c = a.process_noise.current;
    assert!((c.stationary_variance() - 0.09).abs() < 1e-15 && (c.tau_s - 3.0 * HOUR).abs() < 1e-9);
    // Defaults: the FOG class of method.md (σ 0.003 °/h, 1e-4 m/s², current 0.2 m/s, τ 2 h).
    let d = FileConfig::default().to_config().expect("defaults");
    assert!((d.process_noise.gyro_drift.stationary_variance().sqrt() / DEG_PER_HOUR - 0.003).abs() < 1e-15);
    assert!((d.process_noise.accel_bias.stationary_variance().sqrt() - 1e-4).abs() < 1e-18);
    assert!((d.process_noise.current.stationary_variance().sqrt() - 0.2).abs() < 1e-15);
}

#[test]
fn lifting_a_reported_state_is_exact_and_its_parts_follow_the_prior() {
    // Expected: T x_aug = x and T P_aug Tᵀ = P (docs/error-model.md §5, lifting);
    // the total drift splits by the prior variances σ₀² : σ_gm².
    let cfg = EstimatorConfig::default();
    let mut est = Estimator::new(cfg).expect("valid");
    let nav = north_nav();
    for _ in 0..50 {
        est.predict(1.0, &nav).expect("predict");
        est.update(&Measurement::LogOneComponent { v_long: 10.05 }, &nav, &EstimationMask::ALL);
    }
    let (x, p): (StateVector, StateMatrix) = (*est.state(), *est.covariance());
    let mut other = Estimator::new(cfg).expect("valid");
    other.set_state(x, p).expect("lift");
    let (x2, p2) = (*other.state(), *other.covariance());
    for i in 0..N {
        assert!((x2[i] - x[i]).abs() <= 1e-15 * x[i].abs().max(1e-30), "x[{i}]");
        for j in 0..N {
            let s = (p[(i, i)] * p[(j, j)]).sqrt();
            assert!((p2[(i, j)] - p[(i, j)]).abs() <= 1e-13 * s, "P[{i},{j}]");
        }
    }
    let pa: &AugMatrix = other.augmented_covariance();
    assert!(pa.cholesky().is_some() || pa.symmetric_eigenvalues().min() > -1e-20);
    let (pc, pm) =
        (cfg.initial_sigma.gyro_drift_radps.x.powi(2), cfg.process_noise.gyro_drift.stationary_variance());
    let xa = other.augmented_state();
    assert!((xa[DRIFT_GM.at(0)] / x[DRIFT.at(0)] - pm / (pc + pm)).abs() < 1e-12);
    let _ = (N_AUG, CUR_GM);
}
