//! Coarse alignment on a swaying base in the inertial frame ("indirect inertial-frame"
//! alignment: Qin Yongyuan, Yan Gongmin et al., "A Novel Method of Initial Alignment on
//! Moving Base" / Yan Gongmin's PSINS `aligni0`; Silson, "Coarse alignment of a ship's
//! strapdown inertial attitude reference system using velocity loci", IEEE TIM 60(6),
//! 2011).
//!
//! Frames frozen in inertial space at the start `t0`: `b0` (the IMU axes at t0) and
//! `n0` (the ENU axes at t0). Then
//!
//! ```text
//! C_b^n(t) = C_n0^n(t) · C_b0^n0 · C_b^b0(t)
//! ```
//!
//! * `C_b^b0(t)` is integrated from the gyros alone (no attitude knowledge needed);
//! * `C_n^n0(t) = exp(t [w_ie_n ×])` for a base at rest on the Earth (known latitude);
//! * the constant `C_b0^n0` follows from the specific force: at rest `f_n = −g_n =
//!   [0, 0, γ]`, so the velocity integrals `V_b0(t) = ∫ C_b^b0 f_b dτ` and
//!   `V_n0(t) = ∫ C_n^n0 f_n dτ` obey `V_n0 = C_b0^n0 V_b0`. Gravity turns in `n0`
//!   with the Earth (by Ω t about the Earth axis), so two (or more) times give two
//!   independent directions: Wahba's problem ([`crate::attitude_fit::wahba`]).
//!
//! Sway (roll, pitch, yaw about a point that does not move) only rotates `b`: the
//! gyros follow it exactly, and the accelerations of the sway (and heave) integrate to
//! a bounded velocity, not to a growing error — hence the robustness. What is left:
//! the velocity of the sway/heave at the pair times (e.g. 0.1 m/s against
//! `|V| = g t ≈ 1000 m/s` after 100 s, 1e-4 rad), the accelerometer bias (level
//! ≈ ∇/g as in the analytic method) and the gyro drift: `C_b^b0` drifts by ε t, and
//! the heading of the fit is as good as the east rate, `δK ≈ ε_E/(Ω cosφ)` once the
//! direction change Ω cosφ t is large against the noise (see [`crate::accuracy`]).

use crate::attitude_fit::wahba;
use crate::body_integral::BodyIntegral;
use crate::error::AlignError;
use integrator::ImuIncrement;
use integrator::rotation::quat_from_rotation_vector;
use nalgebra::{Matrix3, Vector3};
use shared_types::earth;

/// Interval between the stored pairs `(V_b0, V_n0)` \[s\].
pub const PAIR_INTERVAL_S: f64 = 1.0;

/// The swaying-base coarse alignment, fed one increment at a time.
#[derive(Debug, Clone)]
pub struct InertialFrameCoarse {
    lat: f64,
    f_n: Vector3<f64>,
    w_ie_n: Vector3<f64>,
    t0: f64,
    body: BodyIntegral,
    v_n0: Vector3<f64>,
    next_pair_t: f64,
    pairs: Vec<(f64, Vector3<f64>, Vector3<f64>)>,
}

impl InertialFrameCoarse {
    /// Start at time `t0` (the increments that follow cover `(t0, …]`) at latitude
    /// `lat` \[rad\] and height `h` \[m\].
    #[must_use]
    pub fn new(t0: f64, lat: f64, h: f64) -> Self {
        Self {
            lat,
            f_n: -earth::gravity_n(lat, h),
            w_ie_n: earth::earth_rate_n(lat),
            t0,
            body: BodyIntegral::new(t0),
            v_n0: Vector3::zeros(),
            next_pair_t: t0 + PAIR_INTERVAL_S,
            pairs: Vec::new(),
        }
    }

    /// Seconds of data accumulated.
    #[must_use]
    pub fn duration(&self) -> f64 {
        self.body.t - self.t0
    }

    /// Time of the last increment \[s\].
    #[must_use]
    pub fn time(&self) -> f64 {
        self.body.t
    }

    /// `C_n^n0` at time `t`: the ENU frame turned with the Earth by `(t − t0) w_ie`.
    fn c_n_n0(&self, t: f64) -> Matrix3<f64> {
        quat_from_rotation_vector(&(self.w_ie_n * (t - self.t0))).to_rotation_matrix().into_inner()
    }

