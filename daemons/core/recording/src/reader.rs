//! Typed streaming readers: an `Iterator` of `Result<Row, RecordingError>` over
//! one file, plus [`RowLocator`] to pick a typed row out of a [`TableReader`]
//! row when the extra columns are wanted too (nav.csv).

use std::fs::File;
use std::io::Read;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use crate::error::RecordingError;
use crate::kinds::RowKind;
use crate::records::{GnssRow, ImuRow, LogRow, NavRow, SensorTruthRow};
use crate::table::{Engine, TableReader, Wanted};

/// Streaming reader of one row kind. Columns are found by header name;
/// unknown columns are skipped and listed by [`RowReader::ignored_columns`].
///
/// After an `Err` the iterator ends; the rows it yielded before stay valid.
#[derive(Debug)]
pub struct RowReader<K, R = File> {
    engine: Engine<R>,
    slots: Vec<f64>,
    /// Time of the previous row, for [`RowKind::implausible`].
    previous_t: Option<f64>,
    kind: PhantomData<K>,
    /// A row failed its bounds: nothing more is yielded.
    failed: bool,
}

/// Reader of `imu.csv`.
pub type ImuReader<R = File> = RowReader<ImuRow, R>;
/// Reader of `gnss.csv`.
pub type GnssReader<R = File> = RowReader<GnssRow, R>;
/// Reader of `log.csv`.
pub type LogReader<R = File> = RowReader<LogRow, R>;
/// Reader of `truth.csv` or of the first ten columns of `nav.csv`.
pub type NavReader<R = File> = RowReader<NavRow, R>;
/// Reader of `truth_sensors.csv`.
pub type SensorTruthReader<R = File> = RowReader<SensorTruthRow, R>;

impl<K: RowKind> RowReader<K, File> {
    /// Opens `path` and reads its header.
    ///
    /// # Errors
    /// The file cannot be opened, or its header is invalid or lacks a required column.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, RecordingError> {
        let path = path.as_ref();
        let file =
            File::open(path).map_err(|source| RecordingError::Open { file: path.to_path_buf(), source })?;
        Self::from_reader(path, file)
    }
}

impl<K: RowKind, R: Read> RowReader<K, R> {
    /// Reads from `reader`, naming it `file` in errors, and reads its header.
    ///
    /// # Errors
    /// The header is missing or invalid, or lacks a required column.
    pub fn from_reader(file: impl Into<PathBuf>, reader: R) -> Result<Self, RecordingError> {
        let mut engine = Engine::new(file.into(), reader, &Wanted::Known(K::COLUMNS))?;
        if let Some(c) = K::IN_HEADER.iter().find(|c| !engine.names().iter().any(|n| n == *c)) {
            return Err(RecordingError::MissingColumn {
                file: engine.file().to_path_buf(),
                line: engine.header_line(),
                column: (*c).to_owned(),
            });
        }
        if K::DROP_UNTERMINATED_LAST_LINE {
            engine.drop_unterminated_last_line();
        }
        let slots = vec![f64::NAN; engine.n_slots()];
        Ok(Self { engine, slots, previous_t: None, kind: PhantomData, failed: false })
    }

    /// Blank lines skipped so far (docs/formats.md: ignored, but counted and
    /// reported) and the first one's line number.
    #[must_use]
    pub fn blank_lines(&self) -> (u64, Option<u64>) {
        self.engine.blank_lines()
    }

    /// Line number of an unterminated last line that was dropped (`imu.csv`:
    /// [`RowKind::DROP_UNTERMINATED_LAST_LINE`]).
    #[must_use]
    pub fn dropped_unterminated_line(&self) -> Option<u64> {
        self.engine.dropped_unterminated()
    }

    /// What was skipped or dropped without an error, one sentence each (also
    /// logged as warnings at the end of the file).
    #[must_use]
    pub fn notices(&self) -> Vec<String> {
        self.engine.notices()
    }

