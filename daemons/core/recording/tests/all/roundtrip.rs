//! Write → read must give back the same f64 bit patterns, for every row kind,
//! including awkward values (subnormals, −0.0, extremes, 17-digit values).
//! Writers must refuse what the readers would reject.

use crate::common::{any_finite, any_increment, maybe, times};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use recording::{
    CsvWriter, GnssReader, GnssRow, GnssWriter, ImuReader, ImuRow, ImuWriter, LogReader, LogRow, LogWriter,
    NavReader, NavRow, NavWriter, RecordingError, RowKind, RowLocator, RowReader, RowWriter,
    SensorTruthReader, SensorTruthRow, SensorTruthWriter, TableReader,
};

const NONE: &[&str] = &[];

/// Bit patterns of a row's slots (NaN = None).
fn bits<K: RowKind>(row: &K) -> Vec<u64> {
    let mut s = vec![0.0; K::COLUMNS.len()];
    row.to_slots(&mut s);
    s.iter().map(|v| v.to_bits()).collect()
}

fn roundtrip<K: RowKind>(rows: &[K], file: &str) {
    let mut w = RowWriter::<K, Vec<u8>>::from_writer(file, Vec::new(), NONE).expect("header");
    for r in rows {
        w.write(r).expect("write");
    }
    let bytes = w.into_inner().expect("flush");
    let back: Result<Vec<K>, _> =
        RowReader::<K, &[u8]>::from_reader(file, &bytes[..]).expect("read header").collect();
    let back = back.unwrap_or_else(|e| panic!("{file}: {e}"));
    assert_eq!(back.len(), rows.len(), "{file}");
    for (a, b) in rows.iter().zip(&back) {
        assert_eq!(bits(a), bits(b), "{file}");
    }
}

#[test]
fn every_row_kind_roundtrips_bit_exactly() {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let n = 2000;
    let t = times(&mut rng, n, 1e-6);
    let r = &mut rng;
    let imu: Vec<ImuRow> = t
        .iter()
        .map(|&t_s| ImuRow {
            t_s,
            // Steps ≥ 1e-6 s: inside 2000 deg/s and 200 g (recording::imu_limits).
            dtheta_rad: [any_increment(r, 1e-5), any_increment(r, 1e-5), any_increment(r, 1e-5)],
            dv_mps: [any_increment(r, 1e-3), any_increment(r, 1e-3), any_increment(r, 1e-3)],
        })
        .collect();
    roundtrip(&imu, "imu.csv");
    let gnss: Vec<GnssRow> = t
        .iter()
        .map(|&t_s| GnssRow {
            t_s,
            // Within gnss.csv's physical bounds (|lat| <= 90, |lon| <= 180, h in
            // [-11 km, 20 km]); h blank in about half of the rows (issue 16).
            lat_deg: any_finite(r) % 90.0,
            lon_deg: any_finite(r) % 180.0,
            h_m: maybe(r).map_or(f64::NAN, |h| h % 11_000.0),
            v_enu_mps: [any_finite(r), any_finite(r), any_finite(r)],
            sigma_pos_m: maybe(r),
            sigma_vel_mps: maybe(r),
        })
        .collect();
    roundtrip(&gnss, "gnss.csv");
    let log: Vec<LogRow> =
        t.iter().map(|&t_s| LogRow { t_s, v_long_mps: any_finite(r), v_trans_mps: maybe(r) }).collect();
    roundtrip(&log, "log.csv");
    let nav: Vec<NavRow> = t
        .iter()
        .map(|&t_s| NavRow {
            t_s,
            lat_deg: any_finite(r),
            lon_deg: any_finite(r),
            h_m: any_finite(r),
            v_enu_mps: [any_finite(r), any_finite(r), any_finite(r)],
            heading_deg: any_finite(r),
            pitch_deg: any_finite(r),
            roll_deg: any_finite(r),
        })
        .collect();
    roundtrip(&nav, "truth.csv");
    let sensors: Vec<SensorTruthRow> = t
        .iter()
        .map(|&t_s| SensorTruthRow {
            t_s,
            gyro_drift_dph: [any_finite(r), any_finite(r), any_finite(r)],
            accel_bias_mps2: [any_finite(r), any_finite(r), any_finite(r)],
            current_en_mps: [any_finite(r), any_finite(r)],
        })
        .collect();
    roundtrip(&sensors, "truth_sensors.csv");
}

