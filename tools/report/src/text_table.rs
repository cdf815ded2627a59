//! A small strict by-name CSV reader for files with **text** columns
//! (`events.csv`: `t_s,kind,detail`), which `recording::TableReader` rejects
//! because it parses every column as a number. Header line, `#` comments and
//! blank lines skipped, `t_s` non-decreasing (events share epochs); a column is parsed as
//! numbers only when asked for. Numeric files go through [`crate::table`].

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::error::ReportError;

use crate::table::TIME_COLUMN;

/// Longest piece of field text kept in an error message.
const MAX_ERROR_TEXT: usize = 64;

/// A CSV file held as text fields, parsed column by column on request.
#[derive(Debug)]
pub(crate) struct TextTable {
    file: PathBuf,
    header_line: u64,
    index: HashMap<String, usize>,
    /// Per row: its physical line number.
    lines: Vec<u64>,
    /// Per row: its fields (trimmed).
    rows: Vec<Vec<String>>,
    /// The parsed, checked time column.
    time: Vec<f64>,
}

/// Strips spaces and tabs around a field.
fn trim(f: &str) -> &str {
    f.trim_matches([' ', '\t', '\r'])
}

impl TextTable {
    /// Reads `path`; `required` columns (and `t_s`) must be in the header.
    pub(crate) fn read(path: &Path, required: &[&str]) -> Result<Self, ReportError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| ReportError::Open { file: path.to_path_buf(), source })?;
        Self::parse(path, &text, required)
    }

    /// Parses `text`, naming it `file` in errors.
    pub(crate) fn parse(file: &Path, text: &str, required: &[&str]) -> Result<Self, ReportError> {
        let mut content = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i as u64 + 1, trim(l)))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let Some((header_line, header)) = content.next() else {
            return Err(ReportError::NoHeader { file: file.to_path_buf() });
        };
        let mut index = HashMap::new();
        for (i, raw) in header.split(',').enumerate() {
            let name = trim(raw);
            let bad = |reason: String| ReportError::BadHeader {
                file: file.to_path_buf(),
                line: header_line,
                reason,
            };
            if name.is_empty() {
                return Err(bad(format!("field {} has an empty column name", i + 1)));
            }
            if index.insert(name.to_owned(), i).is_some() {
                return Err(bad(format!("column {name} appears more than once")));
            }
        }
        for name in std::iter::once(&TIME_COLUMN).chain(required) {
            if !index.contains_key(*name) {
                return Err(ReportError::MissingColumn {
                    file: file.to_path_buf(),
                    line: header_line,
                    column: (*name).to_owned(),
                });
            }
        }
        let n = index.len();
        let mut lines = Vec::new();
        let mut rows = Vec::new();
        for (line, l) in content {
            let fields: Vec<String> = l.split(',').map(|f| trim(f).to_owned()).collect();
            if fields.len() != n {
                return Err(ReportError::FieldCount {
                    file: file.to_path_buf(),
                    line,
                    expected: n,
                    found: fields.len(),
                });
            }
            lines.push(line);
            rows.push(fields);
        }
        if rows.is_empty() {
            return Err(ReportError::NoRows { file: file.to_path_buf() });
        }
        let mut table = Self { file: file.to_path_buf(), header_line, index, lines, rows, time: Vec::new() };
        let time = table.column(TIME_COLUMN)?;
        // An event log (the only text table) has several events at one epoch:
        // time must not go backwards, but may repeat.
        for i in 1..time.len() {
            if time[i] < time[i - 1] {
                return Err(ReportError::TimeNotIncreasing {
                    file: table.file.clone(),
                    line: table.lines[i],
                    previous: time[i - 1],
                    time: time[i],
                });
            }
        }
        table.time = time;
        Ok(table)
    }

    /// Number of data rows (at least one).
    pub(crate) fn len(&self) -> usize {
        self.rows.len()
    }

    /// The time column `t_s` \[s\], non-decreasing.
    pub(crate) fn time(&self) -> &[f64] {
        &self.time
    }

    /// Whether the header has column `name`.
    pub(crate) fn has(&self, name: &str) -> bool {
        self.index.contains_key(name)
    }

    /// Column `name` parsed as finite numbers; errors name file, line and column.
    pub(crate) fn column(&self, name: &str) -> Result<Vec<f64>, ReportError> {
        let Some(&c) = self.index.get(name) else {
            return Err(ReportError::MissingColumn {
                file: self.file.clone(),
                line: self.header_line,
                column: name.to_owned(),
            });
        };
        self.rows
            .iter()
            .zip(&self.lines)
            .map(|(row, &line)| {
                let text = &row[c];
                match text.parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(v),
                    _ => Err(ReportError::NotANumber {
                        file: self.file.clone(),
                        line,
                        column: name.to_owned(),
                        text: text.chars().take(MAX_ERROR_TEXT).collect(),
                    }),
                }
            })
            .collect()
    }

    /// Column `name` as text (trimmed), for columns such as `kind` of events.csv.
    pub(crate) fn text_column(&self, name: &str) -> Result<Vec<&str>, ReportError> {
        let Some(&c) = self.index.get(name) else {
            return Err(ReportError::MissingColumn {
                file: self.file.clone(),
                line: self.header_line,
                column: name.to_owned(),
            });
        };
        Ok(self.rows.iter().map(|row| row[c].as_str()).collect())
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;

    #[test]
    fn reads_columns_by_name_and_skips_comments() {
        let text = "# run 7\nt_s, b ,a,note\n0,1,2,x\n\n# mid\n1.5,3,4,y\n";
        let t = TextTable::parse(Path::new("f.csv"), text, &["a"]).unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t.time(), &[0.0, 1.5]);
        assert_eq!(t.column("a").unwrap(), vec![2.0, 4.0]);
        assert_eq!(t.column("b").unwrap(), vec![1.0, 3.0]);
        // The text column is tolerated until someone asks for it as numbers.
        let e = t.column("note").unwrap_err().to_string();
        assert!(e.contains("f.csv:3") && e.contains("column note"), "{e}");
    }

    #[test]
    fn errors_name_file_line_and_column() {
        let e = TextTable::parse(Path::new("nav.csv"), "t_s,x\n0,1\n", &["lat_deg"]).unwrap_err().to_string();
        assert!(e.contains("nav.csv:1") && e.contains("column lat_deg"), "{e}");
        let e = TextTable::parse(Path::new("nav.csv"), "t_s,x\n0,1\n1,2,3\n", &[]).unwrap_err().to_string();
        assert!(e.contains("nav.csv:3") && e.contains("3 fields"), "{e}");
        let e = TextTable::parse(Path::new("nav.csv"), "t_s,x\n1,1\n0.5,2\n", &[]).unwrap_err().to_string();
        assert!(e.contains("nav.csv:3") && e.contains("t_s"), "{e}");
        // Repeated times are events of one epoch, not an error.
        assert!(TextTable::parse(Path::new("events.csv"), "t_s,x\n1,1\n1,2\n", &[]).is_ok());
        let e =
            TextTable::parse(Path::new("nav.csv"), "t_s,x\n0,nan\n", &[]).unwrap().column("x").unwrap_err();
        assert!(e.to_string().contains("nav.csv:2: column x"), "{e}");
        assert!(matches!(
            TextTable::parse(Path::new("n"), "# only\n", &[]),
            Err(ReportError::NoHeader { .. })
        ));
        assert!(matches!(TextTable::parse(Path::new("n"), "t_s\n", &[]), Err(ReportError::NoRows { .. })));
        assert!(matches!(
            TextTable::parse(Path::new("n"), "t_s,a,a\n", &[]),
            Err(ReportError::BadHeader { .. })
        ));
    }
}
