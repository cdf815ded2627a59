//! The one rule that orders the sensor streams, and the one merge of recorded
//! streams by it.
//!
//! A GNSS fix or a log sample is used at the **first IMU sample at or after its
//! time** (method.md "Kalman filter": the measurement is compared with the
//! solution propagated to it, at most one IMU interval late). Times are integer
//! nanoseconds in every message; the tolerance of [`PAIRING_TOLERANCE_NS`] covers
//! nothing but the representation of a time written in seconds. The integrator
//! node pairs by [`due_s`], the alignment hands fixes over by [`due_ns`], the
//! lockstep integrator daemon waits by [`due_ns`], and [`TimeMerge`] interleaves
//! the files of a recording by [`due_s`]: one rule, one constant.

use std::iter::Peekable;

use recording::{GnssRow, ImuRow, LogRow};

/// Tolerance of "at or after" \[ns\]: one nanosecond, the resolution of message times.
pub const PAIRING_TOLERANCE_NS: i64 = 1;

/// [`PAIRING_TOLERANCE_NS`] in seconds.
pub const PAIRING_TOLERANCE_S: f64 = 1e-9;

/// Whether a measurement at `t_meas` is due at the IMU sample at `t_imu` (seconds).
#[must_use]
pub fn due_s(t_meas: f64, t_imu: f64) -> bool {
    t_meas <= t_imu + PAIRING_TOLERANCE_S
}

/// [`due_s`] on message times \[ns\].
#[must_use]
pub fn due_ns(t_meas_ns: i64, t_imu_ns: i64) -> bool {
    t_meas_ns <= t_imu_ns.saturating_add(PAIRING_TOLERANCE_NS)
}

/// One row of a recording, tagged with its stream.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SensorRow {
    /// An IMU increment row.
    Imu(ImuRow),
    /// A GNSS fix row.
    Gnss(GnssRow),
    /// A water-speed log row.
    Log(LogRow),
}

impl SensorRow {
    /// The row's time \[s\].
    #[must_use]
    pub fn t_s(&self) -> f64 {
        match self {
            Self::Imu(r) => r.t_s,
            Self::Gnss(r) => r.t_s,
            Self::Log(r) => r.t_s,
        }
    }
}

/// An error of a sensor source (a bad row: the source's error names file, line
/// and column).
pub type SourceError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// Where the rows of a run come from: files (CSV, binary), rows in memory, a
/// simulator. Rows come in an order in which every GNSS or log row comes before
/// the first IMU row after its time (each stream in its own time order);
/// [`TimeMerge`] makes that order from three time-ordered streams.
pub trait SensorSource {
    /// The recording has a GNSS stream (even if it holds no row).
    fn has_gnss(&self) -> bool;
    /// The recording has a log stream.
    fn has_log(&self) -> bool;
    /// The next row, `None` at the end.
    fn next_row(&mut self) -> Option<Result<SensorRow, SourceError>>;
}

/// Three time-ordered streams merged by the pairing rule: the GNSS and log rows
/// due at an IMU row (at or before its time, [`due_s`]) come before it. A stream
/// is read only as far as the IMU stream has come, so memory does not depend on
/// the length of the recording. A bad row is returned where it is met, after
/// every row before it.
pub struct TimeMerge<I: Iterator, G: Iterator, L: Iterator> {
    imu: I,
    gnss: Option<Peekable<G>>,
    log: Option<Peekable<L>>,
    /// The IMU row read ahead, given out once no measurement is due before it.
    next_imu: Option<ImuRow>,
}

impl<I: Iterator, G: Iterator, L: Iterator> std::fmt::Debug for TimeMerge<I, G, L> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TimeMerge")
            .field("gnss", &self.gnss.is_some())
            .field("log", &self.log.is_some())
            .field("next_imu", &self.next_imu)
            .finish_non_exhaustive()
    }
}

