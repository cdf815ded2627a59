//! Measurements, each as a function returning `(ν, H, R)` from its nonlinear
//! prediction h(x̂) (pyins style, one function per measurement).
//!
//! Sign convention (docs/error-model.md §5): the linear model is
//! `z = h(computed) − y = H x + v` ("computed minus measured", like the errors), so
//! the innovation is `ν = h(nav ⊖ x̂) − y` (predicted minus measured) and
//! `H = −∂h(nav ⊖ x)/∂x` at x̂, exact for the correction convention of
//! [`crate::nav::corrected`]. The update is `x̂ ← x̂ + K ν`.

use crate::config::{EstimatorConfig, MeasurementNoise};
use crate::nav::{NavSnapshot, corrected, metres_per_radian};
use crate::state::{ATT, CUR, N, POS, StateVector, VEL};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use shared_types::conventions::wrap_pi;

/// One external measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Measurement {
    /// GNSS position fix; `sigma_m` overrides the configured horizontal σ (the
    /// vertical σ keeps the configured vertical/horizontal ratio). A NaN `h`
    /// means the receiver gave no height: the update is then horizontal only
    /// ([`gnss_position_horizontal`]) and the caller adds its height reference.
    GnssPosition {
        /// Latitude \[rad\].
        lat: f64,
        /// Longitude \[rad\].
        lon: f64,
        /// Ellipsoidal height \[m\].
        h: f64,
        /// Per-fix horizontal 1σ \[m\].
        sigma_m: Option<f64>,
    },
    /// GNSS velocity over ground, ENU; `sigma_mps` overrides the horizontal σ (the
    /// vertical keeps the configured ratio). A NaN vertical component means the
    /// receiver did not give one (NMEA has none): the update is then horizontal
    /// only ([`gnss_velocity_horizontal`]), never v_U = 0.
    GnssVelocity {
        /// Velocity ENU \[m/s\]; `z` NaN = vertical unknown.
        v_n: Vector3<f64>,
        /// Per-fix horizontal 1σ \[m/s\].
        sigma_mps: Option<f64>,
    },
    /// One-component log: speed through the water along the bow \[m/s\].
    LogOneComponent {
        /// `bow · (v_n − current)` \[m/s\].
        v_long: f64,
    },
    /// Two-component log: along the bow and to starboard \[m/s\].
    LogTwoComponent {
        /// `bow · (v_n − current)` \[m/s\].
        v_long: f64,
        /// `starboard · (v_n − current)` \[m/s\].
        v_trans: f64,
    },
    /// Height reference (method.md eq. 4: `h_ref = 0` at sea, noise = heave) \[m\].
    Height {
        /// Reference height \[m\].
        h_ref: f64,
    },
}

/// The kind of a measurement, for counters and gates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MeasurementKind {
    /// [`Measurement::GnssPosition`].
    GnssPosition,
    /// [`Measurement::GnssVelocity`].
    GnssVelocity,
    /// [`Measurement::LogOneComponent`].
    LogOneComponent,
    /// [`Measurement::LogTwoComponent`].
    LogTwoComponent,
    /// [`Measurement::Height`].
    Height,
}

impl Measurement {
    /// Its number of scalar components (degrees of freedom of its NIS).
    #[must_use]
    pub fn dof(&self) -> usize {
        match self {
            Self::GnssPosition { h, .. } if h.is_nan() => 2,
            Self::GnssPosition { .. } => 3,
            Self::GnssVelocity { v_n, .. } if v_n.z.is_nan() => 2,
            Self::GnssVelocity { .. } => 3,
            Self::LogTwoComponent { .. } => 2,
            Self::LogOneComponent { .. } | Self::Height { .. } => 1,
        }
    }

    /// Its kind.
    #[must_use]
    pub fn kind(&self) -> MeasurementKind {
        match self {
            Self::GnssPosition { .. } => MeasurementKind::GnssPosition,
            Self::GnssVelocity { .. } => MeasurementKind::GnssVelocity,
            Self::LogOneComponent { .. } => MeasurementKind::LogOneComponent,
            Self::LogTwoComponent { .. } => MeasurementKind::LogTwoComponent,
            Self::Height { .. } => MeasurementKind::Height,
        }
    }
}

/// A linearized measurement of dimension `M`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(non_snake_case)]
pub struct Linearized<const M: usize> {
    /// Innovation ν = predicted − measured.
    pub nu: SVector<f64, M>,
    /// Jacobian H = ∂ẑ/∂x.
    pub H: SMatrix<f64, M, N>,
    /// Measurement-noise covariance.
    pub R: SMatrix<f64, M, M>,
}

/// Why a measurement could not be formed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InvalidMeasurement {
    /// A value of the measurement is NaN or infinite.
    NonFiniteValue,
    /// A per-fix σ is not a finite number > 0.
    BadSigma,
    /// The navigation snapshot has a non-finite value.
    NonFiniteNav,
}

