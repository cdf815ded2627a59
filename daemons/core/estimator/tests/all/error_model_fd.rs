//! F against the nonlinear error dynamics: propagate a true and a perturbed
//! computed state with the test's own RK4 mechanization (common.rs) and compare
//! δx(T) with Φ(T) δx(0), Φ(T) the product of the filter's per-step transitions.
//!
//! Scenario (exercises every coupling): 60°N, 10 m/s at heading 30° with 0.3 m/s
//! climb, turning at 1°/s, rolling 6°/6 s and pitching 2°/12 s, T = 60 s.
//! Expected agreement: the residual is second order in δx(0) (perturbations
//! chosen so that |Fδx| terms dominate by ≥ 1e4) plus the O(Δt²) error of the
//! midpoint rule for the time-varying F (Δt = 0.05 s); tolerance 1e-3 of each
//! block's response plus an absolute floor per block (largest ratio seen:
//! 6e-4; dropping the factor 2 of the Coriolis term or the free-air gravity
//! gradient makes the test fail).

use crate::common::{Nav, nav_error, rk4, snapshot};
use estimator::error_model::{discretize, system_matrix};
use estimator::state::{ATT, BIAS, BLOCKS, CUR, DRIFT, N, POS, StateMatrix, VEL};
use nalgebra::{SVector, Vector3};
use shared_types::conventions::{Attitude, skew};
use shared_types::earth;

const T: f64 = 60.0;
const DT: f64 = 0.05;

fn sensors(t: f64) -> (Vector3<f64>, Vector3<f64>) {
    let (ar, wr) = (6f64.to_radians(), std::f64::consts::TAU / 6.0);
    let (ap, wp) = (2f64.to_radians(), std::f64::consts::TAU / 12.0);
    // Body rates: pitch about x, roll about y, a starboard turn about −z, plus a
    // constant Earth-rate-sized term; specific force ≈ gravity plus a small
    // time-varying part (the trajectory need not be a real ship, only smooth).
    let w = Vector3::new(ap * wp * (wp * t).cos(), ar * wr * (wr * t).cos(), -1f64.to_radians())
        + Vector3::new(1e-5, 3e-5, 6e-5);
    let f = Vector3::new(0.05 * (0.3 * t).sin(), 0.1 * (0.2 * t).cos(), 9.819 + 0.02 * (0.5 * t).sin());
    (w, f)
}

fn initial() -> Nav {
    let att = Attitude { heading: 30f64.to_radians(), pitch: 0.0, roll: 0.0 };
    let k = att.heading;
    Nav {
        c: att.c_o_n(),
        v: Vector3::new(10.0 * k.sin(), 10.0 * k.cos(), 0.3),
        lat: 60f64.to_radians(),
        lon: 0.5,
        h: 10.0,
    }
}

/// δx(T) of the nonlinear pair for initial error `dx0` (drift/bias added to the
/// computed run's sensors).
fn nonlinear(dx0: &SVector<f64, N>) -> SVector<f64, N> {
    let truth0 = initial();
    let phi = dx0.fixed_rows::<3>(ATT.idx).into_owned();
    let dv = dx0.fixed_rows::<3>(VEL.idx).into_owned();
    let dr = dx0.fixed_rows::<3>(POS.idx).into_owned();
    let drift = dx0.fixed_rows::<3>(DRIFT.idx).into_owned();
    let bias = dx0.fixed_rows::<3>(BIAS.idx).into_owned();
    // Computed = true with the error added (C' = (I − [φ×])C, v' = v + δv, and the
    // position in metres with the metric at the computed point: a fixed point).
    let mut comp = truth0;
    comp.h = truth0.h + dr.z;
    for _ in 0..4 {
        comp.lat = truth0.lat + dr.y / (earth::radii(comp.lat).meridian + comp.h);
    }
    comp.lon = truth0.lon + dr.x / ((earth::radii(comp.lat).prime_vertical + comp.h) * comp.lat.cos());
    comp.c = (nalgebra::Matrix3::identity() - skew(&phi)) * truth0.c;
    comp.v = truth0.v + dv;
    let mut truth = truth0;
    let mut t = 0.0;
    let comp_sensors = |t: f64| {
        let (w, f) = sensors(t);
        (w + drift, f + bias)
    };
    while t < T - 1e-9 {
        truth = rk4(&truth, t, DT, &sensors);
        comp = rk4(&comp, t, DT, &comp_sensors);
        t += DT;
    }
    let e = nav_error(&comp, &truth);
    let mut dx = *dx0;
    dx.fixed_rows_mut::<9>(ATT.idx).copy_from(&e);
    dx
}

/// Φ(T) from the filter's F at the midpoints of the (unperturbed) trajectory.
fn linear_transition() -> StateMatrix {
    let mut s = initial();
    let mut t = 0.0;
    let mut phi = StateMatrix::identity();
    while t < T - 1e-9 {
        let mid = rk4(&s, t, 0.5 * DT, &sensors);
        let (w, f) = sensors(t + 0.5 * DT);
        let (step, _) = discretize(&system_matrix(&snapshot(&mid, t, &w, &f)), &StateMatrix::zeros(), DT);
        phi = step * phi;
        s = rk4(&s, t, DT, &sensors);
        t += DT;
    }
    phi
}

#[test]
fn transition_matches_nonlinear_error_propagation() {
    let phi = linear_transition();
    // Perturbation per block, and the size below which a response is noise.
    let pert = [1e-6, 1e-4, 0.1, 1e-8, 1e-6, 1e-3];
    let floor = [1e-12, 1e-10, 1e-7, 1e-20, 1e-20, 1e-20];
    let zero = nonlinear(&SVector::zeros());
    assert!(zero.norm() == 0.0, "identical runs must give zero error");
    for (bk, b) in BLOCKS.iter().enumerate() {
        if *b == CUR {
            // The current has no dynamics and does not drive the nav errors.
            for j in b.idx..b.end() {
                let mut e = SVector::<f64, N>::zeros();
                e[j] = 1.0;
                assert!((phi.column(j) - e).norm() == 0.0, "current column {j}");
            }
            continue;
        }
        for j in b.idx..b.end() {
            let mut dx0 = SVector::<f64, N>::zeros();
            dx0[j] = pert[bk];
            let nl = nonlinear(&dx0);
            let lin = phi * dx0;
            for (rk, rb) in BLOCKS.iter().enumerate() {
                let a = nl.rows(rb.idx, rb.dof);
                let l = lin.rows(rb.idx, rb.dof);
                let err = (a - l).norm();
                let tol = 1e-3 * a.norm() + floor[rk];
                assert!(
                    err <= tol,
                    "column {j} (block {bk}) → rows of block {rk}: |nonlinear − Φδx| = {err:.3e} > {tol:.3e}\n  nl {}\n  lin {}",
                    a.transpose(),
                    l.transpose()
                );
            }
        }
    }
}
