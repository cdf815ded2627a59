//! Configuration of the integrator: IMU mounting and vertical channel.

use shared_types::conventions::Mounting;

/// Default largest accepted IMU interval \[s\]; a longer one is a data gap
/// ([`crate::StepError::DtTooLarge`]). Change it with [`crate::Integrator::set_max_dt`].
pub const DEFAULT_MAX_DT_S: f64 = 1.0;

/// Third-order damping of the vertical channel toward a height reference
/// (Widnall & Sinha, "Optimizing the gains of the baro-inertial vertical channel",
/// J. Guidance and Control 3(2), 1980; Titterton & Weston §4.3). For a surface ship
/// the reference is sea level, `h_ref = 0` (method.md eq. 4: `h_et = 0`).
///
/// With `e = h − h_ref`, the mechanised channel is
///
/// ```text
/// ḣ   = v_U − k1·e
/// v̇_U = (f_U + g_U − Coriolis_U) − k2·e − δa
/// δȧ  = k3·e
/// ```
///
/// (δa: the loop's estimate of the vertical acceleration error). With an
/// accelerometer bias and the gravity-gradient instability `+2ω_s²·δh`
/// (ω_s² = g/R), the height error obeys `s³ + k1 s² + (k2 − 2ω_s²) s + k3 = 0`.
/// The gains put a triple real pole at `s = −1/τ`:
///
/// ```text
/// k1 = 3/τ,   k2 = 3/τ² + 2ω_s²,   k3 = 1/τ³
/// ```
///
/// so the channel is critically damped with time constant τ and a constant
/// vertical accelerometer bias leaves no steady height error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerticalDamping {
    /// Height reference \[m\] (0 for a surface ship).
    pub h_ref: f64,
    /// Time constant τ of the triple pole \[s\].
    pub time_constant_s: f64,
}

impl Default for VerticalDamping {
    /// `h_ref = 0`, τ = 100 s: slow enough to average out heave, fast enough to stop
    /// the gravity-gradient instability (time constant ~ 1/(√2 ω_s) ≈ 570 s).
    fn default() -> Self {
        Self { h_ref: 0.0, time_constant_s: 100.0 }
    }
}

impl VerticalDamping {
    /// Loop gains `[k1, k2, k3]` for the squared Schuler frequency `omega_s2 = g/R`
    /// (see the type's documentation).
    #[must_use]
    pub fn gains(&self, omega_s2: f64) -> [f64; 3] {
        let tau = self.time_constant_s;
        [3.0 / tau, 3.0 / (tau * tau) + 2.0 * omega_s2, 1.0 / (tau * tau * tau)]
    }
}

/// The vertical channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VerticalChannel {
    /// Pure inertial: unstable (height error grows as `cosh(√2 ω_s t)`).
    Free,
    /// Damped toward a height reference.
    Damped(VerticalDamping),
}

/// Configuration of an [`crate::Integrator`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntegratorConfig {
    /// IMU mounting `C_b^o`.
    pub mounting: Mounting,
    /// Vertical channel mechanisation.
    pub vertical: VerticalChannel,
}

impl Default for IntegratorConfig {
    /// Identity mounting; vertical channel damped toward `h_ref = 0` with τ = 100 s.
    fn default() -> Self {
        Self { mounting: Mounting::default(), vertical: VerticalChannel::Damped(VerticalDamping::default()) }
    }
}