#[test]
fn nav_with_extra_columns_reads_back_typed_and_by_name() {
    let rows: Vec<(NavRow, [f64; 2])> = (0..50)
        .map(|i| {
            let f = f64::from(i);
            let row = NavRow {
                t_s: f * 0.1,
                lat_deg: 59.9 + f * 1e-7,
                lon_deg: 30.3,
                h_m: -0.5,
                v_enu_mps: [1.0 / 3.0, f, -0.0],
                heading_deg: 359.999_999,
                pitch_deg: 0.25,
                roll_deg: -1.5,
            };
            (row, [f64::from(i % 3), 1e-3 * f])
        })
        .collect();
    let mut w = NavWriter::from_writer("nav.csv", Vec::new(), &["mode", "sigma_h_m"]).expect("header");
    for (row, extras) in &rows {
        w.write_with_extras(row, extras).expect("write");
    }
    let bytes = w.into_inner().expect("flush");

    // Typed: the extras are skipped and reported.
    let reader = NavReader::from_reader("nav.csv", &bytes[..]).expect("header");
    assert_eq!(reader.ignored_columns(), ["mode".to_owned(), "sigma_h_m".to_owned()]);
    let typed: Vec<NavRow> = reader.collect::<Result<_, _>>().expect("rows");
    assert_eq!(typed, rows.iter().map(|r| r.0).collect::<Vec<_>>());

    // By name: TableReader + RowLocator.
    let required = RowLocator::<NavRow>::required_columns();
    let mut table = TableReader::from_reader("nav.csv", &bytes[..], &required).expect("header");
    let mut locate = RowLocator::<NavRow>::new(&table).expect("nav columns");
    let mode = table.column_index("mode").expect("mode");
    let sigma = table.column_index("sigma_h_m").expect("sigma");
    let mut i = 0;
    while let Some(values) = table.next_row() {
        let values = values.expect("row");
        assert_eq!(locate.pick(values), rows[i].0);
        assert_eq!([values[mode], values[sigma]], rows[i].1);
        i += 1;
    }
    assert_eq!(i, rows.len());
}

#[test]
fn estimates_writer_uses_the_sensor_names() {
    let columns = recording::estimates_columns();
    assert_eq!(columns.len(), 17);
    assert_eq!(columns[0], "t_s");
    assert_eq!(columns[1], "gyro_drift_x_dph");
    assert_eq!(columns[16], "current_n_mps_sigma");
    let mut w = CsvWriter::from_writer("estimates.csv", Vec::new(), &columns).expect("header");
    let values: Vec<f64> = (0..17).map(f64::from).collect();
    w.write_row(&values).expect("row");
    let bytes = w.into_inner().expect("flush");
    // The truth_sensors reader reads the estimate columns by name and skips the σ's.
    let r = SensorTruthReader::from_reader("estimates.csv", &bytes[..]).expect("header");
    assert_eq!(r.ignored_columns().len(), 8);
    let rows: Vec<SensorTruthRow> = r.collect::<Result<_, _>>().expect("rows");
    let expected = SensorTruthRow {
        t_s: 0.0,
        gyro_drift_dph: [1.0, 2.0, 3.0],
        accel_bias_mps2: [4.0, 5.0, 6.0],
        current_en_mps: [7.0, 8.0],
    };
    assert_eq!(rows, [expected]);
}

