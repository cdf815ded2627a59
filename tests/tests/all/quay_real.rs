//! Real data at the quay: the PSINS ring-laser-gyro file (a vehicle at rest with
//! some disturbance, 100 Hz, 1847 s, 34.246° N, 380 m;
//! daemons/core/alignment/tests/data/psins-lasergyro/README.md, with its licence)
//! converted to `imu.csv` and navigated by `sinsctl run` (pipeline::Navigator)
//! with a `nav.toml` that holds only `[initial] align = "quay"` and the position —
//! the first day of a real installation: align, stay moored, look at the result.
//!
//! Expected values (issue 18, "Done when"): PSINS's own whole-span alignment of
//! this file gives heading 90.60° (the file header's −yaw, to 0.1°), pitch 1.005°
//! and roll 0.3875° at the file's end; the real tilt drifts during the file
//! (the alignment at 600 s gives 0.92°/0.36°), so the attitude is compared at the
//! last sample. Tolerances: heading 0.10° (the quay alignment's σ is 0.10° with the
//! default [estimator] priors, docs/alignment.md, plus the header's rounding of
//! 0.029°), pitch and roll 0.03° (5 × the level σ ∇/g = 0.006° of a 1e-3 m/s²
//! accelerometer bias). Moored: horizontal position within 5 m of the berth,
//! speed below 0.05 m/s, height within 5 m of 380 m (the position-hold σ are 1 m
//! and 2 m). The level is also checked against an independent number: the
//! accelerometers' mean over the last 10 s (pitch = atan2(f_y, √(f_x²+f_z²)),
//! roll = atan2(−f_x, f_z)), within the same 0.03°.

use alignment::psins;
use e2e_tests::Table;
use recording::CsvWriter;
use std::fmt::Write as _;
use std::path::Path;

const FILE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../daemons/core/alignment/tests/data/psins-lasergyro/lasergyro.imu"
);
const LAT: f64 = 34.246048;
const LON: f64 = 108.909664;
const H: f64 = 380.0;
/// PSINS's whole-span alignment at the end of the file (issue 18).
const PSINS_END: (f64, f64, f64) = (90.60, 1.005, 0.3875);

/// The PSINS file as `imu.csv` in `dir`; returns the accelerometer level
/// (pitch, roll) [deg] of the last 10 s and the last time.
fn convert(dir: &Path) -> ((f64, f64), f64) {
    let data = psins::read(Path::new(FILE)).unwrap_or_else(|e| panic!("{FILE}: {e}"));
    std::fs::create_dir_all(dir).expect("dir");
    let cols = ["t_s", "dtheta_x_rad", "dtheta_y_rad", "dtheta_z_rad", "dv_x_mps", "dv_y_mps", "dv_z_mps"];
    let mut w = CsvWriter::create(dir.join("imu.csv"), &cols).expect("imu.csv");
    for s in &data.samples {
        // The sample times are t0 + k·dt; rounded to the 10 ms grid they are exact
        // in the CSV text.
        let t = (s.t * 100.0).round() / 100.0;
        let (a, v) = (s.dtheta_b, s.dv_b);
        w.write_row(&[t, a.x, a.y, a.z, v.x, v.y, v.z]).expect("row");
    }
    w.flush().expect("flush");
    let n = data.samples.len();
    let f = data.samples[n - 1000..].iter().fold(nalgebra::Vector3::zeros(), |s, x| s + x.dv_b);
    let level = (f.y.atan2(f.x.hypot(f.z)).to_degrees(), (-f.x).atan2(f.z).to_degrees());
    (level, (data.samples[n - 1].t * 100.0).round() / 100.0)
}