    /// Header columns this reader does not know (accepted, not parsed).
    #[must_use]
    pub fn ignored_columns(&self) -> &[String] {
        self.engine.ignored()
    }

    /// All header names in file order.
    #[must_use]
    pub fn columns(&self) -> &[String] {
        self.engine.names()
    }

    /// Whether the header has column `name` (e.g. an optional one).
    #[must_use]
    pub fn has_column(&self, name: &str) -> bool {
        self.engine.names().iter().any(|n| n == name)
    }

    /// Physical line number of the row returned last.
    #[must_use]
    pub fn line(&self) -> u64 {
        self.engine.line()
    }

    /// The file name used in errors.
    #[must_use]
    pub fn file(&self) -> &Path {
        self.engine.file()
    }
}

impl<K: RowKind, R: Read> Iterator for RowReader<K, R> {
    type Item = Result<K, RecordingError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed {
            return None;
        }
        match self.engine.next_into(&mut self.slots)? {
            Ok(()) => {
                let row = K::from_slots(&self.slots);
                if let Some((column, value, bounds)) = row.out_of_bounds() {
                    self.failed = true;
                    return Some(Err(RecordingError::OutOfBounds {
                        file: self.engine.file().to_path_buf(),
                        line: self.engine.line(),
                        column: column.to_owned(),
                        value,
                        bounds,
                    }));
                }
                if let Some(bad) = row.implausible(self.previous_t) {
                    self.engine.finish();
                    self.failed = true;
                    return Some(Err(RecordingError::Implausible {
                        file: self.engine.file().to_path_buf(),
                        line: self.engine.line(),
                        column: bad.column.to_owned(),
                        value: bad.value,
                        reason: bad.reason,
                    }));
                }
                self.previous_t = Some(self.engine.last_time());
                Some(Ok(row))
            }
            Err(e) => Some(Err(e)),
        }
    }
}

/// Picks the columns of row kind `K` out of a [`TableReader`] row, so a tool
/// can read `nav.csv` with its extra columns and still get [`NavRow`]s.
#[derive(Debug, Clone)]
pub struct RowLocator<K> {
    /// Per column of `K`: its index in the table row, if present.
    index: Vec<Option<usize>>,
    slots: Vec<f64>,
    kind: PhantomData<K>,
}

impl<K: RowKind> RowLocator<K> {
    /// Locates `K`'s columns in `table`'s header.
    ///
    /// # Errors
    /// [`RecordingError::MissingColumn`] when `table` lacks a required column of `K`.
    pub fn new<R: Read>(table: &TableReader<R>) -> Result<Self, RecordingError> {
        let mut index = Vec::with_capacity(K::COLUMNS.len());
        for c in K::COLUMNS {
            let i = table.column_index(c.name);
            if i.is_none() && c.required {
                return Err(RecordingError::MissingColumn {
                    file: table.file().to_path_buf(),
                    line: table.header_line(),
                    column: c.name.to_owned(),
                });
            }
            index.push(i);
        }
        Ok(Self { index, slots: vec![f64::NAN; K::COLUMNS.len()], kind: PhantomData })
    }

    /// The typed row from one table row (as returned by [`TableReader::next_row`]).
    ///
    /// A required column of `K` that the table holds as non-required could be
    /// blank (NaN) here: open the table with `K`'s required columns to rule it out.
    pub fn pick(&mut self, values: &[f64]) -> K {
        for (s, i) in self.slots.iter_mut().zip(&self.index) {
            *s = i.and_then(|i| values.get(i).copied()).unwrap_or(f64::NAN);
        }
        K::from_slots(&self.slots)
    }

    /// The required column names of `K`, to pass to [`TableReader::open`].
    #[must_use]
    pub fn required_columns() -> Vec<&'static str> {
        K::COLUMNS.iter().filter(|c| c.required).map(|c| c.name).collect()
    }
}