impl<E, I, G, L> TimeMerge<I, G, L>
where
    E: std::error::Error + Send + Sync + 'static,
    I: Iterator<Item = Result<ImuRow, E>>,
    G: Iterator<Item = Result<GnssRow, E>>,
    L: Iterator<Item = Result<LogRow, E>>,
{
    /// Merge `imu` with the streams the recording has (`None`: no such sensor).
    pub fn new(imu: impl IntoIterator<IntoIter = I>, gnss: Option<G>, log: Option<L>) -> Self {
        Self {
            imu: imu.into_iter(),
            gnss: gnss.map(Iterator::peekable),
            log: log.map(Iterator::peekable),
            next_imu: None,
        }
    }
}

/// A measurement stream's next row if it is due at `t` (or an error, as met).
fn next_due<T, E, S>(
    stream: Option<&mut Peekable<S>>,
    t: f64,
    time: impl Fn(&T) -> f64,
) -> Option<Result<T, E>>
where
    S: Iterator<Item = Result<T, E>>,
{
    // `peek` then `next`, not `next_if`: `next_if` moves the peeked row out and
    // back at every IMU row that nothing is due at (most rows).
    let stream = stream?;
    if stream.peek()?.as_ref().map_or(true, |r| due_s(time(r), t)) { stream.next() } else { None }
}

impl<E, I, G, L> SensorSource for TimeMerge<I, G, L>
where
    E: std::error::Error + Send + Sync + 'static,
    I: Iterator<Item = Result<ImuRow, E>>,
    G: Iterator<Item = Result<GnssRow, E>>,
    L: Iterator<Item = Result<LogRow, E>>,
{
    fn has_gnss(&self) -> bool {
        self.gnss.is_some()
    }

    fn has_log(&self) -> bool {
        self.log.is_some()
    }

    fn next_row(&mut self) -> Option<Result<SensorRow, SourceError>> {
        let row = match self.next_imu {
            Some(r) => r,
            None => match self.imu.next()? {
                Ok(r) => *self.next_imu.insert(r),
                Err(e) => return Some(Err(e.into())),
            },
        };
        if let Some(g) = next_due(self.gnss.as_mut(), row.t_s, |r: &GnssRow| r.t_s) {
            return Some(g.map(SensorRow::Gnss).map_err(Into::into));
        }
        if let Some(l) = next_due(self.log.as_mut(), row.t_s, |r: &LogRow| r.t_s) {
            return Some(l.map(SensorRow::Log).map_err(Into::into));
        }
        self.next_imu = None;
        Some(Ok(SensorRow::Imu(row)))
    }
}

/// The merge of rows already in memory (a simulation kept in memory, tests,
/// studies); `None` for a stream the recording does not have.
pub type RowsMerge<'a> = TimeMerge<
    std::iter::Map<std::iter::Copied<std::slice::Iter<'a, ImuRow>>, fn(ImuRow) -> Result<ImuRow, Never>>,
    std::iter::Map<std::iter::Copied<std::slice::Iter<'a, GnssRow>>, fn(GnssRow) -> Result<GnssRow, Never>>,
    std::iter::Map<std::iter::Copied<std::slice::Iter<'a, LogRow>>, fn(LogRow) -> Result<LogRow, Never>>,
>;

/// The error of a source that cannot fail (rows in memory).
#[derive(Debug, thiserror::Error)]
#[error("unreachable")]
pub enum Never {}

