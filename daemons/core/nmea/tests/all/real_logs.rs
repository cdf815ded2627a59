//! Regression suite on real receiver logs (gpsd's regression logs and Signal K
//! samples, `tests/data/nmea-real/`, licenses there), in gpsd's spirit: each log's
//! GNSS rows, log rows and counters are compared with an expected-output file
//! that was generated once (`NMEA_REGRESSION_BLESS=1`) and checked against
//! pynmea2 (tests/data/nmea-real/README.md says how). Any change fails.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use nmea0183::import::{ImportOptions, Importer, Measurement, lines};

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/nmea-real")
}

fn opt(v: Option<f64>, decimals: usize) -> String {
    v.filter(|x| x.is_finite()).map_or(String::new(), |x| format!("{x:.decimals$}"))
}

/// The regression output of one log: `G,` rows (every reference fix: t_s, lat,
/// lon, h, v_E, v_N, σ_v, quality), `L,` rows (t_s, v_long, v_trans), counters.
fn output(path: &Path) -> String {
    let bytes = std::fs::read(path).expect("log readable");
    let mut imp = Importer::new(ImportOptions::default());
    let mut out = String::from("# kind,t_s,lat_deg,lon_deg,h_m,ve_mps,vn_mps,sigma_vel_mps,quality\n");
    let (mut fixes, mut not_fix, mut logs) = (0_u64, 0_u64, 0_u64);
    let mut malformed_first: std::collections::BTreeMap<&'static str, (u64, usize)> = Default::default();
    let mut unsupported: std::collections::BTreeMap<String, u64> = Default::default();
    let mut on = |m: Measurement, out: &mut String| match m {
        Measurement::Gnss(t, e) if e.is_fix() => {
            fixes += 1;
            let v = e.velocity();
            let _ = writeln!(
                out,
                "G,{t:.3},{},{},{},{},{},{},{:?}",
                opt(e.lat_deg, 9),
                opt(e.lon_deg, 9),
                opt(e.height_m(), 3),
                opt(v.map(|v| v.v_enu_mps[0]), 4),
                opt(v.map(|v| v.v_enu_mps[1]), 4),
                opt(v.and_then(|v| v.sigma_mps), 4),
                e.fix_quality()
            );
        }
        Measurement::Gnss(..) => not_fix += 1,
        Measurement::Log(t, w) => {
            logs += 1;
            let _ = writeln!(out, "L,{t:.3},{:.4},{}", w.v_long_mps, opt(w.v_trans_mps, 4));
        }
    };
    for (i, line) in lines(&bytes).enumerate() {
        let mut ms = Vec::new();
        for e in imp.line(line, |m| ms.push(m)) {
            match e {
                nmea0183::Error::Unsupported(name) => *unsupported.entry(name).or_default() += 1,
                e => malformed_first.entry(e.kind().name()).or_insert((0, i + 1)).0 += 1,
            }
        }
        ms.into_iter().for_each(|m| on(m, &mut out));
    }
    let mut ms = Vec::new();
    imp.finish(|m| ms.push(m));
    ms.into_iter().for_each(|m| on(m, &mut out));
    let dc = imp.decoder_counters();
    let (tc, ic) = (imp.time_counters(), imp.counters);
    let _ = writeln!(out, "# fixes = {fixes}\n# epochs not a fix = {not_fix}\n# log rows = {logs}");
    let _ = writeln!(out, "# sentences = {}, long = {}", dc.sentences, dc.long_sentences);
    let _ = writeln!(
        out,
        "# utc: repeated = {}, backwards = {}, no_utc = {}; comment lines = {}",
        tc.repeated, tc.backwards, tc.no_utc, ic.comment_lines
    );
    for (k, (n, first)) in malformed_first {
        let _ = writeln!(out, "# malformed {k} = {n} (first line {first})");
    }
    for (k, n) in unsupported {
        let _ = writeln!(out, "# unsupported {k} = {n}");
    }
    out
}

#[test]
fn real_logs_give_their_expected_output() {
    let bless = std::env::var_os("NMEA_REGRESSION_BLESS").is_some();
    let mut logs: Vec<PathBuf> = ["gpsd", "signalk"]
        .iter()
        .flat_map(|d| std::fs::read_dir(data().join(d)).expect("data dir"))
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "log"))
        .collect();
    logs.sort();
    assert_eq!(logs.len(), 20, "the logs of tests/data/nmea-real/README.md");
    let mut failed = Vec::new();
    for log in &logs {
        let name = log.file_name().and_then(|n| n.to_str()).expect("name");
        let expected_path = data().join("expected").join(format!("{name}.out"));
        let got = output(log);
        if bless {
            std::fs::write(&expected_path, &got).expect("write expected");
            continue;
        }
        let expected = std::fs::read_to_string(&expected_path).expect("expected file");
        if got != expected {
            let diff = got.lines().zip(expected.lines()).position(|(a, b)| a != b);
            failed.push(format!("{name}: first difference at line {:?}", diff.map(|d| d + 1)));
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

#[test]
fn plaka_gives_gnss_rows_from_gll_and_log_rows_from_vhw() {
    // plaka.log (Signal K, a yacht's bus): GLL + VTG position, VHW water speed.
    // Its first 3000 lines hold 187 GLL and 188 VHW (grep -c).
    let out = output(&data().join("signalk/plaka-head.log"));
    let g = out.lines().filter(|l| l.starts_with("G,")).count();
    let l = out.lines().filter(|l| l.starts_with("L,")).count();
    assert!(g >= 180, "{g} GNSS rows from 187 GLL");
    assert!(l >= 180, "{l} log rows from 188 VHW");
    // GLL gives no height: every row's h_m is blank (field 5 of the row).
    assert!(out.lines().filter(|l| l.starts_with("G,")).all(|l| l.split(',').nth(4) == Some("")));
}

#[test]
fn a_bom_does_not_change_the_time_base() {
    // Issue 20 item 5: a UTF-8 BOM before a time-prefixed first line.
    let text = "1766145600.125 $GPHDT,1.0,T*34\n";
    for bom in [&b""[..], nmea0183::import::UTF8_BOM] {
        let mut imp = Importer::new(ImportOptions::default());
        let mut file = bom.to_vec();
        file.extend_from_slice(text.as_bytes());
        for l in lines(&file) {
            imp.line(l, |_| {});
        }
        assert_eq!(imp.time_base(), Some(nmea0183::import::TimeBase::Receipt), "bom {bom:?}");
        // And the same when the caller passes the raw first line with its BOM.
        let mut imp = Importer::new(ImportOptions::default());
        imp.line(&file[..file.len() - 1], |_| {});
        assert_eq!(imp.time_base(), Some(nmea0183::import::TimeBase::Receipt), "raw bom {bom:?}");
    }
}