    /// Add one increment over `(time(), imu.t]`.
    pub fn push(&mut self, imu: &ImuIncrement) -> Result<(), AlignError> {
        let t_prev = self.body.t;
        let dt = self.body.push(imu)?;
        // ∫ C_n^n0 f_n dτ over the step: midpoint rule (error ∝ (Ω dt)², < 1e-16).
        let t_mid = t_prev + 0.5 * dt;
        self.v_n0 += self.c_n_n0(t_mid) * self.f_n * dt;
        if self.body.t + 1e-9 >= self.next_pair_t {
            self.pairs.push((self.body.t, self.body.v_b0, self.v_n0));
            self.next_pair_t += PAIR_INTERVAL_S;
        }
        Ok(())
    }

    /// `C_b0^n0` by Wahba's problem over all stored pairs (one per
    /// [`PAIR_INTERVAL_S`]). Needs `min_duration_s` of data.
    ///
    /// The vectors themselves are nearly parallel (their directions differ by at most
    /// Ω cosφ t/2, 2e-3 rad after 2 min at 60° N): Wahba's SVD on them is
    /// ill-conditioned (measured: 0.1–17° heading errors with an ideal IMU). So, as
    /// TRIAD does, the common direction is split off: the observations are the unit
    /// vector of the last `V` and the unit cross products `V(t_k) × V(T)`, which are
    /// perpendicular to it and carry the rotation about it. Each cross product is
    /// weighted by its expected length (∝ |V(t_k)| · (T − t_k), the information it
    /// holds), normalised so that the two groups weigh equally.
    pub fn c_b0_n0(&self, min_duration_s: f64) -> Result<Matrix3<f64>, AlignError> {
        let have = self.duration();
        if have < min_duration_s || self.pairs.len() < 2 {
            return Err(AlignError::NotEnoughData {
                what: "inertial-frame coarse alignment",
                have,
                need: min_duration_s,
            });
        }
        solve_pairs(&self.pairs)
    }

    /// `C_b^n` at the time of the last increment.
    pub fn c_b_n(&self, min_duration_s: f64) -> Result<Matrix3<f64>, AlignError> {
        let c_b0_n0 = self.c_b0_n0(min_duration_s)?;
        let c_n0_n = self.c_n_n0(self.body.t).transpose();
        Ok(c_n0_n * c_b0_n0 * self.body.q_b_b0.to_rotation_matrix().into_inner())
    }

    /// Latitude it was started with \[rad\].
    #[must_use]
    pub fn latitude(&self) -> f64 {
        self.lat
    }
}

/// `C_b0^n0` from pairs `(t, V_b0, V_n0)`: Wahba's problem on the unit vector of the
/// last pair and the unit cross products `V(t_k) × V(T)` weighted by their length
/// (see [`InertialFrameCoarse::c_b0_n0`]).
pub(crate) fn solve_pairs(pairs: &[(f64, Vector3<f64>, Vector3<f64>)]) -> Result<Matrix3<f64>, AlignError> {
    let degenerate =
        |d: &str| AlignError::Degenerate { what: "inertial-frame coarse alignment", detail: d.into() };
    let Some(&(_, vb_t, vn_t)) = pairs.last() else { return Err(degenerate("no pairs")) };
    let (Some(ub), Some(un)) = (vb_t.try_normalize(0.0), vn_t.try_normalize(0.0)) else {
        return Err(degenerate("zero velocity integral"));
    };
    let t_end = pairs[pairs.len() - 1].0;
    // Weight of a cross product: its expected (noise-free) length ∝ |V(t_k)| times
    // the angle the reference turned through since t_k (∝ T − t_k), not its measured
    // length — a short early V with velocity noise δ has a cross product of length
    // δ |V(T)| whatever the signal, and would weigh as much as the good ones.
    let crosses: Vec<_> = pairs[..pairs.len() - 1]
        .iter()
        .map(|(t, vb, vn)| (vb.cross(&vb_t), vn.cross(&vn_t), vn.norm() * (t_end - t)))
        .collect();
    let total: f64 = crosses.iter().map(|c| c.2).sum();
    let mut used = vec![(ub, un, 1.0)];
    for (cb, cn, w) in &crosses {
        if let (Some(b), Some(n)) = (cb.try_normalize(0.0), cn.try_normalize(0.0)) {
            used.push((b, n, w / total));
        }
    }
    wahba(&used)
}
