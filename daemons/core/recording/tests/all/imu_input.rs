//! Bad input in `imu.csv` (issue 20 item 5): physically impossible increments,
//! times beyond the nanosecond clock, a last line cut by a recorder, blank lines
//! and a byte-order mark. Each test asserts the exact message; the numbers in
//! the messages follow from the input by hand (e.g. 1e300 rad / 0.01 s = 1e302 rad/s).

use recording::{GnssReader, ImuReader, ImuRow, LogReader, RecordingError, TableReader};

const HEADER: &str = "t_s,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_mps,dv_y_mps,dv_z_mps\n";

fn read(text: &str) -> (Vec<ImuRow>, Option<RecordingError>, Vec<String>) {
    let mut r = ImuReader::from_reader("rec/imu.csv", text.as_bytes()).expect("header");
    let mut rows = Vec::new();
    let mut err = None;
    for item in r.by_ref() {
        match item {
            Ok(row) => rows.push(row),
            Err(e) => err = Some(e),
        }
    }
    (rows, err, r.notices())
}

fn message(text: &str) -> String {
    let (_, err, _) = read(text);
    err.map(|e| e.to_string()).unwrap_or_default()
}

#[test]
fn an_angle_increment_of_1e300_names_file_line_and_column() {
    let text = format!("{HEADER}0,0,0,0,0,0,0\n0.5,0,1e300,0,0,0,0\n");
    let (rows, err, _) = read(&text);
    assert_eq!(rows.len(), 1, "the row before stays accepted");
    let err = err.expect("error");
    assert_eq!(err.line(), Some(3));
    assert_eq!(err.column(), Some("dtheta_y_rad"));
    assert_eq!(
        err.to_string(),
        "rec/imu.csv:3: column dtheta_y_rad: 1e300 rad over 5e-1 s is a rate of 2e300 rad/s about y, \
         beyond the IMU limit of 2000 deg/s (docs/formats.md, imu.csv)"
    );
}

#[test]
fn a_velocity_increment_of_1e300_names_file_line_and_column() {
    let text = format!("{HEADER}0,0,0,0,0,0,0\n0.5,0,0,0,0,0,-1e300\n");
    assert_eq!(
        message(&text),
        "rec/imu.csv:3: column dv_z_mps: -1e300 m/s over 5e-1 s is a specific force of 2e300 m/s² along z, \
         beyond the IMU limit of 200 g (docs/formats.md, imu.csv)"
    );
}

#[test]
fn the_first_row_is_bounded_over_one_second() {
    // First-row rule: no t_prev, bounded as over FIRST_ROW_INTERVAL_S = 1 s.
    let text = format!("{HEADER}0,40,0,0,0,0,0\n");
    assert_eq!(
        message(&text),
        "rec/imu.csv:2: column dtheta_x_rad: 4e1 rad over 1e0 s is a rate of 4e1 rad/s about x, \
         beyond the IMU limit of 2000 deg/s (docs/formats.md, imu.csv)"
    );
}

#[test]
fn violent_but_real_motion_and_an_increment_spanning_a_gap_are_accepted() {
    // 1000 deg/s (17.45 rad/s) and 150 g over 10 ms are inside the limits
    // (2000 deg/s = 34.9 rad/s → 0.349 rad; 200 g → 19.6 m/s per 10 ms), and an
    // increment of 0.3 rad after a 1 s gap is 0.3 rad/s over its interval.
    let text = format!("{HEADER}0,0,0,0,0,0,0\n0.01,0.1745,0,0,0,14.7,0\n1.01,0,0,0.3,0,0,9.8\n");
    let (rows, err, notices) = read(&text);
    assert!(err.is_none(), "{err:?}");
    assert_eq!(rows.len(), 3);
    assert!(notices.is_empty(), "{notices:?}");
    let limit = recording::imu_limits::MAX_ANGULAR_RATE_RAD_S;
    assert!((limit - 34.906_585_039_886_59).abs() < 1e-12, "2000°/s = 2000·π/180 rad/s");
}

#[test]
fn a_time_of_1e300_names_file_line_and_column() {
    let text = format!("{HEADER}0,0,0,0,0,0,0\n1e300,0,0,0,0,0,0\n");
    let (rows, err, _) = read(&text);
    assert_eq!(rows.len(), 1);
    assert_eq!(
        err.map(|e| e.to_string()).unwrap_or_default(),
        "rec/imu.csv:3: column t_s: time 1e300 s is beyond the nanosecond clock (|t_s| ≤ 9.2e9 s)"
    );
}

#[test]
fn a_time_just_beyond_the_nanosecond_clock_is_refused_and_one_inside_accepted() {
    // i64 nanoseconds end at 9.223e9 s; the limit is 9.2e9 s.
    let bad = format!("{HEADER}9.21e9,0,0,0,0,0,0\n");
    assert_eq!(
        message(&bad),
        "rec/imu.csv:2: column t_s: time 9.21e9 s is beyond the nanosecond clock (|t_s| ≤ 9.2e9 s)"
    );
    let good = format!("{HEADER}1.7e9,0,0,0,0,0,0\n");
    let (rows, err, _) = read(&good);
    assert!(err.is_none() && rows.len() == 1, "{err:?}");
}

