//! The strict CSV engine shared by all readers: header → column layout, then
//! each content line → numbers in caller-owned slots, with the checks of the
//! file contract (docs/formats.md) and errors naming file, line and column.

use std::collections::HashMap;
use std::io::Read;
use std::path::{Path, PathBuf};

use crate::error::{RecordingError, error_text};
use crate::lines::LineSource;

/// The time column every file carries, strictly increasing within a file.
pub const TIME_COLUMN: &str = "t_s";

/// Largest accepted `|t_s|` \[s\]: the messages carry time as i64 nanoseconds
/// (`shared_types::units::seconds_to_ns`), which end at 9.22e9 s (292 years);
/// 9.2e9 s keeps the rounding to the nearest ns inside the range.
pub const MAX_TIME_S: f64 = 9.2e9;

/// A column a reader knows by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Column {
    /// Header name.
    pub name: &'static str,
    /// Whether the header must have it and every row must fill it.
    pub required: bool,
    /// A literal `NaN` (any case) is read as NaN: a sample the sensor or its
    /// logger marked unusable (IMU increments; docs/formats.md). The reader's
    /// consumer must treat it as a sensor fault; ±inf stays an error.
    pub nan_is_fault: bool,
}

impl Column {
    /// A required column.
    #[must_use]
    pub const fn required(name: &'static str) -> Self {
        Self { name, required: true, nan_is_fault: false }
    }

    /// A required column in which a literal `NaN` marks an unusable sample.
    #[must_use]
    pub const fn required_nan_fault(name: &'static str) -> Self {
        Self { name, required: true, nan_is_fault: true }
    }

    /// An optional column (may be absent from the header, or blank on a row).
    #[must_use]
    pub const fn optional(name: &'static str) -> Self {
        Self { name, required: false, nan_is_fault: false }
    }
}

/// Marks a header column whose fields are not parsed (unknown to the reader).
const IGNORED: usize = usize::MAX;

/// Which columns the caller wants, and where their values go.
pub(crate) enum Wanted<'a> {
    /// Known columns; slot `i` receives `columns[i]`. Others are ignored.
    Known(&'a [Column]),
    /// Every header column is parsed; slot `i` is header column `i`. The named
    /// columns (and `t_s`) must be present and filled.
    All { required: &'a [&'a str] },
}

/// How each header column maps to a slot.
#[derive(Debug)]
struct Layout {
    /// Header names in file order.
    names: Vec<String>,
    /// Per header column: destination slot, or [`IGNORED`].
    slot_of: Vec<usize>,
    /// Per header column: must the field be filled.
    required: Vec<bool>,
    /// Per header column: a literal NaN is accepted ([`Column::nan_is_fault`]).
    nan_ok: Vec<bool>,
    /// Header columns not parsed, in file order.
    ignored: Vec<String>,
    /// Slot holding `t_s`.
    time_slot: usize,
    /// Number of slots the caller must provide.
    n_slots: usize,
}

/// A problem on one row, before the file name and line are attached (the line
/// buffer is still borrowed when it is found).
enum Fault {
    TooFew { column: usize, found: usize },
    TooMany { found: usize },
    NotANumber { column: usize, text: String },
    NotFinite { column: usize, text: String },
    Blank { column: usize },
}

/// Streaming strict CSV reader writing each row's numbers into slots.
#[derive(Debug)]
pub(crate) struct Engine<R> {
    src: LineSource<R>,
    layout: Layout,
    prev_time: f64,
    /// Line number of the header.
    header_line: u64,
    /// Set after the first error: the reader then yields nothing more, because
    /// rows past a broken one cannot be trusted to be in sequence.
    finished: bool,
}

impl<R: Read> Engine<R> {
    /// Reads the header of `reader` (named `file` in errors) and lays out the columns.
    pub(crate) fn new(file: PathBuf, reader: R, wanted: &Wanted<'_>) -> Result<Self, RecordingError> {
        let mut src = LineSource::new(file, reader);
        let first = src.next_line()?;
        let header = match first {
            Some(h) => h.to_vec(),
            None => {
                return Err(RecordingError::NoHeader { file: src.file().to_path_buf(), line: src.line() });
            }
        };
        let header_line = src.line();
        let layout = Layout::new(src.file(), header_line, &header, wanted)?;
        Ok(Self { src, layout, prev_time: f64::NEG_INFINITY, header_line, finished: false })
    }

    /// Header names in file order.
    pub(crate) fn names(&self) -> &[String] {
        &self.layout.names
    }

    /// Line number of the header.
    pub(crate) fn header_line(&self) -> u64 {
        self.header_line
    }

    /// Header columns the reader does not parse.
    pub(crate) fn ignored(&self) -> &[String] {
        &self.layout.ignored
    }

