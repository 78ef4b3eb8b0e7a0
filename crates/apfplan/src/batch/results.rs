//! `results.csv` as a file: what a previous run left in it, the journal a run appends its rows
//! to (one whole line per write, flushed), and the final file in the study's order, replaced
//! atomically.

use std::collections::HashSet;
use std::fs::File;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use super::row::{Key, Row, header, keys_of_header};
use crate::folder;

/// The rows a `results.csv` holds.
#[derive(Debug, Default)]
pub struct Held {
    /// Its sweep keys.
    pub keys: Vec<String>,
    /// Its whole rows, in file order.
    pub rows: Vec<Row>,
    /// Lines left out: a torn last line (a killed run's), a line that is not a row.
    pub ignored: usize,
}

/// Reads `path`: `Ok(None)` when it does not exist.
///
/// # Errors
/// The file cannot be read, or its first line is no header of `results.csv`.
pub fn read(path: &Path) -> Result<Option<Held>, String> {
    let text = match std::fs::read(path) {
        Ok(b) => String::from_utf8_lossy(&b).into_owned(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(format!("cannot read `{}`: {e}", path.display())),
    };
    let mut lines = text.split_inclusive('\n');
    let first = lines.next().unwrap_or_default();
    let keys = keys_of_header(first.trim_end_matches(['\n', '\r'])).ok_or_else(|| {
        format!(
            "`{}` is no results.csv of apfplan batch (its first line is not the header)",
            path.display()
        )
    })?;
    let mut held = Held {
        keys,
        ..Held::default()
    };
    for line in lines {
        // A line without its newline was torn by a kill: the row is run again.
        let row = line
            .strip_suffix('\n')
            .and_then(|l| Row::parse(l.trim_end_matches('\r'), held.keys.len()));
        match row {
            Some(r) => held.rows.push(r),
            None => held.ignored += 1,
        }
    }
    Ok(Some(held))
}

/// The journal: `results.csv` opened for appending, one whole row per write.
pub struct Journal {
    path: PathBuf,
    file: File,
}

impl Journal {
    /// Replaces `path` atomically by the header of `keys` and `rows`, then opens it for
    /// appending.
    ///
    /// # Errors
    /// The file cannot be written or opened.
    pub fn start(
        path: &Path,
        keys: &[String],
        rows: &[Row],
    ) -> Result<Journal, folder::OutputError> {
        write(path, keys, rows)?;
        let file = File::options().append(true).open(path).map_err(|source| {
            folder::OutputError::Write {
                path: path.to_path_buf(),
                source,
            }
        })?;
        Ok(Journal {
            path: path.to_path_buf(),
            file,
        })
    }

    /// Appends `row` in one write and flushes it: a kill leaves the rows before it whole and
    /// at most this one torn (left out and run again by the next run).
    ///
    /// # Errors
    /// The write fails.
    pub fn push(&mut self, row: &Row) -> Result<(), folder::OutputError> {
        self.file
            .write_all(row.to_line().as_bytes())
            .and_then(|()| self.file.flush())
            .map_err(|source| folder::OutputError::Write {
                path: self.path.clone(),
                source,
            })
    }
}

/// The text of `results.csv`: the header of `keys` and `rows`.
pub fn text(keys: &[String], rows: &[Row]) -> String {
    let mut s = header(keys);
    for r in rows {
        s.push_str(&r.to_line());
    }
    s
}

/// Replaces `path` atomically by the header of `keys` and `rows`.
///
/// # Errors
/// The file cannot be written.
pub fn write(path: &Path, keys: &[String], rows: &[Row]) -> Result<(), folder::OutputError> {
    folder::write_file(path, text(keys, rows).as_bytes())
}

/// The rows in the study's order: by job index, then by key (rows a previous run recorded for
/// jobs this run does not name keep their recorded index); one row per key, the first kept.
pub fn ordered(mut rows: Vec<Row>) -> Vec<Row> {
    let mut seen: HashSet<Key> = HashSet::new();
    rows.retain(|r| seen.insert(r.key()));
    rows.sort_by(|a, b| a.job.cmp(&b.job).then_with(|| a.key().cmp(&b.key())));
    rows
}
