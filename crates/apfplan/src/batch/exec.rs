//! The jobs run on a pool of threads (rayon); each row appended to the journal as it comes,
//! the plans written under `plans/` with `--keep`.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context as _, Result};
use rayon::prelude::*;

use super::job::{self, Input};
use super::results::Journal;
use super::row::Row;
use super::spec::{Job, Plan};
use crate::folder;

/// Where and how the jobs run.
pub struct Exec<'a> {
    /// The study.
    pub plan: &'a Plan,
    /// Its scenario files, read (indexed as [`Plan::files`]).
    pub inputs: &'a [Input],
    /// Threads.
    pub threads: usize,
    /// The memory budget of one plan, bytes.
    pub memory_budget: u64,
    /// `--keep`: the folder the plans go to.
    pub keep: Option<PathBuf>,
}

/// The file of a kept plan: `<scenario file stem>-p<point>-<method>.csv`.
fn kept_name(plan: &Plan, job: &Job) -> String {
    let stem = plan.files[job.file]
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    format!("{stem}-p{}-{}.csv", job.point, job.method.name())
}

impl Exec<'_> {
    /// Runs `todo` on [`Exec::threads`] threads; every row goes to `journal` (and
    /// `progress`) as it is done. Returns the rows in the order they finished.
    ///
    /// # Errors
    /// The thread pool cannot start, a row or a kept plan cannot be written (the jobs not yet
    /// started are then dropped).
    pub fn run(
        &self,
        todo: &[&Job],
        journal: &mut Journal,
        progress: &indicatif::ProgressBar,
    ) -> Result<Vec<Row>> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(self.threads)
            .thread_name(|i| format!("apfplan-batch-{i}"))
            .build()
            .context("cannot start the batch's threads")?;
        let stop = AtomicBool::new(false);
        let (tx, rx) = std::sync::mpsc::channel::<(Row, Option<planner::Plan>, &Job)>();
        let keep = self.keep.as_deref();
        std::thread::scope(|scope| {
            scope.spawn(|| {
                pool.install(|| {
                    todo.par_iter().for_each_with(tx, |tx, &job| {
                        if stop.load(Ordering::Relaxed) {
                            return;
                        }
                        let (row, plan) =
                            job::run(self.plan, job, &self.inputs[job.file], self.memory_budget);
                        let plan = plan.filter(|_| keep.is_some());
                        // The receiver is gone only after a write failed: nothing to do.
                        let _ = tx.send((row, plan, job));
                    });
                });
            });
            let mut rows = Vec::with_capacity(todo.len());
            let result = (|| -> Result<()> {
                for (row, plan, job) in &rx {
                    if let (Some(dir), Some(plan)) = (keep, plan) {
                        write_plan(dir, &kept_name(self.plan, job), &plan)?;
                    }
                    journal.push(&row)?;
                    progress.inc(1);
                    rows.push(row);
                }
                Ok(())
            })();
            if result.is_err() {
                stop.store(true, Ordering::Relaxed);
            }
            drop(rx);
            result.map(|()| rows)
        })
    }
}

fn write_plan(dir: &Path, name: &str, plan: &planner::Plan) -> Result<(), folder::OutputError> {
    folder::write_file(&dir.join(name), apfplan::output::plan_csv(plan).as_bytes())
}