    /// Drop (and report) a last data line without a line break
    /// ([`crate::RowKind::DROP_UNTERMINATED_LAST_LINE`]).
    pub(crate) fn drop_unterminated_last_line(&mut self) {
        self.src.drop_unterminated_last_line();
    }

    /// `t_s` of the row read last (−∞ before the first).
    pub(crate) fn last_time(&self) -> f64 {
        self.prev_time
    }

    /// Stop yielding rows (after an error found by the caller).
    pub(crate) fn finish(&mut self) {
        self.finished = true;
    }

    /// Blank lines skipped so far and the first one's line number.
    pub(crate) fn blank_lines(&self) -> (u64, Option<u64>) {
        self.src.blank_lines()
    }

    /// Line number of the unterminated last line dropped, if any.
    pub(crate) fn dropped_unterminated(&self) -> Option<u64> {
        self.src.dropped_unterminated()
    }

    /// What the reader skipped or dropped without an error (blank lines, an
    /// unterminated last line), one sentence each naming the file; also logged
    /// as warnings when the end of the file is reached.
    pub(crate) fn notices(&self) -> Vec<String> {
        let file = self.file().display();
        let mut out = Vec::new();
        if let (n @ 1.., Some(first)) = self.blank_lines() {
            out.push(format!(
                "{file}: {n} blank line{} skipped (the first is line {first}); blank lines are ignored (docs/formats.md)",
                if n == 1 { "" } else { "s" }
            ));
        }
        if let Some(line) = self.dropped_unterminated() {
            out.push(format!(
                "{file}:{line}: last line has no line break, dropped: a recorder that stopped mid-row may \
                 have cut its last number short (docs/formats.md)"
            ));
        }
        out
    }

    /// Number of slots [`Engine::next_into`] fills.
    pub(crate) fn n_slots(&self) -> usize {
        self.layout.n_slots
    }

    /// The file name used in errors.
    pub(crate) fn file(&self) -> &Path {
        self.src.file()
    }

    /// Physical number of the line read last.
    pub(crate) fn line(&self) -> u64 {
        self.src.line()
    }

    /// Parses the next row into `slots` (length [`Engine::n_slots`]); a blank
    /// optional field leaves NaN (NaN is never accepted from the file, so it is
    /// an unambiguous "absent"). `None` at the end or after an error.
    pub(crate) fn next_into(&mut self, slots: &mut [f64]) -> Option<Result<(), RecordingError>> {
        if self.finished {
            return None;
        }
        let result = self.read_row(slots);
        match result {
            Ok(true) => Some(Ok(())),
            Ok(false) => {
                self.finished = true;
                for notice in self.notices() {
                    tracing::warn!("{notice}");
                }
                None
            }
            Err(e) => {
                self.finished = true;
                Some(Err(e))
            }
        }
    }

    fn read_row(&mut self, slots: &mut [f64]) -> Result<bool, RecordingError> {
        let Some(line) = self.src.next_line()? else { return Ok(false) };
        if let Err(fault) = self.layout.parse(line, slots) {
            return Err(self.fault_error(fault));
        }
        let t = slots[self.layout.time_slot];
        if t.abs() > MAX_TIME_S {
            return Err(RecordingError::TimeOutOfRange {
                file: self.file().to_path_buf(),
                line: self.line(),
                column: TIME_COLUMN.to_owned(),
                time: t,
                limit: MAX_TIME_S,
            });
        }
        if t <= self.prev_time {
            return Err(RecordingError::TimeNotIncreasing {
                file: self.file().to_path_buf(),
                line: self.line(),
                column: TIME_COLUMN.to_owned(),
                previous: self.prev_time,
                time: t,
            });
        }
        self.prev_time = t;
        Ok(true)
    }

    fn fault_error(&self, fault: Fault) -> RecordingError {
        let file = self.file().to_path_buf();
        let line = self.line();
        let names = &self.layout.names;
        let expected = names.len();
        match fault {
            Fault::TooFew { column, found } => {
                RecordingError::TooFewFields { file, line, column: names[column].clone(), expected, found }
            }
            Fault::TooMany { found } => RecordingError::TooManyFields { file, line, expected, found },
            Fault::NotANumber { column, text } => {
                RecordingError::NotANumber { file, line, column: names[column].clone(), text }
            }
            Fault::NotFinite { column, text } => {
                RecordingError::NotFinite { file, line, column: names[column].clone(), text }
            }
            Fault::Blank { column } => {
                RecordingError::BlankField { file, line, column: names[column].clone() }
            }
        }
    }
}

