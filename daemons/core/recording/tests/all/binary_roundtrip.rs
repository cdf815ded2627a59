//! `.sinsrec` write → read gives back the same f64 bit patterns for every
//! stream (subnormals, ±0, extremes, absent optionals); the byte layout is the
//! one of docs/formats.md (checked against hand-computed offsets, not against
//! the writer); CSV → binary → CSV reproduces the CSV writer's bytes.

use crate::common::{any_finite, any_increment, maybe, times};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use recording::binary::{
    BinaryError, BinaryKind, BinaryReader, BinaryWriter, CreationInfo, GnssBinReader, ImuBinReader,
    ImuBinWriter, LogBinReader, StreamKind, binary_to_csv, csv_to_binary, field_hash,
};
use recording::{GnssRow, GnssWriter, ImuReader, ImuRow, ImuWriter, LogRow, LogWriter, RowKind};

fn imu_rows(rng: &mut ChaCha8Rng, n: usize) -> Vec<ImuRow> {
    times(rng, n, 1e-9)
        .into_iter()
        .map(|t_s| ImuRow {
            t_s,
            // Steps ≥ 1e-9 s: 1e-8 rad and 1e-6 m/s are inside 2000 deg/s and 200 g.
            dtheta_rad: [any_increment(rng, 1e-8), any_increment(rng, 1e-8), any_increment(rng, 1e-8)],
            dv_mps: [any_increment(rng, 1e-6), any_increment(rng, 1e-6), any_increment(rng, 1e-6)],
        })
        .collect()
}

fn gnss_rows(rng: &mut ChaCha8Rng, n: usize) -> Vec<GnssRow> {
    times(rng, n, 1e-9)
        .into_iter()
        .map(|t_s| {
            // Within the physical bounds of gnss.csv (|lat| <= 90, |lon| <= 180,
            // h in [-11 km, 20 km]); h and (v_E, v_N) absent in about half of the
            // rows (issue 16), v_U "not given" (NaN, flag bit 2) in about half.
            let h_m = maybe(rng).map_or(f64::NAN, |h| h % 11_000.0);
            let v = match maybe(rng) {
                Some(ve) => [ve, any_finite(rng)],
                None => [f64::NAN; 2],
            };
            GnssRow {
                t_s,
                lat_deg: any_finite(rng) % 90.0,
                lon_deg: any_finite(rng) % 180.0,
                h_m,
                v_enu_mps: [v[0], v[1], maybe(rng).unwrap_or(f64::NAN)],
                sigma_pos_m: maybe(rng),
                sigma_vel_mps: maybe(rng),
            }
        })
        .collect()
}

fn log_rows(rng: &mut ChaCha8Rng, n: usize) -> Vec<LogRow> {
    times(rng, n, 1e-9)
        .into_iter()
        .map(|t_s| LogRow { t_s, v_long_mps: any_finite(rng), v_trans_mps: maybe(rng) })
        .collect()
}

/// Bit patterns of a row's slots (NaN = absent, compared as a NaN).
fn bits<K: RowKind>(row: &K) -> Vec<u64> {
    let mut s = vec![0.0; K::COLUMNS.len()];
    row.to_slots(&mut s);
    s.iter().map(|v| if v.is_nan() { u64::MAX } else { v.to_bits() }).collect()
}

fn write_all<K: BinaryKind>(rows: &[K], block: u32) -> Vec<u8> {
    let mut w =
        BinaryWriter::<K, Vec<u8>>::from_writer("x.sinsrec", Vec::new(), &CreationInfo::default(), block)
            .expect("header");
    for r in rows {
        w.write(r).expect("write");
    }
    w.finish().expect("finish")
}

fn roundtrip<K: BinaryKind + RowKind>(rows: &[K], block: u32) {
    let bytes = write_all(rows, block);
    let back: Vec<K> = BinaryReader::<K, &[u8]>::from_reader("x.sinsrec", &bytes[..])
        .expect("header")
        .collect::<Result<_, _>>()
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(back.len(), rows.len());
    for (i, (a, b)) in rows.iter().zip(&back).enumerate() {
        assert_eq!(bits(a), bits(b), "record {i}, block size {block}");
    }
}

