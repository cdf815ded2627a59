//! `sinsctl import-nmea` end to end: a simulated voyage's gnss.csv and log.csv are
//! written as an NMEA 0183 log with receipt-time prefixes (GGA, RMC, GST, VBW, with
//! noise lines, a bad checksum, an unsupported sentence, a dead-reckoning epoch and a
//! VBW with status V mixed in), imported back, and navigated by `sinsctl run`. The
//! rows must come back to within the quantisation of the written decimals, and the
//! navigation must match the run on the original CSV.
//!
//! Recording: the paper's case shortened to 20 min (turn at 10 min; GNSS until
//! 18 min, then the log only), as tests/tests/all/cli.rs.

use std::fmt::Write as _;
use std::path::Path;

use e2e_tests::{Table, nmea_writer};
use nmea0183::frame::checksum;
use nmea0183::import::{ImportOptions, TimeBase};
use nmea0183::sentence::{Gga, GgaQuality, Mode, Rmc, SpeedPair, Vbw};
use nmea0183::{KNOT_MPS, Sentence};
use recording::{GnssReader, GnssRow, LogReader, LogRow};
use sim::{Scenario, Turn};
use sinsctl_commands::import_nmea::import_nmea;
use sinsctl_commands::run::run_with_config_file;
use sinsctl_commands::simulate::simulate;

fn rows<R: Iterator<Item = Result<T, E>>, T, E: std::fmt::Debug>(r: R) -> Vec<T> {
    r.map(|x| x.expect("row")).collect()
}

/// `line` with the receipt-time prefix `prefix_s`.
fn prefixed(out: &mut String, prefix_s: f64, line: &str) {
    write!(out, "{prefix_s:.3} {line}").expect("string");
}

/// The NMEA log of the recording's GNSS and log rows (receipt time = t_s): the
/// sentences of `e2e_tests::nmea_writer`, with noise and faults mixed in.
fn nmea_log(gnss: &[GnssRow], log: &[LogRow]) -> String {
    let mut out = String::new();
    let (mut gi, mut li) = (0, 0);
    while gi < gnss.len() || li < log.len() {
        let take_gnss = li >= log.len() || (gi < gnss.len() && gnss[gi].t_s <= log[li].t_s);
        if take_gnss {
            let g = &gnss[gi];
            gi += 1;
            let [gga, rmc, gst] = nmea_writer::gnss_lines(g);
            prefixed(&mut out, g.t_s, &gga);
            // Noise the import must count and drop.
            out.push_str(&format!("{:.3} \x01\x02garbage\r\n", g.t_s));
            prefixed(&mut out, g.t_s, &rmc);
            prefixed(&mut out, g.t_s, &gst);
            if gi == 100 {
                // A corrupted copy of the GGA, a GSV (not read), and half a second
                // later a dead-reckoning epoch: none may become a row.
                let mut bad = gga.clone();
                let star = bad.rfind('*').expect("star");
                bad.replace_range(
                    star + 1..star + 3,
                    if &bad[star + 1..star + 3] == "00" { "01" } else { "00" },
                );
                prefixed(&mut out, g.t_s, &bad);
                let gsv = "GPGSV,1,1,01,01,40,083,46";
                out.push_str(&format!("{:.3} ${gsv}*{:02X}\r\n", g.t_s, checksum(gsv.as_bytes())));
                let t = g.t_s + 0.5;
                let dr = Gga {
                    time: nmea_writer::utc(t),
                    lat_deg: Some(g.lat_deg),
                    lon_deg: Some(g.lon_deg),
                    quality: Some(GgaQuality::Estimated),
                    altitude_m: Some(g.h_m - nmea_writer::GEOID_SEPARATION_M),
                    geoid_separation_m: Some(nmea_writer::GEOID_SEPARATION_M),
                    ..Gga::default()
                };
                prefixed(&mut out, t, &nmea_writer::line(&Sentence::Gga(dr), "GP"));
                let rmc_dr = Rmc {
                    time: nmea_writer::utc(t),
                    valid: Some(true),
                    lat_deg: Some(g.lat_deg),
                    lon_deg: Some(g.lon_deg),
                    sog_kn: Some(1.0),
                    cog_deg: Some(0.0),
                    date: nmea_writer::date(),
                    mode: Some(Mode::Estimated),
                    ..Rmc::default()
                };
                prefixed(&mut out, t, &nmea_writer::line(&Sentence::Rmc(rmc_dr), "GP"));
                let vbw_invalid = Vbw {
                    water: SpeedPair { longitudinal_kn: Some(9.9), transverse_kn: None, valid: Some(false) },
                    ..Vbw::default()
                };
                prefixed(&mut out, t, &nmea_writer::line(&Sentence::Vbw(vbw_invalid), "VD"));
            }
        } else {
            let l = &log[li];
            li += 1;
            prefixed(&mut out, l.t_s, &nmea_writer::log_line(l));
        }
    }
    out
}

