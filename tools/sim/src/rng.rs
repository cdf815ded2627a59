//! Random streams and the first-order Gauss–Markov process.
//!
//! Every random process has its own ChaCha12 stream: key = the scenario `seed`
//! as 8 little-endian bytes followed by 24 zero bytes, stream number = the
//! process's [`Stream`] id. A stream is consumed at a fixed pace (a fixed number
//! of draws per epoch, whether or not its output is switched on or in an outage),
//! so enabling, disabling or re-tuning one process never changes another.

use rand::SeedableRng;
use rand_chacha::ChaCha12Rng;
use rand_distr::{Distribution, StandardNormal};

/// The per-process stream numbers (ChaCha stream ids). Fixed: part of the
/// reproducibility contract of recordings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// Current Markov samples: 2 draws (E, N) per knot.
    Current = 1,
    /// Gyro Markov drift: 3 draws per IMU period (after 3 for the initial state).
    GyroMarkov = 2,
    /// Accelerometer Markov bias: 3 draws per IMU period (after 3 for the initial state).
    AccelMarkov = 3,
    /// Gyro white noise: 3 draws per IMU period.
    GyroWhite = 4,
    /// Accelerometer white noise: 3 draws per IMU period.
    AccelWhite = 5,
    /// GNSS: 6 draws (E, N, U position, E, N, U velocity) per GNSS epoch.
    Gnss = 6,
    /// Log: 2 draws (longitudinal, transverse) per log epoch.
    Log = 7,
}

/// A seeded source of standard normal numbers for one [`Stream`].
#[derive(Debug, Clone)]
pub struct Normal {
    rng: ChaCha12Rng,
}

impl Normal {
    /// The stream `stream` of the master seed `seed`.
    #[must_use]
    pub fn new(seed: u64, stream: Stream) -> Self {
        let mut key = [0u8; 32];
        key[..8].copy_from_slice(&seed.to_le_bytes());
        let mut rng = ChaCha12Rng::from_seed(key);
        rng.set_stream(stream as u64);
        Self { rng }
    }

    /// One N(0, 1) draw.
    pub fn draw(&mut self) -> f64 {
        StandardNormal.sample(&mut self.rng)
    }

    /// Three independent N(0, 1) draws.
    pub fn draw3(&mut self) -> [f64; 3] {
        [self.draw(), self.draw(), self.draw()]
    }
}

/// A scalar first-order Gauss–Markov process `ẋ = −x/τ + w`, stationary with
/// standard deviation σ, sampled exactly at a fixed step Δ:
/// `x_{k+1} = a x_k + σ √(1 − a²) n_k`, `a = e^{−Δ/τ}` (Gelb, "Applied Optimal
/// Estimation", §4.4; Groves 2nd ed. §14.2.6). The initial state is drawn from the
/// stationary distribution N(0, σ²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Markov {
    /// Current state.
    pub x: f64,
    a: f64,
    q: f64,
}

impl Markov {
    /// A process with σ, τ and step Δ, started from `sigma · n0` (n0 ~ N(0, 1)).
    #[must_use]
    pub fn new(sigma: f64, tau: f64, step: f64, n0: f64) -> Self {
        let a = (-step / tau).exp();
        // 1 − a² = −expm1(−2Δ/τ), accurate when Δ ≪ τ.
        let q = sigma * (-(-2.0 * step / tau).exp_m1()).sqrt();
        Self { x: sigma * n0, a, q }
    }

    /// Advance one step with the N(0, 1) draw `n`; returns the new state.
    pub fn step(&mut self, n: f64) -> f64 {
        self.x = self.a * self.x + self.q * n;
        self.x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_differ_and_repeat() {
        let a: Vec<f64> = (0..5)
            .map({
                let mut n = Normal::new(7, Stream::Gnss);
                move |_| n.draw()
            })
            .collect();
        let mut n2 = Normal::new(7, Stream::Gnss);
        let b: Vec<f64> = (0..5).map(|_| n2.draw()).collect();
        let mut n3 = Normal::new(7, Stream::Log);
        let c: Vec<f64> = (0..5).map(|_| n3.draw()).collect();
        assert_eq!(a, b, "same seed and stream must repeat");
        assert_ne!(a, c, "different streams must differ");
    }
}