#[test]
fn every_stream_roundtrips_bit_exactly() {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let imu = imu_rows(&mut rng, 3000);
    let gnss = gnss_rows(&mut rng, 3000);
    let log = log_rows(&mut rng, 3000);
    // 1: one record per block; 7: many blocks and a partial last one; 4096: one partial block.
    for block in [1, 7, 4096] {
        roundtrip(&imu, block);
        roundtrip(&gnss, block);
        roundtrip(&log, block);
    }
    roundtrip::<ImuRow>(&[], 4096);
}

#[test]
fn a_nan_given_as_some_is_written_as_absent_like_the_csv_writer() {
    let row = LogRow { t_s: 1.0, v_long_mps: 2.0, v_trans_mps: Some(f64::NAN) };
    let bytes = write_all(&[row], 16);
    let back: Vec<LogRow> =
        LogBinReader::from_reader("x", &bytes[..]).expect("header").collect::<Result<_, _>>().expect("rows");
    assert_eq!(back[0].v_trans_mps, None);
}

/// The layout of docs/formats.md, from hand-computed offsets: header fields,
/// the first block's count, the IMU record's fields, the CRC and the end marker.
#[test]
fn bytes_are_laid_out_as_documented() {
    let info = CreationInfo { tool: Some("t".into()), source: Some("src".into()), created_unix_s: Some(7) };
    let mut w = ImuBinWriter::from_writer("x", Vec::new(), &info, 4096).expect("header");
    let row = ImuRow { t_s: 0.5, dtheta_rad: [1.0, -2.0, 3.0], dv_mps: [4.0, 5.0, -0.0] };
    w.write(&row).expect("write");
    let b = w.finish().expect("finish");
    let u16_at = |at: usize| u16::from_le_bytes([b[at], b[at + 1]]);
    let u32_at = |at: usize| u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]);
    let f64_at = |at: usize| f64::from_le_bytes(b[at..at + 8].try_into().expect("8 bytes"));
    assert_eq!(&b[..8], b"\x89SINSREC");
    assert_eq!((u16_at(8), u16_at(10)), (1, 1));
    // Fixed 32 bytes + TLVs (4+1, 4+3, 4+8) + CRC 4.
    let h = 32 + 5 + 7 + 12 + 4;
    assert_eq!(u32_at(12) as usize, h);
    assert_eq!((u16_at(16), u16_at(18)), (1, 56));
    assert_eq!(u32_at(24), 4096);
    assert_eq!((u16_at(32), u16_at(34), b[36]), (1, 1, b't'));
    assert_eq!((u16_at(37), u16_at(39), &b[41..44]), (2, 3, &b"src"[..]));
    assert_eq!((u16_at(44), u16_at(46), b[48]), (3, 8, 7));
    assert_eq!(u32_at(h - 4), crc32fast::hash(&b[..h - 4]));
    assert_eq!(u32_at(h), 1, "block count");
    let expect: [f64; 7] = [0.5, 1.0, -2.0, 3.0, 4.0, 5.0, -0.0];
    for (i, v) in expect.iter().enumerate() {
        assert_eq!(f64_at(h + 4 + 8 * i).to_bits(), v.to_bits(), "field {i}");
    }
    let crc_at = h + 4 + 56;
    assert_eq!(u32_at(crc_at), crc32fast::hash(&b[h..crc_at]));
    // End marker: count 0, total records (u64), CRC of those 12 bytes; then EOF.
    let end = crc_at + 4;
    assert_eq!(u32_at(end), 0);
    assert_eq!(u64::from_le_bytes(b[end + 4..end + 12].try_into().expect("8 bytes")), 1);
    assert_eq!(u32_at(end + 12), crc32fast::hash(&b[end..end + 12]));
    assert_eq!(b.len(), end + 16);
}