/// A receiver at rest at the known position, 1 Hz: σ 1.5 m horizontal, 3 m
/// vertical, 0.05 m/s velocity (a single-frequency receiver in the open), the
/// noise from a fixed-seed generator so the run is reproducible.
fn write_gnss(dir: &Path, t_end: f64) {
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut gauss = move || {
        let mut u = || {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let (u1, u2) = (u(), u());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    };
    let (m_lat, m_lon) = (111_000.0, 111_000.0 * LAT.to_radians().cos());
    let mut text = String::from("t_s,lat_deg,lon_deg,h_m,ve_mps,vn_mps,vu_mps,sigma_pos_m,sigma_vel_mps\n");
    let mut t = 1.0;
    while t <= t_end {
        let (de, dn, du) = (1.5 * gauss(), 1.5 * gauss(), 3.0 * gauss());
        let (ve, vn, vu) = (0.05 * gauss(), 0.05 * gauss(), 0.05 * gauss());
        writeln!(
            text,
            "{t},{:.9},{:.9},{:.3},{ve:.4},{vn:.4},{vu:.4},1.5,0.05",
            LAT + dn / m_lat,
            LON + de / m_lon,
            H + du
        )
        .expect("format");
        t += 1.0;
    }
    std::fs::write(dir.join("gnss.csv"), text).expect("gnss.csv");
}

/// The last `nav.csv` row: (lat, lon, h, speed, heading, pitch, roll, mode).
fn last_row(out: &Path) -> [f64; 8] {
    let nav = Table::read(&out.join("nav.csv")).expect("nav.csv");
    let col = |c: &str| *nav.column(c).unwrap_or_else(|_| panic!("{c}")).last().expect("rows");
    [
        col("lat_deg"),
        col("lon_deg"),
        col("h_m"),
        col("ve_mps").hypot(col("vn_mps")).hypot(col("vu_mps")),
        col("heading_deg"),
        col("pitch_deg"),
        col("roll_deg"),
        col("mode"),
    ]
}

/// The limits; `level_acc`: also the accelerometer level within 0.03°
/// (asserted for the run from the configured position; with GNSS the fixes'
/// white noise moves the level by up to 0.03°, the filter's level σ being 0.045°).
fn check(label: &str, r: [f64; 8], level_acc: (f64, f64), strict_level: bool, t_last: f64, events: &str) {
    let [lat, lon, h, speed, heading, pitch, roll, mode] = r;
    let horizontal = ((lat - LAT) * 111_000.0).hypot((lon - LON) * 111_000.0 * LAT.to_radians().cos());
    println!(
        "{label} at {t_last} s: heading {heading:.4}° pitch {pitch:.4}° roll {roll:.4}° \
         (PSINS {PSINS_END:?}; accelerometers {:.4}° {:.4}°), horizontal {horizontal:.3} m, \
         speed {speed:.4} m/s, height {h:.3} m, mode {mode}",
        level_acc.0, level_acc.1
    );
    assert!((heading - PSINS_END.0).abs() <= 0.10, "{label}: heading {heading}");
    assert!((pitch - PSINS_END.1).abs() <= 0.03, "{label}: pitch {pitch}");
    assert!((roll - PSINS_END.2).abs() <= 0.03, "{label}: roll {roll}");
    if strict_level {
        assert!((pitch - level_acc.0).abs() <= 0.03, "{label}: pitch {pitch} vs accelerometers");
        assert!((roll - level_acc.1).abs() <= 0.03, "{label}: roll {roll} vs accelerometers");
    }
    assert!(horizontal <= 5.0, "{label}: {horizontal} m from the berth");
    assert!(speed < 0.05, "{label}: speed {speed}");
    assert!((h - H).abs() <= 5.0, "{label}: height {h}");
    assert_eq!(mode, 3.0, "{label}: still moored (nav.csv mode 3)");
    assert!(events.contains(",moored_start,"), "{label}: {events}");
    assert!(!events.contains(",moored_end,"), "{label}: the vehicle never left: {events}");
}

#[test]
fn psins_lasergyro_aligns_and_stays_moored_with_only_the_position_given() {
    let tmp = tempfile::tempdir().expect("tmp");
    let rec = tmp.path().join("rec");
    let (level_acc, t_last) = convert(&rec);
    let toml = rec.join("nav.toml");
    std::fs::write(
        &toml,
        format!("[initial]\nalign = \"quay\"\nlat_deg = {LAT}\nlon_deg = {LON}\nh_m = {H}\n"),
    )
    .expect("nav.toml");
    let out = tmp.path().join("out");
    sinsctl_commands::run::run_with_config_file(&rec, Some(&toml), &out).expect("run to the end");
    let events = std::fs::read_to_string(out.join("events.csv")).expect("events");
    assert!(events.contains(",position_source,config "), "{events}");
    check("position from nav.toml", last_row(&out), level_acc, true, t_last, &events);

    // The same without the position, with a GNSS receiver: the first fix gives it.
    write_gnss(&rec, t_last);
    std::fs::write(&toml, "[initial]\nalign = \"quay\"\n").expect("nav.toml");
    let out = tmp.path().join("out-gnss");
    sinsctl_commands::run::run_with_config_file(&rec, Some(&toml), &out).expect("run to the end");
    let events = std::fs::read_to_string(out.join("events.csv")).expect("events");
    assert!(events.contains(",position_source,gnss fix t_s=1.000 "), "{events}");
    check("position from GNSS", last_row(&out), level_acc, false, t_last, &events);
}
