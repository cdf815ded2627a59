//! The Earth terms of one strapdown step from one `sin_cos` of the latitude.
//!
//! `shared_types::earth` defines each term on its own (`radii`, `earth_rate_n`,
//! `transport_rate_n`, `gravity`), and each calls `lat.sin()` again: the step
//! used to evaluate the sine of the same latitude five times, plus a cosine for
//! the longitude rate and the radii twice (docs/benchmarks.md, "Where the ns of a
//! sample go"). [`EarthTerms::at`] evaluates the same formulas, operation for
//! operation in the same order, from a single `sin_cos`, so every value is the
//! same f64 bit pattern as the separate functions give (test
//! `tests/all/earth_terms.rs` compares the bits over the whole latitude range;
//! the identity of `sinsctl run` against the previous release is checked with
//! `cmp` in docs/benchmarks.md). Only `tan(lat)` remains a second
//! transcendental call: `sin/cos` is not the same bits as `tan`.

use nalgebra::Vector3;
use shared_types::earth::{A, E2, F, GAMMA_E, M, OMEGA_E, SOMIGLIANA_K};

/// Earth terms at one latitude, height and velocity (ENU).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EarthTerms {
    /// `sin(lat)`.
    pub sin_lat: f64,
    /// `cos(lat)`.
    pub cos_lat: f64,
    /// Meridian radius of curvature `R_M(lat)` \[m\] (`earth::radii`).
    pub meridian: f64,
    /// Prime-vertical radius `R_N(lat)` \[m\] (`earth::radii`).
    pub prime_vertical: f64,
    /// Earth rate in n, `earth::earth_rate_n(lat)` \[rad/s\].
    pub w_ie_n: Vector3<f64>,
    /// Transport rate in n, `earth::transport_rate_n(lat, h, v_n)` \[rad/s\].
    pub w_en_n: Vector3<f64>,
}

impl EarthTerms {
    /// The terms at `lat` \[rad\], `h` \[m\], `v_n` \[m/s\], bit for bit those of
    /// `shared_types::earth` (module docs).
    #[inline]
    #[must_use]
    pub fn at(lat: f64, h: f64, v_n: &Vector3<f64>) -> Self {
        let (s, c) = lat.sin_cos();
        // earth::radii
        let w2 = 1.0 - E2 * s * s;
        let w = w2.sqrt();
        let meridian = A * (1.0 - E2) / (w2 * w);
        let prime_vertical = A / w;
        // earth::earth_rate_n
        let w_ie_n = Vector3::new(0.0, OMEGA_E * c, OMEGA_E * s);
        // earth::transport_rate_n
        let rn = prime_vertical + h;
        let w_en_n = Vector3::new(-v_n.y / (meridian + h), v_n.x / rn, v_n.x * lat.tan() / rn);
        Self { sin_lat: s, cos_lat: c, meridian, prime_vertical, w_ie_n, w_en_n }
    }

    /// `w_in_n = w_ie_n + w_en_n` \[rad/s\].
    #[inline]
    #[must_use]
    pub fn w_in_n(&self) -> Vector3<f64> {
        self.w_ie_n + self.w_en_n
    }

    /// Normal gravity at this latitude and height `h` \[m/s²\], bit for bit
    /// `earth::gravity(lat, h)`.
    #[inline]
    #[must_use]
    pub fn gravity(&self, h: f64) -> f64 {
        gravity_from_sin(self.sin_lat, h)
    }
}

/// Normal gravity `earth::gravity(lat, h)` \[m/s²\] from `sin(lat)`, bit for bit
/// (the same operations in the same order: `sin().powi(2)` is `s·s`).
#[inline]
#[must_use]
pub fn gravity_from_sin(sin_lat: f64, h: f64) -> f64 {
    let s2 = sin_lat.powi(2);
    let g0 = GAMMA_E * (1.0 + SOMIGLIANA_K * s2) / (1.0 - E2 * s2).sqrt();
    g0 * (1.0 - 2.0 / A * (1.0 + F + M - 2.0 * F * s2) * h + 3.0 / (A * A) * h * h)
}
