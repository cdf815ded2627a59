//! `Recording::open`: which files are present, readers for them, and the
//! required `imu.csv`.

use recording::{FileKind, ImuRow, ImuWriter, LogRow, LogWriter, Recording, RecordingError};

const NONE: &[&str] = &[];

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("recording-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

#[test]
fn open_lists_present_files_and_reads_them() {
    let dir = temp_dir("dir");
    let mut imu = ImuWriter::create(dir.join("imu.csv"), NONE).expect("imu");
    for i in 0..3 {
        imu.write(&ImuRow { t_s: f64::from(i) * 0.01, ..ImuRow::default() }).expect("row");
    }
    imu.flush().expect("flush");
    let mut log = LogWriter::create(dir.join("log.csv"), NONE).expect("log");
    log.write(&LogRow { t_s: 0.0, v_long_mps: 5.0, v_trans_mps: None }).expect("row");
    log.flush().expect("flush");

    let rec = Recording::open(&dir).expect("open");
    assert_eq!(rec.present(), [FileKind::Imu, FileKind::Log]);
    assert!(!rec.has(FileKind::Gnss));
    assert_eq!(rec.imu().expect("imu reader").count(), 3);
    assert!(rec.gnss().expect("no error").is_none());
    let logs: Vec<LogRow> = rec.log().expect("ok").expect("present").collect::<Result<_, _>>().expect("rows");
    assert_eq!(logs, [LogRow { t_s: 0.0, v_long_mps: 5.0, v_trans_mps: None }]);
    let table = rec.table(FileKind::Log, &["v_long_mps"]).expect("ok").expect("present");
    assert_eq!(table.columns(), ["t_s", "v_long_mps", "v_trans_mps"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn missing_imu_or_directory_names_the_path() {
    let dir = temp_dir("noimu");
    let e = Recording::open(&dir).expect_err("no imu.csv");
    assert!(matches!(e, RecordingError::MissingFile { .. }));
    assert_eq!(e.file(), dir.join("imu.csv"));
    assert!(e.to_string().contains("imu.csv"), "{e}");
    let gone = dir.join("does-not-exist");
    let e = Recording::open(&gone).expect_err("no directory");
    assert_eq!(e.file(), gone);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn errors_from_files_of_a_recording_carry_the_full_path() {
    let dir = temp_dir("badimu");
    std::fs::write(dir.join("imu.csv"), "t_s,dtheta_x_rad\n").expect("write");
    let rec = Recording::open(&dir).expect("imu.csv exists");
    let e = rec.imu().expect_err("header lacks columns");
    assert_eq!(e.file(), dir.join("imu.csv"));
    assert_eq!((e.line(), e.column()), (Some(1), Some("dtheta_y_rad")));
    let _ = std::fs::remove_dir_all(&dir);
}
