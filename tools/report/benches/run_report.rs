//! Cost of a report over a 24 h run at 1 Hz (86 400 nav and estimate rows),
//! with and without the PNG plots.

#![allow(missing_docs, clippy::unwrap_used)] // bench harness

use std::fmt::Write as _;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use report::{ReportOptions, run_report};

const SENSORS: &str = "gyro_drift_x_dph,gyro_drift_y_dph,gyro_drift_z_dph,accel_bias_x_mps2,accel_bias_y_mps2,accel_bias_z_mps2,current_e_mps,current_n_mps";
const ROWS: u32 = 86_400;

fn write_dirs(run: &Path, truth: &Path) {
    let nav_header = "t_s,lat_deg,lon_deg,h_m,ve_mps,vn_mps,vu_mps,heading_deg,pitch_deg,roll_deg";
    let (mut nav, mut tru) = (format!("{nav_header},mode,turn\n"), format!("{nav_header}\n"));
    let mut est = format!("t_s,{SENSORS}");
    for c in SENSORS.split(',') {
        write!(est, ",{c}_sigma").unwrap();
    }
    est.push('\n');
    let mut ts = format!("t_s,{SENSORS}\n");
    for i in 0..ROWS {
        let t = f64::from(i);
        let hdg = (30.0 + 0.001 * t).rem_euclid(360.0);
        let lat = 59.9 + 1e-5 * t / 3600.0;
        let e = (t / 3000.0).sin();
        writeln!(tru, "{t},{lat},30.3,0,5,8.66,0,{hdg},{},{}", (t / 12.0).sin(), 6.0 * (t / 6.0).sin())
            .unwrap();
        writeln!(
            nav,
            "{t},{},30.3,0,{},8.66,0,{},{},{},{},{}",
            lat + 1e-6 * e,
            5.0 + 0.01 * e,
            (hdg + 0.05 * e).rem_euclid(360.0),
            (t / 12.0).sin() + 0.01 * e,
            6.0 * (t / 6.0).sin(),
            u8::from(t >= 1080.0) + 1,
            u8::from((7200.0..7800.0).contains(&t))
        )
        .unwrap();
        writeln!(ts, "{t},0.02,0.01,-0.03,-0.001,0.01,0.001,0.2,0.1").unwrap();
        let s = 0.003 / (1.0 + t / 3600.0);
        writeln!(est, "{t},0.021,0.011,-0.03,-0.0011,0.0101,0.001,0.21,0.1,{s},{s},{s},{s},{s},{s},{s},{s}")
            .unwrap();
    }
    std::fs::write(run.join("nav.csv"), nav).unwrap();
    std::fs::write(run.join("estimates.csv"), est).unwrap();
    std::fs::write(truth.join("truth.csv"), tru).unwrap();
    std::fs::write(truth.join("truth_sensors.csv"), ts).unwrap();
}

fn bench(c: &mut Criterion) {
    let run = tempfile::tempdir().unwrap();
    let truth = tempfile::tempdir().unwrap();
    write_dirs(run.path(), truth.path());
    let mut g = c.benchmark_group("run_report_24h_1hz");
    g.sample_size(10);
    let no_plots = ReportOptions { plots: false, ..ReportOptions::default() };
    g.bench_function("tables_only", |b| b.iter(|| run_report(run.path(), truth.path(), &no_plots).unwrap()));
    let plots = ReportOptions::default();
    g.bench_function("with_plots", |b| b.iter(|| run_report(run.path(), truth.path(), &plots).unwrap()));
    g.finish();
    if let Ok(keep) = std::env::var("REPORT_KEEP_PNG") {
        // For looking at a long run's plots by eye.
        for p in run_report(run.path(), truth.path(), &plots).unwrap().plots {
            std::fs::copy(run.path().join("report").join(&p), Path::new(&keep).join(format!("long_{p}")))
                .unwrap();
        }
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
