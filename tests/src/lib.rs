//! End-to-end tests of sinsd live in `tests/*.rs` (one file per topic); this
//! library holds what they share:
//!
//! * [`simulate_in_memory`]: a scenario into a [`VecSink`];
//! * [`run_config`]: the `nav.toml` that `sinsctl simulate` would write (true
//!   initial state, the scenario's mounting) plus extra TOML, parsed;
//! * [`run_in_memory`]: the navigator over the in-memory rows (`pipeline::merge_rows`);
//! * [`nav_errors`] / [`ErrorMaxima`]: errors of the outputs against the truth,
//!   with the report crate's pure functions (`report::nav_error`), so the tests
//!   and `sinsctl report` measure errors the same way;
//! * [`sensor_truth_at`]: the true sensor errors at a time.

pub mod nmea_writer;
pub mod voyage;
pub mod voyage_daemons;

use anyhow::Context;
use pipeline::config::RunConfig;
use pipeline::{MemorySink, NavOutput, Navigator, merge_rows};
use recording::{NavRow, SensorTruthRow};
use report::interp::bracket;
use report::nav_error::{NavError, interpolate_state, nav_error};
use sim::{Scenario, VecSink};
use sinsctl_commands::simulate::nav_toml_text;

/// Which measurement streams the navigator is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Streams {
    /// Hand the GNSS rows to the navigator.
    pub gnss: bool,
    /// Hand the log rows to the navigator.
    pub log: bool,
}

impl Streams {
    /// No measurements at all: a free-inertial run.
    pub const NONE: Self = Self { gnss: false, log: false };
    /// GNSS and log: the streams of a full recording.
    pub const ALL: Self = Self { gnss: true, log: true };
}

/// Simulate `scenario` into memory.
///
/// # Errors
/// The simulator's (an invalid scenario).
pub fn simulate_in_memory(scenario: &Scenario) -> anyhow::Result<VecSink> {
    let mut sink = VecSink::default();
    sim::simulate(scenario, &mut sink).context("simulation")?;
    Ok(sink)
}

/// The `nav.toml` text of `sinsctl simulate` for this recording (true state at
/// the first truth row, the scenario's mounting), followed by `extra` (further
/// tables, e.g. `"[output]\nnav_rate_hz = 10\n"`).
///
/// # Errors
/// No truth rows.
pub fn nav_toml(rec: &VecSink, scenario: &Scenario, extra: &str) -> anyhow::Result<String> {
    let first = rec.truth.first().context("the simulation has no truth rows")?;
    Ok(format!("{}\n{extra}", nav_toml_text(first, scenario)))
}

/// [`nav_toml`], parsed and checked by the loader `sinsctl run` uses
/// ([`RunConfig::from_toml_str`]).
///
/// # Errors
/// No truth rows, or `extra` makes an invalid `nav.toml`.
pub fn run_config(rec: &VecSink, scenario: &Scenario, extra: &str) -> anyhow::Result<RunConfig> {
    let text = nav_toml(rec, scenario, extra)?;
    Ok(RunConfig::from_toml_str(&text, "nav.toml")?)
}

/// Run the navigator over the in-memory rows, with the streams chosen. Returns the
/// navigator (for its counters and estimator) and everything it emitted.
///
/// # Errors
/// The navigator's.
pub fn run_in_memory(
    cfg: RunConfig,
    rec: &VecSink,
    streams: Streams,
) -> anyhow::Result<(Navigator, MemorySink)> {
    let mut source = merge_rows(
        &rec.imu,
        streams.gnss.then_some(rec.gnss.as_slice()),
        streams.log.then_some(rec.log.as_slice()),
    );
    let mut nav = Navigator::for_source(cfg, &source)?;
    let mut out = MemorySink::default();
    nav.run(&mut source, &mut out)?;
    Ok((nav, out))
}