#[test]
fn writer_output_is_deterministic_text() {
    // Expected text written by hand: header, shortest round-trip numbers, blank
    // optional fields, comment lines as given.
    let mut w = GnssWriter::from_writer("gnss.csv", Vec::new(), NONE).expect("header");
    w.write_comment("seed 7").expect("comment");
    let row = GnssRow {
        t_s: 1.0,
        lat_deg: 59.5,
        lon_deg: -0.1,
        h_m: 0.0,
        v_enu_mps: [1e-7, 2.0, -0.0],
        sigma_pos_m: None,
        sigma_vel_mps: Some(0.05),
    };
    w.write(&row).expect("row");
    let text = String::from_utf8(w.into_inner().expect("flush")).expect("utf8");
    assert_eq!(
        text,
        "t_s,lat_deg,lon_deg,h_m,ve_mps,vn_mps,vu_mps,sigma_pos_m,sigma_vel_mps\n# seed 7\n1.0,59.5,-0.1,0.0,1e-7,2.0,-0.0,,0.05\n"
    );
}

#[test]
fn writers_refuse_what_readers_reject() {
    let mut w = ImuWriter::from_writer("imu.csv", Vec::new(), NONE).expect("header");
    let ok = ImuRow { t_s: 1.0, ..ImuRow::default() };
    w.write(&ok).expect("first row");
    // inf → refused, naming the column and the line it would have gone to (a NaN
    // increment is an unusable sample and is written `NaN`: imu_nan_*).
    let inf = ImuRow { t_s: 2.0, dv_mps: [0.0, f64::INFINITY, 0.0], ..ImuRow::default() };
    let e = w.write(&inf).expect_err("inf refused");
    assert!(matches!(e, RecordingError::BadValue { .. }));
    assert_eq!((e.line(), e.column()), (Some(3), Some("dv_y_mps")));
    // Equal time → refused.
    let e = w.write(&ok).expect_err("equal time refused");
    assert_eq!(e.column(), Some("t_s"));
    // The refused rows left nothing behind: the file still reads back whole.
    w.write(&ImuRow { t_s: 2.0, ..ImuRow::default() }).expect("later row");
    let bytes = w.into_inner().expect("flush");
    let back: Vec<ImuRow> =
        ImuReader::from_reader("imu.csv", &bytes[..]).expect("h").collect::<Result<_, _>>().expect("rows");
    assert_eq!(back.iter().map(|r| r.t_s).collect::<Vec<_>>(), [1.0, 2.0]);

    let mut w = CsvWriter::from_writer("x.csv", Vec::new(), &["t_s", "a"]).expect("header");
    let e = w.write_row(&[1.0]).expect_err("short row");
    assert!(matches!(e, RecordingError::WrongRowLength { expected: 2, found: 1, .. }));
    let e = w.write_row_opt(&[None, Some(1.0)]).expect_err("blank time");
    assert_eq!(e.column(), Some("t_s"));
    assert!(w.write_comment("two\nlines").is_err());
    for bad in [&["t_s", "t_s"][..], &["t_s", "a,b"], &["#t_s"], &[" t_s"], &["t_s", ""], &[]] {
        let r = CsvWriter::from_writer("x.csv", Vec::new(), bad);
        assert!(matches!(r, Err(RecordingError::BadHeader { .. })), "{bad:?}");
    }
    let mut w = LogWriter::from_writer("log.csv", Vec::new(), &["extra"]).expect("header");
    let e = w.write(&LogRow::default()).expect_err("missing extra value");
    assert!(matches!(e, RecordingError::WrongRowLength { expected: 4, found: 3, .. }));
}

