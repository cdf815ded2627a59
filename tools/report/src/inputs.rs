//! Reading the run and truth directories into typed series (file units), and
//! interpolating the truth to the run's times with errors that name the row.

use std::path::{Path, PathBuf};

use crate::error::ReportError;
use crate::interp::bracket;
use crate::nav_error::{NavState, interpolate_state};
use crate::sensors::{SENSOR_STATES, SIGMA_SUFFIX};
use crate::table::Table;
use crate::text_table::TextTable;
use recording::RowKind;

/// nav.csv column with the navigation mode (0 free inertial, 1 GNSS, 2 log).
pub const MODE_COLUMN: &str = "mode";
/// nav.csv column with the turn flag (0/1).
pub const TURN_COLUMN: &str = "turn";

/// A nav or truth file: states plus, for nav.csv, the optional mode and turn flags.
#[derive(Debug)]
pub(crate) struct NavFile {
    pub(crate) table: Table,
    pub(crate) states: Vec<NavState>,
    pub(crate) mode: Option<Vec<f64>>,
    pub(crate) turn: Option<Vec<f64>>,
}

/// Reads nav.csv or truth.csv by column name (extra columns tolerated).
pub(crate) fn read_nav_file(path: &Path) -> Result<NavFile, ReportError> {
    // The ten contract columns, as the recording crate defines them.
    let names: Vec<&str> = NavState::COLUMNS.iter().map(|c| c.name).collect();
    let table = Table::read(path, &names)?;
    let cols: Vec<Vec<f64>> = names.iter().map(|c| table.column(c)).collect::<Result<_, _>>()?;
    let mut slots = vec![0.0; names.len()];
    let states = (0..table.len())
        .map(|i| {
            for (slot, col) in slots.iter_mut().zip(&cols) {
                *slot = col[i];
            }
            NavState::from_slots(&slots)
        })
        .collect();
    let mode = table.optional_column(MODE_COLUMN)?;
    let turn = table.optional_column(TURN_COLUMN)?;
    Ok(NavFile { table, states, mode, turn })
}

/// The truth interpolated at the nav times inside the truth span, with the
/// indices of those nav rows. A truth file that starts later or ends earlier
/// than the run is not an error (the caller notes it); no nav row inside the
/// span is, naming nav.csv's first row.
pub(crate) fn truth_at_nav_times(
    nav: &NavFile,
    truth: &NavFile,
) -> Result<(Vec<usize>, Vec<NavState>), ReportError> {
    let times = truth.table.time();
    let mut kept = Vec::new();
    let mut states = Vec::new();
    for (i, s) in nav.states.iter().enumerate() {
        if let Some(b) = bracket(times, s.t_s) {
            kept.push(i);
            states.push(interpolate_state(&truth.states, &b));
        }
    }
    if kept.is_empty() && !nav.states.is_empty() {
        return Err(outside(&nav.table, 0, &truth.table));
    }
    Ok((kept, states))
}

/// The error for row `i` of `file` lying outside the span of `reference`.
fn outside(file: &Table, i: usize, reference: &Table) -> ReportError {
    let t = reference.time();
    ReportError::OutsideTruthSpan {
        file: file.file().to_path_buf(),
        line: file.line(i),
        time: file.time()[i],
        reference: reference.file().to_path_buf(),
        start: t[0],
        end: t[t.len() - 1],
    }
}

/// Sensor estimates (estimates.csv) with the truth at the same times.
#[derive(Debug)]
pub(crate) struct SensorComparison {
    pub(crate) estimates_file: PathBuf,
    pub(crate) truth_file: PathBuf,
    /// Estimate times \[s\].
    pub(crate) t_s: Vec<f64>,
    /// Per state of [`SENSOR_STATES`]: the estimates.
    pub(crate) estimate: Vec<Vec<f64>>,
    /// Per state: the truth interpolated linearly at the estimate times.
    pub(crate) truth: Vec<Vec<f64>>,
    /// Per state: the 1σ column, if the file has it.
    pub(crate) sigma: Vec<Option<Vec<f64>>>,
}

