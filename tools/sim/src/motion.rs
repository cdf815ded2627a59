//! The analytic ship motion: attitude K(t), ψ(t), θ(t) with their rates, and the
//! ground velocity v_n(t) with its derivative, all closed-form in time (given the
//! current). Position is not analytic (it is the integral of v_n) and lives in
//! [`crate::simulate`].
//!
//! * Heading `K = K0 + ΔK_turns(t) + A_K sin(ω_K t + φ_K)`, pitch `ψ = A_ψ sin(ω_ψ t + φ_ψ)`,
//!   roll `θ = A_θ sin(ω_θ t + φ_θ)`; height `h = h0 + A_h sin(ω_h t + φ_h)`.
//! * Velocity through the water: horizontal, speed V, course through the water
//!   `χ = K0 + ΔK_turns(t) − β(t)` with β the signed drift angle (positive in a
//!   starboard turn: the water velocity points to port of the bow, to the outside
//!   of the turn). The yaw oscillation is a rotation of the hull about its centre;
//!   it does not swing the velocity.
//! * Ground velocity `v_n = V[sin χ, cos χ, 0] + [c_E, c_N, 0] + [0, 0, ḣ]`
//!   (method.md: ground velocity = velocity through the water + current), or
//!   `[0, 0, ḣ]` when the ship holds its position.

use std::f64::consts::TAU;

use nalgebra::{Matrix3, Vector3};
use shared_types::conventions::Attitude;
use shared_types::units::DEG;

use crate::current::CurrentSample;
use crate::scenario::{Harmonic, Scenario};
use crate::turns::TurnProfile;

/// `A sin(ωt + φ)` in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sine {
    amp: f64,
    omega: f64,
    phase: f64,
}

impl Sine {
    fn from_deg(h: &Harmonic) -> Self {
        Self { amp: h.amplitude_deg * DEG, omega: TAU / h.period_s, phase: h.phase_deg * DEG }
    }
    /// Value, first and second derivative.
    fn eval(&self, t: f64) -> [f64; 3] {
        if self.amp == 0.0 {
            return [0.0; 3];
        }
        let (s, c) = (self.omega * t + self.phase).sin_cos();
        [self.amp * s, self.amp * self.omega * c, -self.amp * self.omega * self.omega * s]
    }
}

/// Ship attitude and its rates at an instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeState {
    /// Heading (not wrapped), pitch, roll [rad].
    pub attitude: Attitude,
    /// `[K̇, ψ̇, θ̇]` [rad/s].
    pub euler_rates: [f64; 3],
    /// `C_o^n`.
    pub c_o_n: Matrix3<f64>,
    /// Angular rate of the ship relative to the navigation frame, ship axes [rad/s].
    pub w_no_o: Vector3<f64>,
}

/// Ship velocity and height at an instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityState {
    /// Ground velocity ENU [m/s].
    pub v_n: Vector3<f64>,
    /// Its time derivative [m/s²].
    pub a_n: Vector3<f64>,
    /// Velocity through the water ENU (= v_n − current) [m/s].
    pub water_n: Vector3<f64>,
    /// Ellipsoidal height [m].
    pub h: f64,
}

/// The analytic motion of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionModel {
    k0: f64,
    speed: f64,
    hold_position: bool,
    yaw: Sine,
    pitch: Sine,
    roll: Sine,
    heave: Sine,
    h0: f64,
    turns: TurnProfile,
}

impl MotionModel {
    /// The motion of a (validated) scenario.
    #[must_use]
    pub fn new(s: &Scenario) -> Self {
        let m = &s.motion;
        Self {
            k0: m.heading_deg * DEG,
            speed: m.speed_mps,
            hold_position: m.hold_position,
            yaw: Sine::from_deg(&m.yaw),
            pitch: Sine::from_deg(&m.pitch),
            roll: Sine::from_deg(&m.roll),
            heave: Sine {
                amp: m.heave.amplitude_m,
                omega: TAU / m.heave.period_s,
                phase: m.heave.phase_deg * DEG,
            },
            h0: s.start.h_m,
            turns: TurnProfile::new(&s.turns, m.drift_angle_deg),
        }
    }

    /// Times where a derivative of the motion has a kink (turn phase boundaries).
    #[must_use]
    pub fn breakpoints(&self) -> Vec<f64> {
        self.turns.breakpoints()
    }

    /// Attitude and rates at elapsed time `t` [s].
    #[must_use]
    pub fn attitude(&self, t: f64) -> AttitudeState {
        let turn = self.turns.at(t);
        let [ky, ky_dot, _] = self.yaw.eval(t);
        let [psi, psi_dot, _] = self.pitch.eval(t);
        let [theta, theta_dot, _] = self.roll.eval(t);
        let k = self.k0 + turn.angle + ky;
        let k_dot = turn.rate + ky_dot;
        let attitude = Attitude { heading: k, pitch: psi, roll: theta };
        let (st, ct) = theta.sin_cos();
        let (sp, cp) = psi.sin_cos();
        // Inverse of Attitude::euler_rates (conventions.rs): differentiating
        // C_o^n = R_z(−K)R_x(ψ)R_y(θ).
        let w_no_o = Vector3::new(
            k_dot * st * cp + psi_dot * ct,
            -k_dot * sp + theta_dot,
            -k_dot * ct * cp + psi_dot * st,
        );
        AttitudeState { attitude, euler_rates: [k_dot, psi_dot, theta_dot], c_o_n: attitude.c_o_n(), w_no_o }
    }

    /// Ground velocity, its derivative and the height at elapsed time `t` [s],
    /// given the current at `t`.
    #[must_use]
    pub fn velocity(&self, t: f64, current: &CurrentSample) -> VelocityState {
        let [dh, h_dot, h_ddot] = self.heave.eval(t);
        let h = self.h0 + dh;
        let c = Vector3::new(current.v_en.x, current.v_en.y, 0.0);
        if self.hold_position {
            let v_n = Vector3::new(0.0, 0.0, h_dot);
            return VelocityState { v_n, a_n: Vector3::new(0.0, 0.0, h_ddot), water_n: v_n - c, h };
        }
        let turn = self.turns.at(t);
        let chi = self.k0 + turn.angle - turn.drift;
        let chi_dot = turn.rate - turn.drift_rate;
        let (s, co) = chi.sin_cos();
        let water_h = Vector3::new(self.speed * s, self.speed * co, 0.0);
        let v_n = water_h + c + Vector3::new(0.0, 0.0, h_dot);
        let a_n = Vector3::new(
            self.speed * chi_dot * co + current.a_en.x,
            -self.speed * chi_dot * s + current.a_en.y,
            h_ddot,
        );
        VelocityState { v_n, a_n, water_n: v_n - c, h }
    }
}
