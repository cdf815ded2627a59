//! Attitude from vector observations: TRIAD and the SVD solution of Wahba's problem.
//!
//! Both return `C_b^n` such that `r_n ≈ C_b^n · r_b` for the given pairs.

use crate::error::AlignError;
use nalgebra::{Matrix3, Vector3};

/// Smallest sine of the angle between the two TRIAD vectors accepted (2e-5°; the inertial-frame vectors are only Ω cosφ t/4 apart).
pub const MIN_TRIAD_SINE: f64 = 1e-7;

fn triad_frame(a: &Vector3<f64>, b: &Vector3<f64>) -> Option<Matrix3<f64>> {
    let u1 = a.try_normalize(0.0)?;
    let u2 = a.cross(b);
    let s = u2.norm() / (a.norm() * b.norm());
    if !(s > MIN_TRIAD_SINE) {
        return None;
    }
    let u2 = u2 / u2.norm();
    let u3 = u1.cross(&u2);
    Some(Matrix3::from_columns(&[u1, u2, u3]))
}

/// TRIAD (Black 1964; Shuster & Oh, J. Guidance 4(1) 1981, eq. 2–9): the first pair
/// is matched exactly, the second only fixes the rotation about the first.
/// Error if a vector is zero or the two are within `asin(MIN_TRIAD_SINE)` of parallel.
pub fn triad(
    first_b: &Vector3<f64>,
    second_b: &Vector3<f64>,
    first_n: &Vector3<f64>,
    second_n: &Vector3<f64>,
) -> Result<Matrix3<f64>, AlignError> {
    let degenerate = |frame: &str| AlignError::Degenerate {
        what: "TRIAD",
        detail: format!(
            "the {frame}-frame vectors are zero or parallel (sine of their angle < {MIN_TRIAD_SINE})"
        ),
    };
    let mb = triad_frame(first_b, second_b).ok_or_else(|| degenerate("body"))?;
    let mn = triad_frame(first_n, second_n).ok_or_else(|| degenerate("reference"))?;
    Ok(mn * mb.transpose())
}

/// Wahba's problem, `min Σ wᵢ |r_nᵢ − C r_bᵢ|²` over rotations C, by the SVD of the
/// attitude profile matrix `B = Σ wᵢ r_nᵢ r_bᵢᵀ` (Markley, J. Astronaut. Sci. 36(3)
/// 1988): `C = U diag(1, 1, det U det V) Vᵀ`. Give unit vectors with comparable
/// weights: the SVD resolves the small singular values only to ~1e-16 of the largest,
/// and a nearly rank-one B loses the rotation about its dominant direction (measured).
/// Error if the pairs do not span two
/// directions (the second singular value below `1e-9` of the first).
pub fn wahba(pairs: &[(Vector3<f64>, Vector3<f64>, f64)]) -> Result<Matrix3<f64>, AlignError> {
    let mut b = Matrix3::zeros();
    for (r_b, r_n, w) in pairs {
        b += *w * r_n * r_b.transpose();
    }
    let svd = b.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return Err(AlignError::Degenerate { what: "Wahba SVD", detail: "SVD did not converge".into() });
    };
    let mut s = svd.singular_values;
    // nalgebra sorts singular values in decreasing order; keep U, V consistent with that.
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| s[j].total_cmp(&s[i]));
    let u = Matrix3::from_columns(&[u.column(order[0]), u.column(order[1]), u.column(order[2])]);
    let v = Matrix3::from_columns(&[
        v_t.row(order[0]).transpose(),
        v_t.row(order[1]).transpose(),
        v_t.row(order[2]).transpose(),
    ]);
    s = Vector3::new(s[order[0]], s[order[1]], s[order[2]]);
    if !(s[1] > 1e-9 * s[0]) {
        return Err(AlignError::Degenerate {
            what: "Wahba SVD",
            detail: format!("the observations span one direction only (singular values {s:?})"),
        });
    }
    let d = (u.determinant() * v.determinant()).signum();
    Ok(u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * v.transpose())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    fn rot() -> Matrix3<f64> {
        Rotation3::from_euler_angles(0.3, -0.2, 2.1).into_inner()
    }

    #[test]
    fn triad_and_wahba_recover_a_known_rotation() {
        // Expected: the rotation that generated the reference vectors.
        let c = rot();
        let a = Vector3::new(0.1, 0.2, 9.8);
        let b = Vector3::new(3.0e-5, -5.0e-5, 4.0e-5);
        let t = triad(&a, &b, &(c * a), &(c * b)).expect("triad");
        assert!((t - c).norm() < 1e-12);
        // Unit vectors: the SVD is accurate for comparable singular values only (the
        // callers normalise, inertial.rs).
        let pairs: Vec<_> =
            [a, b, a.cross(&b)].iter().map(|v| (v.normalize(), c * v.normalize(), 1.0)).collect();
        let w = wahba(&pairs).expect("wahba");
        assert!((w - c).norm() < 1e-12, "{w} vs {c}");
    }

    #[test]
    fn parallel_vectors_are_refused() {
        let a = Vector3::new(0.0, 0.0, 1.0);
        assert!(matches!(triad(&a, &(2.0 * a), &a, &Vector3::x()), Err(AlignError::Degenerate { .. })));
        assert!(matches!(wahba(&[(a, a, 1.0), (2.0 * a, 2.0 * a, 1.0)]), Err(AlignError::Degenerate { .. })));
    }
}
