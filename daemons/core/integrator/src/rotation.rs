//! Rotation vector ↔ quaternion, exact for any angle and accurate near zero.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// Quaternion of the rotation by the rotation vector `phi` (angle `|phi|` about
/// `phi/|phi|`): `[cos(|φ|/2), sin(|φ|/2)/|φ| · φ]` (Savage, "Strapdown Analytics",
/// eq. 3.2.2.1-8). Below |φ| = 1e-5 the Taylor series (error < 1e-22) avoids 0/0.
#[must_use]
pub fn quat_from_rotation_vector(phi: &Vector3<f64>) -> UnitQuaternion<f64> {
    let a2 = phi.norm_squared();
    let (w, s) = if a2 < 1e-10 {
        (1.0 - a2 / 8.0 + a2 * a2 / 384.0, 0.5 - a2 / 48.0 + a2 * a2 / 3840.0)
    } else {
        let a = a2.sqrt();
        let (sn, cs) = (0.5 * a).sin_cos();
        (cs, sn / a)
    };
    UnitQuaternion::new_unchecked(Quaternion::new(w, s * phi.x, s * phi.y, s * phi.z))
}

/// Rotation vector of a unit quaternion, angle in `[0, π]`.
#[must_use]
pub fn rotation_vector_from_quat(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    // Take the representative with w ≥ 0 so that the angle is at most π.
    let (w, v) = if q.w < 0.0 { (-q.w, -q.imag()) } else { (q.w, q.imag()) };
    let s = v.norm();
    if s < 1e-10 {
        // angle/sin(angle/2) → 2(1 + s²/6) for small s = sin(angle/2).
        return v * (2.0 * (1.0 + s * s / 6.0));
    }
    let angle = 2.0 * s.atan2(w);
    v * (angle / s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_nalgebra_and_round_trips() {
        // Independent reference: nalgebra's axis-angle constructor.
        for phi in [
            Vector3::new(0.3, -0.2, 1.1),
            Vector3::new(1e-7, 2e-7, -3e-7),
            Vector3::new(0.0, 3.0, 0.0),
            Vector3::new(2e-6, 0.0, 5e-6),
        ] {
            let q = quat_from_rotation_vector(&phi);
            let r = UnitQuaternion::from_scaled_axis(phi);
            assert!(q.angle_to(&r) < 1e-15, "{phi}");
            assert!((q.norm() - 1.0).abs() < 1e-15);
            assert!((rotation_vector_from_quat(&q) - phi).norm() < 1e-15 * (1.0 + phi.norm()));
        }
        assert_eq!(quat_from_rotation_vector(&Vector3::zeros()), UnitQuaternion::identity());
    }
}