impl Layout {
    fn new(file: &Path, line: u64, header: &[u8], wanted: &Wanted<'_>) -> Result<Self, RecordingError> {
        let text = std::str::from_utf8(header)
            .map_err(|_| RecordingError::HeaderNotUtf8 { file: file.to_path_buf(), line })?;
        let mut names: Vec<String> = Vec::new();
        let mut index: HashMap<&str, usize> = HashMap::new();
        for (i, raw) in text.split(',').enumerate() {
            let name = raw.trim_matches([' ', '\t']);
            if name.is_empty() {
                return Err(RecordingError::EmptyColumnName {
                    file: file.to_path_buf(),
                    line,
                    position: i + 1,
                });
            }
            if index.insert(name, i).is_some() {
                return Err(RecordingError::DuplicateColumn {
                    file: file.to_path_buf(),
                    line,
                    column: name.to_owned(),
                });
            }
            names.push(name.to_owned());
        }
        let missing = |column: &str| RecordingError::MissingColumn {
            file: file.to_path_buf(),
            line,
            column: column.to_owned(),
        };
        let n = names.len();
        let mut nan_ok = vec![false; n];
        let (slot_of, required, n_slots, time_slot) = match wanted {
            Wanted::Known(columns) => {
                let mut slot_of = vec![IGNORED; n];
                let mut required = vec![false; n];
                for (slot, c) in columns.iter().enumerate() {
                    match index.get(c.name) {
                        Some(&i) => {
                            slot_of[i] = slot;
                            required[i] = c.required;
                            nan_ok[i] = c.nan_is_fault;
                        }
                        None if c.required => return Err(missing(c.name)),
                        None => {}
                    }
                }
                let time_slot = columns.iter().position(|c| c.name == TIME_COLUMN && c.required);
                let Some(time_slot) = time_slot else { return Err(missing(TIME_COLUMN)) };
                (slot_of, required, columns.len(), time_slot)
            }
            Wanted::All { required: names_required } => {
                let mut required = vec![false; n];
                for name in std::iter::once(&TIME_COLUMN).chain(names_required.iter()) {
                    let &i = index.get(name).ok_or_else(|| missing(name))?;
                    required[i] = true;
                }
                let time_slot = index.get(TIME_COLUMN).copied().ok_or_else(|| missing(TIME_COLUMN))?;
                ((0..n).collect(), required, n, time_slot)
            }
        };
        let ignored =
            names.iter().zip(&slot_of).filter(|&(_, &s)| s == IGNORED).map(|(n, _)| n.clone()).collect();
        Ok(Self { names, slot_of, required, nan_ok, ignored, time_slot, n_slots })
    }

    /// Splits one content line on commas and parses the wanted fields.
    fn parse(&self, line: &[u8], slots: &mut [f64]) -> Result<(), Fault> {
        slots.fill(f64::NAN);
        let n = self.slot_of.len();
        let mut rest = line;
        for col in 0..n {
            let slot = self.slot_of[col];
            let (field, next) = if slot == IGNORED { (None, split_field(rest).1) } else { take_number(rest) };
            match (next, col + 1 == n) {
                (None, false) => return Err(Fault::TooFew { column: col + 1, found: col + 1 }),
                (Some(_), true) => {
                    let found = line.iter().filter(|&&b| b == b',').count() + 1;
                    return Err(Fault::TooMany { found });
                }
                _ => {}
            }
            match field {
                None => {}
                Some(Field::Value(v)) => slots[slot] = v,
                Some(Field::Blank) if self.required[col] => return Err(Fault::Blank { column: col }),
                Some(Field::Blank) => {}
                Some(Field::NotANumber(t)) => {
                    return Err(Fault::NotANumber { column: col, text: error_text(t) });
                }
                Some(Field::NotFinite(t)) if self.nan_ok[col] && t.eq_ignore_ascii_case(b"nan") => {
                    slots[slot] = f64::NAN;
                }
                Some(Field::NotFinite(t)) => {
                    return Err(Fault::NotFinite { column: col, text: error_text(t) });
                }
            }
            if let Some(next) = next {
                rest = next;
            }
        }
        Ok(())
    }
}