/// [`RowsMerge`] over slices.
#[must_use]
pub fn merge_rows<'a>(
    imu: &'a [ImuRow],
    gnss: Option<&'a [GnssRow]>,
    log: Option<&'a [LogRow]>,
) -> RowsMerge<'a> {
    TimeMerge::new(
        imu.iter().copied().map(Ok as fn(ImuRow) -> Result<ImuRow, Never>),
        gnss.map(|g| g.iter().copied().map(Ok as fn(GnssRow) -> Result<GnssRow, Never>)),
        log.map(|l| l.iter().copied().map(Ok as fn(LogRow) -> Result<LogRow, Never>)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn imu(t_s: f64) -> ImuRow {
        ImuRow { t_s, dtheta_rad: [0.0; 3], dv_mps: [0.0; 3] }
    }
    fn gnss(t_s: f64) -> GnssRow {
        GnssRow {
            t_s,
            lat_deg: 0.0,
            lon_deg: 0.0,
            h_m: 0.0,
            v_enu_mps: [0.0; 3],
            sigma_pos_m: None,
            sigma_vel_mps: None,
        }
    }
    fn log(t_s: f64) -> LogRow {
        LogRow { t_s, v_long_mps: 0.0, v_trans_mps: None }
    }
    fn order(src: &mut impl SensorSource) -> Vec<(char, f64)> {
        let mut out = Vec::new();
        while let Some(r) = src.next_row() {
            let r = r.expect("rows in memory");
            let c = match r {
                SensorRow::Imu(_) => 'i',
                SensorRow::Gnss(_) => 'g',
                SensorRow::Log(_) => 'l',
            };
            out.push((c, r.t_s()));
        }
        out
    }

    #[test]
    fn a_measurement_comes_before_the_first_imu_row_at_or_after_its_time() {
        let i = [imu(0.0), imu(0.5), imu(1.0), imu(1.5)];
        // 0.0 and 1.0 fall on IMU rows (due there), 0.7 between rows (due at 1.0),
        // 2.0 after the last row (never due: not given out).
        let g = [gnss(0.0), gnss(0.7), gnss(1.0), gnss(2.0)];
        let l = [log(0.2), log(1.5)];
        let got = order(&mut merge_rows(&i, Some(&g), Some(&l)));
        let want = vec![
            ('g', 0.0),
            ('i', 0.0),
            ('l', 0.2),
            ('i', 0.5),
            ('g', 0.7),
            ('g', 1.0),
            ('i', 1.0),
            ('l', 1.5),
            ('i', 1.5),
        ];
        assert_eq!(got, want);
    }

    #[test]
    fn the_tolerance_is_one_nanosecond() {
        // A fix written 0.5 ns after the IMU row is the same instant (1 ns
        // resolution); 2 ns after is the next sample's.
        assert!(due_s(1.0 + 0.5e-9, 1.0));
        assert!(!due_s(1.0 + 2e-9, 1.0));
        assert!(due_ns(1_000_000_001, 1_000_000_000));
        assert!(!due_ns(1_000_000_002, 1_000_000_000));
        assert!(due_ns(i64::MAX, i64::MAX));
    }

    #[test]
    fn a_bad_row_is_returned_where_it_is_met_after_every_row_before_it() {
        #[derive(Debug, thiserror::Error)]
        #[error("bad row at line {0}")]
        struct Bad(u32);
        let i = vec![Ok(imu(0.0)), Ok(imu(1.0)), Ok(imu(2.0))];
        let g = vec![Ok(gnss(0.0)), Err(Bad(3)), Ok(gnss(2.0))];
        let mut m = TimeMerge::new(i, Some(g.into_iter()), None::<std::vec::IntoIter<Result<LogRow, Bad>>>);
        let mut seen = Vec::new();
        let err = loop {
            match m.next_row() {
                Some(Ok(r)) => seen.push(r.t_s()),
                Some(Err(e)) => break e.to_string(),
                None => panic!("the bad row must be reported"),
            }
        };
        // The GNSS row at 0; the bad row is met when the GNSS stream is looked at
        // for the IMU row at 0 (its time is unknown, so it cannot wait): the IMU
        // row at 0 is not given, as a row cannot be complete before its
        // measurements are known.
        assert_eq!(seen, vec![0.0]);
        assert_eq!(err, "bad row at line 3");
    }

    #[test]
    fn a_recording_without_a_stream_says_so() {
        let i = [imu(0.0)];
        let m = merge_rows(&i, None, Some(&[]));
        assert!(!m.has_gnss());
        assert!(m.has_log());
    }
}
