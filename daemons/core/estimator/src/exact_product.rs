//! Matrix products that skip the terms with a zero factor and still return the
//! bits of nalgebra's dense product (issue 22: the filter epoch's Φ, Q_d, the
//! Joseph update and `T P Tᵀ` are block-sparse, most of their dense products'
//! terms are `x · 0`).
//!
//! **Why the bits are the same.** nalgebra 0.35 multiplies fixed-size matrices
//! column by column (`gemm_uninit` → `gemv_uninit` → `axcpy`): entry `(i, c)`
//! of `A B` is the fold `t₀ + t₁ + … + t_{K−1}` in ascending `k`, with
//! `t_k = (1 · A[i,k]) · B[k,c]`, the first term stored without an addition.
//! When `A` is finite, a term with a zero factor is `±0`, and adding `±0` to a
//! nonzero partial sum returns it unchanged, while a zero partial sum followed
//! by a nonzero term gives that term either way. So the fold over only the terms
//! without a zero factor, in the same ascending order, equals the dense fold
//! whenever the result is not zero. A zero result has its sign fixed by IEEE 754
//! round-to-nearest: an exact cancellation gives `+0`, `+0 + (±0) = +0` and
//! `−0 + −0 = −0`, so the dense fold is `−0` exactly when every one of its terms
//! is `−0` and `+0` otherwise ([`zero_sign`], which stops at the first term
//! that is not `−0`). A non-finite `A` (`inf · 0 = NaN`) takes nalgebra's
//! product. No FMA is involved: Rust does not contract `a * b + c`.
//!
//! Used where the skipping pays (criterion, `benches/filter_step.rs`): the
//! discretisation's `F Δt · F Δt`, `Φ Q_c`, `(Φ Q_c) Φᵀ` ([`rhs_sparse`]), and the
//! reported covariance `T P Tᵀ` ([`report_covariance`], 1–2 additions an entry).
//! `Φ P Φᵀ` and the Joseph update stay nalgebra's: a general skip over Φ's
//! ~205 of 625 nonzeros measured slower than the dense product (3.6 against
//! 3.2 µs), whose SIMD loop has no branch.
//!
//! Tested bit for bit against nalgebra (tests/all/exact_product.rs), zero
//! patterns and signed zeros included.

use crate::state::{AugMatrix, N, N_AUG, StateMatrix, report_matrix, reported_index};
use nalgebra::SMatrix;

/// `A B`, bit-identical to nalgebra's `a * b`, skipping the columns `k` of `A`
/// whose factor `B[k, c]` is zero (the work scales with the nonzeros of `B`).
#[must_use]
pub fn rhs_sparse<const R: usize, const K: usize, const C: usize>(
    a: &SMatrix<f64, R, K>,
    b: &SMatrix<f64, K, C>,
) -> SMatrix<f64, R, C> {
    if !all_finite(a.as_slice()) {
        return a * b;
    }
    let mut out = SMatrix::<f64, R, C>::zeros();
    let a_s = a.as_slice();
    let b_s = b.as_slice();
    for c in 0..C {
        let b_col = &b_s[c * K..(c + 1) * K];
        let o_col = &mut out.as_mut_slice()[c * R..(c + 1) * R];
        let mut started = false;
        for (k, &bk) in b_col.iter().enumerate() {
            if bk == 0.0 {
                continue;
            }
            let a_col = &a_s[k * R..(k + 1) * R];
            if started {
                for (o, &x) in o_col.iter_mut().zip(a_col) {
                    *o += x * bk;
                }
            } else {
                for (o, &x) in o_col.iter_mut().zip(a_col) {
                    *o = x * bk;
                }
                started = true;
            }
        }
        for (i, o) in o_col.iter_mut().enumerate() {
            if *o == 0.0 {
                *o = zero_sign(a_s, b_col, R, i);
            }
        }
    }
    out
}

/// The dense fold's value for entry `i` of `A b_col` (column-major `A` with
/// `rows` rows) when that value is zero: `−0` if every term `A[i,k] · b[k]` is
/// `−0`, else `+0` (module docs).
fn zero_sign(a: &[f64], b_col: &[f64], rows: usize, i: usize) -> f64 {
    for (k, &bk) in b_col.iter().enumerate() {
        let t = a[k * rows + i] * bk;
        if t.to_bits() != (-0.0f64).to_bits() {
            return 0.0;
        }
    }
    -0.0
}

