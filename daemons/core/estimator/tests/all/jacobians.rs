//! Every measurement's H against central differences of an independent nonlinear
//! h(x): the true state is the computed one with the error x removed by the
//! correction convention (common::apply_errors), and h is written here again from
//! its definition (Measurement docs). Expected: H = −∂(h(nav ⊖ x) − y)/∂x to 1e-6
//! relative; also the filter's innovation equals h(nav ⊖ x̂) − y.

use crate::common::{Nav, Rng, apply_errors, metric};
use estimator::measurement::{self, Linearized};
use estimator::state::{ATT, CUR, N, POS, StateVector, VEL};
use estimator::{EstimatorConfig, NavSnapshot};
use nalgebra::{DVector, Matrix3, SMatrix, Vector3};
use shared_types::conventions::{Attitude, Mounting, wrap_pi};

const STEP: [f64; 6] = [1e-4, 1e-3, 1.0, 1e-6, 1e-4, 1e-3];

fn step_of(j: usize) -> f64 {
    // Steps per block (ATT, VEL, POS, DRIFT, BIAS, CUR); every h here is linear or
    // bilinear in a single component, so central differences are exact up to rounding.
    estimator::state::BLOCKS.iter().position(|b| (b.idx..b.end()).contains(&j)).map_or(1e-3, |k| STEP[k])
}

fn computed_nav(rng: &mut Rng) -> (Nav, NavSnapshot) {
    let att = Attitude {
        heading: rng.range(0.0, std::f64::consts::TAU),
        pitch: rng.range(-0.1, 0.1),
        roll: rng.range(-0.2, 0.2),
    };
    let c = att.c_o_n();
    let nav = Nav {
        c,
        v: Vector3::new(rng.range(-10.0, 10.0), rng.range(-10.0, 10.0), rng.range(-0.5, 0.5)),
        lat: rng.range(-1.3, 1.3),
        lon: rng.range(-3.1, 3.1),
        h: rng.range(-20.0, 50.0),
    };
    let snap = NavSnapshot {
        t: 0.0,
        lat: nav.lat,
        lon: nav.lon,
        h: nav.h,
        v_n: nav.v,
        c_b_n: nav.c,
        f_n: Vector3::new(0.0, 0.0, 9.8),
        w_ib_b: Vector3::zeros(),
    };
    (nav, snap)
}

fn true_of(nav: &Nav, x: &StateVector) -> (Nav, Vector3<f64>) {
    let phi = x.fixed_rows::<3>(ATT.idx).into_owned();
    let dv = x.fixed_rows::<3>(VEL.idx).into_owned();
    let dr = x.fixed_rows::<3>(POS.idx).into_owned();
    let current = Vector3::new(x[CUR.at(0)], x[CUR.at(1)], 0.0);
    (apply_errors(nav, &phi, &dv, &dr), current)
}

/// Check `lin` against the independent residual function `resid(x) = h(nav ⊖ x) − y`.
fn check<const M: usize, R: Fn(&StateVector) -> DVector<f64>>(
    lin: &Linearized<M>,
    x: &StateVector,
    resid: R,
    what: &str,
) {
    let nu = resid(x);
    for i in 0..M {
        assert!(
            (nu[i] - lin.nu[i]).abs() < 1e-9 * (1.0 + nu[i].abs()),
            "{what}: ν[{i}] {} vs {}",
            lin.nu[i],
            nu[i]
        );
    }
    let mut h_num = SMatrix::<f64, M, N>::zeros();
    for j in 0..N {
        let d = step_of(j);
        let mut xp = *x;
        let mut xm = *x;
        xp[j] += d;
        xm[j] -= d;
        let col = -(resid(&xp) - resid(&xm)) / (2.0 * d);
        for i in 0..M {
            h_num[(i, j)] = col[i];
        }
    }
    for i in 0..M {
        let scale = lin.H.row(i).abs().max().max(h_num.row(i).abs().max());
        for j in 0..N {
            let err = (lin.H[(i, j)] - h_num[(i, j)]).abs();
            assert!(
                err <= 1e-6 * scale,
                "{what}: H[{i},{j}] = {} vs numerical {}",
                lin.H[(i, j)],
                h_num[(i, j)]
            );
        }
    }
}