/// CRC-32 is the IEEE 802.3 polynomial (zlib's): its standard check value.
/// The field-list hash is that CRC of the documented field-list text.
#[test]
fn crc_is_ieee_and_field_hash_is_crc_of_the_field_list() {
    assert_eq!(crc32fast::hash(b"123456789"), 0xCBF4_3926);
    let imu =
        "t_s:f64,dtheta_x_rad:f64,dtheta_y_rad:f64,dtheta_z_rad:f64,dv_x_mps:f64,dv_y_mps:f64,dv_z_mps:f64";
    assert_eq!(field_hash::<ImuRow>(), crc32fast::hash(imu.as_bytes()));
    let log = "t_s:f64,v_long_mps:f64,v_trans_mps:f64?";
    assert_eq!(field_hash::<LogRow>(), crc32fast::hash(log.as_bytes()));
    let gnss = "t_s:f64,lat_deg:f64,lon_deg:f64,h_m:f64,ve_mps:f64,vn_mps:f64,vu_mps:f64,\
                sigma_pos_m:f64?,sigma_vel_mps:f64?,flags:u32,reserved:u32";
    assert_eq!(field_hash::<GnssRow>(), crc32fast::hash(gnss.as_bytes()));
    assert_eq!((ImuRow::RECORD_SIZE, GnssRow::RECORD_SIZE, LogRow::RECORD_SIZE), (56, 80, 24));
}

#[test]
fn header_keeps_the_creation_info() {
    let info = CreationInfo::now("sim scenarios/paper.toml");
    let w = ImuBinWriter::from_writer("x", Vec::new(), &info, 64).expect("header");
    let bytes = w.finish().expect("finish");
    let r = ImuBinReader::from_reader("x", &bytes[..]).expect("header");
    assert_eq!(r.header().info, info);
    assert_eq!(r.header().kind, StreamKind::Imu);
    assert_eq!(r.header().block_records, 64);
    assert_eq!(r.count(), 0);
}

/// flush() closes a partial block; the file then holds blocks of different
/// sizes and reads back whole.
#[test]
fn flush_mid_file_closes_a_short_block() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let rows = imu_rows(&mut rng, 50);
    let mut w = ImuBinWriter::from_writer("x", Vec::new(), &CreationInfo::default(), 16).expect("header");
    for (i, r) in rows.iter().enumerate() {
        w.write(r).expect("write");
        if i % 5 == 2 {
            w.flush().expect("flush");
        }
    }
    let bytes = w.finish().expect("finish");
    let back: Vec<ImuRow> =
        ImuBinReader::from_reader("x", &bytes[..]).expect("header").collect::<Result<_, _>>().expect("rows");
    assert_eq!(back, rows);
}

/// A writer dropped without finish (a killed recorder): the complete blocks
/// are on disk and read back, then "truncated" at the first missing record.
#[test]
fn dropped_writer_leaves_complete_blocks_then_truncated() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("imu.sinsrec");
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let rows = imu_rows(&mut rng, 45);
    {
        let f = std::fs::File::create(&path).expect("create");
        let mut w = ImuBinWriter::from_writer(&path, f, &CreationInfo::default(), 10).expect("header");
        for r in &rows {
            w.write(r).expect("write");
        }
    }
    let mut got = Vec::new();
    let mut err = None;
    for r in ImuBinReader::open(&path).expect("open") {
        match r {
            Ok(r) => got.push(r),
            Err(e) => err = Some(e),
        }
    }
    // 4 complete blocks of 10; the 5 rows of the open block were never written.
    assert_eq!(got, rows[..40]);
    let err = err.expect("an error after the last complete block");
    assert!(matches!(err, BinaryError::Truncated { record: 40, .. }), "{err}");
    let msg = err.to_string();
    assert!(msg.contains("imu.sinsrec") && msg.contains("record 40") && msg.contains("truncated"), "{msg}");
}

