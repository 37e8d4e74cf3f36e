//! `runs.csv`: appended and flushed per environment, read back for `--resume`, rewritten
//! sorted at the end so that equal seeds give byte-identical files.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::Path;

use crate::error::StudyError;

/// `text` up to and including its last newline: what a killed writer left complete.
fn complete_lines(text: &str) -> &str {
    text.rfind('\n').map_or("", |k| &text[..=k])
}

/// Reads the rows of a runs file (a truncated last line from a killed run is dropped): the
/// study's [`RunRow`](crate::RunRow)s or the map runner's rows.
pub fn read_rows<R: serde::de::DeserializeOwned>(path: &Path) -> Result<Vec<R>, StudyError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| StudyError::Io(format!("{}: {e}", path.display())))?;
    parse_rows(&text, &path.display().to_string())
}

/// The rows of runs.csv text from `source` (named in errors); a truncated last line is dropped.
pub fn parse_rows<R: serde::de::DeserializeOwned>(
    text: &str,
    source: &str,
) -> Result<Vec<R>, StudyError> {
    let complete = complete_lines(text);
    let mut rdr = csv::Reader::from_reader(complete.as_bytes());
    let mut rows = Vec::new();
    for (i, r) in rdr.deserialize::<R>().enumerate() {
        rows.push(r.map_err(|e| StudyError::Io(format!("{source}: row {}: {e}", i + 2)))?);
    }
    Ok(rows)
}

/// Appends rows to a CSV file, writing the header when the file is new, flushing each batch.
pub struct RowAppender {
    file: File,
    header: bool,
}

impl RowAppender {
    /// Opens (creating) `path` for appending.
    pub fn open(path: &Path) -> Result<Self, StudyError> {
        let io = |e: std::io::Error| StudyError::Io(format!("{}: {e}", path.display()));
        let mut has_rows = false;
        if path.exists() {
            // Drop a partial last line left by a killed run.
            let text = std::fs::read_to_string(path).map_err(io)?;
            let complete = complete_lines(&text);
            if complete.len() != text.len() {
                std::fs::write(path, complete).map_err(io)?;
            }
            has_rows = !complete.is_empty();
        }
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(io)?;
        Ok(RowAppender {
            file,
            header: !has_rows,
        })
    }

    /// Appends and flushes (any row type: the study's and the map runner's).
    pub fn append<R: serde::Serialize>(&mut self, rows: &[R]) -> Result<(), StudyError> {
        let mut w = csv::WriterBuilder::new()
            .has_headers(self.header)
            .from_writer(Vec::new());
        for r in rows {
            w.serialize(r).map_err(|e| StudyError::Io(e.to_string()))?;
        }
        let bytes = w.into_inner().map_err(|e| StudyError::Io(e.to_string()))?;
        self.header = false;
        self.file
            .write_all(&bytes)
            .and_then(|_| self.file.flush())
            .map_err(|e| StudyError::Io(e.to_string()))
    }
}

/// Writes all rows (header first) to `path`, replacing it atomically.
pub fn write_rows<R: serde::Serialize>(path: &Path, rows: &[R]) -> Result<(), StudyError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|e| StudyError::Io(e.to_string()))?;
    }
    let bytes = w.into_inner().map_err(|e| StudyError::Io(e.to_string()))?;
    let tmp = path.with_extension("csv.tmp");
    std::fs::write(&tmp, bytes)
        .and_then(|_| std::fs::rename(&tmp, path))
        .map_err(|e| StudyError::Io(format!("{}: {e}", path.display())))
}
