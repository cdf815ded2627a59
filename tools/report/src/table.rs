//! Numeric CSV tables (nav.csv, truth.csv, estimates.csv, truth_sensors.csv)
//! read whole, by column name, through the project's one strict CSV engine,
//! `recording::TableReader` (its errors name file, line and column).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use recording::TableReader;

use crate::error::ReportError;

/// The time column of every file.
pub const TIME_COLUMN: &str = recording::TIME_COLUMN;

/// A numeric CSV file held column by column.
#[derive(Debug)]
pub(crate) struct Table {
    file: PathBuf,
    header_line: u64,
    index: HashMap<String, usize>,
    /// Per header column: the values, NaN where an optional field was blank.
    columns: Vec<Vec<f64>>,
    /// Per row: its physical line number.
    lines: Vec<u64>,
}

impl Table {
    /// Reads `path`; `required` columns (and `t_s`) must be in the header and
    /// filled on every row (checked by the reader, with `t_s` strictly increasing).
    pub(crate) fn read(path: &Path, required: &[&str]) -> Result<Self, ReportError> {
        let mut reader = TableReader::open(path, required)?;
        let index: HashMap<String, usize> =
            reader.columns().iter().enumerate().map(|(i, n)| (n.clone(), i)).collect();
        let mut columns = vec![Vec::new(); index.len()];
        let mut lines = Vec::new();
        while let Some(row) = reader.next_row() {
            for (col, &v) in columns.iter_mut().zip(row?) {
                col.push(v);
            }
            lines.push(reader.line());
        }
        if lines.is_empty() {
            return Err(ReportError::NoRows { file: path.to_path_buf() });
        }
        Ok(Self { file: path.to_path_buf(), header_line: reader.header_line(), index, columns, lines })
    }

    /// The file name used in errors.
    pub(crate) fn file(&self) -> &Path {
        &self.file
    }

    /// Number of data rows (at least one).
    pub(crate) fn len(&self) -> usize {
        self.lines.len()
    }

    /// Physical line of data row `i`.
    pub(crate) fn line(&self, i: usize) -> u64 {
        self.lines[i]
    }

    /// The time column `t_s` \[s\], strictly increasing (the reader checks it).
    pub(crate) fn time(&self) -> &[f64] {
        // t_s is always required by the reader, so the index has it.
        self.index.get(TIME_COLUMN).map_or(&[], |&c| &self.columns[c])
    }

    /// Column `name`; a blank field is an error naming its line, because every
    /// column the report uses must be filled on every row.
    pub(crate) fn column(&self, name: &str) -> Result<Vec<f64>, ReportError> {
        let Some(&c) = self.index.get(name) else {
            return Err(ReportError::MissingColumn {
                file: self.file.clone(),
                line: self.header_line,
                column: name.to_owned(),
            });
        };
        let values = &self.columns[c];
        if let Some(i) = values.iter().position(|v| v.is_nan()) {
            return Err(ReportError::NotANumber {
                file: self.file.clone(),
                line: self.lines[i],
                column: name.to_owned(),
                text: String::new(),
            });
        }
        Ok(values.clone())
    }

    /// Column `name` if the header has it.
    pub(crate) fn optional_column(&self, name: &str) -> Result<Option<Vec<f64>>, ReportError> {
        if self.index.contains_key(name) { self.column(name).map(Some) } else { Ok(None) }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;

    fn table(text: &str, required: &[&str]) -> Result<Table, ReportError> {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("nav.csv");
        std::fs::write(&p, text).unwrap();
        Table::read(&p, required)
    }

    #[test]
    fn reads_columns_by_name_and_skips_comments() {
        let t = table("# run 7\nt_s, b ,a\n0,1,2\n\n# mid\n1.5,3,4\n", &["a"]).unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t.time(), &[0.0, 1.5]);
        assert_eq!(t.column("a").unwrap(), vec![2.0, 4.0]);
        assert_eq!(t.column("b").unwrap(), vec![1.0, 3.0]);
        assert_eq!(t.line(1), 6);
        assert!(t.optional_column("c").unwrap().is_none());
    }

    #[test]
    fn errors_name_file_line_and_column() {
        let e = table("t_s,x\n0,1\n", &["lat_deg"]).unwrap_err().to_string();
        assert!(e.contains("nav.csv:1") && e.contains("column lat_deg"), "{e}");
        let e = table("t_s,x\n0,1\n1,\n", &[]).unwrap().column("x").unwrap_err().to_string();
        assert!(e.contains("nav.csv:3: column x"), "{e}");
        let e = table("t_s,x\n1,1\n1,2\n", &[]).unwrap_err().to_string();
        assert!(e.contains("nav.csv:3") && e.contains("t_s"), "{e}");
        assert!(matches!(table("t_s,x\n", &[]), Err(ReportError::NoRows { .. })));
    }
}
