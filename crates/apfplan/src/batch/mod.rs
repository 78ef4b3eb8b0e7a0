//! `apfplan batch` (docs/formats.md section 7): many scenarios x sweep points x methods planned
//! on a pool of threads into `results.csv`, `summary.md` and two plots, resumable and
//! shardable.
//!
//! * [`spec`]: the scenario files, sweeps, methods and the jobs in their fixed order
//!   (scenario, then sweep point, then method); `--shard I/N` takes the jobs whose index is
//!   `I` modulo `N`.
//! * [`job`]: one job: the sweep point written into the scenario's TOML (layout and comments
//!   kept) before it is validated, loaded, planned on one thread; an error is a row too.
//! * [`row`]: a row of `results.csv` and its line.
//! * [`results`]: the file: a previous run's rows (a torn last line left out), the journal a
//!   run appends whole rows to, the final file in the study's order, replaced atomically.
//! * [`exec`]: the pool of threads.
//! * [`study`]: `summary.md`; [`plots`]: `arrival.svg`, `j-ratio.svg`.

pub mod exec;
pub mod job;
pub mod plots;
pub mod results;
pub mod row;
pub mod spec;
pub mod study;

use std::path::Path;

use anyhow::Result;

use crate::folder;
use row::Row;

/// Some rows of a batch failed (exit 4): their scenario did not load or their planner failed.
/// Every other row ran and every file was written.
#[derive(Debug, thiserror::Error)]
#[error(
    "{failed} of {rows} rows failed (status `error` in `{file}`, the reason in its last column)"
)]
pub struct RowsFailed {
    /// The failed rows.
    pub failed: usize,
    /// All rows.
    pub rows: usize,
    /// `results.csv`.
    pub file: String,
}

/// Writes `results.csv`, `summary.md`, `arrival.svg` and `j-ratio.svg` of `rows` into `out`,
/// each replaced atomically; returns the files' count.
///
/// # Errors
/// A file cannot be written, a plot cannot be drawn.
pub fn write_reports(out: &Path, keys: &[String], rows: &[Row]) -> Result<usize> {
    results::write(&out.join("results.csv"), keys, rows)?;
    folder::write_file(
        &out.join("summary.md"),
        study::markdown(keys, rows).as_bytes(),
    )?;
    let plots = plots::plots(keys, rows)?;
    for (name, svg) in &plots {
        folder::write_file(&out.join(name), svg.as_bytes())?;
    }
    Ok(2 + plots.len())
}

/// `Err(RowsFailed)` if any row of `rows` failed.
///
/// # Errors
/// [`RowsFailed`].
pub fn check_failed(out: &Path, rows: &[Row]) -> Result<()> {
    let failed = rows.iter().filter(|r| r.failed()).count();
    if failed > 0 {
        return Err(RowsFailed {
            failed,
            rows: rows.len(),
            file: out.join("results.csv").display().to_string(),
        }
        .into());
    }
    Ok(())
}
