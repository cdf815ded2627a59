//! `exact_product`: the sparse products return nalgebra's dense products bit for
//! bit (the expected value is nalgebra's own `a * b`), over random matrices with
//! zero blocks, scattered `+0`/`−0` entries, cancelling sums and the filter's
//! real Φ, Q_c and `T`.

use estimator::error_model::{augmented_system_matrix, continuous_noise, discretize_augmented};
use estimator::exact_product::{
    mul_top_rows_t, report_covariance, rhs_sparse, top_rows_congruence, top_rows_mul,
};
use estimator::state::{AugMatrix, report_matrix};
use estimator::{EstimatorConfig, NavSnapshot};
use nalgebra::{Matrix3, SMatrix, Vector3};

/// xorshift64*: a fixed, dependency-free sequence.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn uniform(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// A value that is often exactly ±0, sometimes 1, sometimes a small integer
    /// (so that sums cancel exactly), else a random magnitude over 1e±6.
    fn entry(&mut self, zero_share: f64) -> f64 {
        let u = self.uniform();
        if u < zero_share * 0.5 {
            0.0
        } else if u < zero_share {
            -0.0
        } else if u < zero_share + 0.05 {
            1.0
        } else if u < zero_share + 0.15 {
            (self.next() % 5) as f64 - 2.0
        } else {
            let m = 10f64.powf(12.0 * self.uniform() - 6.0);
            if self.next() & 1 == 0 { m } else { -m }
        }
    }
    fn matrix<const R: usize, const C: usize>(&mut self, zero_share: f64) -> SMatrix<f64, R, C> {
        SMatrix::from_fn(|_, _| self.entry(zero_share))
    }
}

fn same_bits<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> bool {
    a.iter().zip(b.iter()).all(|(x, y)| x.to_bits() == y.to_bits())
}

#[test]
fn rhs_sparse_is_nalgebras_product_bit_for_bit() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    for round in 0..400 {
        let share = [0.0, 0.3, 0.7, 0.95][round % 4];
        let a: SMatrix<f64, 25, 25> = rng.matrix(share);
        let b: SMatrix<f64, 25, 25> = rng.matrix(share);
        assert!(same_bits(&rhs_sparse(&a, &b), &(a * b)), "round {round}");
        let a3: SMatrix<f64, 3, 25> = rng.matrix(share);
        let b3: SMatrix<f64, 25, 3> = rng.matrix(share);
        assert!(same_bits(&rhs_sparse(&a3, &b3), &(a3 * b3)), "round {round} (3x25·25x3)");
        assert!(same_bits(&rhs_sparse(&b3, &a3), &(b3 * a3)), "round {round} (25x3·3x25)");
    }
}

#[test]
fn report_covariance_is_nalgebras_t_p_tt_bit_for_bit() {
    let t = report_matrix();
    let mut rng = Rng(0xD1B5_4A32_D192_ED03);
    for round in 0..400 {
        let share = [0.0, 0.3, 0.7, 0.95][round % 4];
        let m: AugMatrix = rng.matrix(share);
        assert!(same_bits(&report_covariance(&m), &(t * m * t.transpose())), "round {round}");
        let s = 0.5 * (m + m.transpose());
        assert!(same_bits(&report_covariance(&s), &(t * s * t.transpose())), "round {round} (symmetric)");
    }
    // A row and column of −0 in a matrix of −1 (every sign bit set): −0 results.
    let mut m3: AugMatrix = SMatrix::from_element(-1.0);
    m3.column_mut(4).fill(-0.0);
    m3.row_mut(4).fill(-0.0);
    m3.column_mut(20).fill(-0.0);
    m3.row_mut(20).fill(-0.0);
    let y = t * m3 * t.transpose();
    assert_eq!(y[(4, 4)].to_bits(), (-0.0f64).to_bits());
    assert!(same_bits(&report_covariance(&m3), &y));
    let mut m4 = m3;
    m4[(7, 3)] = f64::INFINITY;
    let (x4, y4) = (report_covariance(&m4), t * m4 * t.transpose());
    assert!(x4.iter().zip(y4.iter()).all(|(p, q)| p.to_bits() == q.to_bits() || (p.is_nan() && q.is_nan())));
}

#[test]
fn non_finite_inputs_give_nalgebras_nan_and_inf() {
    let mut rng = Rng(7);
    let mut a: SMatrix<f64, 25, 25> = rng.matrix(0.7);
    let b: SMatrix<f64, 25, 25> = rng.matrix(0.7);
    a[(3, 4)] = f64::INFINITY;
    a[(5, 6)] = f64::NAN;
    let (x, y) = (rhs_sparse(&a, &b), a * b);
    assert!(x.iter().zip(y.iter()).all(|(p, q)| p.to_bits() == q.to_bits() || (p.is_nan() && q.is_nan())));
}