/// A sink that accepts the header and then fails.
#[derive(Debug)]
struct Failing;
impl std::io::Write for Failing {
    fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
        Err(std::io::Error::other("disk full"))
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[test]
fn flush_returns_write_errors() {
    let mut w = SensorTruthWriter::from_writer("truth_sensors.csv", Failing, NONE).expect("buffered header");
    w.write(&SensorTruthRow::default()).expect("buffered row");
    let e = w.flush().expect_err("the sink fails");
    assert!(matches!(e, RecordingError::Write { .. }));
    assert_eq!(e.file().to_str(), Some("truth_sensors.csv"));
}

#[test]
fn files_on_disk_roundtrip_and_gnss_reader_sees_blank_sigmas() {
    let dir = std::env::temp_dir().join(format!("recording-rt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("gnss.csv");
    let row = GnssRow { t_s: 3.0, lat_deg: 1.0, ..GnssRow::default() };
    let mut w = GnssWriter::create(&path, NONE).expect("create");
    w.write(&row).expect("row");
    w.flush().expect("flush");
    drop(w);
    let back: Vec<GnssRow> = GnssReader::open(&path).expect("open").collect::<Result<_, _>>().expect("rows");
    assert_eq!(back, [row]);
    let log_missing = LogReader::open(dir.join("log.csv")).expect_err("no such file");
    assert!(matches!(log_missing, RecordingError::Open { .. }));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `vu_mps` is optional (NMEA gives no vertical velocity): blank or an absent
/// column reads as NaN, and a NaN is written blank.
#[test]
fn gnss_vertical_velocity_may_be_blank_or_absent() {
    let dir = tempfile_dir("vu");
    let blank = dir.join("blank.csv");
    std::fs::write(
        &blank,
        "t_s,lat_deg,lon_deg,h_m,ve_mps,vn_mps,vu_mps\n1,60,30,0,1.5,2.5,\n2,60,30,0,1.5,2.5,0.25\n",
    )
    .expect("write");
    let rows: Vec<GnssRow> = GnssReader::open(&blank).expect("open").collect::<Result<_, _>>().expect("rows");
    assert!(rows[0].v_enu_mps[2].is_nan());
    assert_eq!(rows[0].v_enu_mps[..2], [1.5, 2.5]);
    assert_eq!(rows[1].v_enu_mps[2], 0.25);
    let absent = dir.join("absent.csv");
    std::fs::write(&absent, "t_s,lat_deg,lon_deg,h_m,ve_mps,vn_mps\n1,60,30,0,1.5,2.5\n").expect("write");
    let rows2: Vec<GnssRow> =
        GnssReader::open(&absent).expect("open").collect::<Result<_, _>>().expect("rows");
    assert!(rows2[0].v_enu_mps[2].is_nan());
    let mut w = GnssWriter::from_writer("gnss.csv", Vec::new(), NONE).expect("header");
    w.write(&rows[0]).expect("a NaN v_U is written blank");
    let text = String::from_utf8(w.into_inner().expect("flush")).expect("utf8");
    let line = text.lines().nth(1).expect("row");
    assert_eq!(line, "1.0,60.0,30.0,0.0,1.5,2.5,,,");
    let _ = std::fs::remove_dir_all(&dir);
}

fn tempfile_dir(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("recording-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// A NaN increment (an unusable sample) is written as `NaN` and read back as NaN;
/// a NaN time is still refused.
#[test]
fn imu_nan_increment_round_trips_as_an_unusable_sample() {
    let mut w = ImuWriter::from_writer("imu.csv", Vec::new(), NONE).expect("header");
    w.write(&ImuRow { t_s: 1.0, ..ImuRow::default() }).expect("row");
    let nan = ImuRow { t_s: 2.0, dtheta_rad: [f64::NAN; 3], dv_mps: [0.5, f64::NAN, 0.0] };
    w.write(&nan).expect("a NaN increment is written");
    let e = w.write(&ImuRow { t_s: f64::NAN, ..ImuRow::default() }).expect_err("NaN time");
    assert_eq!(e.column(), Some("t_s"));
    let text = String::from_utf8(w.into_inner().expect("flush")).expect("utf8");
    assert_eq!(text.lines().nth(2), Some("2.0,NaN,NaN,NaN,0.5,NaN,0.0"));
    let back: Vec<ImuRow> = ImuReader::from_reader("imu.csv", text.as_bytes())
        .expect("open")
        .collect::<Result<_, _>>()
        .expect("rows");
    assert_eq!(back.len(), 2);
    assert!(
        back[1].dtheta_rad.iter().all(|v| v.is_nan())
            && back[1].dv_mps[0] == 0.5
            && back[1].dv_mps[1].is_nan()
    );
}
