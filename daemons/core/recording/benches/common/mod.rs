//! Benchmark input shared by the CSV and the binary readers' benches.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use recording::ImuRow;

/// `n` rows of a ship at rest: Earth rate and gravity increments over 10 ms plus
/// white noise, so every value needs ~17 significant digits in CSV.
pub fn rows(n: usize) -> Vec<ImuRow> {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let dt = 0.01;
    (0..n)
        .map(|i| {
            let mut noise = || rng.random_range(-1e-7..1e-7);
            ImuRow {
                t_s: i as f64 * dt,
                dtheta_rad: [noise(), 7.292115e-7 * 0.5 + noise(), 7.292115e-7 * 0.85 + noise()],
                dv_mps: [1e3 * noise(), 1e3 * noise(), 9.81 * dt + 1e3 * noise()],
            }
        })
        .collect()
}