fn sigma_or(per_fix: Option<f64>, default: f64) -> Result<f64, InvalidMeasurement> {
    match per_fix {
        None => Ok(default),
        Some(s) if s.is_finite() && s > 0.0 => Ok(s),
        Some(_) => Err(InvalidMeasurement::BadSigma),
    }
}

fn finite(values: &[f64]) -> Result<(), InvalidMeasurement> {
    if values.iter().all(|v| v.is_finite()) { Ok(()) } else { Err(InvalidMeasurement::NonFiniteValue) }
}

/// GNSS position. The innovation is expressed in local metres E, N, U with the
/// metric at the computed position, so `H = [0 0 I 0 0 0]` exactly (state.rs).
pub fn gnss_position(
    nav: &NavSnapshot,
    x: &StateVector,
    (lat, lon, h): (f64, f64, f64),
    sigma_m: Option<f64>,
    noise: &MeasurementNoise,
) -> Result<Linearized<3>, InvalidMeasurement> {
    finite(&[lat, lon, h])?;
    let sh = sigma_or(sigma_m, noise.gnss_position_horizontal_m)?;
    let sv = sh * noise.gnss_position_vertical_m / noise.gnss_position_horizontal_m;
    let p = corrected(nav, x);
    let (m_lat, m_lon) = metres_per_radian(nav.lat, nav.h);
    let nu = Vector3::new(wrap_pi(p.lon - lon) * m_lon, (p.lat - lat) * m_lat, p.h - h);
    let mut hm = SMatrix::<f64, 3, N>::zeros();
    hm.fixed_view_mut::<3, 3>(0, POS.idx).copy_from(&Matrix3::identity());
    let r = Matrix3::from_diagonal(&Vector3::new(sh * sh, sh * sh, sv * sv));
    Ok(Linearized { nu, H: hm, R: r })
}

/// GNSS position without height (the receiver gave none): the E and N rows of
/// [`gnss_position`], `ν = (wrap(λ' − λ) R_E cos φ, (φ' − φ) R_N)`, `H` the E, N
/// rows of `[0 0 I 0 0 0]`, `R = σ_h² I₂`. The vertical is left to the height
/// reference (method.md eq. 4), never to a guessed GNSS height.
pub fn gnss_position_horizontal(
    nav: &NavSnapshot,
    x: &StateVector,
    (lat, lon): (f64, f64),
    sigma_m: Option<f64>,
    noise: &MeasurementNoise,
) -> Result<Linearized<2>, InvalidMeasurement> {
    finite(&[lat, lon])?;
    let sh = sigma_or(sigma_m, noise.gnss_position_horizontal_m)?;
    let p = corrected(nav, x);
    let (m_lat, m_lon) = metres_per_radian(nav.lat, nav.h);
    let nu = SVector::<f64, 2>::new(wrap_pi(p.lon - lon) * m_lon, (p.lat - lat) * m_lat);
    let mut hm = SMatrix::<f64, 2, N>::zeros();
    hm[(0, POS.at(0))] = 1.0;
    hm[(1, POS.at(1))] = 1.0;
    let r = SMatrix::<f64, 2, 2>::from_diagonal(&SVector::<f64, 2>::new(sh * sh, sh * sh));
    Ok(Linearized { nu, H: hm, R: r })
}

/// GNSS velocity: `ν = (v' − δv̂) − v_gnss`, `H = [0 I 0 0 0 0]`.
pub fn gnss_velocity(
    nav: &NavSnapshot,
    x: &StateVector,
    v_n: &Vector3<f64>,
    sigma_mps: Option<f64>,
    noise: &MeasurementNoise,
) -> Result<Linearized<3>, InvalidMeasurement> {
    finite(v_n.as_slice())?;
    let sh = sigma_or(sigma_mps, noise.gnss_velocity_horizontal_mps)?;
    let sv = sh * noise.gnss_velocity_vertical_mps / noise.gnss_velocity_horizontal_mps;
    let p = corrected(nav, x);
    let nu = p.v_n - v_n;
    let mut hm = SMatrix::<f64, 3, N>::zeros();
    hm.fixed_view_mut::<3, 3>(0, VEL.idx).copy_from(&Matrix3::identity());
    let r = Matrix3::from_diagonal(&Vector3::new(sh * sh, sh * sh, sv * sv));
    Ok(Linearized { nu, H: hm, R: r })
}

