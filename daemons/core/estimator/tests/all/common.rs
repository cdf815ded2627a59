//! Test helpers: an independent small ENU mechanization (RK4 of the navigation
//! ODEs, Titterton & Weston eq. 3.x/ Groves §5.4 in continuous form), the
//! correction convention written out again, and a seeded Gaussian generator.

use estimator::NavSnapshot;
use nalgebra::{Matrix3, SVector, Vector3};
use shared_types::conventions::skew;
use shared_types::earth;

/// Level ship heading north, IMU axes = ENU, 10 m/s: the one-component log is
/// then exactly `z = δv_N + c_N` (bow = north, heading term zero), a 2-state toy.
pub fn north_nav() -> NavSnapshot {
    NavSnapshot {
        t: 0.0,
        lat: 1.0,
        lon: 0.0,
        h: 0.0,
        v_n: Vector3::new(0.0, 10.0, 0.0),
        c_b_n: Matrix3::identity(),
        f_n: Vector3::new(0.0, 0.0, 9.8),
        w_ib_b: Vector3::zeros(),
    }
}

/// Navigation state of the test mechanization.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nav {
    pub c: Matrix3<f64>,
    pub v: Vector3<f64>,
    pub lat: f64,
    pub lon: f64,
    pub h: f64,
}

/// Time derivative of the navigation state (continuous ODEs):
/// `Ċ = C[ω_ib×] − [ω_in×]C`, `v̇ = C f − (2ω_ie + ω_en)×v + g`,
/// `φ̇ = v_N/(R_M+h)`, `λ̇ = v_E/((R_N+h)cosφ)`, `ḣ = v_U`.
fn deriv(s: &Nav, w_ib_b: &Vector3<f64>, f_b: &Vector3<f64>) -> Nav {
    let w_ie = earth::earth_rate_n(s.lat);
    let w_en = earth::transport_rate_n(s.lat, s.h, &s.v);
    let r = earth::radii(s.lat);
    Nav {
        c: s.c * skew(w_ib_b) - skew(&(w_ie + w_en)) * s.c,
        v: s.c * f_b - (2.0 * w_ie + w_en).cross(&s.v) + earth::gravity_n(s.lat, s.h),
        lat: s.v.y / (r.meridian + s.h),
        lon: s.v.x / ((r.prime_vertical + s.h) * s.lat.cos()),
        h: s.v.z,
    }
}

fn axpy(s: &Nav, k: &Nav, a: f64) -> Nav {
    Nav {
        c: s.c + k.c * a,
        v: s.v + k.v * a,
        lat: s.lat + k.lat * a,
        lon: s.lon + k.lon * a,
        h: s.h + k.h * a,
    }
}

/// One classical RK4 step; `sensors(t)` returns `(ω_ib^b, f^b)` as functions of time.
pub fn rk4<S: Fn(f64) -> (Vector3<f64>, Vector3<f64>)>(s: &Nav, t: f64, dt: f64, sensors: &S) -> Nav {
    let (w1, f1) = sensors(t);
    let (wm, fm) = sensors(t + 0.5 * dt);
    let (w4, f4) = sensors(t + dt);
    let k1 = deriv(s, &w1, &f1);
    let k2 = deriv(&axpy(s, &k1, 0.5 * dt), &wm, &fm);
    let k3 = deriv(&axpy(s, &k2, 0.5 * dt), &wm, &fm);
    let k4 = deriv(&axpy(s, &k3, dt), &w4, &f4);
    Nav {
        c: s.c + (k1.c + 2.0 * k2.c + 2.0 * k3.c + k4.c) * (dt / 6.0),
        v: s.v + (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v) * (dt / 6.0),
        lat: s.lat + (k1.lat + 2.0 * k2.lat + 2.0 * k3.lat + k4.lat) * (dt / 6.0),
        lon: s.lon + (k1.lon + 2.0 * k2.lon + 2.0 * k3.lon + k4.lon) * (dt / 6.0),
        h: s.h + (k1.h + 2.0 * k2.h + 2.0 * k3.h + k4.h) * (dt / 6.0),
    }
}

/// The snapshot the filter would receive for state `s` with sensors `(w, f)`.
pub fn snapshot(s: &Nav, t: f64, w_ib_b: &Vector3<f64>, f_b: &Vector3<f64>) -> NavSnapshot {
    NavSnapshot { t, lat: s.lat, lon: s.lon, h: s.h, v_n: s.v, c_b_n: s.c, f_n: s.c * f_b, w_ib_b: *w_ib_b }
}

/// Metres per radian of latitude and longitude at (lat, h) — written again from
/// the radii (state.rs: position errors in local metres at the computed point).
pub fn metric(lat: f64, h: f64) -> (f64, f64) {
    let r = earth::radii(lat);
    (r.meridian + h, (r.prime_vertical + h) * lat.cos())
}

/// Navigation errors (computed − true) in the filter's layout [φ, δv, δr]:
/// `C' = (I − [φ×]) C` ⇒ `[φ×] ≈ (C'Cᵀ)ᵀ − C'Cᵀ)/2`; δr in metres with the metric
/// at the computed point.
pub fn nav_error(computed: &Nav, truth: &Nav) -> SVector<f64, 9> {
    let m = computed.c * truth.c.transpose();
    let a = 0.5 * (m.transpose() - m);
    let phi = Vector3::new(a[(2, 1)], a[(0, 2)], a[(1, 0)]);
    let dv = computed.v - truth.v;
    let (m_lat, m_lon) = metric(computed.lat, computed.h);
    let dr = Vector3::new(
        (computed.lon - truth.lon) * m_lon,
        (computed.lat - truth.lat) * m_lat,
        computed.h - truth.h,
    );
    let mut e = SVector::<f64, 9>::zeros();
    e.fixed_rows_mut::<3>(0).copy_from(&phi);
    e.fixed_rows_mut::<3>(3).copy_from(&dv);
    e.fixed_rows_mut::<3>(6).copy_from(&dr);
    e
}

/// The integrator's correction convention (Correction doc), written out again:
/// `C ← (I + [φ×]) C`, `v ← v − δv`, `lat ← lat − δr_N/(R_M+h)`,
/// `lon ← lon − δr_E/((R_N+h)cosφ)`, `h ← h − δr_U`, metric at the computed point.
pub fn apply_errors(nav: &Nav, phi: &Vector3<f64>, dv: &Vector3<f64>, dr: &Vector3<f64>) -> Nav {
    let (m_lat, m_lon) = metric(nav.lat, nav.h);
    Nav {
        c: (Matrix3::identity() + skew(phi)) * nav.c,
        v: nav.v - dv,
        lat: nav.lat - dr.y / m_lat,
        lon: nav.lon - dr.x / m_lon,
        h: nav.h - dr.z,
    }
}

/// Re-orthonormalise a direction-cosine matrix (after a first-order correction).
pub fn orthonormalize(c: &Matrix3<f64>) -> Matrix3<f64> {
    let svd = c.svd(true, true);
    match (svd.u, svd.v_t) {
        (Some(u), Some(v_t)) => u * v_t,
        _ => *c,
    }
}

/// SplitMix64 with Box–Muller: a small seeded generator (no dependency needed).
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [a, b).
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.uniform()
    }
    /// Standard normal.
    pub fn gauss(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
    pub fn gauss3(&mut self, s: f64) -> Vector3<f64> {
        Vector3::new(self.gauss() * s, self.gauss() * s, self.gauss() * s)
    }
}