/// One parsed field.
enum Field<'a> {
    Value(f64),
    Blank,
    NotANumber(&'a [u8]),
    NotFinite(&'a [u8]),
}

/// Parses the number at the start of `rest`; also returns what follows its
/// comma (`None` if the line ends). Fast path: one pass, the parser itself
/// finds the end of the number and only a comma or the line end may follow
/// (after blanks) — exactly the fields a whole-field parse would accept.
/// Anything else (blank, malformed) goes through the slow path that splits
/// the field first, so that the error can quote it.
fn take_number(rest: &[u8]) -> (Option<Field<'_>>, Option<&[u8]>) {
    let s = skip_blanks(rest);
    if let Ok((v, used)) = fast_float2::parse_partial::<f64, _>(s) {
        let after = skip_blanks(&s[used..]);
        let next = match after.split_first() {
            None => Some(None),
            Some((b',', tail)) => Some(Some(tail)),
            Some(_) => None,
        };
        if let Some(next) = next {
            let field = if v.is_finite() { Field::Value(v) } else { Field::NotFinite(&s[..used]) };
            return (Some(field), next);
        }
    }
    let (field, next) = split_field(rest);
    let f = trim(field);
    let parsed = if f.is_empty() {
        Field::Blank
    } else {
        match fast_float2::parse::<f64, _>(f) {
            Ok(v) if v.is_finite() => Field::Value(v),
            Ok(_) => Field::NotFinite(f),
            Err(_) => Field::NotANumber(f),
        }
    };
    (Some(parsed), next)
}

/// The field at the start of `rest` and what follows its comma (`None` at the line end).
fn split_field(rest: &[u8]) -> (&[u8], Option<&[u8]>) {
    match rest.iter().position(|&b| b == b',') {
        Some(i) => (&rest[..i], Some(&rest[i + 1..])),
        None => (rest, None),
    }
}

/// Skips leading spaces and tabs.
fn skip_blanks(mut f: &[u8]) -> &[u8] {
    while let [b' ' | b'\t', tail @ ..] = f {
        f = tail;
    }
    f
}

/// Strips spaces and tabs around a field.
fn trim(mut f: &[u8]) -> &[u8] {
    while let [b' ' | b'\t', tail @ ..] = f {
        f = tail;
    }
    while let [head @ .., b' ' | b'\t'] = f {
        f = head;
    }
    f
}

/// Generic table reader: every column of the file parsed as a number, for tools
/// that want columns by name (reports over `nav.csv`, `estimates.csv`).
///
/// Not an `Iterator` because each row borrows the reader's buffer (no
/// allocation per row): use `while let Some(row) = reader.next_row() { … }`.
#[derive(Debug)]
pub struct TableReader<R = std::fs::File> {
    engine: Engine<R>,
    index: HashMap<String, usize>,
    values: Vec<f64>,
}

impl TableReader<std::fs::File> {
    /// Opens `path`; `required` columns (and `t_s`, always) must be present and filled.
    ///
    /// # Errors
    /// The file cannot be opened, or its header is invalid.
    pub fn open(path: impl AsRef<Path>, required: &[&str]) -> Result<Self, RecordingError> {
        let path = path.as_ref();
        let file = std::fs::File::open(path)
            .map_err(|source| RecordingError::Open { file: path.to_path_buf(), source })?;
        Self::from_reader(path, file, required)
    }
}

impl<R: Read> TableReader<R> {
    /// Reads from `reader`, naming it `file` in errors.
    ///
    /// # Errors
    /// The header is missing or invalid, or lacks a required column.
    pub fn from_reader(
        file: impl Into<PathBuf>,
        reader: R,
        required: &[&str],
    ) -> Result<Self, RecordingError> {
        let engine = Engine::new(file.into(), reader, &Wanted::All { required })?;
        let index = engine.names().iter().enumerate().map(|(i, n)| (n.clone(), i)).collect();
        let values = vec![f64::NAN; engine.n_slots()];
        Ok(Self { engine, index, values })
    }

    /// Header names in file order (the order of each row's values).
    #[must_use]
    pub fn columns(&self) -> &[String] {
        self.engine.names()
    }

    /// Position of column `name` in each row's values.
    #[must_use]
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.index.get(name).copied()
    }

    /// The next row's values in header order; NaN marks a blank field in a
    /// non-required column. `None` at the end of the file or after an error.
    pub fn next_row(&mut self) -> Option<Result<&[f64], RecordingError>> {
        match self.engine.next_into(&mut self.values)? {
            Ok(()) => Some(Ok(&self.values)),
            Err(e) => Some(Err(e)),
        }
    }

    /// Physical line number of the row returned last.
    #[must_use]
    pub fn line(&self) -> u64 {
        self.engine.line()
    }

    /// Line number of the header.
    #[must_use]
    pub fn header_line(&self) -> u64 {
        self.engine.header_line()
    }

    /// The file name used in errors.
    #[must_use]
    pub fn file(&self) -> &Path {
        self.engine.file()
    }
}

#[cfg(test)]
mod tests {
    use super::trim;

    #[test]
    fn trim_strips_spaces_and_tabs_only() {
        assert_eq!(trim(b" \t1.5 \t"), b"1.5");
        assert_eq!(trim(b"   "), b"");
        assert_eq!(trim(b"\x0b1"), b"\x0b1");
    }
}
