//! Fuzz-style robustness: thousands of seeded random mutations of valid files
//! must give `Err`, never a panic, and whatever a reader accepts must satisfy
//! the contract (finite values, strictly increasing time, nothing after an error).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use recording::{
    GnssReader, ImuReader, LogReader, NavReader, RecordingError, SensorTruthReader, TableReader,
};

fn valid_imu(rng: &mut ChaCha8Rng) -> Vec<u8> {
    let mut s =
        String::from("# generated\nt_s,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_mps,dv_y_mps,dv_z_mps\n");
    for i in 0..40 {
        let v: Vec<String> = (0..6).map(|_| format!("{:e}", rng.random_range(-1.0..1.0))).collect();
        s.push_str(&format!("{},{}\n", f64::from(i) * 0.01, v.join(",")));
        if i % 13 == 5 {
            s.push_str("# mid comment\n\n");
        }
    }
    s.into_bytes()
}

fn valid_gnss() -> Vec<u8> {
    let mut s =
        String::from("t_s,lat_deg,lon_deg,h_m,ve_mps,vn_mps,vu_mps,sigma_pos_m,sigma_vel_mps,extra\r\n");
    for i in 0..20 {
        s.push_str(&format!(
            "{i},59.93,30.31,{}.5,1.25,-2.5,0,{},0.05,x\r\n",
            i % 4,
            if i % 3 == 0 { "" } else { "2" }
        ));
    }
    s.into_bytes()
}

/// One random edit of `data`.
fn mutate(rng: &mut ChaCha8Rng, data: &mut Vec<u8>) {
    const INTERESTING: &[&[u8]] = &[
        b",",
        b"\n",
        b"\r",
        b"#",
        b"nan",
        b"inf",
        b"-",
        b"e",
        b".",
        b" ",
        b"\xff",
        b"\xEF\xBB\xBF",
        b"1e999",
        b",,",
    ];
    let len = data.len().max(1);
    match rng.random_range(0..7) {
        0 => {
            if !data.is_empty() {
                let i = rng.random_range(0..data.len());
                data[i] = rng.random::<u8>();
            }
        }
        1 => {
            let i = rng.random_range(0..=data.len());
            let piece = INTERESTING[rng.random_range(0..INTERESTING.len())];
            data.splice(i..i, piece.iter().copied());
        }
        2 => {
            let a = rng.random_range(0..len);
            let b = (a + rng.random_range(0..20)).min(data.len());
            if a < b {
                data.drain(a..b);
            }
        }
        3 => data.truncate(rng.random_range(0..len)),
        4 => {
            // Duplicate a slice (repeats lines: equal times, duplicate header columns).
            let a = rng.random_range(0..len);
            let b = (a + rng.random_range(0..200)).min(data.len());
            let copy = data.get(a..b).map(<[u8]>::to_vec).unwrap_or_default();
            data.splice(a..a, copy);
        }
        5 => {
            let i = rng.random_range(0..=data.len());
            let junk: Vec<u8> = (0..rng.random_range(1..50)).map(|_| rng.random::<u8>()).collect();
            data.splice(i..i, junk);
        }
        _ => {
            if rng.random_bool(0.05) {
                // A huge line (past the reader's limit, or just under it).
                let i = rng.random_range(0..=data.len());
                let n = recording::MAX_LINE_BYTES + rng.random_range(0..2) * 100 - 50;
                data.splice(i..i, std::iter::repeat_n(b'7', n));
            }
        }
    }
}

/// Reads `data` with reader `R` and checks the contract on what was accepted.
macro_rules! check_reader {
    ($reader:ty, $data:expr, $time:expr, $values:expr) => {{
        match <$reader>::from_reader("f.csv", &$data[..]) {
            Err(e) => check_error(&e, $data),
            Ok(reader) => {
                let mut prev = f64::NEG_INFINITY;
                let mut errored = false;
                for r in reader {
                    assert!(!errored, "item after an error");
                    match r {
                        Ok(row) => {
                            let t = $time(&row);
                            assert!(t > prev, "time not increasing: {prev} then {t}");
                            prev = t;
                            let values: Vec<f64> = $values(&row);
                            assert!(
                                values.iter().all(|v| v.is_finite()),
                                "non-finite value accepted: {values:?}"
                            );
                        }
                        Err(e) => {
                            check_error(&e, $data);
                            errored = true;
                        }
                    }
                }
            }
        }
    }};
}

/// Every error names the file and, unless it is about the whole file, a line
/// that exists (or the one just past the end, for a missing header).
fn check_error(e: &RecordingError, data: &[u8]) {
    assert_eq!(e.file().to_str(), Some("f.csv"));
    let lines = data.iter().filter(|&&b| b == b'\n').count() as u64 + 1;
    let line = e.line().expect("content errors name a line");
    assert!((1..=lines + 1).contains(&line), "line {line} of {lines}: {e}");
    // Display must work (and not be absurdly long even for huge input).
    assert!(e.to_string().len() < 400, "{e}");
}

#[test]
fn random_mutations_never_panic() {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let imu = valid_imu(&mut rng);
    let gnss = valid_gnss();
    let mut errors = 0;
    let cases = 3000;
    for case in 0..cases {
        let base = if case % 2 == 0 { &imu } else { &gnss };
        let mut data = base.clone();
        for _ in 0..rng.random_range(1..4) {
            mutate(&mut rng, &mut data);
        }
        check_reader!(ImuReader<&[u8]>, &data, |r: &recording::ImuRow| r.t_s, |r: &recording::ImuRow| {
            // A NaN increment is an unusable sample (Column::nan_is_fault); ±inf never.
            [r.dtheta_rad, r.dv_mps].concat().into_iter().filter(|x| !x.is_nan()).collect::<Vec<_>>()
        });
        check_reader!(GnssReader<&[u8]>, &data, |r: &recording::GnssRow| r.t_s, |r: &recording::GnssRow| {
            let mut v = vec![r.lat_deg, r.lon_deg, r.h_m, r.v_enu_mps[0], r.v_enu_mps[1]];
            // v_U is optional: NaN = not given (blank); it must never be ±inf.
            v.extend([r.v_enu_mps[2]].into_iter().filter(|x| !x.is_nan()));
            v.extend(r.sigma_pos_m);
            v.extend(r.sigma_vel_mps);
            v
        });
        check_reader!(LogReader<&[u8]>, &data, |r: &recording::LogRow| r.t_s, |r: &recording::LogRow| vec![
            r.v_long_mps
        ]);
        check_reader!(NavReader<&[u8]>, &data, |r: &recording::NavRow| r.t_s, |r: &recording::NavRow| vec![
            r.heading_deg
        ]);
        check_reader!(
            SensorTruthReader<&[u8]>,
            &data,
            |r: &recording::SensorTruthRow| r.t_s,
            |r: &recording::SensorTruthRow| { r.current_en_mps.to_vec() }
        );
        match TableReader::from_reader("f.csv", &data[..], &[]) {
            Err(e) => {
                check_error(&e, &data);
                errors += 1;
            }
            Ok(mut t) => {
                while let Some(row) = t.next_row() {
                    match row {
                        Ok(v) => assert!(v.iter().all(|x| !x.is_infinite())),
                        Err(e) => {
                            check_error(&e, &data);
                            errors += 1;
                            break;
                        }
                    }
                }
                assert!(t.next_row().is_none(), "table reader yields after an error or the end");
            }
        }
    }
    // The mutations must actually break files (else this test tests nothing):
    // at least a third of the mutated files fail the table reader.
    assert!(errors > cases / 3, "only {errors} of {cases} mutated files were rejected");
}