/// Errors (computed − true) of every navigation output, the truth interpolated to
/// its time (exact where the times coincide, `report::nav_error::interpolate_state`).
///
/// # Errors
/// An output outside the truth's time span.
pub fn nav_errors(nav: &[NavOutput], truth: &[NavRow]) -> anyhow::Result<Vec<NavError>> {
    let times: Vec<f64> = truth.iter().map(|r| r.t_s).collect();
    nav.iter()
        .map(|o| {
            let b = bracket(&times, o.row.t_s)
                .with_context(|| format!("nav output at t = {} s is outside the truth", o.row.t_s))?;
            Ok(nav_error(&o.row, &interpolate_state(truth, &b)))
        })
        .collect()
}

/// Largest errors over a run, and when they occurred.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ErrorMaxima {
    /// Largest horizontal position error √(δE² + δN²) \[m\].
    pub horizontal_position_m: f64,
    /// Largest horizontal velocity error √(δv_E² + δv_N²) \[m/s\].
    pub horizontal_velocity_mps: f64,
    /// Largest |φ| (norm of the small-angle attitude error vector) \[rad\].
    pub attitude_rad: f64,
    /// Largest |height error| \[m\].
    pub height_m: f64,
    /// Time of the largest position error \[s\].
    pub t_position_s: f64,
    /// Time of the largest velocity error \[s\].
    pub t_velocity_s: f64,
    /// Time of the largest attitude error \[s\].
    pub t_attitude_s: f64,
}

impl ErrorMaxima {
    /// Maxima of `errors`.
    #[must_use]
    pub fn of(errors: &[NavError]) -> Self {
        let mut m = Self::default();
        for e in errors {
            let p = e.east_m.hypot(e.north_m);
            let v = e.vel_enu_mps[0].hypot(e.vel_enu_mps[1]);
            let a = nalgebra::Vector3::from(e.phi_enu_rad).norm();
            if p > m.horizontal_position_m {
                m.horizontal_position_m = p;
                m.t_position_s = e.t_s;
            }
            if v > m.horizontal_velocity_mps {
                m.horizontal_velocity_mps = v;
                m.t_velocity_s = e.t_s;
            }
            if a > m.attitude_rad {
                m.attitude_rad = a;
                m.t_attitude_s = e.t_s;
            }
            m.height_m = m.height_m.max(e.height_m.abs());
        }
        m
    }

    /// Largest attitude error in arc seconds.
    #[must_use]
    pub fn attitude_arcsec(&self) -> f64 {
        self.attitude_rad.to_degrees() * 3600.0
    }
}

impl std::fmt::Display for ErrorMaxima {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "max horizontal position error {:.3e} m (t = {} s), max horizontal velocity error {:.3e} m/s \
             (t = {} s), max |φ| {:.3e} arcsec (t = {} s), max |height error| {:.3e} m",
            self.horizontal_position_m,
            self.t_position_s,
            self.horizontal_velocity_mps,
            self.t_velocity_s,
            self.attitude_arcsec(),
            self.t_attitude_s,
            self.height_m
        )
    }
}

/// The true sensor errors at `t`, linearly interpolated between the 1 Hz rows.
///
/// # Errors
/// `t` outside the rows.
pub fn sensor_truth_at(rows: &[SensorTruthRow], t: f64) -> anyhow::Result<SensorTruthRow> {
    let times: Vec<f64> = rows.iter().map(|r| r.t_s).collect();
    let b = bracket(&times, t).with_context(|| format!("t = {t} s is outside the sensor truth"))?;
    let r0 = &rows[b.i];
    let r1 = rows.get(b.i + 1).unwrap_or(r0);
    let lin = |a: f64, c: f64| a + b.frac * (c - a);
    Ok(SensorTruthRow {
        t_s: t,
        gyro_drift_dph: std::array::from_fn(|k| lin(r0.gyro_drift_dph[k], r1.gyro_drift_dph[k])),
        accel_bias_mps2: std::array::from_fn(|k| lin(r0.accel_bias_mps2[k], r1.accel_bias_mps2[k])),
        current_en_mps: std::array::from_fn(|k| lin(r0.current_en_mps[k], r1.current_en_mps[k])),
    })
}

/// The output at the first time ≥ `t` (outputs are in time order).
#[must_use]
pub fn first_at_or_after<T>(rows: &[T], t: f64, time: impl Fn(&T) -> f64) -> Option<&T> {
    let i = rows.partition_point(|r| time(r) < t);
    rows.get(i)
}

