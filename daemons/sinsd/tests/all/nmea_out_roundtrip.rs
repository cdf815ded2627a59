//! Round trip: what `sinsd-nmea-out` writes (its `Scheduler` and `compose`, the
//! code the daemon runs) read back by `sinsctl import-nmea` (the project's NMEA
//! importer) gives the solution it was written from, to the precision of the
//! written decimals. A logger on the INS's output line, re-imported as a GNSS-like
//! reference (e.g. to compare two installations), depends on this.
//!
//! The solution: a ship at 59.9° N 10.5° E, 25 m, going 3 m/s east and 4 m/s
//! north (5 m/s, course 36.87°), published at 10 Hz for 60 s, crossing UTC
//! midnight (23:59:30 → 00:00:30) with aiding `Observation` (GGA quality 1, VTG
//! mode A: a reference fix for the importer). GGA and VTG at 1 Hz, HDT at 1 Hz.
//!
//! Expected values, each from the written decimals (nmea0183 `Decimals`
//! defaults, docs/nmea.md "Output"), not from a run:
//! * one gnss.csv row per second: 61 rows (t = 0 … 60 s of the run);
//! * `t_s` = the solution's UTC: seconds of day, plus 86 400 s after the midnight
//!   without a date (the importer counts the rollover, docs/nmea.md "Time");
//!   GGA time has 2 decimals → within 0.005 s;
//! * latitude and longitude: minutes to 5 decimals → within 1e-5′/60 = 1.7e-7°;
//! * height: altitude to 2 decimals (geoid separation 0) → within 0.005 m;
//! * velocity from VTG: speed 2 decimals in knots (0.005 kn = 2.6 mm/s) and
//!   course 2 decimals (0.005° of 5 m/s = 0.44 mm/s) → each component within
//!   3.1 mm/s.

use std::fmt::Write as _;

use nmea0183::import::ImportOptions;
use nmea0183::{Talker, UtcTime};
use shared_types::messages::{AidingMode, Header, NavMode, NavState};
use sinsd::nmea_out::compose::Kind;
use sinsd::nmea_out::{Plan, Scheduler};

const RATE_HZ: i64 = 10;
const RUN_S: i64 = 60;
/// UTC of the first solution: 23:59:30.
const UTC0_S: f64 = 86_400.0 - 30.0;
const V_E: f64 = 3.0;
const V_N: f64 = 4.0;

fn solution(k: i64) -> (NavState, f64) {
    let t = k as f64 / RATE_HZ as f64;
    let r = shared_types::earth::radii(59.9_f64.to_radians());
    let lat = 59.9_f64.to_radians() + V_N * t / (r.meridian + 25.0);
    let lon = 10.5_f64.to_radians() + V_E * t / ((r.prime_vertical + 25.0) * lat.cos());
    let mut n = NavState {
        header: Header {
            sensor_time_ns: k * 1_000_000_000 / RATE_HZ,
            flags: NavState::VALID_MASK,
            ..Header::default()
        },
        lat,
        lon,
        h: 25.0,
        v_n: [V_E, V_N, 0.0],
        heading: 40.0_f64.to_radians(),
        sigma_heading: 0.05_f64.to_radians(),
        ..NavState::default()
    };
    n.mode = NavMode::Navigating.as_raw();
    n.aiding = AidingMode::Observation.as_raw();
    (n, t)
}

#[test]
fn what_nmea_out_writes_imports_back_to_the_solution() -> anyhow::Result<()> {
    let second = 1_000_000_000_i64;
    let plan = Plan {
        talker: Talker::new("IN").expect("a valid talker"),
        schedule: vec![(Kind::Gga, second), (Kind::Vtg, second), (Kind::Hdt, second)],
    };
    let mut scheduler = Scheduler::new(plan);
    let mut text = String::new();
    let mut expected = Vec::new();
    for k in 0..=RUN_S * RATE_HZ {
        let (n, t) = solution(k);
        let utc_s = (UTC0_S + t).rem_euclid(86_400.0);
        let utc = UtcTime::from_ns_of_day((utc_s * 1e9).round() as u64);
        let mut out = Vec::new();
        scheduler.due(&n, Some(utc), &mut out);
        if !out.is_empty() {
            expected.push((UTC0_S + t, n));
        }
        for s in out {
            writeln!(text, "{}", s.trim_end())?;
        }
    }
    assert_eq!(expected.len(), 61, "one GGA a second for 60 s, both ends");

    let dir = tempfile::tempdir()?;
    let log = dir.path().join("ins-output.nmea");
    std::fs::write(&log, &text)?;
    let summary = sinsctl_commands::import_nmea::import_nmea(&log, dir.path(), &ImportOptions::default())?;
    let table = summary.table();

    let csv = std::fs::read_to_string(dir.path().join("gnss.csv"))?;
    let mut lines = csv.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let col = |name: &str| {
        header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no {name}: {header:?}"))
    };
    let (ct, clat, clon, ch, cve, cvn) =
        (col("t_s"), col("lat_deg"), col("lon_deg"), col("h_m"), col("ve_mps"), col("vn_mps"));
    let rows: Vec<Vec<f64>> =
        lines.map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap_or(f64::NAN)).collect()).collect();
    assert_eq!(rows.len(), expected.len(), "one gnss.csv row per GGA epoch\n{table}");
    for (row, (utc, n)) in rows.iter().zip(&expected) {
        let at = format!("at UTC {utc} s");
        assert!((row[ct] - utc).abs() < 0.005, "{at}: t_s {}", row[ct]);
        assert!((row[clat] - n.lat.to_degrees()).abs() < 1.7e-7, "{at}: lat {}", row[clat]);
        assert!((row[clon] - n.lon.to_degrees()).abs() < 1.7e-7, "{at}: lon {}", row[clon]);
        assert!((row[ch] - n.h).abs() < 0.005, "{at}: h {}", row[ch]);
        assert!((row[cve] - V_E).abs() < 3.1e-3, "{at}: ve {}", row[cve]);
        assert!((row[cvn] - V_N).abs() < 3.1e-3, "{at}: vn {}", row[cvn]);
    }
    Ok(())
}