/// A ship under way at 59.9° N (course ≈ 30°, body axes turned 36.9° about the
/// vertical), body rate `w_ib_b`:
/// every block of the augmented Φ is populated.
fn moving_ship(w_ib_b: Vector3<f64>) -> NavSnapshot {
    NavSnapshot {
        t: 0.0,
        lat: 59.9f64.to_radians(),
        lon: 30.3f64.to_radians(),
        h: 3.0,
        v_n: Vector3::new(4.8, 8.4, 0.01),
        c_b_n: Matrix3::new(0.8, -0.6, 0.0, 0.6, 0.8, 0.0, 0.0, 0.0, 1.0),
        f_n: Vector3::new(0.01, -0.02, 9.819),
        w_ib_b,
    }
}

#[test]
fn the_filters_own_matrices_give_the_dense_bits() {
    // Φ, Q_c of the augmented model at a moving ship, a full random symmetric P
    // and one with the zero rows of an unobserved state: Φ P, T P Tᵀ, Φ Q_c Φᵀ.
    let nav = moving_ship(Vector3::new(1e-5, 2e-5, 1e-3));
    let q = EstimatorConfig::default().process_noise;
    let (phi, _) = discretize_augmented(&nav, &q, 1.0);
    let f = augmented_system_matrix(&nav, &q);
    let qc = continuous_noise(&nav, &q);
    let mut rng = Rng(42);
    for round in 0..50 {
        let m: AugMatrix = rng.matrix(0.0);
        let mut p = m * m.transpose() * 1e-6;
        if round % 2 == 1 {
            p.row_mut(15).fill(0.0);
            p.column_mut(15).fill(0.0);
        }
        let p = 0.5 * (p + p.transpose());
        let t = report_matrix();
        assert!(same_bits(&report_covariance(&p), &(t * p * t.transpose())), "round {round}");
        assert!(same_bits(&rhs_sparse(&phi, &p), &(phi * p)), "round {round}");
    }
    let fdt = f * 1.0;
    assert!(same_bits(&rhs_sparse(&(0.5 * fdt), &fdt), &(0.5 * fdt * fdt)));
    assert!(same_bits(&rhs_sparse(&rhs_sparse(&phi, &qc), &phi.transpose()), &(phi * qc * phi.transpose())));
}

#[test]
fn all_negative_zero_terms_give_negative_zero_like_nalgebra() {
    // A row of −0 against a positive column: every term is −0, nalgebra's fold
    // is −0; one +0 term among them makes it +0.
    let mut rng = Rng(11);
    let mut a: SMatrix<f64, 25, 25> = rng.matrix(0.5);
    let mut b: SMatrix<f64, 25, 25> = rng.matrix(0.5);
    a.row_mut(2).fill(-0.0);
    b.column_mut(3).fill(1.5);
    b.column_mut(4).fill(1.5);
    a[(2, 7)] = 0.0;
    b.column_mut(5).fill(-0.0);
    let (x, y) = (rhs_sparse(&a, &b), a * b);
    assert_eq!(y[(2, 3)].to_bits(), 0.0f64.to_bits(), "one +0 term");
    a[(2, 7)] = -0.0;
    let (x2, y2) = (rhs_sparse(&a, &b), a * b);
    assert_eq!(y2[(2, 3)].to_bits(), (-0.0f64).to_bits(), "all terms −0");
    assert!(same_bits(&x, &y) && same_bits(&x2, &y2));
}

#[test]
fn top_rows_products_are_nalgebras_bit_for_bit() {
    // Random A with rows 9.. diagonal (the shape of Φ and F), random and
    // sparse B, ±0 and cancelling entries; and an A that is not of that shape
    // (nalgebra's product).
    let mut rng = Rng(0xA5A5_5A5A_1234_5678);
    for round in 0..400 {
        let share = [0.0, 0.3, 0.7, 0.95][round % 4];
        let mut a: AugMatrix = rng.matrix(share);
        for i in 9..25 {
            for k in 0..25 {
                if k != i {
                    a[(i, k)] = if rng.next() & 1 == 0 { 0.0 } else { -0.0 };
                }
            }
        }
        let b: AugMatrix = rng.matrix(share);
        assert!(same_bits(&top_rows_mul::<9, 25>(&a, &b), &(a * b)), "round {round}");
        assert!(same_bits(&mul_top_rows_t::<9, 25>(&b, &a), &(b * a.transpose())), "round {round}");
        assert!(same_bits(&top_rows_congruence::<9, 25>(&a, &b), &(a * b * a.transpose())), "round {round}");
        let mut a2 = a;
        a2[(20, 3)] = 1.5;
        assert!(
            same_bits(&top_rows_congruence::<9, 25>(&a2, &b), &(a2 * b * a2.transpose())),
            "round {round}"
        );
    }
    // The filter's own Φ (moving ship) against a covariance with a zero state.
    let nav = moving_ship(Vector3::zeros());
    let (phi, _) = discretize_augmented(&nav, &EstimatorConfig::default().process_noise, 1.0);
    let m: AugMatrix = rng.matrix(0.0);
    let mut p = m * m.transpose();
    p.row_mut(16).fill(0.0);
    p.column_mut(16).fill(-0.0);
    assert!(same_bits(&top_rows_congruence::<9, 25>(&phi, &p), &(phi * p * phi.transpose())));
    // Shapes where the check must refuse: diagonal below is false for a full A.
    let full: AugMatrix = rng.matrix(0.0);
    assert!(same_bits(&top_rows_mul::<9, 25>(&full, &p), &(full * p)));
}