/// CSV → binary → CSV gives the CSV writer's bytes back, and the binary
/// readers give the same rows as the CSV readers.
#[test]
fn csv_binary_csv_is_byte_identical() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let src = tempfile::tempdir().expect("temp dir");
    let (imu, gnss, log) = (imu_rows(&mut rng, 500), gnss_rows(&mut rng, 200), log_rows(&mut rng, 300));
    let none: &[&str] = &[];
    let mut w = ImuWriter::create(src.path().join("imu.csv"), none).expect("imu.csv");
    imu.iter().for_each(|r| w.write(r).expect("write"));
    w.flush().expect("flush");
    let mut w = GnssWriter::create(src.path().join("gnss.csv"), none).expect("gnss.csv");
    gnss.iter().for_each(|r| w.write(r).expect("write"));
    w.flush().expect("flush");
    let mut w = LogWriter::create(src.path().join("log.csv"), none).expect("log.csv");
    log.iter().for_each(|r| w.write(r).expect("write"));
    w.flush().expect("flush");

    let bin = tempfile::tempdir().expect("temp dir");
    let s = csv_to_binary(src.path(), bin.path(), &CreationInfo::default()).expect("csv → binary");
    assert_eq!((s.imu, s.gnss, s.log), (500, Some(200), Some(300)));
    let src_info = ImuBinReader::open(bin.path().join("imu.sinsrec")).expect("open");
    assert!(src_info.header().info.source.as_deref().is_some_and(|s| s.ends_with("imu.csv")));

    let back = tempfile::tempdir().expect("temp dir");
    let s2 = binary_to_csv(bin.path(), back.path()).expect("binary → csv");
    assert_eq!(s, s2);
    for f in ["imu.csv", "gnss.csv", "log.csv"] {
        let a = std::fs::read(src.path().join(f)).expect("read");
        let b = std::fs::read(back.path().join(f)).expect("read");
        assert!(a == b, "{f} differs after the round trip");
    }
    let from_csv: Vec<ImuRow> =
        ImuReader::open(src.path().join("imu.csv")).expect("open").collect::<Result<_, _>>().expect("rows");
    let from_bin: Vec<ImuRow> = ImuBinReader::open(bin.path().join("imu.sinsrec"))
        .expect("open")
        .collect::<Result<_, _>>()
        .expect("rows");
    assert_eq!(from_csv, from_bin);
    let g: Vec<GnssRow> = GnssBinReader::open(bin.path().join("gnss.sinsrec"))
        .expect("open")
        .collect::<Result<_, _>>()
        .expect("rows");
    assert_eq!(g.len(), 200);
}

/// Either format through one reader type: the same rows, the format detected.
#[test]
fn sensor_streams_of_either_format_give_the_same_rows() {
    use recording::binary::{Format, SensorStreams, open_sensor_streams};
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let src = tempfile::tempdir().expect("temp dir");
    let (imu, log) = (imu_rows(&mut rng, 300), log_rows(&mut rng, 40));
    let none: &[&str] = &[];
    let mut w = ImuWriter::create(src.path().join("imu.csv"), none).expect("imu.csv");
    imu.iter().for_each(|r| w.write(r).expect("write"));
    w.flush().expect("flush");
    let mut w = LogWriter::create(src.path().join("log.csv"), none).expect("log.csv");
    log.iter().for_each(|r| w.write(r).expect("write"));
    w.flush().expect("flush");
    let bin = tempfile::tempdir().expect("temp dir");
    csv_to_binary(src.path(), bin.path(), &CreationInfo::default()).expect("convert");

    let collect = |s: SensorStreams| {
        let imu: Vec<ImuRow> = s.imu.collect::<Result<_, _>>().expect("imu rows");
        let log: Vec<LogRow> = s.log.expect("log stream").collect::<Result<_, _>>().expect("log rows");
        assert!(s.gnss.is_none());
        (imu, log)
    };
    let c = open_sensor_streams(src.path(), None).expect("csv");
    assert_eq!(c.format, Format::Csv);
    let b = open_sensor_streams(bin.path(), None).expect("binary");
    assert_eq!(b.format, Format::Binary);
    assert_eq!(collect(c), (imu.clone(), log.clone()));
    assert_eq!(collect(b), (imu, log));
    let e = open_sensor_streams(src.path(), Some(Format::Binary)).expect_err("no imu.sinsrec");
    assert!(e.to_string().contains("imu.sinsrec"), "{e}");
}

/// `?` into `anyhow::Error` (sinsctl) needs `Error + Send + Sync + 'static`.
#[test]
fn errors_convert_into_anyhow() {
    fn is_anyhow_compatible<E: std::error::Error + Send + Sync + 'static>() {}
    is_anyhow_compatible::<BinaryError>();
    is_anyhow_compatible::<recording::binary::FormatError>();
}

#[test]
fn missing_imu_file_is_named() {
    let dir = tempfile::tempdir().expect("temp dir");
    let err = recording::binary::BinaryRecording::open(dir.path()).expect_err("no imu.sinsrec");
    assert!(err.to_string().contains("imu.sinsrec"), "{err}");
}
