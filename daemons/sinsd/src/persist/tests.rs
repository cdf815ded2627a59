//! Each way a state file is accepted or refused (issue 20, item 6). The refused
//! cases expect the exact message an engineer reads in the journal.

use std::os::unix::fs::PermissionsExt;

use pipeline::persist::{EstimatorState, IntegratorState};

use super::*;

fn integ() -> IntegratorState {
    IntegratorState {
        t_s: 1234.5,
        lat: 0.9,
        lon: 0.2,
        h: 3.0,
        v_n: [1.0, 5.0, 0.0],
        q_b_n: [0.5, 0.5, 0.5, 0.5],
        gyro_drift_b: [1e-8, -2e-8, 3e-8],
        accel_bias_b: [1e-4, 0.0, -1e-4],
        sigma: [1e-3, 1e-4, 1e-4, 5.0, 5.0, 2.0],
        last_epoch_t_s: 1234.0,
        nominal_dt_s: 0.01,
        nav_sequence: 123_450,
        epoch_sequence: 1234,
        corrections: 1233,
        reset_counter: 2,
        last_correction: Some((1_233_000_000_000, 123_300)),
    }
}

/// A frame around `payload` with `kind` and `version`, its CRC correct.
fn frame(kind: [u8; 4], version: u16, payload: &[u8]) -> Vec<u8> {
    let mut b = MAGIC.to_vec();
    b.extend_from_slice(&kind);
    b.extend_from_slice(&version.to_le_bytes());
    b.extend_from_slice(&[0, 0]);
    b.extend_from_slice(&u32::try_from(payload.len()).expect("small").to_le_bytes());
    b.extend_from_slice(payload);
    let crc = crc32fast::hash(&b);
    b.extend_from_slice(&crc.to_le_bytes());
    b
}

/// The files of `dir` whose name starts with `prefix`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// A refused file: `read` gives `expected`; `load` gives `None`, moves the file
/// aside unchanged, and a new save then works.
fn assert_refused(bytes: &[u8], expected: &str) {
    let dir = tempfile::tempdir().expect("tmp");
    let p = dir.path().join("integrator.state");
    std::fs::write(&p, bytes).expect("write");
    let e = read::<IntegratorState>(&p).expect_err("refused");
    assert_eq!(e.to_string(), expected.replace("FILE", &p.display().to_string()));
    assert_eq!(load::<IntegratorState>(&p), None, "starts as without one");
    let left = names(dir.path());
    assert_eq!(left.len(), 1, "{left:?}");
    assert!(left[0].starts_with("integrator.state.rejected-"), "{left:?}");
    assert_eq!(std::fs::read(dir.path().join(&left[0])).expect("aside"), bytes, "kept unchanged");
    save(&p, &integ()).expect("save after refusal");
    assert_eq!(read::<IntegratorState>(&p).expect("read"), Some(integ()));
}

#[test]
fn round_trip_is_exact_and_leaves_one_private_file() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = dir.path().join("integrator.state");
    save(&p, &integ()).expect("save");
    assert_eq!(read::<IntegratorState>(&p).expect("read"), Some(integ()));
    assert_eq!(load::<IntegratorState>(&p), Some(integ()));
    let bytes = std::fs::read(&p).expect("bytes");
    assert_eq!(&bytes[..12], b"SINSDSTFINTG");
    assert_eq!(u16::from_le_bytes([bytes[12], bytes[13]]), 1);
    // 20 header + postcard payload + 4 CRC. Postcard writes an f64 raw (25 of
    // them: 8 bytes each) and an integer as a varint of 7 bits a byte (123 450: 3
    // bytes, 1234 and 1233: 2, 2: 1; the option: a tag byte, then i64 zigzag
    // 2 466 000 000 000 < 2^42: 6 bytes, and 123 300: 3).
    assert_eq!(bytes.len(), 20 + 25 * 8 + (3 + 2 + 2 + 1) + (1 + 6 + 3) + 4);
    assert_eq!(names(dir.path()), ["integrator.state"], "no temporary file left");
    let mode = std::fs::metadata(&p).expect("meta").permissions().mode() & 0o777;
    assert_eq!(mode, 0o600);
    // A second save replaces it.
    let mut s = integ();
    s.t_s += 1.0;
    save(&p, &s).expect("save again");
    assert_eq!(read::<IntegratorState>(&p).expect("read"), Some(s));
}

