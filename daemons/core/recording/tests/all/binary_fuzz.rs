//! Seeded random mutations of valid `.sinsrec` files (bit flips, byte
//! overwrites, insertions, deletions, truncations, garbage): the readers never
//! panic, and what they yield is always a prefix of the original rows (every
//! block is CRC-checked before its records are yielded; CRC-32 detects every
//! burst of ≤ 32 bits and misses a random change with probability 2⁻³², so with
//! fixed seeds this cannot flake). A single flipped bit after the header is
//! always reported (in the header: at open), and exactly the blocks before it
//! are yielded.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use recording::binary::{BinaryKind, BinaryReader, BinaryWriter, CreationInfo};
use recording::{GnssRow, ImuRow, LogRow};

const B: usize = 8;

fn file<K: BinaryKind>(rows: &[K]) -> Vec<u8> {
    let info =
        CreationInfo { tool: Some("fuzz".into()), source: Some("seeded".into()), created_unix_s: Some(1) };
    let mut w = BinaryWriter::<K, Vec<u8>>::from_writer("f", Vec::new(), &info, B as u32).expect("header");
    for r in rows {
        w.write(r).expect("write");
    }
    w.finish().expect("finish")
}

/// Rows yielded and whether the stream ended with an error.
fn read<K: BinaryKind>(bytes: &[u8]) -> (Vec<K>, bool) {
    let Ok(reader) = BinaryReader::<K, &[u8]>::from_reader("f", bytes) else { return (Vec::new(), true) };
    let mut got = Vec::new();
    for r in reader {
        match r {
            Ok(r) => got.push(r),
            Err(_) => return (got, true),
        }
    }
    (got, false)
}

fn mutate(rng: &mut ChaCha8Rng, b: &mut Vec<u8>) {
    let len = b.len();
    match rng.random_range(0..6) {
        0 => {
            let i = rng.random_range(0..len);
            b[i] ^= 1 << rng.random_range(0..8);
        }
        1 => {
            for _ in 0..rng.random_range(1..8) {
                let i = rng.random_range(0..len);
                b[i] = rng.random();
            }
        }
        2 => {
            let i = rng.random_range(0..=len);
            let n = rng.random_range(1..64);
            let junk: Vec<u8> = (0..n).map(|_| rng.random()).collect();
            b.splice(i..i, junk);
        }
        3 => {
            let i = rng.random_range(0..len);
            let j = (i + rng.random_range(1..64)).min(len);
            b.drain(i..j);
        }
        4 => b.truncate(rng.random_range(0..len)),
        _ if len < 4 => b.clear(),
        _ => {
            // Overwrite a little-endian u32/u16 field with an extreme value.
            let i = rng.random_range(0..len.saturating_sub(4));
            let v: u32 = [0, 1, u32::MAX, 0x8000_0000, 65_536, 65_537][rng.random_range(0..6)];
            b[i..i + 4].copy_from_slice(&v.to_le_bytes());
        }
    }
}

fn fuzz<K: BinaryKind + PartialEq + std::fmt::Debug>(rows: &[K], seed: u64, cases: usize) {
    let good = file(rows);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for case in 0..cases {
        let mut b = good.clone();
        for _ in 0..rng.random_range(1..4) {
            if !b.is_empty() {
                mutate(&mut rng, &mut b);
            }
        }
        let (got, _) = read::<K>(&b);
        assert!(got.len() <= rows.len() && got[..] == rows[..got.len()], "seed {seed} case {case}");
    }
    // Pure garbage of every length up to 200 bytes, and garbage after a valid magic.
    for n in 0..200 {
        let mut b: Vec<u8> = (0..n).map(|_| rng.random()).collect();
        let _ = read::<K>(&b);
        if n >= 8 {
            b[..8].copy_from_slice(&good[..8]);
            let _ = read::<K>(&b);
        }
    }
}

/// Every single-bit flip after the header: an error, and exactly the records
/// of the blocks wholly before the flipped byte.
fn every_bit_after_header<K: BinaryKind + PartialEq + std::fmt::Debug>(rows: &[K]) {
    let good = file(rows);
    let h = u32::from_le_bytes([good[12], good[13], good[14], good[15]]) as usize;
    // End offset of each block and the records up to it (the last may be short).
    let mut ends = Vec::new();
    let (mut at, mut n) = (h, 0);
    while n < rows.len() {
        let k = B.min(rows.len() - n);
        at += 4 + k * K::RECORD_SIZE + 4;
        n += k;
        ends.push((at, n));
    }
    // In the header: refused at open (magic, version, length or header CRC).
    for pos in 0..h {
        for bit in 0..8 {
            let mut b = good.clone();
            b[pos] ^= 1 << bit;
            assert!(
                BinaryReader::<K, &[u8]>::from_reader("f", &b[..]).is_err(),
                "header byte {pos} bit {bit}"
            );
        }
    }
    for pos in h..good.len() {
        for bit in 0..8 {
            let mut b = good.clone();
            b[pos] ^= 1 << bit;
            let (got, failed) = read::<K>(&b);
            assert!(failed, "flip at byte {pos} bit {bit} not detected");
            let expected = ends.iter().take_while(|&&(end, _)| end <= pos).last().map_or(0, |&(_, n)| n);
            assert_eq!(got.len(), expected, "flip at byte {pos} bit {bit}");
            assert_eq!(got[..], rows[..expected]);
        }
    }
}

fn imu(n: usize) -> Vec<ImuRow> {
    (0..n)
        .map(|i| {
            let x = i as f64;
            ImuRow { t_s: 0.01 * x, dtheta_rad: [1e-6 * x, 2e-7, -3e-9], dv_mps: [0.0, -x, 0.0981] }
        })
        .collect()
}

fn gnss(n: usize) -> Vec<GnssRow> {
    (0..n)
        .map(|i| GnssRow {
            t_s: i as f64,
            lat_deg: 59.9,
            lon_deg: 30.3 + 1e-5 * i as f64,
            h_m: 12.0,
            v_enu_mps: [1.0, 5.0, 0.0],
            sigma_pos_m: (i % 2 == 0).then_some(3.0),
            sigma_vel_mps: (i % 3 == 0).then_some(0.1),
        })
        .collect()
}

fn log(n: usize) -> Vec<LogRow> {
    (0..n)
        .map(|i| LogRow { t_s: i as f64, v_long_mps: 5.0, v_trans_mps: (i % 2 == 0).then_some(0.1) })
        .collect()
}

#[test]
fn random_mutations_never_panic_and_yield_a_prefix() {
    fuzz(&imu(61), 1, 20_000);
    fuzz(&gnss(29), 2, 10_000);
    fuzz(&log(45), 3, 10_000);
}

#[test]
fn every_single_bit_flip_after_the_header_is_caught() {
    every_bit_after_header(&imu(21));
    every_bit_after_header(&gnss(11));
    every_bit_after_header(&log(19));
}