/// GNSS velocity without its vertical component (the receiver gave none):
/// `ν = (v' − δv̂)_EN − v_gnss,EN`, `H` the E and N rows of `[0 I 0 0 0 0]`.
/// Taking v_U = 0 instead would be a false measurement on a heaving ship
/// (0.5 m heave at 8 s is ±0.4 m/s, 8σ of the default vertical σ).
pub fn gnss_velocity_horizontal(
    nav: &NavSnapshot,
    x: &StateVector,
    v_en: (f64, f64),
    sigma_mps: Option<f64>,
    noise: &MeasurementNoise,
) -> Result<Linearized<2>, InvalidMeasurement> {
    finite(&[v_en.0, v_en.1])?;
    let sh = sigma_or(sigma_mps, noise.gnss_velocity_horizontal_mps)?;
    let p = corrected(nav, x);
    let nu = SVector::<f64, 2>::new(p.v_n.x - v_en.0, p.v_n.y - v_en.1);
    let mut hm = SMatrix::<f64, 2, N>::zeros();
    hm[(0, VEL.at(0))] = 1.0;
    hm[(1, VEL.at(1))] = 1.0;
    let r = SMatrix::<f64, 2, 2>::from_diagonal(&SVector::<f64, 2>::new(sh * sh, sh * sh));
    Ok(Linearized { nu, H: hm, R: r })
}

/// Prediction and Jacobian row of one log component along the ship axis
/// `axis_o` (ship frame): `h = a·(v − c)` with `a = (I + [φ×]) C' C_o^b axis_o`,
/// `c = [c_E, c_N, 0]`; `ẑ = h(nav) − h(nav ⊖ x)` gives
/// `∂ẑ/∂φ = −(a'×w)ᵀ`, `∂ẑ/∂δv = aᵀ`, `∂ẑ/∂c = a_EN` with `w = v − δv̂ − ĉ`,
/// `a' = C' C_o^b axis_o` (method.md eq. 3 generalised, docs/error-model.md §5.3).
fn log_component(
    nav: &NavSnapshot,
    x: &StateVector,
    c_b_o: &Matrix3<f64>,
    axis_o: &Vector3<f64>,
) -> (f64, SMatrix<f64, 1, N>) {
    let p = corrected(nav, x);
    let a_computed = nav.c_b_n * c_b_o.transpose() * axis_o;
    let a = p.c_b_n * c_b_o.transpose() * axis_o;
    let current = Vector3::new(x[CUR.at(0)], x[CUR.at(1)], 0.0);
    let w = p.v_n - current;
    let mut row = SMatrix::<f64, 1, N>::zeros();
    row.fixed_view_mut::<1, 3>(0, ATT.idx).copy_from(&(-a_computed.cross(&w)).transpose());
    row.fixed_view_mut::<1, 3>(0, VEL.idx).copy_from(&a.transpose());
    row[(0, CUR.at(0))] = a.x;
    row[(0, CUR.at(1))] = a.y;
    (a.dot(&w), row)
}

/// One-component log (bow axis, `axis_o = y_o`). `r_scale` multiplies R (e.g. to
/// de-weight the log while turning; 1 otherwise).
pub fn log_one_component(
    nav: &NavSnapshot,
    x: &StateVector,
    v_long: f64,
    config: &EstimatorConfig,
    r_scale: f64,
) -> Result<Linearized<1>, InvalidMeasurement> {
    finite(&[v_long])?;
    let (pred, row) = log_component(nav, x, &config.c_b_o, &Vector3::y());
    let s = config.measurement_noise.log_long_mps;
    Ok(Linearized {
        nu: SVector::<f64, 1>::new(pred - v_long),
        H: row,
        R: SMatrix::<f64, 1, 1>::new(s * s * r_scale),
    })
}

/// Two-component log: bow (`y_o`) and starboard (`x_o`) components.
pub fn log_two_component(
    nav: &NavSnapshot,
    x: &StateVector,
    (v_long, v_trans): (f64, f64),
    config: &EstimatorConfig,
    r_scale: f64,
) -> Result<Linearized<2>, InvalidMeasurement> {
    finite(&[v_long, v_trans])?;
    let (p_long, row_long) = log_component(nav, x, &config.c_b_o, &Vector3::y());
    let (p_trans, row_trans) = log_component(nav, x, &config.c_b_o, &Vector3::x());
    let mut hm = SMatrix::<f64, 2, N>::zeros();
    hm.set_row(0, &row_long);
    hm.set_row(1, &row_trans);
    let n = &config.measurement_noise;
    let r = SMatrix::<f64, 2, 2>::new(
        n.log_long_mps.powi(2) * r_scale,
        0.0,
        0.0,
        n.log_trans_mps.powi(2) * r_scale,
    );
    Ok(Linearized { nu: SVector::<f64, 2>::new(p_long - v_long, p_trans - v_trans), H: hm, R: r })
}

/// Height (method.md eq. 4): `ν = (h' − δr̂_U) − h_ref`, `H = e_{δr_U}`, σ = heave.
pub fn height(
    nav: &NavSnapshot,
    x: &StateVector,
    h_ref: f64,
    noise: &MeasurementNoise,
) -> Result<Linearized<1>, InvalidMeasurement> {
    finite(&[h_ref])?;
    let p = corrected(nav, x);
    let mut hm = SMatrix::<f64, 1, N>::zeros();
    hm[(0, POS.at(2))] = 1.0;
    Ok(Linearized {
        nu: SVector::<f64, 1>::new(p.h - h_ref),
        H: hm,
        R: SMatrix::<f64, 1, 1>::new(noise.height_m.powi(2)),
    })
}