/// Every value finite (a branch-free fold over the storage: nalgebra's strided
/// `iter` cost more than the products it guards).
fn all_finite(v: &[f64]) -> bool {
    v.iter().fold(true, |ok, x| ok & x.is_finite())
}

/// Per reported state `r`: the augmented states that sum to it, `(r, its
/// Gauss–Markov part)`: the ones of row `r` of `report_matrix()` (state.rs).
const REPORT_ROWS: [(usize, Option<usize>); N] = {
    let mut rows = [(0, None); N];
    let mut r = 0;
    while r < N {
        rows[r] = (r, None);
        r += 1;
    }
    let mut i = N;
    while i < N_AUG {
        let r = reported_index(i);
        rows[r] = (r, Some(i));
        i += 1;
    }
    rows
};

/// The reported covariance `T P Tᵀ` (`T = report_matrix()`, whose rows hold one
/// or two ones), bit for bit nalgebra's `t * p * t.transpose()`: each entry of
/// `T P` and then of `(T P) Tᵀ` is one entry or the sum of two in the dense
/// fold's order (`1 · x = x` exactly, every other term `±0`; zero results by
/// the sign rule of the module docs). A non-finite `P` takes nalgebra's product.
#[must_use]
pub fn report_covariance(p: &AugMatrix) -> StateMatrix {
    if !all_finite(p.as_slice()) {
        let t = report_matrix();
        return t * p * t.transpose();
    }
    unit_congruence_with(&REPORT_ROWS, p)
}

fn unit_congruence_with<const R: usize, const K: usize>(
    rows: &[(usize, Option<usize>); R],
    p: &SMatrix<f64, K, K>,
) -> SMatrix<f64, R, R> {
    // The terms of T's row (ones at k1, k2) against x: 1 · x[k] at the ones,
    // +0 · x[k] elsewhere; the fold is −0 only if every term is (module docs),
    // i.e. x[k1], x[k2] are −0 and every x[k] has its sign bit set.
    let neg_zero = (-0.0f64).to_bits();
    let zero = |(k1, k2): (usize, Option<usize>), x: &dyn Fn(usize) -> f64| -> f64 {
        if x(k1).to_bits() != neg_zero || k2.is_some_and(|k2| x(k2).to_bits() != neg_zero) {
            return 0.0;
        }
        if (0..K).all(|k| x(k).is_sign_negative()) { -0.0 } else { 0.0 }
    };
    let p_s = p.as_slice();
    let mut tp = SMatrix::<f64, R, K>::zeros();
    for j in 0..K {
        let p_col = &p_s[j * K..(j + 1) * K];
        let o_col = &mut tp.as_mut_slice()[j * R..(j + 1) * R];
        for (o, &(k1, k2)) in o_col.iter_mut().zip(rows.iter()) {
            let v = match k2 {
                Some(k2) => p_col[k1] + p_col[k2],
                None => p_col[k1],
            };
            *o = if v == 0.0 { zero((k1, k2), &|k| p_col[k]) } else { v };
        }
    }
    let tp_s = tp.as_slice();
    let mut out = SMatrix::<f64, R, R>::zeros();
    for (c, &(k1, k2)) in rows.iter().enumerate() {
        let c1 = &tp_s[k1 * R..(k1 + 1) * R];
        let o_col = &mut out.as_mut_slice()[c * R..(c + 1) * R];
        match k2 {
            Some(k2) => {
                let c2 = &tp_s[k2 * R..(k2 + 1) * R];
                for ((o, &x), &y) in o_col.iter_mut().zip(c1).zip(c2) {
                    *o = x + y;
                }
            }
            None => o_col.copy_from_slice(c1),
        }
        for (r, o) in o_col.iter_mut().enumerate() {
            if *o == 0.0 {
                // Row r of T P against T's row c.
                *o = zero((k1, k2), &|j| tp_s[j * R + r]);
            }
        }
    }
    out
}