#[test]
fn a_last_line_cut_inside_a_number_is_dropped_and_reported() {
    // The recorder stopped while writing "0.0980665": the cut value 0.098 must
    // not be read as a sample.
    let text = format!("{HEADER}0,0,0,0,0,0,0\n0.01,0,0,0,0,0,0.0980665\n0.02,0,0,0,0,0,0.098");
    let (rows, err, notices) = read(&text);
    assert!(err.is_none(), "{err:?}");
    assert_eq!(rows.len(), 2, "the cut row is not read");
    assert_eq!(rows[1].dv_mps[2], 0.098_066_5);
    assert_eq!(
        notices,
        vec![
            "rec/imu.csv:4: last line has no line break, dropped: a recorder that stopped mid-row may have \
             cut its last number short (docs/formats.md)"
                .to_owned()
        ]
    );
    let r = ImuReader::from_reader("rec/imu.csv", text.as_bytes()).expect("header");
    let mut r = r;
    assert_eq!(r.by_ref().count(), 2);
    assert_eq!(r.dropped_unterminated_line(), Some(4));
}

#[test]
fn a_last_line_with_its_line_break_is_read() {
    let text = format!("{HEADER}0,0,0,0,0,0,0\n0.01,0,0,0,0,0,0.098\n");
    let (rows, err, notices) = read(&text);
    assert!(err.is_none() && notices.is_empty());
    assert_eq!(rows.len(), 2);
}

#[test]
fn blank_lines_are_skipped_counted_and_reported() {
    let text =
        format!("{HEADER}0,0,0,0,0,0,0\n\n  \t\n0.01,0,0,0,0,0,0.098\n# comment\n\n0.02,0,0,0,0,0,0.098\n");
    let (rows, err, notices) = read(&text);
    assert!(err.is_none());
    assert_eq!(rows.iter().map(|r| r.t_s).collect::<Vec<_>>(), vec![0.0, 0.01, 0.02]);
    assert_eq!(
        notices,
        vec![
            "rec/imu.csv: 3 blank lines skipped (the first is line 3); blank lines are ignored (docs/formats.md)"
                .to_owned()
        ]
    );
    let mut r = ImuReader::from_reader("rec/imu.csv", text.as_bytes()).expect("header");
    assert_eq!(r.by_ref().count(), 3);
    assert_eq!(r.blank_lines(), (3, Some(3)));
}

#[test]
fn a_byte_order_mark_is_handled_the_same_in_every_reader() {
    // Each file read with and without a UTF-8 BOM gives the same rows and the
    // same line numbers (docs/formats.md: accepted and ignored before the header).
    const BOM: &str = "\u{feff}";
    let imu = format!("{HEADER}0,0,0,0,0,0,0\n0.01,1e-5,0,0,0,0,0.098\n");
    let gnss = "t_s,lat_deg,lon_deg,h_m,ve_mps,vn_mps\n1,59.9,30.3,0,4.8,8.4\n";
    let log = "t_s,v_long_mps\n1,9.7\n";
    for with in [false, true] {
        let pre = if with { BOM } else { "" };
        let text = format!("{pre}{imu}");
        let mut r = ImuReader::from_reader("imu.csv", text.as_bytes()).expect("imu header");
        let rows: Vec<_> = r.by_ref().collect::<Result<_, _>>().expect("imu rows");
        assert_eq!((rows.len(), rows[1].dtheta_rad[0], r.line()), (2, 1e-5, 4), "imu, BOM {with}");
        let text = format!("{pre}{gnss}");
        let mut r = GnssReader::from_reader("gnss.csv", text.as_bytes()).expect("gnss header");
        let rows: Vec<_> = r.by_ref().collect::<Result<_, _>>().expect("gnss rows");
        assert_eq!((rows.len(), rows[0].lat_deg, r.line()), (1, 59.9, 3), "gnss, BOM {with}");
        let text = format!("{pre}{log}");
        let mut r = LogReader::from_reader("log.csv", text.as_bytes()).expect("log header");
        let rows: Vec<_> = r.by_ref().collect::<Result<_, _>>().expect("log rows");
        assert_eq!((rows.len(), rows[0].v_long_mps, r.line()), (1, 9.7, 3), "log, BOM {with}");
        let text = format!("{pre}{log}");
        let mut t = TableReader::from_reader("log.csv", text.as_bytes(), &[]).expect("table header");
        assert_eq!(t.columns(), ["t_s", "v_long_mps"], "table, BOM {with}");
        assert_eq!(
            t.next_row().map(|r| r.map(<[f64]>::to_vec)).transpose().ok().flatten(),
            Some(vec![1.0, 9.7])
        );
    }
    // A BOM anywhere but the start of the file is not a BOM but bad text.
    let text = format!("{HEADER}0,0,0,0,0,0,0\n{BOM}0.01,0,0,0,0,0,0\n");
    assert_eq!(message(&text), "rec/imu.csv:3: column t_s: \"\\u{feff}0.01\" is not a number");
}
