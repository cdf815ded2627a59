//! Table of malformed (and tricky but valid) inputs. Each case states the file,
//! line and column the error must name; expected values are read off the input
//! by hand.

use recording::{GnssReader, ImuReader, ImuRow, RecordingError, TableReader};

const H: &str = "t_s,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_mps,dv_y_mps,dv_z_mps\n";

/// Reads all of `input` as imu.csv: the rows accepted and the error, if any.
fn read_imu(input: &[u8]) -> (Vec<ImuRow>, Option<RecordingError>) {
    let reader = match ImuReader::from_reader("imu.csv", input) {
        Ok(r) => r,
        Err(e) => return (Vec::new(), Some(e)),
    };
    let mut rows = Vec::new();
    let mut err = None;
    for r in reader {
        match r {
            Ok(row) => rows.push(row),
            Err(e) => {
                assert!(err.is_none(), "reader yielded something after an error");
                err = Some(e);
            }
        }
    }
    (rows, err)
}

/// What a case expects.
enum Expect {
    /// Reading succeeds with this many rows.
    Ok(usize),
    /// Reading fails after `rows` good rows with an error at `line`, naming
    /// `column`, of the kind checked by `kind`.
    Err { rows: usize, line: u64, column: Option<&'static str>, kind: fn(&RecordingError) -> bool },
}

struct Case {
    name: &'static str,
    input: Vec<u8>,
    expect: Expect,
}

fn case(name: &'static str, input: impl Into<Vec<u8>>, expect: Expect) -> Case {
    Case { name, input: input.into(), expect }
}

fn with_header(body: &str) -> Vec<u8> {
    format!("{H}{body}").into_bytes()
}

#[test]
fn malformed_imu_cases() {
    use Expect::{Err as E, Ok as K};
    let cases = vec![
        case(
            "bad number",
            with_header("0,0,0,0,0,0,0\n1,0,0,0,1.2.3,0,0\n"),
            E {
                rows: 1,
                line: 3,
                column: Some("dv_x_mps"),
                kind: |e| matches!(e, RecordingError::NotANumber { .. }),
            },
        ),
        // A literal NaN in an increment is an unusable sample (Column::nan_is_fault):
        // read, for the integrator to hold the state and report it.
        case("NaN increment (an unusable sample)", with_header("0,0,NaN,0,0,0,0\n1,0,0,0,nan,0,0\n"), K(2)),
        case(
            "NaN time",
            with_header("NaN,0,0,0,0,0,0\n"),
            E {
                rows: 0,
                line: 2,
                column: Some("t_s"),
                kind: |e| matches!(e, RecordingError::NotFinite { .. }),
            },
        ),
        case(
            "inf",
            with_header("0,0,0,0,0,-inf,0\n"),
            E {
                rows: 0,
                line: 2,
                column: Some("dv_y_mps"),
                kind: |e| matches!(e, RecordingError::NotFinite { .. }),
            },
        ),
        case(
            "overflow to inf",
            with_header("0,1e999,0,0,0,0,0\n"),
            E {
                rows: 0,
                line: 2,
                column: Some("dtheta_x_rad"),
                kind: |e| matches!(e, RecordingError::NotFinite { .. }),
            },
        ),
        case(
            "time going backwards",
            with_header("0,0,0,0,0,0,0\n1,0,0,0,0,0,0\n0.5,0,0,0,0,0,0\n"),
            E {
                rows: 2,
                line: 4,
                column: Some("t_s"),
                kind: |e| matches!(e, RecordingError::TimeNotIncreasing { previous, time, .. } if *previous == 1.0 && *time == 0.5),
            },
        ),
        case(
            "equal times",
            with_header("0.01,0,0,0,0,0,0\n0.01,0,0,0,0,0,0\n"),
            E {
                rows: 1,
                line: 3,
                column: Some("t_s"),
                kind: |e| matches!(e, RecordingError::TimeNotIncreasing { .. }),
            },
        ),
        case(
            "missing column",
            "t_s,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_mps,dv_y_mps\n0,0,0,0,0,0\n",
            E {
                rows: 0,
                line: 1,
                column: Some("dv_z_mps"),
                kind: |e| matches!(e, RecordingError::MissingColumn { .. }),
            },
        ),
        case(
            "missing time column",
            "dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_mps,dv_y_mps,dv_z_mps\n",
            E {
                rows: 0,
                line: 1,
                column: Some("t_s"),
                kind: |e| matches!(e, RecordingError::MissingColumn { .. }),
            },
        ),
        case(
            "duplicate column",
            format!("# c\n{}", H.replace("dv_z_mps", "dv_z_mps,dv_y_mps")),
            E {
                rows: 0,
                line: 2,
                column: Some("dv_y_mps"),
                kind: |e| matches!(e, RecordingError::DuplicateColumn { .. }),
            },
        ),
        case(
            "empty column name",
            H.replace(",dv_y_mps", ",,dv_y_mps"),
            E {
                rows: 0,
                line: 1,
                column: None,
                kind: |e| matches!(e, RecordingError::EmptyColumnName { position: 6, .. }),
            },
        ),
        case(
            "too few fields",
            with_header("0,0,0,0,0,0\n"),
            E {
                rows: 0,
                line: 2,
                column: Some("dv_z_mps"),
                kind: |e| matches!(e, RecordingError::TooFewFields { expected: 7, found: 6, .. }),
            },
        ),
        case(
            "too many fields",
            with_header("0,0,0,0,0,0,0\n1,0,0,0,0,0,0,9\n"),
            E {
                rows: 1,
                line: 3,
                column: None,
                kind: |e| matches!(e, RecordingError::TooManyFields { expected: 7, found: 8, .. }),
            },
        ),
        case(
            "empty file",
            "",
            E { rows: 0, line: 1, column: None, kind: |e| matches!(e, RecordingError::NoHeader { .. }) },
        ),
        case(
            "only comments",
            "# a\n\n# b\n",
            E { rows: 0, line: 4, column: None, kind: |e| matches!(e, RecordingError::NoHeader { .. }) },
        ),
        case("header only is an empty recording", H, K(0)),
        case("UTF-8 BOM before the header", format!("\u{feff}{H}0,0,0,0,0,0,0\n"), K(1)),
        case("CRLF line endings", H.replace('\n', "\r\n") + "0,0,0,0,0,0,0\r\n1,0,0,0,0,0,0\r\n", K(2)),
        case(
            "no newline at the end: the last line is dropped and reported (tests/all/imu_input.rs)",
            with_header("0,0,0,0,0,0,0\n1,0,0,0,0,0,0"),
            K(1),
        ),
        case(
            "comments and blank lines count in line numbers",
            format!("# sim v1\n{H}\n# mid\n  # indented\n0,0,0,0,0,0,0\n\n1,0,0,0,0,x,0\n"),
            E {
                rows: 1,
                line: 8,
                column: Some("dv_y_mps"),
                kind: |e| matches!(e, RecordingError::NotANumber { .. }),
            },
        ),
        case(
            "blank required field",
            with_header("0,0,,0,0,0,0\n"),
            E {
                rows: 0,
                line: 2,
                column: Some("dtheta_y_rad"),
                kind: |e| matches!(e, RecordingError::BlankField { .. }),
            },
        ),
        case(
            "whitespace-only required field",
            with_header("0,0,0, \t,0,0,0\n"),
            E {
                rows: 0,
                line: 2,
                column: Some("dtheta_z_rad"),
                kind: |e| matches!(e, RecordingError::BlankField { .. }),
            },
        ),
        case(
            "blank time",
            with_header(",0,0,0,0,0,0\n"),
            E {
                rows: 0,
                line: 2,
                column: Some("t_s"),
                kind: |e| matches!(e, RecordingError::BlankField { .. }),
            },
        ),
        case(
            "non-UTF-8 bytes in a field",
            [H.as_bytes(), b"0,0,\xff\xfe,0,0,0,0\n"].concat(),
            E {
                rows: 0,
                line: 2,
                column: Some("dtheta_y_rad"),
                kind: |e| matches!(e, RecordingError::NotANumber { .. }),
            },
        ),
        case(
            "non-UTF-8 bytes in the header",
            [b"t_s\xff,", &H.as_bytes()[4..]].concat(),
            E { rows: 0, line: 1, column: None, kind: |e| matches!(e, RecordingError::HeaderNotUtf8 { .. }) },
        ),
        case(
            "non-UTF-8 bytes in a comment are fine",
            [H.as_bytes(), b"# \xff\xfe\n0,0,0,0,0,0,0\n"].concat(),
            K(1),
        ),
        case(
            "line too long",
            with_header(&format!("0,0,0,0,0,0,{}\n", "1".repeat(recording::MAX_LINE_BYTES))),
            E { rows: 0, line: 2, column: None, kind: |e| matches!(e, RecordingError::LineTooLong { .. }) },
        ),
        case(
            "number with trailing garbage",
            with_header("0,0,0,0,0,0,1e-3x\n"),
            E {
                rows: 0,
                line: 2,
                column: Some("dv_z_mps"),
                kind: |e| matches!(e, RecordingError::NotANumber { .. }),
            },
        ),
        case(
            "unknown extra column with text in it",
            H.replace('\n', ",note\n") + "0,0,0,0,0,0,0,hello\n",
            K(1),
        ),
    ];
    assert!(cases.len() >= 15);
    for c in &cases {
        let (rows, err) = read_imu(&c.input);
        match (&c.expect, err) {
            (Expect::Ok(n), None) => assert_eq!(rows.len(), *n, "{}: row count", c.name),
            (Expect::Ok(_), Some(e)) => panic!("{}: unexpected error {e}", c.name),
            (Expect::Err { .. }, None) => panic!("{}: no error", c.name),
            (Expect::Err { rows: n, line, column, kind }, Some(e)) => {
                assert!(kind(&e), "{}: wrong kind: {e:?}", c.name);
                assert_eq!(e.file().to_str(), Some("imu.csv"), "{}", c.name);
                assert_eq!(e.line(), Some(*line), "{}: line ({e})", c.name);
                assert_eq!(e.column(), *column, "{}: column ({e})", c.name);
                assert_eq!(rows.len(), *n, "{}: rows kept before the error", c.name);
                assert!(e.to_string().starts_with(&format!("imu.csv:{line}: ")), "{}: display {e}", c.name);
            }
        }
    }
}

#[test]
fn display_names_file_line_column_and_text() {
    let (_, err) = read_imu(&with_header("0,0,0,0,1.2.3,0,0\n"));
    let text = err.map(|e| e.to_string());
    assert_eq!(text.as_deref(), Some("imu.csv:2: column dv_x_mps: \"1.2.3\" is not a number"));
}

#[test]
fn valid_tricky_input_gives_exact_values() {
    // CRLF, BOM, spaces around fields, a '+' sign, columns out of order, an
    // unknown column: the values must land in the right fields.
    let input = "\u{feff}dv_z_mps , t_s,temp_c,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_mps,dv_y_mps\r\n\
                 -9.8e-2, 0.01 ,25, +1e-6,2e-6,3e-6, 0.5,-0.25\r\n";
    let mut reader = ImuReader::from_reader("imu.csv", input.as_bytes()).expect("valid header");
    assert_eq!(reader.ignored_columns(), ["temp_c".to_owned()]);
    let row = reader.next().map(|r| r.map_err(|e| e.to_string()));
    let expected = ImuRow { t_s: 0.01, dtheta_rad: [1e-6, 2e-6, 3e-6], dv_mps: [0.5, -0.25, -9.8e-2] };
    assert_eq!(row, Some(Ok(expected)));
    assert!(reader.next().is_none());
}

#[test]
fn gnss_optional_columns() {
    let header = "t_s,lat_deg,lon_deg,h_m,ve_mps,vn_mps,vu_mps,sigma_pos_m,sigma_vel_mps\n";
    // Present but empty → None; present → Some.
    let input = format!("{header}1,59.9,30.3,0,1,2,0,,0.05\n2,59.9,30.3,0,1,2,0,2.5,\n");
    let rows: Result<Vec<_>, _> =
        GnssReader::from_reader("gnss.csv", input.as_bytes()).expect("header").collect();
    let rows = rows.expect("valid rows");
    assert_eq!((rows[0].sigma_pos_m, rows[0].sigma_vel_mps), (None, Some(0.05)));
    assert_eq!((rows[1].sigma_pos_m, rows[1].sigma_vel_mps), (Some(2.5), None));
    // Absent from the header → None, and the reader says so.
    let input = "t_s,lat_deg,lon_deg,h_m,ve_mps,vn_mps,vu_mps\n1,59.9,30.3,0,1,2,0\n";
    let reader = GnssReader::from_reader("gnss.csv", input.as_bytes()).expect("header");
    assert!(!reader.has_column("sigma_pos_m"));
    let rows: Vec<_> = reader.collect();
    assert!(matches!(rows[..], [Ok(recording::GnssRow { sigma_pos_m: None, sigma_vel_mps: None, .. })]));
    // A present optional field must still be a number.
    let input = format!("{header}1,59.9,30.3,0,1,2,0,abc,\n");
    let err = GnssReader::from_reader("gnss.csv", input.as_bytes()).expect("header").find_map(Result::err);
    let err = err.expect("an error");
    assert_eq!((err.line(), err.column()), (Some(2), Some("sigma_pos_m")));
}

#[test]
fn table_reader_gives_columns_by_name_and_nan_for_blank_extras() {
    let input = "t_s,lat_deg,mode,sigma_h_m\n0,1.5,2,\n1,1.6,3,0.25\n";
    let mut t = TableReader::from_reader("nav.csv", input.as_bytes(), &["lat_deg"]).expect("header");
    let mode = t.column_index("mode").expect("mode column");
    let sigma = t.column_index("sigma_h_m").expect("sigma column");
    let mut seen = Vec::new();
    while let Some(row) = t.next_row() {
        let row = row.expect("valid row");
        seen.push((row[mode], row[sigma]));
    }
    assert_eq!(seen.len(), 2);
    assert_eq!(seen[0].0, 2.0);
    assert!(seen[0].1.is_nan());
    assert_eq!(seen[1], (3.0, 0.25));
    // Every table column is parsed: text in an extra column is an error naming it.
    let input = "t_s,lat_deg,mode\n0,1.5,GNSS\n";
    let mut t = TableReader::from_reader("nav.csv", input.as_bytes(), &[]).expect("header");
    let err = t.next_row().and_then(Result::err).expect("an error");
    assert_eq!((err.line(), err.column()), (Some(2), Some("mode")));
    // A required table column missing from the header.
    let err =
        TableReader::from_reader("nav.csv", "t_s,lat_deg\n".as_bytes(), &["lon_deg"]).expect_err("missing");
    assert_eq!((err.line(), err.column()), (Some(1), Some("lon_deg")));
    // Required columns of a table must be filled.
    let input = "t_s,lat_deg\n0,\n";
    let mut t = TableReader::from_reader("nav.csv", input.as_bytes(), &["lat_deg"]).expect("header");
    let err = t.next_row().and_then(Result::err).expect("an error");
    assert_eq!((err.line(), err.column()), (Some(2), Some("lat_deg")));
}

#[test]
fn number_spellings_of_the_contract() {
    // docs/formats.md lists these as valid; the values are the decimal ones.
    // (+2.5E2 m/s: a first row is bounded by 200 g over 1 s, imu_limits.rs.)
    let input = with_header("12,-0.5,.5,5.,1e-7,+2.5E2,-0\n");
    let (rows, err) = read_imu(&input);
    assert!(err.is_none(), "{err:?}");
    let expected = ImuRow { t_s: 12.0, dtheta_rad: [-0.5, 0.5, 5.0], dv_mps: [1e-7, 250.0, -0.0] };
    assert_eq!(rows, [expected]);
    assert!(rows[0].dv_mps[2].is_sign_negative(), "-0 keeps its sign");
    // No end-of-line comments, no hex, no thousands separators.
    for bad in ["1.0 # x", "0x10", "1_000", "1e", "--1", "1,5"] {
        let input = with_header(&format!("0,0,0,0,0,0,{bad}\n"));
        let (_, err) = read_imu(&input);
        assert!(err.is_some(), "{bad:?} accepted");
    }
}

/// Issue 20 item 5: a latitude of 1e300 is a format error naming file, line and
/// column; h, ve, vn may be blank (issue 16) but stay in the header.
#[test]
fn gnss_out_of_bounds_and_blank_fields() {
    use recording::GnssReader;
    let text =
        "t_s,lat_deg,lon_deg,h_m,ve_mps,vn_mps\n1,59.9,10.5,,,\n2,1e300,10.5,1,0,0\n3,59.9,10.5,1,0,0\n";
    let mut r = GnssReader::from_reader("gnss.csv", text.as_bytes()).expect("header");
    let first = r.next().expect("a row").expect("blank h and v accepted");
    assert!(first.h_m.is_nan() && first.v_enu_mps[0].is_nan() && first.v_enu_mps[1].is_nan());
    let e = r.next().expect("an error").expect_err("1e300 refused");
    assert_eq!((e.line(), e.column()), (Some(3), Some("lat_deg")), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("gnss.csv:3") && msg.contains("lat_deg") && msg.contains("1e300"), "{msg}");
    assert!(r.next().is_none(), "nothing after the error");
    for (row, col) in [("1,0,180.5,0,0,0", "lon_deg"), ("1,0,0,25000,0,0", "h_m"), ("1,0,0,0,1,", "vn_mps")] {
        let text = format!("t_s,lat_deg,lon_deg,h_m,ve_mps,vn_mps\n{row}\n");
        let e = GnssReader::from_reader("g.csv", text.as_bytes()).expect("header").next().expect("row");
        assert_eq!(e.expect_err(row).column(), Some(col), "{row}");
    }
    let e = GnssReader::from_reader("g.csv", "t_s,lat_deg,lon_deg,ve_mps,vn_mps\n".as_bytes())
        .expect_err("h_m must be in the header");
    assert_eq!(e.column(), Some("h_m"));
}