fn last_row(path: &Path) -> Vec<f64> {
    Table::read(path).expect("nav.csv").rows.pop().expect("a row")
}

#[test]
fn import_nmea_round_trips_a_voyage_and_navigates_like_the_csv() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let rec = tmp.path().join("rec");
    let sc = Scenario {
        duration_s: 1200.0,
        turns: vec![Turn { start_s: 600.0, ..Turn::default() }],
        ..Scenario::default()
    };
    // The default 0.5 m / 8 s heave (v_U up to 0.4 m/s): NMEA has no vertical
    // velocity, the import leaves `vu_mps` blank, and the filter's GNSS velocity
    // update is horizontal only (docs/nmea.md "Vertical velocity"). With v_U = 0
    // taken as a measurement the integrity monitor distrusted these fixes at 16 s.
    assert!(sc.motion.heave.amplitude_m > 0.4, "the test needs a heaving ship");
    simulate(&sc, &rec).expect("simulate");
    let gnss: Vec<GnssRow> = rows(GnssReader::open(rec.join("gnss.csv")).expect("gnss.csv"));
    let log: Vec<LogRow> = rows(LogReader::open(rec.join("log.csv")).expect("log.csv"));
    let nmea = tmp.path().join("voyage.nmea");
    std::fs::write(&nmea, nmea_log(&gnss, &log)).expect("write nmea");

    let imported = tmp.path().join("imported");
    let s = import_nmea(&nmea, &imported, &ImportOptions::default()).expect("import");
    assert_eq!(s.time_base, Some(TimeBase::Receipt), "prefixes present: receipt time");
    assert_eq!((s.gnss_rows, s.log_rows), (Some(gnss.len() as u64), Some(log.len() as u64)), "{s:?}");
    assert_eq!(s.gnss_skipped, 1, "the dead-reckoning epoch");
    // One noise line per GNSS row (no `$`), one bad checksum.
    assert_eq!(s.malformed, gnss.len() as u64 + 1, "{s:?}");
    assert_eq!(s.unsupported, 1);
    assert!(s.details.contains(&("log.status_invalid".to_string(), 1)), "{:?}", s.details);
    // Refuses to overwrite.
    assert!(import_nmea(&nmea, &imported, &ImportOptions::default()).is_err());

    // Rows back within the written decimals (sentence/mod.rs `Decimals::default`):
    // 1e-5' of arc = 1.9 cm → 0.5e-5/60 deg; height 0.005 m; speed 0.005 kn =
    // 2.6 mm/s plus course 0.005° × speed; σ 0.0005 m. v_U is "not given" (NaN:
    // NMEA has none), whatever the simulated heave velocity was.
    let back: Vec<GnssRow> = rows(GnssReader::open(imported.join("gnss.csv")).expect("gnss.csv"));
    for (a, b) in gnss.iter().zip(&back) {
        assert!((a.t_s - b.t_s).abs() < 1e-9, "{} vs {}", a.t_s, b.t_s);
        assert!(
            (a.lat_deg - b.lat_deg).abs() <= 0.5e-5 / 60.0 + 1e-12
                && (a.lon_deg - b.lon_deg).abs() <= 0.5e-5 / 60.0 + 1e-12
        );
        assert!((a.h_m - b.h_m).abs() <= 0.01 + 1e-9, "{} vs {}", a.h_m, b.h_m);
        let speed = a.v_enu_mps[0].hypot(a.v_enu_mps[1]);
        let tol = 0.005 * KNOT_MPS + speed * 0.005_f64.to_radians() + 1e-9;
        for k in 0..2 {
            assert!(
                (a.v_enu_mps[k] - b.v_enu_mps[k]).abs() <= tol,
                "t {} axis {k}: {:?} vs {:?}",
                a.t_s,
                a.v_enu_mps,
                b.v_enu_mps
            );
        }
        assert!(b.v_enu_mps[2].is_nan(), "v_U {}", b.v_enu_mps[2]);
        match (a.sigma_pos_m, b.sigma_pos_m) {
            (Some(x), Some(y)) => assert!((x - y).abs() <= 0.0005 + 1e-12, "σ {x} vs {y}"),
            (x, y) => assert_eq!(x, y, "σ absent in both"),
        }
    }
    let back_log: Vec<LogRow> = rows(LogReader::open(imported.join("log.csv")).expect("log.csv"));
    for (a, b) in log.iter().zip(&back_log) {
        assert!(
            (a.t_s - b.t_s).abs() < 1e-9 && (a.v_long_mps - b.v_long_mps).abs() <= 0.005 * KNOT_MPS + 1e-9
        );
        assert_eq!(a.v_trans_mps.is_some(), b.v_trans_mps.is_some());
    }

    // Navigate both: the IMU and nav.toml of the recording, GNSS and log from NMEA.
    for f in ["imu.csv", "nav.toml"] {
        std::fs::copy(rec.join(f), imported.join(f)).expect("copy");
    }
    run_with_config_file(&rec, None, &tmp.path().join("out_csv")).expect("run csv");
    run_with_config_file(&imported, None, &tmp.path().join("out_nmea")).expect("run nmea");
    // No integrity event on the NMEA run: the horizontal-only update keeps the
    // heaving fixes consistent (with v_U = 0 they were distrusted at 16 s).
    let events = std::fs::read_to_string(tmp.path().join("out_nmea/events.csv")).expect("events.csv");
    let gnss_events: Vec<&str> =
        events.lines().filter(|l| l.split(',').nth(1).is_some_and(|k| k.starts_with("gnss_"))).collect();
    assert!(gnss_events.is_empty(), "GNSS integrity events on the NMEA run: {gnss_events:?}");
    let (a, b) =
        (last_row(&tmp.path().join("out_csv/nav.csv")), last_row(&tmp.path().join("out_nmea/nav.csv")));
    let d_heading = (a[7] - b[7] + 540.0).rem_euclid(360.0) - 180.0;
    let d_north_m = (a[1] - b[1]).to_radians() * 6.371e6;
    let d_east_m = (a[2] - b[2]).to_radians() * 6.371e6 * a[1].to_radians().cos();
    eprintln!("final heading diff {d_heading:e} deg, position diff {d_north_m:.3} m N {d_east_m:.3} m E");
    // Measured (docs/nmea.md "Vertical velocity"): 6.8e-5° and 1.2 cm, from the
    // rounding of the sentences (1.9 cm, 2.6 mm/s) and the missing v_U. The bounds
    // are 15× and 20× that, and reject the 0.017° / 21 m that taking v_U = 0 as
    // measured gives (docs/decisions.md, "NMEA 0183").
    assert!(d_heading.abs() < 1e-3, "heading {} vs {}", a[7], b[7]);
    assert!(d_north_m.hypot(d_east_m) < 0.25, "position {d_north_m} m N, {d_east_m} m E");
}
