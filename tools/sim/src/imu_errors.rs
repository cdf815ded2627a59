//! IMU error model applied to the exact increments (Groves 2nd ed. §4.4, eq. 4.18
//! in increment form; Titterton & Weston §8.2):
//!
//! ```text
//! dθ = (I + diag k_g) ∫ω dt + (d + m̄_g) dt + N_g √dt n_g
//! dv = (I + diag k_a) ∫f dt + (b + m̄_a) dt + N_a √dt n_a
//! ```
//!
//! `m̄` is the trapezoid mean of the Markov state at both ends of the period (the
//! exact-discretized process of [`crate::rng::Markov`], stepped once per period);
//! white noise of density N [unit/√Hz] integrates to an increment of σ = N √dt.

use nalgebra::Vector3;
use shared_types::units::DEG_PER_HOUR;

use crate::rng::{Markov, Normal, Stream};
use crate::scenario::ImuErrors;

/// One sensor triad's error processes.
#[derive(Debug, Clone)]
struct Triad {
    constant: Vector3<f64>,
    scale: Vector3<f64>,
    markov: [Markov; 3],
    markov_rng: Normal,
    white_sigma: f64,
    white_rng: Normal,
}

impl Triad {
    #[allow(clippy::too_many_arguments)]
    fn new(
        seed: u64,
        markov_stream: Stream,
        white_stream: Stream,
        constant: Vector3<f64>,
        scale_ppm: &[f64; 3],
        markov_sigma: Vector3<f64>,
        tau: f64,
        white_density: f64,
        dt: f64,
    ) -> Self {
        let mut markov_rng = Normal::new(seed, markov_stream);
        let n0 = markov_rng.draw3();
        let markov = [0, 1, 2].map(|i| Markov::new(markov_sigma[i], tau, dt, n0[i]));
        Self {
            constant,
            scale: Vector3::from(*scale_ppm) * 1e-6,
            markov,
            markov_rng,
            white_sigma: white_density * dt.sqrt(),
            white_rng: Normal::new(seed, white_stream),
        }
    }

    fn markov_state(&self) -> Vector3<f64> {
        Vector3::new(self.markov[0].x, self.markov[1].x, self.markov[2].x)
    }

    fn total_bias(&self) -> Vector3<f64> {
        self.constant + self.markov_state()
    }

    fn apply(&mut self, exact: &Vector3<f64>, dt: f64) -> Vector3<f64> {
        let before = self.markov_state();
        let n = self.markov_rng.draw3();
        for (m, n) in self.markov.iter_mut().zip(n) {
            m.step(n);
        }
        let mean_markov = (before + self.markov_state()) / 2.0;
        let w = Vector3::from(self.white_rng.draw3()) * self.white_sigma;
        exact + exact.component_mul(&self.scale) + (self.constant + mean_markov) * dt + w
    }
}

/// The IMU error model of a scenario; [`ImuErrorModel::apply`] is called once per period.
#[derive(Debug, Clone)]
pub struct ImuErrorModel {
    /// `None` for an ideal IMU.
    triads: Option<(Triad, Triad)>,
    dt: f64,
}

impl ImuErrorModel {
    /// From the scenario's `[imu]`, the master seed and the IMU period dt [s].
    #[must_use]
    pub fn new(e: &ImuErrors, seed: u64, dt: f64) -> Self {
        if e.ideal {
            return Self { triads: None, dt };
        }
        let gyro = Triad::new(
            seed,
            Stream::GyroMarkov,
            Stream::GyroWhite,
            Vector3::from(e.gyro_drift_dph) * DEG_PER_HOUR,
            &e.gyro_scale_factor_ppm,
            Vector3::from(e.gyro_markov_sigma_dph) * DEG_PER_HOUR,
            e.gyro_markov_tau_s,
            e.gyro_noise_dph_per_sqrt_hz * DEG_PER_HOUR,
            dt,
        );
        let accel = Triad::new(
            seed,
            Stream::AccelMarkov,
            Stream::AccelWhite,
            Vector3::from(e.accel_bias_mps2),
            &e.accel_scale_factor_ppm,
            Vector3::from(e.accel_markov_sigma_mps2),
            e.accel_markov_tau_s,
            e.accel_noise_mps2_per_sqrt_hz,
            dt,
        );
        Self { triads: Some((gyro, accel)), dt }
    }

    /// Corrupt one period's exact increments `(∫ω dt, ∫f dt)`; advances the processes.
    pub fn apply(&mut self, dtheta: &Vector3<f64>, dv: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        match self.triads.as_mut() {
            None => (*dtheta, *dv),
            Some((g, a)) => (g.apply(dtheta, self.dt), a.apply(dv, self.dt)),
        }
    }

    /// Present gyro drift (constant + Markov) [rad/s], IMU axes.
    #[must_use]
    pub fn gyro_drift(&self) -> Vector3<f64> {
        self.triads.as_ref().map_or_else(Vector3::zeros, |(g, _)| g.total_bias())
    }

    /// Present accelerometer bias (constant + Markov) [m/s²], IMU axes.
    #[must_use]
    pub fn accel_bias(&self) -> Vector3<f64> {
        self.triads.as_ref().map_or_else(Vector3::zeros, |(_, a)| a.total_bias())
    }
}
