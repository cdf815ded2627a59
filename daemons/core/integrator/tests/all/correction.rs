//! Test 7: full-state feedback restores the true state.
use crate::common;

use integrator::{Integrator, IntegratorConfig, NavCorrection, NavSolution};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use shared_types::conventions::{Attitude, skew};

fn truth() -> NavSolution {
    NavSolution {
        t: 10.0,
        lat: 0.9,
        lon: 3.1,
        h: 12.0,
        v_n: Vector3::new(3.0, -7.0, 0.2),
        q_b_n: UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
            Attitude::from_degrees(123.0, 4.0, -7.0).c_o_n(),
        )),
    }
}

#[test]
fn correction_from_a_known_error_restores_the_truth() {
    let tr = truth();
    let err = NavCorrection {
        phi_n: Vector3::new(2e-3, -1e-3, 0.05),
        dv_n: Vector3::new(0.3, -0.2, 0.01),
        d_lat: 1e-5,
        d_lon: 0.1, // crosses ±π: lon 3.1 + 0.1 wraps
        d_h: -4.0,
    };
    // Computed state built here from the definitions (errors = computed − true,
    // C' = R(−φ) C, R by Rodrigues' formula), not by the library.
    let c_true = tr.q_b_n.to_rotation_matrix().into_inner();
    let c_comp = Rotation3::from_scaled_axis(-err.phi_n).into_inner() * c_true;
    let lon = tr.lon + err.d_lon - 2.0 * std::f64::consts::PI;
    let computed = NavSolution {
        lat: tr.lat + err.d_lat,
        lon,
        h: tr.h + err.d_h,
        v_n: tr.v_n + err.dv_n,
        q_b_n: UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(c_comp)),
        ..tr
    };
    let mut nav = Integrator::new(IntegratorConfig::default(), computed);
    nav.apply_correction(&err);
    let s = nav.solution();
    assert!((nav.c_b_n() - c_true).abs().max() < 1e-12);
    assert!((s.v_n - tr.v_n).norm() < 1e-12);
    assert!((s.lat - tr.lat).abs() < 1e-12 && (s.lon - tr.lon).abs() < 1e-12 && (s.h - tr.h).abs() < 1e-12);
    // The library's own error constructors agree with the definitions.
    let back = NavCorrection::between(&computed, &tr);
    assert!((back.phi_n - err.phi_n).norm() < 1e-12 && (back.d_lon - err.d_lon).abs() < 1e-12);
    let c = err.corrupt(&tr);
    assert!((c.q_b_n.to_rotation_matrix().into_inner() - c_comp).abs().max() < 1e-12);
}

#[test]
fn small_errors_follow_the_first_order_convention() {
    // C' = (I − [φ×]) C to first order: the residual is O(|φ|²).
    let tr = truth();
    let phi = Vector3::new(1e-6, -2e-6, 3e-6);
    let c = NavCorrection { phi_n: phi, ..Default::default() }.corrupt(&tr);
    let c_true = tr.q_b_n.to_rotation_matrix().into_inner();
    let first_order = (Matrix3::identity() - skew(&phi)) * c_true;
    assert!((c.q_b_n.to_rotation_matrix().into_inner() - first_order).abs().max() < 1e-11);
    assert!(
        (common::attitude_error(&c.q_b_n.to_rotation_matrix().into_inner(), &c_true) - phi).norm() < 1e-15
    );
}