/// A CSV output file read back by header name (`recording::TableReader`): the
/// header and every row as numbers (blank optional fields as NaN).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names, in file order.
    pub columns: Vec<String>,
    /// Rows, in file order.
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// Read `path` with the recording crate's strict table reader.
    ///
    /// # Errors
    /// The reader's (naming file, line and column).
    pub fn read(path: &std::path::Path) -> anyhow::Result<Self> {
        let mut r = recording::TableReader::open(path, &[])?;
        let columns = r.columns().to_vec();
        let mut rows = Vec::new();
        while let Some(row) = r.next_row() {
            rows.push(row?.to_vec());
        }
        Ok(Self { columns, rows })
    }

    /// The values of column `name`.
    ///
    /// # Errors
    /// No such column.
    pub fn column(&self, name: &str) -> anyhow::Result<Vec<f64>> {
        let i = self
            .columns
            .iter()
            .position(|c| c == name)
            .with_context(|| format!("no column {name} in {:?}", self.columns))?;
        Ok(self.rows.iter().map(|r| r[i]).collect())
    }
}

/// One navigation output as the numbers of its `nav.csv` row (ten contract
/// columns, then the extras in `NAV_EXTRA_COLUMNS` order).
#[must_use]
pub fn nav_output_values(o: &NavOutput) -> Vec<f64> {
    let r = &o.row;
    let mut v = vec![
        r.t_s,
        r.lat_deg,
        r.lon_deg,
        r.h_m,
        r.v_enu_mps[0],
        r.v_enu_mps[1],
        r.v_enu_mps[2],
        r.heading_deg,
        r.pitch_deg,
        r.roll_deg,
    ];
    v.extend_from_slice(&o.extras());
    v
}

/// Replace physical line `line` (1-based, as in the readers' errors) of a text
/// file by `edit(old_line)`; `None` deletes the line.
///
/// # Errors
/// I/O, or the file has fewer lines.
pub fn edit_line(
    path: &std::path::Path,
    line: usize,
    edit: impl FnOnce(&str) -> Option<String>,
) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    anyhow::ensure!(line >= 1 && line <= lines.len(), "{} has no line {line}", path.display());
    match edit(&lines[line - 1]) {
        Some(new) => lines[line - 1] = new,
        None => {
            lines.remove(line - 1);
        }
    }
    let mut out = lines.join("\n");
    out.push('\n');
    std::fs::write(path, out).with_context(|| format!("writing {}", path.display()))
}

/// Replace field `column` (0-based) of a CSV line.
#[must_use]
pub fn replace_field(line: &str, column: usize, value: &str) -> String {
    let mut f: Vec<&str> = line.split(',').collect();
    if column < f.len() {
        f[column] = value;
    }
    f.join(",")
}

/// Delete `count` physical lines starting at line `first` (1-based) of a text file.
///
/// # Errors
/// I/O, or the file is shorter.
pub fn delete_lines(path: &std::path::Path, first: usize, count: usize) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut lines: Vec<&str> = text.lines().collect();
    anyhow::ensure!(first >= 1 && first - 1 + count <= lines.len(), "{} is too short", path.display());
    lines.drain(first - 1..first - 1 + count);
    let mut out = lines.join("\n");
    out.push('\n');
    std::fs::write(path, out).with_context(|| format!("writing {}", path.display()))
}

/// The directory of the `sinsd-*` daemon binaries of this build: beside the test
/// executable's `deps/` directory (`target/<profile>/`), where cargo puts the
/// binaries of the workspace when it builds the tests (the `sinsd` package has
/// integration tests, so its binaries are always built with them).
///
/// # Panics
/// If a binary is missing, with the command that builds them.
#[must_use]
pub fn daemon_binaries() -> std::path::PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let dir = exe.parent().and_then(std::path::Path::parent).expect("target/<profile>").to_path_buf();
    for d in sinsd::system::launch::DAEMONS {
        assert!(
            dir.join(d).is_file(),
            "daemon binary {} missing: build it with `cargo build -p sinsd` (or run the whole test suite)",
            dir.join(d).display()
        );
    }
    dir
}
