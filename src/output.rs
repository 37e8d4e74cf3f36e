//! `runs.csv`: appended and flushed per environment, read back for `--resume`, rewritten
//! sorted at the end so that equal seeds give byte-identical files.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::Path;

use crate::error::StudyError;
use crate::study::RunRow;

/// Reads the rows of a runs file (a truncated last line from a killed run is dropped).
pub fn read_rows(path: &Path) -> Result<Vec<RunRow>, StudyError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| StudyError::Io(format!("{}: {e}", path.display())))?;
    // A run killed mid-write can leave a partial last line; keep only complete lines.
    let complete = match text.rfind('\n') {
        Some(k) => &text[..=k],
        None => "",
    };
    let mut rdr = csv::Reader::from_reader(complete.as_bytes());
    let mut rows = Vec::new();
    for (i, r) in rdr.deserialize::<RunRow>().enumerate() {
        rows.push(
            r.map_err(|e| StudyError::Io(format!("{}: row {}: {e}", path.display(), i + 2)))?,
        );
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
        let exists = path.exists()
            && std::fs::metadata(path)
                .map(|m| m.len() > 0)
                .unwrap_or(false);
        if exists {
            // Drop a partial last line left by a killed run.
            let text = std::fs::read_to_string(path)
                .map_err(|e| StudyError::Io(format!("{}: {e}", path.display())))?;
            if !text.ends_with('\n') {
                let keep = text.rfind('\n').map_or(0, |k| k + 1);
                std::fs::write(path, &text[..keep])
                    .map_err(|e| StudyError::Io(format!("{}: {e}", path.display())))?;
            }
        }
        let exists = exists
            && std::fs::metadata(path)
                .map(|m| m.len() > 0)
                .unwrap_or(false);
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|e| StudyError::Io(format!("{}: {e}", path.display())))?;
        Ok(RowAppender {
            file,
            header: !exists,
        })
    }

    /// Appends and flushes.
    pub fn append(&mut self, rows: &[RunRow]) -> Result<(), StudyError> {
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
pub fn write_rows(path: &Path, rows: &[RunRow]) -> Result<(), StudyError> {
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
