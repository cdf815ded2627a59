//! Errors of [`crate::Integrator::step`].

/// Why a step was rejected. On any error the integrator's state is unchanged.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum StepError {
    /// A field of the increment is NaN or infinite.
    #[error("IMU increment at t = {t} s: field `{field}` is not finite")]
    NonFinite {
        /// Name of the offending field (`t`, `dtheta_b`, `dv_b`).
        field: &'static str,
        /// Time stamp of the increment (may itself be non-finite).
        t: f64,
    },
    /// The time stamp does not increase (dt ≤ 0).
    #[error("IMU increment time {t} s does not increase (previous {t_prev} s)")]
    TimeNotIncreasing {
        /// Time of the rejected increment \[s\].
        t: f64,
        /// Time of the current solution \[s\].
        t_prev: f64,
    },
    /// The interval is longer than the configured maximum (a gap in the data).
    #[error("IMU increment at t = {t} s spans dt = {dt} s, more than the maximum {max_dt} s")]
    DtTooLarge {
        /// Time of the rejected increment \[s\].
        t: f64,
        /// Its interval \[s\].
        dt: f64,
        /// The configured maximum \[s\] ([`crate::Integrator::set_max_dt`]).
        max_dt: f64,
    },
}
