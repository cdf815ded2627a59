//! `NavState`: the strapdown integrator's output at IMU rate.

#[cfg(feature = "ipc")]
use iceoryx2::prelude::ZeroCopySend;
use nalgebra::{Quaternion, UnitQuaternion};

use super::aiding_mode::AidingMode;
use super::header::Header;
use super::layout::message_layout;
use super::raw_enum::{InvalidEnum, decode, raw_enum};

raw_enum! {
    /// What the integrator is doing.
    pub enum NavMode {
        /// Waiting for IMU data or for an initial position.
        Initialising = 0,
        /// Aligning: attitude (at least heading) is not yet fit for use.
        Aligning = 1,
        /// Navigating: the outputs follow the `NavState::*_VALID` bits.
        Navigating = 2,
        /// Stopped on a fault (IMU lost, numerical failure); outputs are stale.
        Fault = 3,
    }
}

/// The navigation solution at `header.sensor_time_ns` (the end of the IMU
/// interval it integrated), after the corrections received so far.
///
/// Attitude is given twice: as the quaternion `q_b_n` for computation and as ship
/// heading/pitch/roll (`crate::conventions`) for people and for the maneuver
/// detector. `header.reset_counter` increments whenever the state jumps (alignment
/// done, a [`super::Correction`] applied); `header.flags` carries the
/// `NavState::*_VALID` bits.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend), type_name("sinsd.NavState.v2"))]
#[repr(C)]
pub struct NavState {
    /// Common header.
    pub header: Header,
    /// Geodetic latitude φ. `[rad]` `[@frame WGS-84]` `[@invalid NaN]`
    pub lat: f64,
    /// Longitude λ, in `(-π, π]`. `[rad]` `[@frame WGS-84]` `[@invalid NaN]`
    pub lon: f64,
    /// Ellipsoidal height h. `[m]` `[@frame WGS-84]` `[@invalid NaN]`
    pub h: f64,
    /// Velocity over ground `[v_E, v_N, v_U]`. `[m/s]` `[@frame ENU]` `[@invalid NaN]`
    pub v_n: [f64; 3],
    /// Attitude quaternion `[q0, q1, q2, q3]`: **Hamilton, scalar first**, unit
    /// norm, mapping IMU axes to ENU: `v_n = q ⊗ (0, v_b) ⊗ q*`, i.e. the rotation
    /// matrix of q is `C_b^n`. (nalgebra: `Quaternion::new(q0, q1, q2, q3)`; see
    /// [`NavState::attitude_b_n`].) `[1]` `[@frame IMU b → ENU n]` `[@invalid NaN]`
    pub q_b_n: [f64; 4],
    /// Ship heading K, clockwise from true north, `[0, 2π)`, from
    /// `C_o^n = C_b^n (C_b^o)ᵀ`. `[rad]` `[@frame ship o vs ENU]` `[@invalid NaN]`
    pub heading: f64,
    /// Ship pitch ψ, bow up positive. `[rad]` `[@frame ship o vs ENU]` `[@invalid NaN]`
    pub pitch: f64,
    /// Ship roll θ, starboard down positive. `[rad]` `[@frame ship o vs ENU]`
    /// `[@invalid NaN]`
    pub roll: f64,
    /// Angular rate of the IMU relative to inertial space, compensated for the
    /// estimated gyro drift, mean over the last IMU interval. `[rad/s]`
    /// `[@frame IMU axes b]` `[@invalid NaN]`
    pub w_ib_b: [f64; 3],
    /// Specific force, compensated for the estimated accelerometer bias, mean over
    /// the last IMU interval. `[m/s²]` `[@frame IMU axes b]` `[@invalid NaN]`
    pub f_b: [f64; 3],
    /// Ship attitude rates `[K̇, ψ̇, θ̇]` over the last IMU interval (heading, pitch,
    /// roll; `conventions::Attitude::euler_rates`, method.md eq. 1 for K̇, unsmoothed);
    /// K̇ is positive for a clockwise (starboard) turn. `[rad/s]`
    /// `[@frame ship o vs ENU]` `[@invalid NaN]`
    pub attitude_rates: [f64; 3],
    /// 1σ heading error (of φ_U = δK). `[rad]` `[@invalid NaN = unknown]`
    pub sigma_heading: f64,
    /// 1σ level errors `[σ(φ_E), σ(φ_N)]` (the paper's β, γ). `[rad]` `[@frame ENU]`
    /// `[@invalid NaN = unknown]`
    pub sigma_level_n: [f64; 2],
    /// 1σ position errors `[σ_E, σ_N, σ_U]`. `[m]` `[@frame ENU]`
    /// `[@invalid NaN = unknown]`
    pub sigma_pos_n: [f64; 3],
    /// Raw [`NavMode`]; read it with [`NavState::mode`]. `[enum NavMode]`
    /// `[@invalid any other value]`
    pub mode: u8,
    /// Raw [`AidingMode`] of the last correction applied (which reference the
    /// filter uses); read it with [`NavState::aiding`]. `[enum AidingMode]`
    /// `[@invalid any other value]`
    pub aiding: u8,
    /// Explicit padding, always zero.
    pub _pad: [u8; 6],
}

