//! Deterministic buffered CSV writers. Numbers are written in the shortest
//! form that parses back to the same f64 bit pattern (`crate::shortest`: ryu's
//! text, zmij's speed), so write → read is exact. Writers refuse what the readers would reject (NaN/inf, time not
//! increasing, wrong row length): a file written here always reads back.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use crate::error::RecordingError;
use crate::kinds::RowKind;
use crate::records::{GnssRow, ImuRow, LogRow, NavRow, SensorTruthRow};
use crate::table::TIME_COLUMN;

/// Output buffer size: rows are small, so batch them into large writes.
const BUFFER_BYTES: usize = 256 * 1024;

/// Generic CSV writer with a header given as a column list (e.g. `estimates.csv`
/// with [`crate::estimates_columns`]). If a column is named `t_s`, its values
/// must be strictly increasing.
///
/// Call [`CsvWriter::flush`] (or [`CsvWriter::into_inner`]) at the end: dropping
/// the writer flushes too, but then a write error cannot be reported.
#[derive(Debug)]
pub struct CsvWriter<W: Write = File> {
    out: BufWriter<W>,
    file: PathBuf,
    columns: Vec<String>,
    time_col: Option<usize>,
    prev_time: f64,
    /// Lines written so far (header and comments included).
    lines: u64,
    /// Per column: a NaN is written as `NaN` ([`crate::Column::nan_is_fault`]).
    nan_ok: Vec<bool>,
    /// The row being formatted, handed to the buffered writer in one piece (a
    /// `write_all` per field cost more than the copy; docs/benchmarks.md).
    row: Vec<u8>,
}

impl CsvWriter<File> {
    /// Creates (truncates) `path` and writes the header.
    ///
    /// # Errors
    /// The file cannot be created, the header is invalid, or writing fails.
    pub fn create<S: AsRef<str>>(path: impl AsRef<Path>, columns: &[S]) -> Result<Self, RecordingError> {
        let path = path.as_ref();
        let file =
            File::create(path).map_err(|source| RecordingError::Open { file: path.to_path_buf(), source })?;
        Self::from_writer(path, file, columns)
    }
}

impl<W: Write> CsvWriter<W> {
    /// Writes to `out`, naming it `file` in errors, and writes the header.
    ///
    /// # Errors
    /// The header is invalid (empty, a duplicate name, a name with a comma,
    /// line break, surrounding blanks or a leading `#`), or writing fails.
    pub fn from_writer<S: AsRef<str>>(
        file: impl Into<PathBuf>,
        out: W,
        columns: &[S],
    ) -> Result<Self, RecordingError> {
        let file = file.into();
        let columns: Vec<String> = columns.iter().map(|c| c.as_ref().to_owned()).collect();
        check_header(&file, &columns)?;
        let time_col = columns.iter().position(|c| c == TIME_COLUMN);
        let mut w = Self {
            out: BufWriter::with_capacity(BUFFER_BYTES, out),
            file,
            columns,
            time_col,
            prev_time: f64::NEG_INFINITY,
            lines: 0,
            nan_ok: Vec::new(),
            row: Vec::with_capacity(512),
        };
        let header = w.columns.join(",");
        w.put(header.as_bytes())?;
        w.put(b"\n")?;
        w.lines = 1;
        Ok(w)
    }

    /// The header columns.
    #[must_use]
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// Writes a `# text` comment line.
    ///
    /// # Errors
    /// `text` contains a line break, or writing fails.
    pub fn write_comment(&mut self, text: &str) -> Result<(), RecordingError> {
        if text.contains(['\n', '\r']) {
            return Err(RecordingError::BadHeader {
                file: self.file.clone(),
                reason: "a comment must not contain a line break".to_owned(),
            });
        }
        self.put(b"# ")?;
        self.put(text.as_bytes())?;
        self.put(b"\n")?;
        self.lines += 1;
        Ok(())
    }

    /// Writes one row; every value must be finite.
    ///
    /// # Errors
    /// Wrong length, a non-finite value, time not increasing, or writing fails.
    pub fn write_row(&mut self, values: &[f64]) -> Result<(), RecordingError> {
        self.write_fields(values.len(), values.iter().map(|&v| Some(v)))
    }