fn random_x(rng: &mut Rng) -> StateVector {
    let mut x = StateVector::zeros();
    for i in 0..3 {
        x[ATT.at(i)] = rng.gauss() * 1e-3;
        x[VEL.at(i)] = rng.gauss() * 0.1;
        x[POS.at(i)] = rng.gauss() * 5.0;
    }
    x[CUR.at(0)] = rng.gauss() * 0.3;
    x[CUR.at(1)] = rng.gauss() * 0.3;
    x
}

#[test]
fn measurement_jacobians_match_central_differences() {
    let mut rng = Rng::new(7);
    let cfg = EstimatorConfig {
        c_b_o: Mounting::from_angles(0.02, -0.01, 0.015).c_b_o,
        ..EstimatorConfig::default()
    };
    let noise = cfg.measurement_noise;
    for case in 0..50 {
        let (nav, snap) = computed_nav(&mut rng);
        // Half the cases at x̂ = 0 (just after feedback), half at a random x̂.
        let x = if case % 2 == 0 { StateVector::zeros() } else { random_x(&mut rng) };
        let (m_lat, m_lon) = metric(nav.lat, nav.h);

        let (y_lat, y_lon, y_h) = (nav.lat + 1e-6, nav.lon - 2e-6, nav.h + 3.0);
        let lin = measurement::gnss_position(&snap, &x, (y_lat, y_lon, y_h), None, &noise).expect("valid");
        check(
            &lin,
            &x,
            |x| {
                let (t, _) = true_of(&nav, x);
                DVector::from_vec(vec![wrap_pi(t.lon - y_lon) * m_lon, (t.lat - y_lat) * m_lat, t.h - y_h])
            },
            "gnss position",
        );

        let y_v = nav.v + Vector3::new(0.1, -0.2, 0.05);
        let lin = measurement::gnss_velocity(&snap, &x, &y_v, Some(0.1), &noise).expect("valid");
        check(
            &lin,
            &x,
            |x| DVector::from_column_slice((true_of(&nav, x).0.v - y_v).as_slice()),
            "gnss velocity",
        );

        // The log measures the ground velocity minus the current in ship axes:
        // ship axes in n are C_b^n (C_b^o)ᵀ applied to x_o (starboard), y_o (bow).
        let ship = |x: &StateVector| {
            let (t, cur) = true_of(&nav, x);
            let c_o_n: Matrix3<f64> = t.c * cfg.c_b_o.transpose();
            let w = t.v - cur;
            (c_o_n.column(1).dot(&w), c_o_n.column(0).dot(&w))
        };
        let (y_long, y_trans) = (7.3, -0.4);
        let lin = measurement::log_one_component(&snap, &x, y_long, &cfg, 1.0).expect("valid");
        check(&lin, &x, |x| DVector::from_vec(vec![ship(x).0 - y_long]), "log one");
        let lin = measurement::log_two_component(&snap, &x, (y_long, y_trans), &cfg, 1.0).expect("valid");
        check(
            &lin,
            &x,
            |x| {
                let (l, t) = ship(x);
                DVector::from_vec(vec![l - y_long, t - y_trans])
            },
            "log two",
        );

        let lin = measurement::height(&snap, &x, 0.0, &noise).expect("valid");
        check(&lin, &x, |x| DVector::from_vec(vec![true_of(&nav, x).0.h]), "height");
    }
}