message_layout!(NavState, size = 264, align = 8, chain = Header, {
    header: Header = "Header" @ 0,
    lat: f64 = "f64" @ 32,
    lon: f64 = "f64" @ 40,
    h: f64 = "f64" @ 48,
    v_n: [f64; 3] = "f64[3]" @ 56,
    q_b_n: [f64; 4] = "f64[4]" @ 80,
    heading: f64 = "f64" @ 112,
    pitch: f64 = "f64" @ 120,
    roll: f64 = "f64" @ 128,
    w_ib_b: [f64; 3] = "f64[3]" @ 136,
    f_b: [f64; 3] = "f64[3]" @ 160,
    attitude_rates: [f64; 3] = "f64[3]" @ 184,
    sigma_heading: f64 = "f64" @ 208,
    sigma_level_n: [f64; 2] = "f64[2]" @ 216,
    sigma_pos_n: [f64; 3] = "f64[3]" @ 232,
    mode: u8 = "u8" @ 256,
    aiding: u8 = "u8" @ 257,
    _pad: [u8; 6] = "u8[6]" @ 258,
});

impl NavState {
    /// iceoryx2 type name of this payload.
    pub const TYPE_NAME: &'static str = "sinsd.NavState.v2";

    /// `header.flags`: pitch, roll and the level part of `q_b_n` are fit for use.
    pub const ATTITUDE_VALID: u32 = 1 << 0;
    /// `header.flags`: heading (and the full `q_b_n`) is fit for use.
    pub const HEADING_VALID: u32 = 1 << 1;
    /// `header.flags`: `v_n` is fit for use.
    pub const VELOCITY_VALID: u32 = 1 << 2;
    /// `header.flags`: `lat`, `lon`, `h` are fit for use.
    pub const POSITION_VALID: u32 = 1 << 3;
    /// `header.flags`: degraded, not invalid. The solution was carried across an
    /// IMU gap in which samples were lost (docs/faults-imu.md, "Gap recovery"):
    /// it is the best there is and its 1σ (`sigma_*`) says how good; the
    /// `ATTITUDE_VALID` / `HEADING_VALID` bits stay cleared while their σ is above
    /// the valid threshold (0.1° level, 0.5° heading) and come back by themselves,
    /// with this bit cleared, once the filter has brought the σ below it. A
    /// reader that does not know this bit sees the attitude invalid meanwhile.
    pub const DEGRADED: u32 = 1 << 4;
    /// All four validity bits.
    pub const VALID_MASK: u32 =
        Self::ATTITUDE_VALID | Self::HEADING_VALID | Self::VELOCITY_VALID | Self::POSITION_VALID;

    /// The integrator mode, or [`InvalidEnum`] if the raw byte is unknown.
    pub fn mode(&self) -> Result<NavMode, InvalidEnum> {
        decode(self.mode, "NavState", "mode")
    }

