//! Every defect of a `.sinsrec` file gives the documented error, naming the
//! file, the record index and the byte offset (expected offsets computed from
//! the layout of docs/formats.md, not taken from the reader), and the records
//! before a damaged block are yielded first. Damaged files are built by hand
//! (blocks and CRCs computed here) or by patching a valid file.

use recording::binary::{
    BinaryError, BinaryKind, BinaryReader, CreationInfo, GnssBinReader, GnssBinWriter, ImuBinReader,
    ImuBinWriter, LogBinReader, LogBinWriter,
};
use recording::{GnssRow, ImuRow, LogRow};

const FILE: &str = "rec/imu.sinsrec";
/// Block size used by these tests.
const B: usize = 10;
/// Bytes of one full IMU block: count + 10 records + CRC.
const BLOCK_BYTES: usize = 4 + B * 56 + 4;

fn rows(n: usize) -> Vec<ImuRow> {
    (0..n)
        .map(|i| {
            let x = i as f64;
            ImuRow { t_s: 0.01 * x, dtheta_rad: [x, -x, 1e-9 * x], dv_mps: [0.5, x * x, 0.0981] }
        })
        .collect()
}

fn valid(n: usize) -> Vec<u8> {
    let info = CreationInfo { source: Some("test".into()), ..CreationInfo::default() };
    let mut w = ImuBinWriter::from_writer(FILE, Vec::new(), &info, B as u32).expect("header");
    for r in rows(n) {
        w.write(&r).expect("write");
    }
    w.finish().expect("finish")
}

fn header_len(b: &[u8]) -> usize {
    u32::from_le_bytes([b[12], b[13], b[14], b[15]]) as usize
}

/// Recomputes the header CRC after a patch (so a test reaches the check after it).
fn fix_header_crc(b: &mut [u8]) {
    let h = header_len(b);
    let crc = crc32fast::hash(&b[..h - 4]);
    b[h - 4..h].copy_from_slice(&crc.to_le_bytes());
}

/// Reads everything: the rows yielded and the error that ended the stream.
fn read_all<K: BinaryKind>(bytes: &[u8]) -> (Vec<K>, Option<BinaryError>) {
    let reader = match BinaryReader::<K, &[u8]>::from_reader(FILE, bytes) {
        Ok(r) => r,
        Err(e) => return (Vec::new(), Some(e)),
    };
    let mut got = Vec::new();
    for r in reader {
        match r {
            Ok(r) => got.push(r),
            Err(e) => return (got, Some(e)),
        }
    }
    (got, None)
}

fn open_err(bytes: &[u8]) -> BinaryError {
    match ImuBinReader::from_reader(FILE, bytes) {
        Ok(_) => panic!("header accepted"),
        Err(e) => e,
    }
}

/// The header of an empty file of kind `K` with blocks of `B` records.
fn header_of<K: BinaryKind>() -> Vec<u8> {
    let w = recording::binary::BinaryWriter::<K, Vec<u8>>::from_writer(
        FILE,
        Vec::new(),
        &CreationInfo::default(),
        B as u32,
    )
    .expect("header");
    let b = w.finish().expect("finish");
    b[..header_len(&b)].to_vec()
}