/// Whether every row of `a` from `TOP` on is diagonal (its off-diagonal entries
/// `±0`): Φ and F of the error model below the navigation errors (the sensor
/// parts and the current are constants or first-order Gauss–Markov processes).
fn diagonal_below<const TOP: usize, const D: usize>(a: &SMatrix<f64, D, D>) -> bool {
    let s = a.as_slice();
    let mut ok = TOP <= D;
    for k in 0..D {
        for i in TOP.max(k + 1)..D {
            ok &= s[k * D + i] == 0.0;
        }
        for i in TOP..k.min(D) {
            ok &= s[k * D + i] == 0.0;
        }
    }
    ok
}

/// `A B`, bit for bit nalgebra's `a * b`, for an `A` whose rows from `TOP` on
/// are diagonal: rows `0..TOP` are nalgebra's own product of those rows (the same
/// fold, entry by entry), every other row one term `A[i,i] B[i,c]` (the others
/// are `±0`; a zero result by [`zero_sign`]). Any other `A`, or a non-finite `B`,
/// takes nalgebra's product.
#[must_use]
pub fn top_rows_mul<const TOP: usize, const D: usize>(
    a: &SMatrix<f64, D, D>,
    b: &SMatrix<f64, D, D>,
) -> SMatrix<f64, D, D> {
    if !diagonal_below::<TOP, D>(a) || !all_finite(b.as_slice()) {
        return a * b;
    }
    let mut out = SMatrix::<f64, D, D>::zeros();
    out.fixed_rows_mut::<TOP>(0).copy_from(&(a.fixed_rows::<TOP>(0) * b));
    let a_s = a.as_slice();
    let b_s = b.as_slice();
    for c in 0..D {
        let b_col = &b_s[c * D..(c + 1) * D];
        let o_col = &mut out.as_mut_slice()[c * D..(c + 1) * D];
        for i in TOP..D {
            let v = a_s[i * D + i] * b_col[i];
            o_col[i] = if v == 0.0 { zero_sign(a_s, b_col, D, i) } else { v };
        }
    }
    out
}

/// `M Aᵀ`, bit for bit nalgebra's `m * a.transpose()`, for the `A` of
/// [`top_rows_mul`]: columns `0..TOP` by nalgebra's product with those rows of `A`
/// transposed, every other column one term `M[i,c] A[c,c]`. Any other `A`, or a
/// non-finite `M`, takes nalgebra's product.
#[must_use]
pub fn mul_top_rows_t<const TOP: usize, const D: usize>(
    m: &SMatrix<f64, D, D>,
    a: &SMatrix<f64, D, D>,
) -> SMatrix<f64, D, D> {
    if !diagonal_below::<TOP, D>(a) || !all_finite(m.as_slice()) {
        return m * a.transpose();
    }
    let mut out = SMatrix::<f64, D, D>::zeros();
    out.fixed_columns_mut::<TOP>(0).copy_from(&(m * a.fixed_rows::<TOP>(0).transpose()));
    let m_s = m.as_slice();
    let mut a_row = [0.0; D];
    let a_s = a.as_slice();
    for c in TOP..D {
        let acc = a_s[c * D + c];
        let m_col = &m_s[c * D..(c + 1) * D];
        let o_col = &mut out.as_mut_slice()[c * D..(c + 1) * D];
        let mut gathered = false;
        for (i, (o, &x)) in o_col.iter_mut().zip(m_col).enumerate() {
            let v = x * acc;
            *o = if v == 0.0 {
                if !gathered {
                    for (k, r) in a_row.iter_mut().enumerate() {
                        *r = a_s[k * D + c];
                    }
                    gathered = true;
                }
                zero_sign(m_s, &a_row, D, i)
            } else {
                v
            };
        }
    }
    out
}

/// `A B Aᵀ` as nalgebra's `a * b * a.transpose()`, bit for bit, for the `A` of
/// [`top_rows_mul`] (Φ P Φᵀ: 2 × 9/25 of the dense work).
#[must_use]
pub fn top_rows_congruence<const TOP: usize, const D: usize>(
    a: &SMatrix<f64, D, D>,
    b: &SMatrix<f64, D, D>,
) -> SMatrix<f64, D, D> {
    mul_top_rows_t::<TOP, D>(&top_rows_mul::<TOP, D>(a, b), a)
}
