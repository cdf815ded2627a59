//! `recording::shortest` writes what `ryu` writes (the text of every CSV file
//! before issue 22), byte for byte. Expected values: `ryu::Buffer::format_finite`
//! itself, an independent implementation of the shortest round-trip digits.

use rand::{RngExt, SeedableRng};
use recording::shortest::shortest;

fn check(v: f64) {
    if v.is_finite() {
        let want = ryu::Buffer::new().format_finite(v).to_owned();
        assert_eq!(shortest(v), want, "bits {:#018x}", v.to_bits());
    }
}

#[test]
fn random_bit_patterns_give_ryus_text() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(22);
    for _ in 0..1_000_000 {
        check(f64::from_bits(rng.random::<u64>()));
    }
    // Numbers like the files' (times, angles, increments): random in [-1e4, 1e4].
    for _ in 0..300_000 {
        check(rng.random_range(-1e4..1e4));
    }
}

#[test]
fn powers_of_ten_integers_and_their_neighbours_give_ryus_text() {
    // Where the decimal and the exponent forms switch (1e-5, 1e16, …).
    for e in -325..=308 {
        let p: f64 = format!("1e{e}").parse().expect("a power of ten");
        for v in [p, -p] {
            let b = v.to_bits();
            for d in 0..4u64 {
                check(f64::from_bits(b.wrapping_add(d)));
                check(f64::from_bits(b.wrapping_sub(d)));
            }
            check(v * 1.5);
        }
    }
    for v in [0.0, -0.0, 1.0, 15.0, 9_007_199_254_740_993.0, f64::MAX, f64::MIN_POSITIVE, 5e-324] {
        check(v);
    }
    for k in 0..100_000 {
        check(f64::from(k) * 0.01);
    }
}