/// A file built by hand: header, then one block per entry (count, records,
/// CRC-32 of count and records), then the end marker.
fn raw(header: &[u8], blocks: &[Vec<Vec<u8>>]) -> Vec<u8> {
    let mut out = header.to_vec();
    let mut total = 0u64;
    for block in blocks {
        let start = out.len();
        out.extend_from_slice(&(block.len() as u32).to_le_bytes());
        for rec in block {
            out.extend_from_slice(rec);
        }
        let crc = crc32fast::hash(&out[start..]);
        out.extend_from_slice(&crc.to_le_bytes());
        total += block.len() as u64;
    }
    let start = out.len();
    out.extend_from_slice(&0u32.to_le_bytes());
    out.extend_from_slice(&total.to_le_bytes());
    let crc = crc32fast::hash(&out[start..]);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

fn f64s(v: &[f64]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn imu_rec(t: f64) -> Vec<u8> {
    f64s(&[t, 1e-6, 2e-6, 3e-6, 0.0, 0.0, 0.0981])
}

fn message_has(e: &BinaryError, parts: &[&str]) {
    let m = e.to_string();
    for p in parts {
        assert!(m.contains(p), "message {m:?} lacks {p:?}");
    }
}

#[test]
fn the_hand_built_file_is_valid() {
    let hdr = header_of::<ImuRow>();
    let bytes = raw(&hdr, &[(0..B).map(|i| imu_rec(i as f64)).collect(), vec![imu_rec(20.0)]]);
    let (got, err) = read_all::<ImuRow>(&bytes);
    assert!(err.is_none(), "{err:?}");
    assert_eq!(got.len(), B + 1);
}

#[test]
fn bad_magic() {
    let mut b = valid(5);
    b[0] = b'X';
    let e = open_err(&b);
    assert!(matches!(e, BinaryError::BadMagic { .. }), "{e}");
    message_has(&e, &[FILE, "not a sinsrec file"]);
    let csv = b"t_s,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_mps,dv_y_mps,dv_z_mps\n";
    assert!(matches!(open_err(csv), BinaryError::BadMagic { .. }));
    assert!(matches!(open_err(b""), BinaryError::BadMagic { ref found, .. } if found.is_empty()));
}

#[test]
fn unknown_major_version_names_both_versions() {
    let mut b = valid(5);
    b[8..10].copy_from_slice(&2u16.to_le_bytes());
    b[10..12].copy_from_slice(&4u16.to_le_bytes());
    let e = open_err(&b);
    assert!(
        matches!(
            e,
            BinaryError::UnsupportedVersion { found_major: 2, found_minor: 4, supported_major: 1, .. }
        ),
        "{e}"
    );
    message_has(&e, &[FILE, "version 2.4", "1.x"]);
}

/// A newer minor may add optional header fields: they are skipped (and kept).
#[test]
fn newer_minor_version_with_an_unknown_field_is_accepted() {
    let b = valid(25);
    let h = header_len(&b);
    let mut patched = b[..h - 4].to_vec();
    patched[10..12].copy_from_slice(&3u16.to_le_bytes());
    patched.extend_from_slice(&77u16.to_le_bytes());
    patched.extend_from_slice(&3u16.to_le_bytes());
    patched.extend_from_slice(b"new");
    let new_len = (patched.len() + 4) as u32;
    patched[12..16].copy_from_slice(&new_len.to_le_bytes());
    patched.extend_from_slice(&[0; 4]);
    fix_header_crc(&mut patched);
    patched.extend_from_slice(&b[h..]);
    let r = ImuBinReader::from_reader(FILE, &patched[..]).expect("newer minor accepted");
    assert_eq!(r.header().minor, 3);
    assert_eq!(r.header().unknown_fields, vec![(77, b"new".to_vec())]);
    let got: Vec<ImuRow> = r.collect::<Result<_, _>>().expect("rows");
    assert_eq!(got, rows(25));
}

#[test]
fn wrong_record_size() {
    let mut b = valid(5);
    b[18..20].copy_from_slice(&64u16.to_le_bytes());
    fix_header_crc(&mut b);
    let e = open_err(&b);
    assert!(matches!(e, BinaryError::WrongRecordSize { expected: 56, found: 64, .. }), "{e}");
    message_has(&e, &[FILE, "record size 64"]);
}

#[test]
fn wrong_field_list_hash() {
    let mut b = valid(5);
    b[20] ^= 1;
    fix_header_crc(&mut b);
    assert!(matches!(open_err(&b), BinaryError::WrongFieldList { .. }));
}

#[test]
fn imu_file_opened_as_gnss_is_the_wrong_kind() {
    let b = valid(5);
    let e = GnssBinReader::from_reader(FILE, &b[..]).expect_err("wrong kind");
    assert!(matches!(e, BinaryError::WrongKind { found: 1, .. }), "{e}");
    message_has(&e, &["stream kind 1", "gnss (2)"]);
}

#[test]
fn corrupt_header_byte_fails_the_header_crc() {
    let mut b = valid(5);
    let h = header_len(&b);
    b[h - 6] ^= 0x20; // inside the source text
    let e = open_err(&b);
    assert!(matches!(e, BinaryError::BadHeader { offset, .. } if offset == (h - 4) as u64), "{e}");
    message_has(&e, &["header CRC mismatch"]);
}

/// A flipped byte in block 3: the 30 records of blocks 0..3 are yielded, then
/// the error names block 3, its first record (30) and its offset.
#[test]
fn crc_mismatch_at_block_k_yields_the_blocks_before() {
    let mut b = valid(100);
    let h = header_len(&b);
    let block_at = h + 3 * BLOCK_BYTES;
    b[block_at + 4 + 4 * 56 + 17] ^= 0x01;
    let (got, err) = read_all::<ImuRow>(&b);
    assert_eq!(got, rows(30));
    let e = err.expect("CRC error");
    assert!(
        matches!(e, BinaryError::CrcMismatch { block: 3, record: 30, offset, .. } if offset == block_at as u64),
        "{e}"
    );
    message_has(&e, &[FILE, "record 30", &format!("byte {block_at}"), "CRC mismatch in block 3"]);
    assert_eq!((e.record(), e.offset()), (Some(30), Some(block_at as u64)));
}

#[test]
fn truncated_inside_a_block() {
    let b = valid(100);
    let cut = header_len(&b) + 5 * BLOCK_BYTES + 100;
    let (got, err) = read_all::<ImuRow>(&b[..cut]);
    assert_eq!(got, rows(50));
    let e = err.expect("truncated");
    assert!(matches!(e, BinaryError::Truncated { record: 50, offset, .. } if offset == cut as u64), "{e}");
    message_has(&e, &[FILE, "record 50", "truncated"]);
}

#[test]
fn truncated_at_a_block_boundary_lacks_the_end_marker() {
    let b = valid(100);
    let cut = header_len(&b) + 5 * BLOCK_BYTES;
    let (got, err) = read_all::<ImuRow>(&b[..cut]);
    assert_eq!(got, rows(50));
    let e = err.expect("truncated");
    assert!(matches!(e, BinaryError::Truncated { record: 50, offset, .. } if offset == cut as u64), "{e}");
    message_has(&e, &["no end marker"]);
}

#[test]
fn truncated_inside_the_header() {
    let b = valid(1);
    for cut in [12, 20, header_len(&b) - 1] {
        let e = open_err(&b[..cut]);
        assert!(matches!(e, BinaryError::Truncated { record: 0, .. }), "cut {cut}: {e}");
    }
}

#[test]
fn data_after_the_end_marker() {
    let mut b = valid(15);
    let len = b.len();
    b.push(0);
    let (got, err) = read_all::<ImuRow>(&b);
    assert_eq!(got, rows(15));
    let e = err.expect("trailing data");
    assert!(matches!(e, BinaryError::TrailingData { offset, .. } if offset == len as u64), "{e}");
}

#[test]
fn end_marker_count_must_match() {
    let mut b = valid(15);
    let end = b.len() - 16;
    b[end + 4..end + 12].copy_from_slice(&14u64.to_le_bytes());
    let crc = crc32fast::hash(&b[end..end + 12]);
    b[end + 12..].copy_from_slice(&crc.to_le_bytes());
    let (got, err) = read_all::<ImuRow>(&b);
    assert_eq!(got.len(), 15);
    assert!(matches!(err, Some(BinaryError::CountMismatch { stated: 14, found: 15, .. })), "{err:?}");
}

#[test]
fn block_count_over_the_header_limit() {
    let hdr = header_of::<ImuRow>();
    let h = hdr.len();
    let mut b = raw(&hdr, &[(0..B).map(|i| imu_rec(i as f64)).collect()]);
    b[h..h + 4].copy_from_slice(&(B as u32 + 1).to_le_bytes());
    let (got, err) = read_all::<ImuRow>(&b);
    assert!(got.is_empty());
    assert!(matches!(err, Some(BinaryError::BadBlockCount { count: 11, max: 10, .. })), "{err:?}");
}

/// Equal times inside a block, and a time going back across a block boundary.
#[test]
fn time_not_increasing() {
    let hdr = header_of::<ImuRow>();
    let h = hdr.len();
    let b = raw(&hdr, &[vec![imu_rec(0.0), imu_rec(1.0), imu_rec(2.0), imu_rec(2.0)]]);
    let (got, err) = read_all::<ImuRow>(&b);
    assert_eq!(got.len(), 3);
    let e = err.expect("time error");
    let at = (h + 4 + 3 * 56) as u64;
    assert!(
        matches!(e, BinaryError::TimeNotIncreasing { record: 3, offset, previous, time, .. }
            if offset == at && previous == 2.0 && time == 2.0),
        "{e}"
    );
    message_has(&e, &[FILE, "record 3", &format!("byte {at}"), "t_s"]);

    let first: Vec<Vec<u8>> = (0..B).map(|i| imu_rec(i as f64)).collect();
    let b = raw(&hdr, &[first, vec![imu_rec(5.0)]]);
    let (got, err) = read_all::<ImuRow>(&b);
    assert_eq!(got.len(), B);
    let at = (h + BLOCK_BYTES + 4) as u64;
    assert!(
        matches!(err, Some(BinaryError::TimeNotIncreasing { record: 10, offset, .. }) if offset == at),
        "{err:?}"
    );
}

/// NaN/inf in a required field (CRC valid: written so by a foreign writer). A
/// NaN increment is an unusable sample and is read (`Column::nan_is_fault`).
#[test]
fn nan_or_inf_in_a_required_field() {
    let hdr = header_of::<ImuRow>();
    let h = hdr.len();
    let mut nan = imu_rec(2.0);
    nan[40..48].copy_from_slice(&f64::NAN.to_le_bytes()); // dv_y_mps
    let mut bad = imu_rec(3.0);
    bad[40..48].copy_from_slice(&f64::INFINITY.to_le_bytes()); // dv_y_mps
    let b = raw(&hdr, &[vec![imu_rec(0.0), imu_rec(1.0), nan, bad]]);
    let (got, err) = read_all::<ImuRow>(&b);
    assert_eq!(got.len(), 3);
    assert!(got[2].dv_mps[1].is_nan());
    let e = err.expect("not finite");
    let at = (h + 4 + 3 * 56 + 40) as u64;
    assert!(
        matches!(e, BinaryError::NotFinite { record: 3, offset, field: "dv_y_mps", .. } if offset == at),
        "{e}"
    );
    message_has(&e, &[FILE, "record 3", &format!("byte {at}"), "dv_y_mps", "inf"]);

    let mut bad = imu_rec(0.0);
    bad[..8].copy_from_slice(&f64::NEG_INFINITY.to_le_bytes());
    let (_, err) = read_all::<ImuRow>(&raw(&hdr, &[vec![bad]]));
    assert!(matches!(err, Some(BinaryError::NotFinite { record: 0, field: "t_s", .. })), "{err:?}");
}

/// NaN in an optional field is "absent"; ±inf there is an error.
#[test]
fn optional_fields_nan_absent_inf_rejected() {
    let hdr = header_of::<LogRow>();
    let h = hdr.len();
    let ok = f64s(&[0.0, 5.0, f64::NAN]);
    let bad = f64s(&[1.0, 5.0, f64::INFINITY]);
    let (got, err) = read_all::<LogRow>(&raw(&hdr, &[vec![ok, bad]]));
    assert_eq!(got, vec![LogRow { t_s: 0.0, v_long_mps: 5.0, v_trans_mps: None }]);
    let at = (h + 4 + 24 + 16) as u64;
    assert!(
        matches!(err, Some(BinaryError::NotFinite { record: 1, field: "v_trans_mps", offset, .. }) if offset == at),
        "{err:?}"
    );
}

/// GNSS presence flags must agree with the σ fields.
#[test]
fn gnss_flag_disagreeing_with_sigma() {
    let hdr = header_of::<GnssRow>();
    let h = hdr.len();
    let rec = |t: f64, sp: f64, flags: u32| {
        let mut r = f64s(&[t, 59.9, 30.3, 10.0, 1.0, 2.0, 0.0, sp, f64::NAN]);
        r.extend_from_slice(&flags.to_le_bytes());
        r.extend_from_slice(&[0; 4]);
        r
    };
    let b = raw(&hdr, &[vec![rec(0.0, 3.0, 1), rec(1.0, f64::NAN, 0), rec(2.0, 3.0, 0)]]);
    let (got, err) = read_all::<GnssRow>(&b);
    assert_eq!(got.len(), 2);
    assert_eq!((got[0].sigma_pos_m, got[1].sigma_pos_m, got[0].sigma_vel_mps), (Some(3.0), None, None));
    let at = (h + 4 + 2 * 80 + 72) as u64;
    assert!(
        matches!(err, Some(BinaryError::FlagMismatch { record: 2, field: "sigma_pos_m", offset, .. }) if offset == at),
        "{err:?}"
    );
}

/// Writers refuse what the reader would reject; a refused row writes nothing.
#[test]
fn writers_refuse_bad_rows() {
    let mut w = ImuBinWriter::from_writer(FILE, Vec::new(), &CreationInfo::default(), 4).expect("header");
    w.write(&ImuRow { t_s: 1.0, ..ImuRow::default() }).expect("first row");
    let inf = ImuRow { t_s: 2.0, dv_mps: [0.0, f64::INFINITY, 0.0], ..ImuRow::default() };
    let e = w.write(&inf).expect_err("inf refused");
    assert!(matches!(e, BinaryError::BadValue { record: 1, field: "dv_y_mps", .. }), "{e}");
    let e = w.write(&ImuRow { t_s: 1.0, ..ImuRow::default() }).expect_err("equal time refused");
    assert!(matches!(e, BinaryError::BadValue { field: "t_s", .. }), "{e}");
    w.write(&ImuRow { t_s: 2.0, ..ImuRow::default() }).expect("valid row after refusals");
    let b = w.finish().expect("finish");
    let (got, err) = read_all::<ImuRow>(&b);
    assert!(err.is_none(), "{err:?}");
    assert_eq!(got.iter().map(|r| r.t_s).collect::<Vec<_>>(), vec![1.0, 2.0]);

    let mut w = LogBinWriter::from_writer(FILE, Vec::new(), &CreationInfo::default(), 4).expect("header");
    let inf = LogRow { t_s: 0.0, v_long_mps: 1.0, v_trans_mps: Some(f64::INFINITY) };
    assert!(matches!(w.write(&inf), Err(BinaryError::BadValue { field: "v_trans_mps", .. })));
    let mut w = GnssBinWriter::from_writer(FILE, Vec::new(), &CreationInfo::default(), 4).expect("header");
    let g = GnssRow { t_s: 0.0, lat_deg: f64::INFINITY, ..GnssRow::default() };
    assert!(matches!(w.write(&g), Err(BinaryError::BadValue { field: "lat_deg", .. })));
}

#[test]
fn open_names_a_missing_file() {
    let e = LogBinReader::open("/nonexistent/dir/log.sinsrec").expect_err("missing");
    assert!(matches!(e, BinaryError::Open { .. }));
    message_has(&e, &["/nonexistent/dir/log.sinsrec"]);
}

/// Format 1.1: GNSS flag bit 2 says `vu_mps` is not given; it must agree with
/// the field being NaN, and an infinite `vu_mps` is refused.
#[test]
fn gnss_vu_absent_flag_must_agree_with_the_field() {
    let hdr = header_of::<GnssRow>();
    let h = hdr.len();
    let rec = |t: f64, vu: f64, flags: u32| {
        let mut r = f64s(&[t, 59.9, 30.3, 10.0, 1.0, 2.0, vu, f64::NAN, f64::NAN]);
        r.extend_from_slice(&flags.to_le_bytes());
        r.extend_from_slice(&[0; 4]);
        r
    };
    let b = raw(&hdr, &[vec![rec(0.0, 0.25, 0), rec(1.0, f64::NAN, 4), rec(2.0, 0.1, 4)]]);
    let (got, err) = read_all::<GnssRow>(&b);
    assert_eq!(got.len(), 2);
    assert_eq!(got[0].v_enu_mps[2], 0.25);
    assert!(got[1].v_enu_mps[2].is_nan());
    let at = (h + 4 + 2 * 80 + 72) as u64;
    assert!(
        matches!(err, Some(BinaryError::FlagMismatch { record: 2, field: "vu_mps", offset, .. }) if offset == at),
        "{err:?}"
    );
    // NaN without the flag (a 1.0 writer never writes it): a flag mismatch too.
    let (got, err) = read_all::<GnssRow>(&raw(&hdr, &[vec![rec(0.0, f64::NAN, 0)]]));
    assert!(got.is_empty());
    assert!(matches!(err, Some(BinaryError::FlagMismatch { record: 0, field: "vu_mps", .. })), "{err:?}");
    let (_, err) = read_all::<GnssRow>(&raw(&hdr, &[vec![rec(0.0, f64::INFINITY, 0)]]));
    let at = (h + 4 + 48) as u64;
    assert!(
        matches!(err, Some(BinaryError::NotFinite { record: 0, field: "vu_mps", offset, .. }) if offset == at),
        "{err:?}"
    );
}
