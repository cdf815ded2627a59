//! State of the vertical-channel damping loop (gains: [`crate::VerticalDamping`]).

use crate::config::{VerticalChannel, VerticalDamping};

/// Corrections of one step from the vertical loop.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct VerticalCorrection {
    /// Added to the vertical velocity increment \[m/s\].
    pub dv_u: f64,
    /// Added to the height increment \[m\].
    pub dh: f64,
    /// New value of the loop's acceleration-error estimate δa \[m/s²\].
    pub accel_error: f64,
}

/// The loop: its parameters (when damped) and its integrator state δa.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct VerticalLoop {
    /// `None` for a free channel.
    pub damping: Option<VerticalDamping>,
    /// `false` while the height reference is withdrawn (`set_height_reference(None)`).
    pub reference_valid: bool,
    /// δa \[m/s²\], the estimated vertical acceleration error, subtracted from v̇_U.
    pub accel_error: f64,
}

impl VerticalLoop {
    pub(crate) fn new(channel: VerticalChannel) -> Self {
        match channel {
            VerticalChannel::Free => Self { damping: None, reference_valid: false, accel_error: 0.0 },
            VerticalChannel::Damped(d) => Self { damping: Some(d), reference_valid: true, accel_error: 0.0 },
        }
    }

    /// Corrections over a step of `dt` starting at height `h`, with `omega_s2 = g/R`.
    /// Explicit Euler on the loop: its poles (≥ τ = tens of seconds) are far slower
    /// than any IMU interval (≤ 1 s), so the discretisation is stable and its error
    /// is O(dt/τ) on the loop dynamics only.
    pub(crate) fn correction(&self, h: f64, dt: f64, omega_s2: f64) -> VerticalCorrection {
        match self.damping {
            Some(d) if self.reference_valid => {
                let [k1, k2, k3] = d.gains(omega_s2);
                let e = h - d.h_ref;
                VerticalCorrection {
                    dv_u: -(k2 * e + self.accel_error) * dt,
                    dh: -k1 * e * dt,
                    accel_error: self.accel_error + k3 * e * dt,
                }
            }
            // Reference withdrawn: keep applying the last δa estimate, update nothing.
            Some(_) => {
                VerticalCorrection { dv_u: -self.accel_error * dt, dh: 0.0, accel_error: self.accel_error }
            }
            None => VerticalCorrection::default(),
        }
    }
}