    /// Writes one row where `None` is written as an empty field.
    ///
    /// # Errors
    /// As [`CsvWriter::write_row`]; `t_s` must not be `None`.
    pub fn write_row_opt(&mut self, values: &[Option<f64>]) -> Result<(), RecordingError> {
        self.write_fields(values.len(), values.iter().copied())
    }

    /// Validates the whole row first, so a refused row leaves no partial line.
    fn write_fields<I>(&mut self, len: usize, fields: I) -> Result<(), RecordingError>
    where
        I: Iterator<Item = Option<f64>> + Clone,
    {
        let line = self.lines + 1;
        if len != self.columns.len() {
            return Err(RecordingError::WrongRowLength {
                file: self.file.clone(),
                line,
                expected: self.columns.len(),
                found: len,
            });
        }
        let mut time = None;
        for (i, v) in fields.clone().enumerate() {
            let bad = |value: f64, reason| RecordingError::BadValue {
                file: self.file.clone(),
                line,
                column: self.columns[i].clone(),
                value,
                reason,
            };
            match v {
                Some(v) if v.is_nan() && self.nan_ok.get(i).copied().unwrap_or(false) => {}
                Some(v) if !v.is_finite() => return Err(bad(v, "not finite")),
                None if Some(i) == self.time_col => return Err(bad(f64::NAN, "time must not be blank")),
                Some(v) if Some(i) == self.time_col => {
                    if v <= self.prev_time {
                        return Err(bad(v, "time not after the previous row's"));
                    }
                    time = Some(v);
                }
                _ => {}
            }
        }
        // The formatter's buffer is a plain stack array; one per row costs nothing.
        let mut fmt = crate::shortest::Shortest::new();
        let mut row = std::mem::take(&mut self.row);
        row.clear();
        for (i, v) in fields.enumerate() {
            if i > 0 {
                row.push(b',');
            }
            if let Some(v) = v {
                if v.is_nan() {
                    row.extend_from_slice(b"NaN");
                } else {
                    fmt.push(&mut row, v);
                }
            }
        }
        row.push(b'\n');
        let written = self.put(&row);
        self.row = row;
        written?;
        self.lines = line;
        if let Some(t) = time {
            self.prev_time = t;
        }
        Ok(())
    }

    /// Flushes buffered rows to the underlying writer.
    ///
    /// # Errors
    /// Writing fails.
    pub fn flush(&mut self) -> Result<(), RecordingError> {
        self.out.flush().map_err(|source| RecordingError::Write { file: self.file.clone(), source })
    }

    /// Flushes and returns the underlying writer.
    ///
    /// # Errors
    /// Writing fails.
    pub fn into_inner(self) -> Result<W, RecordingError> {
        let file = self.file;
        self.out.into_inner().map_err(|e| RecordingError::Write { file, source: e.into_error() })
    }

    fn put(&mut self, bytes: &[u8]) -> Result<(), RecordingError> {
        self.out.write_all(bytes).map_err(|source| RecordingError::Write { file: self.file.clone(), source })
    }
}

/// Rejects a header the reader would misread.
fn check_header(file: &Path, columns: &[String]) -> Result<(), RecordingError> {
    let bad = |reason: String| Err(RecordingError::BadHeader { file: file.to_path_buf(), reason });
    if columns.is_empty() {
        return bad("no columns".to_owned());
    }
    for (i, c) in columns.iter().enumerate() {
        if c.is_empty()
            || c.contains([',', '\n', '\r'])
            || c.trim_matches([' ', '\t']) != c
            || (i == 0 && c.starts_with('#'))
        {
            return bad(format!("invalid column name {c:?}"));
        }
        if columns[..i].contains(c) {
            return bad(format!("duplicate column name {c:?}"));
        }
    }
    Ok(())
}

/// Writer of one row kind, optionally followed by extra numeric columns
/// (e.g. `nav.csv`'s `mode`, σ columns).
#[derive(Debug)]
pub struct RowWriter<K, W: Write = File> {
    csv: CsvWriter<W>,
    fields: Vec<Option<f64>>,
    slots: Vec<f64>,
    kind: PhantomData<K>,
}