#[test]
fn no_file_is_no_state() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = dir.path().join("estimator.state");
    assert_eq!(read::<EstimatorState>(&p).expect("read"), None);
    assert_eq!(load::<EstimatorState>(&p), None);
    assert!(names(dir.path()).is_empty());
}

#[test]
fn a_bare_postcard_file_of_an_earlier_release_is_refused() {
    let legacy = postcard::to_stdvec(&integ()).expect("postcard");
    assert_refused(
        &legacy,
        "state file FILE: not a sinsd state file (no `SINSDSTF` magic; a bare postcard file of a release before state file format 1?)",
    );
}

#[test]
fn another_layout_version_is_refused() {
    let payload = postcard::to_stdvec(&integ()).expect("postcard");
    assert_refused(
        &frame(*b"INTG", 2, &payload),
        "state file FILE: `INTG` layout version 2, this release reads version 1 only (written by another release)",
    );
}

#[test]
fn another_daemons_file_is_refused() {
    let est = EstimatorState {
        t_s: 1.0,
        x: vec![0.0; 25],
        p: vec![1.0; 625],
        markov_feedback: vec![0.0; 25],
        last_gnss_t_s: None,
    };
    assert_refused(
        &encode(&est).expect("encode"),
        "state file FILE: holds a `ESTM` state, this daemon reads `INTG`",
    );
}

#[test]
fn a_torn_write_is_refused() {
    let full = encode(&integ()).expect("encode");
    // Cut inside the payload, as a write interrupted by a power loss without the
    // rename would leave it (the header says 218 payload bytes: 242 in all).
    assert_refused(&full[..100], "state file FILE: 100 bytes, its header says 242 (truncated or torn)");
    assert_refused(&full[..15], "state file FILE: 15 bytes, its header says 24 (truncated or torn)");
    let mut longer = full.clone();
    longer.push(0);
    assert_refused(&longer, "state file FILE: 243 bytes, its header says 242 (truncated or torn)");
}

#[test]
fn a_damaged_byte_is_refused_by_the_crc() {
    let mut b = encode(&integ()).expect("encode");
    let stored = u32::from_le_bytes(b[b.len() - 4..].try_into().expect("4"));
    b[40] ^= 0x01;
    let computed = crc32fast::hash(&b[..b.len() - 4]);
    assert_ne!(stored, computed);
    assert_refused(
        &b,
        &format!("state file FILE: CRC {stored:#010x} stored, {computed:#010x} computed (damaged)"),
    );
}

#[test]
fn a_frame_whose_payload_is_another_layout_is_refused() {
    // Correct frame and CRC, payload too short for the struct (postcard: end of input).
    assert_refused(
        &frame(*b"INTG", 1, &[0u8; 8]),
        "state file FILE: payload does not decode as `INTG` version 1: Hit the end of buffer, expected more data",
    );
    // Payload longer than the struct.
    let mut payload = postcard::to_stdvec(&integ()).expect("postcard");
    payload.extend_from_slice(&[0u8; 8]);
    assert_refused(
        &frame(*b"INTG", 1, &payload),
        "state file FILE: payload of `INTG` has 8 bytes past the struct (another layout)",
    );
}

#[test]
fn a_crash_during_a_save_leaves_the_previous_state() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = dir.path().join("integrator.state");
    save(&p, &integ()).expect("save");
    // Killed after writing part of the temporary file, before the rename.
    let full = encode(&IntegratorState { t_s: 9.0, ..integ() }).expect("encode");
    std::fs::write(temp_path(&p), &full[..50]).expect("torn tmp");
    assert_eq!(load::<IntegratorState>(&p), Some(integ()), "the previous state, whole");
    // The next save overwrites the leftover.
    save(&p, &IntegratorState { t_s: 9.0, ..integ() }).expect("save");
    assert_eq!(names(dir.path()), ["integrator.state"]);
    assert_eq!(read::<IntegratorState>(&p).expect("read").map(|s| s.t_s), Some(9.0));
}

#[test]
fn an_unreadable_path_is_an_io_error_naming_it() {
    let dir = tempfile::tempdir().expect("tmp");
    // A directory where the file should be: read fails with EISDIR.
    let e = read::<IntegratorState>(dir.path()).expect_err("a directory");
    assert!(
        e.to_string().starts_with(&format!("state file {}: cannot be read: ", dir.path().display())),
        "{e}"
    );
}