#[test]
fn two_component_log_reduces_to_paper_eq3() {
    // method.md eq. 3: z_VE = V_E − V_L sinK ≈ δV_E − V_N α + V_TE,
    //                  z_VN = V_N − V_L cosK ≈ δV_N + V_E α + V_TN.
    // For a level ship the ship-axis rows rotate into those E/N rows:
    // z_n ≈ [stbd' bow'] [ẑ_trans; ẑ_long] (v' = bow'(bow'·v') + stbd'(stbd'·v')).
    let k: f64 = 0.5;
    let vl = 10.0;
    let c = Attitude { heading: k, pitch: 0.0, roll: 0.0 }.c_o_n();
    let snap = NavSnapshot {
        t: 0.0,
        lat: 1.0,
        lon: 0.0,
        h: 0.0,
        v_n: Vector3::new(vl * k.sin(), vl * k.cos(), 0.0),
        c_b_n: c,
        f_n: Vector3::zeros(),
        w_ib_b: Vector3::zeros(),
    };
    let cfg = EstimatorConfig::default();
    let lin =
        measurement::log_two_component(&snap, &StateVector::zeros(), (vl, 0.0), &cfg, 1.0).expect("valid");
    let bow = c.column(1).into_owned();
    let stbd = c.column(0).into_owned();
    let h_en = |comp: usize, j: usize| bow[comp] * lin.H[(0, j)] + stbd[comp] * lin.H[(1, j)];
    let (ve, vn) = (snap.v_n.x, snap.v_n.y);
    let expect = [
        // (row E/N, state, coefficient) from eq. 3
        (0, VEL.at(0), 1.0),
        (0, VEL.at(1), 0.0),
        (0, ATT.at(2), -vn),
        (0, CUR.at(0), 1.0),
        (0, CUR.at(1), 0.0),
        (1, VEL.at(0), 0.0),
        (1, VEL.at(1), 1.0),
        (1, ATT.at(2), ve),
        (1, CUR.at(0), 0.0),
        (1, CUR.at(1), 1.0),
    ];
    for (row, j, want) in expect {
        assert!((h_en(row, j) - want).abs() < 1e-9, "row {row} state {j}: {} vs eq.3 {want}", h_en(row, j));
    }
}

#[test]
fn one_component_log_has_no_sideslip_error_unlike_the_eq3_form() {
    // A ship heading K with a 6° drift angle (method.md: up to ~6° in a turn):
    // its velocity through the water points 6° off the bow. A log along the bow
    // reads the along-bow component of the flow, V cos 6°. With zero nav errors
    // and the true current in the state, our projection model must predict the
    // reading exactly (ν = 0), whereas eq. 3's 2-D form, which assumes the water
    // velocity along the bow, is off by V sin 6° ≈ 1.05 m/s (docs/error-model.md §9).
    let (k, beta, speed) = (0.7f64, 6f64.to_radians(), 10.0);
    let current = Vector3::new(0.2, -0.15, 0.0);
    let v_water = speed * Vector3::new((k + beta).sin(), (k + beta).cos(), 0.0);
    let v_ground = v_water + current;
    let reading = speed * beta.cos();
    let c = Attitude { heading: k, pitch: 0.0, roll: 0.0 }.c_o_n();
    let snap = NavSnapshot {
        t: 0.0,
        lat: 1.0,
        lon: 0.0,
        h: 0.0,
        v_n: v_ground,
        c_b_n: c,
        f_n: Vector3::zeros(),
        w_ib_b: Vector3::zeros(),
    };
    let mut x = StateVector::zeros();
    x[CUR.at(0)] = current.x;
    x[CUR.at(1)] = current.y;
    let lin =
        measurement::log_one_component(&snap, &x, reading, &EstimatorConfig::default(), 1.0).expect("valid");
    assert!(lin.nu[0].abs() < 1e-12, "ν = {}", lin.nu[0]);
    // Eq. 3: z = V − V_L [sinK, cosK] − V_T.
    let z_eq3 = (v_ground - current).xy() - reading * nalgebra::Vector2::new(k.sin(), k.cos());
    assert!((z_eq3.norm() - speed * beta.sin()).abs() < 1e-9, "eq. 3 residual {}", z_eq3.norm());
}