/// Writer of `imu.csv`.
pub type ImuWriter<W = File> = RowWriter<ImuRow, W>;
/// Writer of `gnss.csv` (always with the σ columns, blank when `None`).
pub type GnssWriter<W = File> = RowWriter<GnssRow, W>;
/// Writer of `log.csv` (always with `v_trans_mps`, blank when `None`).
pub type LogWriter<W = File> = RowWriter<LogRow, W>;
/// Writer of `truth.csv` and `nav.csv`.
pub type NavWriter<W = File> = RowWriter<NavRow, W>;
/// Writer of `truth_sensors.csv`.
pub type SensorTruthWriter<W = File> = RowWriter<SensorTruthRow, W>;

impl<K: RowKind> RowWriter<K, File> {
    /// Creates `path` with `K`'s columns followed by `extra_columns`.
    ///
    /// # Errors
    /// As [`CsvWriter::create`].
    pub fn create<S: AsRef<str>>(
        path: impl AsRef<Path>,
        extra_columns: &[S],
    ) -> Result<Self, RecordingError> {
        let path = path.as_ref();
        let file =
            File::create(path).map_err(|source| RecordingError::Open { file: path.to_path_buf(), source })?;
        Self::from_writer(path, file, extra_columns)
    }
}

impl<K: RowKind, W: Write> RowWriter<K, W> {
    /// Writes to `out` (named `file` in errors) with `K`'s columns then `extra_columns`.
    ///
    /// # Errors
    /// As [`CsvWriter::from_writer`].
    pub fn from_writer<S: AsRef<str>>(
        file: impl Into<PathBuf>,
        out: W,
        extra_columns: &[S],
    ) -> Result<Self, RecordingError> {
        let mut columns: Vec<&str> = K::COLUMNS.iter().map(|c| c.name).collect();
        columns.extend(extra_columns.iter().map(AsRef::as_ref));
        let mut csv = CsvWriter::from_writer(file, out, &columns)?;
        csv.nan_ok = K::COLUMNS.iter().map(|c| c.nan_is_fault).collect();
        let n = K::COLUMNS.len();
        Ok(Self {
            csv,
            fields: Vec::with_capacity(n + extra_columns.len()),
            slots: vec![f64::NAN; n],
            kind: PhantomData,
        })
    }

    /// Writes a row (the writer must have no extra columns).
    ///
    /// # Errors
    /// As [`CsvWriter::write_row`].
    pub fn write(&mut self, row: &K) -> Result<(), RecordingError> {
        self.write_with_extras(row, &[])
    }

    /// Writes a row followed by the values of the extra columns.
    ///
    /// # Errors
    /// As [`CsvWriter::write_row`] (`extras` must match the extra columns).
    pub fn write_with_extras(&mut self, row: &K, extras: &[f64]) -> Result<(), RecordingError> {
        // Refuse what the reader would refuse (a latitude of 1e300, …).
        if let Some((column, value, reason)) = row.out_of_bounds() {
            return Err(RecordingError::BadValue {
                file: self.csv.file.clone(),
                line: self.csv.lines + 1,
                column: column.to_owned(),
                value,
                reason,
            });
        }
        row.to_slots(&mut self.slots);
        self.fields.clear();
        // A NaN slot is an absent optional value → blank field; in a required
        // column it stays Some(NaN) and is refused as not finite.
        self.fields.extend(
            self.slots
                .iter()
                .zip(K::COLUMNS)
                .map(|(&v, c)| if v.is_nan() && !c.required { None } else { Some(v) }),
        );
        // A wrong number of extras is reported by the generic writer's length check.
        self.fields.extend(extras.iter().map(|&v| Some(v)));
        let fields = std::mem::take(&mut self.fields);
        let result = self.csv.write_row_opt(&fields);
        self.fields = fields;
        result
    }

    /// Writes a `# text` comment line.
    ///
    /// # Errors
    /// As [`CsvWriter::write_comment`].
    pub fn write_comment(&mut self, text: &str) -> Result<(), RecordingError> {
        self.csv.write_comment(text)
    }

    /// Flushes buffered rows.
    ///
    /// # Errors
    /// Writing fails.
    pub fn flush(&mut self) -> Result<(), RecordingError> {
        self.csv.flush()
    }

    /// Flushes and returns the underlying writer.
    ///
    /// # Errors
    /// Writing fails.
    pub fn into_inner(self) -> Result<W, RecordingError> {
        self.csv.into_inner()
    }
}