    /// Store `m` in the raw field.
    pub fn set_mode(&mut self, m: NavMode) {
        self.mode = m.as_raw();
    }

    /// The aiding mode, or [`InvalidEnum`] if the raw byte is unknown.
    pub fn aiding(&self) -> Result<AidingMode, InvalidEnum> {
        decode(self.aiding, "NavState", "aiding")
    }

    /// Store `m` in the raw field.
    pub fn set_aiding(&mut self, m: AidingMode) {
        self.aiding = m.as_raw();
    }

    /// `q_b_n` as a nalgebra unit quaternion (renormalised); its rotation matrix
    /// is `C_b^n`. `None` if a component is not finite or the norm is zero.
    #[must_use]
    pub fn attitude_b_n(&self) -> Option<UnitQuaternion<f64>> {
        let [w, x, y, z] = self.q_b_n;
        let q = Quaternion::new(w, x, y, z);
        if !self.q_b_n.iter().all(|c| c.is_finite()) || q.norm() == 0.0 {
            return None;
        }
        Some(UnitQuaternion::from_quaternion(q))
    }

    /// Store the attitude `C_b^n` given as a unit quaternion, scalar first.
    pub fn set_attitude_b_n(&mut self, q: &UnitQuaternion<f64>) {
        self.q_b_n = [q.w, q.i, q.j, q.k];
    }
}

impl Default for NavState {
    /// Nothing known: NaN everywhere, mode `Initialising`, no valid bits.
    fn default() -> Self {
        Self {
            header: Header::default(),
            lat: f64::NAN,
            lon: f64::NAN,
            h: f64::NAN,
            v_n: [f64::NAN; 3],
            q_b_n: [f64::NAN; 4],
            heading: f64::NAN,
            pitch: f64::NAN,
            roll: f64::NAN,
            w_ib_b: [f64::NAN; 3],
            f_b: [f64::NAN; 3],
            attitude_rates: [f64::NAN; 3],
            sigma_heading: f64::NAN,
            sigma_level_n: [f64::NAN; 2],
            sigma_pos_n: [f64::NAN; 3],
            mode: NavMode::Initialising.as_raw(),
            aiding: AidingMode::None.as_raw(),
            _pad: [0; 6],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::conventions::Attitude;
    use nalgebra::{Rotation3, Vector3};

    #[test]
    fn quaternion_maps_imu_axes_to_enu() {
        // Identity mounting, ship heading 90° (east), level: the bow axis y_b must
        // map to East and the starboard axis x_b to South (conventions.rs).
        let c_b_n = Attitude::from_degrees(90.0, 0.0, 0.0).c_o_n();
        let mut s = NavState::default();
        s.set_attitude_b_n(&UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(c_b_n)));
        let q = s.attitude_b_n().expect("finite quaternion");
        assert!((q * Vector3::y() - Vector3::x()).norm() < 1e-12);
        assert!((q * Vector3::x() + Vector3::y()).norm() < 1e-12);
        // Scalar first: a 90° turn about Up has q = [cos45°, 0, 0, ±sin45°], and
        // the clockwise heading is a negative rotation about Up.
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let [w, x, y, z] = s.q_b_n;
        assert!((w.abs() - h).abs() < 1e-12 && x.abs() < 1e-12 && y.abs() < 1e-12);
        assert!((z * w.signum() + h).abs() < 1e-12);
    }

    #[test]
    fn invalid_quaternion_is_none_and_mode_decodes() {
        let mut s = NavState::default();
        assert!(s.attitude_b_n().is_none());
        assert_eq!(s.mode(), Ok(NavMode::Initialising));
        s.set_mode(NavMode::Navigating);
        assert_eq!(s.mode, 2);
        s.mode = 9;
        let e = s.mode().expect_err("9 is not a NavMode");
        assert_eq!((e.message, e.field, e.value), ("NavState", "mode", 9));
    }
}
