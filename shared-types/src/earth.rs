//! WGS-84 Earth model: ellipsoid, radii of curvature, Somigliana normal gravity
//! with a height correction, Earth rate and transport rate in ENU axes.
//!
//! Source: NIMA TR8350.2, "Department of Defense World Geodetic System 1984",
//! 3rd ed., 2000 (constants: Table 3.1 and 3.3; normal gravity: eq. 4-1;
//! gravity above the ellipsoid: eq. 4-3).

use nalgebra::Vector3;

/// Semi-major axis a [m].
pub const A: f64 = 6_378_137.0;
/// Flattening f.
pub const F: f64 = 1.0 / 298.257_223_563;
/// Semi-minor axis b = a(1 − f) [m].
pub const B: f64 = A * (1.0 - F);
/// First eccentricity squared e² = f(2 − f).
pub const E2: f64 = F * (2.0 - F);
/// Angular velocity of the Earth Ω [rad/s].
pub const OMEGA_E: f64 = 7.292_115e-5;
/// Geocentric gravitational constant GM [m³/s²].
pub const GM: f64 = 3.986_004_418e14;
/// Normal gravity at the equator γ_e [m/s²].
pub const GAMMA_E: f64 = 9.780_325_335_9;
/// Normal gravity at the poles γ_p [m/s²].
pub const GAMMA_P: f64 = 9.832_184_937_8;
/// Somigliana's constant k = (b γ_p)/(a γ_e) − 1.
pub const SOMIGLIANA_K: f64 = 0.001_931_852_652_41;
/// m = ω²a²b/GM (TR8350.2 Table 3.3).
pub const M: f64 = 0.003_449_786_506_84;
/// Mean radius of the Earth used where the paper neglects the ellipticity [m]:
/// R₁ = (2a + b)/3.
pub const R_MEAN: f64 = (2.0 * A + B) / 3.0;

/// Radii of curvature at a latitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Radii {
    /// Meridian radius R_M (north–south curvature) [m].
    pub meridian: f64,
    /// Prime-vertical radius R_N (east–west curvature) [m].
    pub prime_vertical: f64,
}

/// Meridian and prime-vertical radii of curvature at geodetic latitude `lat` (rad):
/// `R_N = a/√(1 − e² sin²φ)`, `R_M = a(1 − e²)/(1 − e² sin²φ)^{3/2}`.
#[must_use]
pub fn radii(lat: f64) -> Radii {
    let s = lat.sin();
    let w2 = 1.0 - E2 * s * s;
    let w = w2.sqrt();
    Radii { meridian: A * (1.0 - E2) / (w2 * w), prime_vertical: A / w }
}

/// Somigliana normal gravity on the ellipsoid (TR8350.2 eq. 4-1) [m/s²].
#[must_use]
pub fn gravity_on_ellipsoid(lat: f64) -> f64 {
    let s2 = lat.sin().powi(2);
    GAMMA_E * (1.0 + SOMIGLIANA_K * s2) / (1.0 - E2 * s2).sqrt()
}

/// Normal gravity magnitude at height `h` above the ellipsoid (TR8350.2 eq. 4-3,
/// the second-order Taylor expansion in h) [m/s²]. It includes the centrifugal
/// acceleration of the Earth's rotation, which is what an accelerometer at rest
/// on the Earth measures (with opposite sign).
#[must_use]
pub fn gravity(lat: f64, h: f64) -> f64 {
    let s2 = lat.sin().powi(2);
    let g0 = gravity_on_ellipsoid(lat);
    g0 * (1.0 - 2.0 / A * (1.0 + F + M - 2.0 * F * s2) * h + 3.0 / (A * A) * h * h)
}

/// Normal gravity vector in ENU axes: `[0, 0, −γ(φ, h)]` (the deflection of the
/// normal-gravity vector from the ellipsoid normal above the surface, < 1e-6 rad at
/// sea level, is neglected).
#[must_use]
pub fn gravity_n(lat: f64, h: f64) -> Vector3<f64> {
    Vector3::new(0.0, 0.0, -gravity(lat, h))
}

/// Earth rate in ENU axes: `w_ie_n = [0, Ω cosφ, Ω sinφ]`.
#[must_use]
pub fn earth_rate_n(lat: f64) -> Vector3<f64> {
    let (s, c) = lat.sin_cos();
    Vector3::new(0.0, OMEGA_E * c, OMEGA_E * s)
}

/// Transport rate (rate of the ENU frame relative to the Earth) in ENU axes:
/// `w_en_n = [−v_N/(R_M + h), v_E/(R_N + h), v_E tanφ/(R_N + h)]`.
#[must_use]
pub fn transport_rate_n(lat: f64, h: f64, v_n: &Vector3<f64>) -> Vector3<f64> {
    let r = radii(lat);
    let rn = r.prime_vertical + h;
    Vector3::new(-v_n.y / (r.meridian + h), v_n.x / rn, v_n.x * lat.tan() / rn)
}

/// Geodetic (lat, lon, h) to Earth-centred Earth-fixed coordinates [m].
#[must_use]
pub fn geodetic_to_ecef(lat: f64, lon: f64, h: f64) -> Vector3<f64> {
    let rn = radii(lat).prime_vertical;
    let (sl, cl) = lat.sin_cos();
    let (so, co) = lon.sin_cos();
    Vector3::new((rn + h) * cl * co, (rn + h) * cl * so, (rn * (1.0 - E2) + h) * sl)
}