/// Reads estimates.csv and truth_sensors.csv and puts the truth at the
/// estimate times (linear interpolation; exact at matching times).
pub(crate) fn read_sensor_comparison(
    estimates: &Path,
    truth: &Path,
) -> Result<SensorComparison, ReportError> {
    let names: Vec<&str> = SENSOR_STATES.iter().map(|s| s.column).collect();
    let est = Table::read(estimates, &names)?;
    let tru = Table::read(truth, &names)?;
    let mut estimate = Vec::new();
    let mut truth_values = Vec::new();
    let mut sigma = Vec::new();
    // Rows outside the truth span are left out (a truth that starts late is a
    // note of the report, not a failure); none inside is an error.
    let (kept, brackets): (Vec<usize>, Vec<_>) =
        est.time().iter().enumerate().filter_map(|(i, &t)| bracket(tru.time(), t).map(|b| (i, b))).unzip();
    if kept.is_empty() && est.len() > 0 {
        return Err(outside(&est, 0, &tru));
    }
    let pick = |c: Vec<f64>| -> Vec<f64> { kept.iter().map(|&i| c[i]).collect() };
    for s in &SENSOR_STATES {
        estimate.push(pick(est.column(s.column)?));
        let tc = tru.column(s.column)?;
        truth_values.push(brackets.iter().map(|b| b.linear(&tc)).collect());
        sigma.push(est.optional_column(&format!("{}{SIGMA_SUFFIX}", s.column))?.map(pick));
    }
    Ok(SensorComparison {
        estimates_file: estimates.to_path_buf(),
        truth_file: truth.to_path_buf(),
        t_s: pick(est.time().to_vec()),
        estimate,
        truth: truth_values,
        sigma,
    })
}

/// One row of events.csv.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Time \[s\].
    pub t_s: f64,
    /// Event kind (e.g. `turn_start`, `turn_end`, `mode`).
    pub kind: String,
    /// Free text.
    pub detail: String,
}

/// Reads events.csv (`t_s,kind,detail`; `detail` optional).
pub(crate) fn read_events(path: &Path) -> Result<Vec<Event>, ReportError> {
    let table = TextTable::read(path, &["kind"])?;
    let kinds = table.text_column("kind")?;
    let details = if table.has("detail") { table.text_column("detail")? } else { vec![""; table.len()] };
    Ok(table
        .time()
        .iter()
        .zip(kinds)
        .zip(details)
        .map(|((&t_s, kind), detail)| Event { t_s, kind: kind.to_owned(), detail: detail.to_owned() })
        .collect())
}

/// Turn intervals from events: a `*turn*start*` event opens one, the next
/// `*turn*end*` closes it; a turn still open at the end closes at `t_end`.
#[must_use]
pub fn turns_from_events(events: &[Event], t_end: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut open: Option<f64> = None;
    for e in events {
        let k = e.kind.to_ascii_lowercase();
        if !k.contains("turn") {
            continue;
        }
        if k.contains("start") || k.contains("begin") {
            open.get_or_insert(e.t_s);
        } else if (k.contains("end") || k.contains("stop"))
            && let Some(s) = open.take()
        {
            out.push((s, e.t_s));
        }
    }
    if let Some(s) = open {
        out.push((s, t_end));
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;

    fn ev(t: f64, kind: &str) -> Event {
        Event { t_s: t, kind: kind.to_owned(), detail: String::new() }
    }

    #[test]
    fn turns_pair_start_and_end_events() {
        let e = [ev(1.0, "mode"), ev(2.0, "turn_start"), ev(5.0, "turn_end"), ev(7.0, "TURN_START")];
        assert_eq!(turns_from_events(&e, 9.0), vec![(2.0, 5.0), (7.0, 9.0)]);
    }
}
