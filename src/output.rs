//! `runs.csv`, for the study and the map runner alike: appended and flushed per finished
//! problem, read back for `--resume` (a torn last line from a killed run is dropped), and
//! rewritten sorted at the end so that equal seeds give byte-identical files. The Python
//! campaign reads and writes its files through the same functions.

use std::collections::BTreeSet;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::StudyError;
use crate::planners::PlannerKind;
use crate::rows::{Flown, PlannerColumn, Row, RowKey, complete_keys, sort_rows};

/// `text` up to and including its last newline: what a killed writer left complete.
fn complete_lines(text: &str) -> &str {
    text.rfind('\n').map_or("", |k| &text[..=k])
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> StudyError + '_ {
    move |e| StudyError::Io(format!("{}: {e}", path.display()))
}

/// Reads the rows of a runs file (a truncated last line from a killed run is dropped).
pub fn read_rows<K: RowKey>(path: &Path) -> Result<Vec<Row<K>>, StudyError> {
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    parse_rows(&text, &path.display().to_string())
}

/// The rows of runs.csv text from `source` (named in errors); a truncated last line is
/// dropped. Columns are found by name: the key's, `planner`, and the flight's.
pub fn parse_rows<K: RowKey>(text: &str, source: &str) -> Result<Vec<Row<K>>, StudyError> {
    let mut rdr = csv::Reader::from_reader(complete_lines(text).as_bytes());
    let bad = |line: usize, e: csv::Error| StudyError::Io(format!("{source}: row {line}: {e}"));
    let headers = rdr.headers().map_err(|e| bad(1, e))?.clone();
    let moving_columns = headers.iter().any(|h| h == "min_moving_clearance_m");
    let mut rows = Vec::new();
    for (i, rec) in rdr.records().enumerate() {
        let line = i + 2;
        let rec = rec.map_err(|e| bad(line, e))?;
        let key: K = rec.deserialize(Some(&headers)).map_err(|e| bad(line, e))?;
        let p: PlannerColumn = rec.deserialize(Some(&headers)).map_err(|e| bad(line, e))?;
        let mut flight: Flown = rec.deserialize(Some(&headers)).map_err(|e| bad(line, e))?;
        flight.moving_columns = moving_columns;
        rows.push(Row {
            key,
            planner: p.planner,
            flight,
        });
    }
    Ok(rows)
}

/// The CSV text of `rows`, with the header line when `header`.
fn to_csv<K: RowKey>(rows: &[Row<K>], header: bool) -> Result<Vec<u8>, StudyError> {
    let mut w = csv::WriterBuilder::new()
        .has_headers(header)
        .from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|e| StudyError::Io(e.to_string()))?;
    }
    w.into_inner().map_err(|e| StudyError::Io(e.to_string()))
}

/// Appends rows to a CSV file, writing the header when the file is new, flushing each batch.
pub struct RowAppender {
    file: File,
    header: bool,
}

impl RowAppender {
    /// Opens (creating) `path` for appending; a partial last line left by a killed run is
    /// cut off first.
    pub fn open(path: &Path) -> Result<Self, StudyError> {
        let mut has_rows = false;
        if path.exists() {
            let text = std::fs::read_to_string(path).map_err(io_err(path))?;
            let complete = complete_lines(&text);
            if complete.len() != text.len() {
                std::fs::write(path, complete).map_err(io_err(path))?;
            }
            has_rows = !complete.is_empty();
        }
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(io_err(path))?;
        Ok(RowAppender {
            file,
            header: !has_rows,
        })
    }

    /// Appends and flushes.
    pub fn append<K: RowKey>(&mut self, rows: &[Row<K>]) -> Result<(), StudyError> {
        let bytes = to_csv(rows, self.header)?;
        self.header = false;
        self.file
            .write_all(&bytes)
            .and_then(|_| self.file.flush())
            .map_err(|e| StudyError::Io(e.to_string()))
    }
}

/// Writes all rows (header first) to `path`, replacing it atomically.
pub fn write_rows<K: RowKey>(path: &Path, rows: &[Row<K>]) -> Result<(), StudyError> {
    let bytes = to_csv(rows, true)?;
    let tmp = path.with_extension("csv.tmp");
    std::fs::write(&tmp, bytes)
        .and_then(|_| std::fs::rename(&tmp, path))
        .map_err(io_err(path))
}

/// A runs file being written by a study or a map run: what a resumed run keeps, the
/// appender of the rows that finish, and the sorted rewrite at the end.
pub struct RunsFile<K: RowKey> {
    path: PathBuf,
    kept: Vec<Row<K>>,
    done: BTreeSet<K::Id>,
    appender: RowAppender,
}

impl<K: RowKey> RunsFile<K> {
    /// Opens `path`. With `resume`, the rows that `wanted` accepts are kept for the
    /// problems whose rows hold every one of `planners` (a problem cut short is flown
    /// again); without, the file is started afresh.
    pub fn open(
        path: &Path,
        resume: bool,
        planners: &[PlannerKind],
        wanted: impl Fn(&Row<K>) -> bool,
    ) -> Result<Self, StudyError> {
        let mut kept = Vec::new();
        if resume && path.exists() {
            kept = read_rows::<K>(path)?;
            kept.retain(|r| planners.contains(&r.planner) && wanted(r));
        } else if path.exists() {
            std::fs::remove_file(path).map_err(io_err(path))?;
        }
        let done = complete_keys(&kept, planners);
        kept.retain(|r| done.contains(&r.key.id()));
        write_rows(path, &kept)?;
        let appender = RowAppender::open(path)?;
        Ok(RunsFile {
            path: path.to_path_buf(),
            kept,
            done,
            appender,
        })
    }

    /// The problems a resumed run need not fly again.
    pub fn done(&self) -> &BTreeSet<K::Id> {
        &self.done
    }

    /// The rows kept from a previous run.
    pub fn kept(&self) -> &[Row<K>] {
        &self.kept
    }

    /// Appends one finished problem's rows (flushed: a killed run keeps them).
    pub fn append(&mut self, rows: &[Row<K>]) -> Result<(), StudyError> {
        self.appender.append(rows)
    }

    /// Rewrites the file sorted with the kept rows and `new`; returns every row.
    pub fn finish(self, new: Vec<Row<K>>) -> Result<Vec<Row<K>>, StudyError> {
        let mut rows = self.kept;
        rows.extend(new);
        sort_rows(&mut rows);
        write_rows(&self.path, &rows)?;
        Ok(rows)
    }
}
