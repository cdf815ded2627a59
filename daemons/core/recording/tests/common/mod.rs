//! Random rows for the round-trip tests of the CSV and the binary formats.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// A random finite f64 from random bits (every exponent equally likely, so
/// subnormals and huge values occur), mixed with hand-picked awkward ones.
pub fn any_finite(rng: &mut ChaCha8Rng) -> f64 {
    const SPECIAL: [f64; 9] =
        [0.0, -0.0, f64::MIN_POSITIVE, 5e-324, -5e-324, f64::MAX, f64::MIN, 0.1, 1.0 / 3.0];
    if rng.random_range(0..7) == 0 {
        return SPECIAL[rng.random_range(0..SPECIAL.len())];
    }
    loop {
        let v = f64::from_bits(rng.random::<u64>());
        if v.is_finite() {
            return v;
        }
    }
}

/// `n` strictly increasing times with full-precision fractions, steps of at
/// least `min_step_s`.
pub fn times(rng: &mut ChaCha8Rng, n: usize, min_step_s: f64) -> Vec<f64> {
    let mut t = rng.random_range(-1e3..1e3);
    (0..n)
        .map(|_| {
            t += rng.random_range(min_step_s..10.0);
            t
        })
        .collect()
}

/// An optional value, absent 30 % of the time.
pub fn maybe(rng: &mut ChaCha8Rng) -> Option<f64> {
    if rng.random_bool(0.3) { None } else { Some(any_finite(rng)) }
}

/// A random finite increment of magnitude at most `cap`: [`any_finite`] when it
/// is within `cap`, otherwise its sign and mantissa bits scaled into
/// `[cap/2, cap)`, so the values stay bit-diverse but physically possible for
/// the IMU reader's limits (recording::imu_limits; `cap` below limit × the
/// shortest interval of the rows).
pub fn any_increment(rng: &mut ChaCha8Rng, cap: f64) -> f64 {
    let v = any_finite(rng);
    if v.abs() <= cap {
        return v;
    }
    let unit = f64::from_bits((v.to_bits() & 0x800F_FFFF_FFFF_FFFF) | (1023_u64 << 52));
    unit * 0.5 * cap
}