/// Small position differences (Δlat, Δlon, Δh) at a point to local east/north/up
/// metres: `[Δλ (R_N+h) cosφ, Δφ (R_M+h), Δh]`.
#[must_use]
pub fn delta_geodetic_to_enu(lat: f64, h: f64, d_lat: f64, d_lon: f64, d_h: f64) -> Vector3<f64> {
    let r = radii(lat);
    Vector3::new(d_lon * (r.prime_vertical + h) * lat.cos(), d_lat * (r.meridian + h), d_h)
}

/// Schuler angular frequency at a point, `√(g/R)` with R the geometric mean radius
/// `√(R_M R_N)` [rad/s]. Its period is ≈ 84.4 min.
#[must_use]
pub fn schuler_frequency(lat: f64, h: f64) -> f64 {
    let r = radii(lat);
    (gravity(lat, h) / ((r.meridian + h) * (r.prime_vertical + h)).sqrt()).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_gravity_matches_tr8350_published_values() {
        // TR8350.2 Table 3.3 / Table 4.1: γ at equator and pole (from the constants).
        assert!((gravity_on_ellipsoid(0.0) - 9.780_325_335_9).abs() < 1e-9);
        assert!((gravity_on_ellipsoid(std::f64::consts::FRAC_PI_2) - 9.832_184_937_8).abs() < 1e-8);
        // GRS80 normal gravity at 45°: 9.806 199 203 m/s² (Moritz, "Geodetic Reference
        // System 1980"). WGS-84 differs from GRS80 in γ_e (9.780 325 335 9 vs
        // 9.780 326 771 5); k and e² agree to 1e-9, so scale by the γ_e ratio.
        let expected = 9.806_199_203 * 9.780_325_335_9 / 9.780_326_771_5;
        assert!((gravity_on_ellipsoid(45f64.to_radians()) - expected).abs() < 2e-8);
    }

    #[test]
    fn free_air_gradient_is_about_3_086e_minus_6_per_metre() {
        // Free-air gradient of normal gravity: −0.3086 mGal/m (textbook value).
        let g = gravity(0.5, 0.0) - gravity(0.5, 1000.0);
        assert!((g / 1000.0 - 3.086e-6).abs() < 0.01e-6);
    }

    #[test]
    fn radii_match_known_values() {
        // At the equator R_N = a and R_M = a(1 − e²); at the pole both are a²/b.
        let r0 = radii(0.0);
        assert!((r0.prime_vertical - A).abs() < 1e-6);
        assert!((r0.meridian - A * (1.0 - E2)).abs() < 1e-6);
        let rp = radii(std::f64::consts::FRAC_PI_2);
        assert!((rp.prime_vertical - A * A / B).abs() < 1e-4);
        assert!((rp.meridian - A * A / B).abs() < 1e-4);
    }

    #[test]
    fn ecef_matches_map_3d() {
        // Independent implementation: the map_3d crate (WGS-84).
        for &(lat, lon, h) in &[(59.9, 30.3, 15.0), (-33.0, 151.2, 0.0), (0.0, -179.0, 1200.0)] {
            let ours = geodetic_to_ecef(f64::to_radians(lat), f64::to_radians(lon), h);
            let (x, y, z) = map_3d::geodetic2ecef(
                f64::to_radians(lat),
                f64::to_radians(lon),
                h,
                map_3d::Ellipsoid::WGS84,
            );
            assert!((ours - Vector3::new(x, y, z)).norm() < 1e-6, "{lat},{lon}: {ours} vs {x},{y},{z}");
        }
    }

    #[test]
    fn radii_agree_with_ecef_finite_differences() {
        // R_M and R_N are the metres per radian of latitude and of longitude/cosφ.
        let (lat, lon, h, d) = (0.9, 0.4, 0.0, 1e-7);
        let p = geodetic_to_ecef(lat, lon, h);
        let r = radii(lat);
        let dn = (geodetic_to_ecef(lat + d, lon, h) - p).norm() / d;
        let de = (geodetic_to_ecef(lat, lon + d, h) - p).norm() / d;
        assert!((dn - r.meridian).abs() < 1.0, "{dn} vs {}", r.meridian);
        assert!((de - r.prime_vertical * lat.cos()).abs() < 1.0);
    }

    #[test]
    fn schuler_period_is_84_4_minutes() {
        // Textbook: 2π√(R/g) ≈ 84.4 min (Titterton & Weston, §3.5).
        let t = 2.0 * std::f64::consts::PI / schuler_frequency(59.9f64.to_radians(), 0.0) / 60.0;
        assert!((t - 84.4).abs() < 0.2, "{t} min");
    }

    #[test]
    fn transport_rate_signs() {
        // Sailing north rotates the ENU frame about −east; sailing east about +north.
        let w = transport_rate_n(0.5, 0.0, &Vector3::new(0.0, 10.0, 0.0));
        assert!(w.x < 0.0 && w.y == 0.0 && w.z == 0.0);
        let w = transport_rate_n(0.5, 0.0, &Vector3::new(10.0, 0.0, 0.0));
        assert!(w.x == 0.0 && w.y > 0.0 && w.z > 0.0);
    }
}
