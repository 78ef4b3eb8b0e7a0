//! The jobs run on a pool of threads (rayon); each row appended to the journal as it comes,
//! the plans written under `plans/` with `--keep`.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::{Context as _, Result};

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
                // The likely long jobs first, then the short ones fill the threads' last
                // moments: one thread left alone with a long plan at the end is what costs a
                // pool its speed-up. The caller puts the rows back in job order.
                let mut order = todo.to_vec();
                order.sort_by_key(|job| std::cmp::Reverse(expected_cost(job.method)));
                let next = AtomicUsize::new(0);
                pool.scope(|s| {
                    for _ in 0..self.threads {
                        let tx = tx.clone();
                        let (order, next, stop) = (&order, &next, &stop);
                        s.spawn(move |_| {
                            while !stop.load(Ordering::Relaxed) {
                                let Some(&job) = order.get(next.fetch_add(1, Ordering::Relaxed))
                                else {
                                    break;
                                };
                                let (row, plan) = job::run(
                                    self.plan,
                                    job,
                                    &self.inputs[job.file],
                                    self.memory_budget,
                                );
                                let plan = plan.filter(|_| keep.is_some());
                                // The receiver is gone only after a write failed: nothing to do.
                                let _ = tx.send((row, plan, job));
                            }
                        });
                    }
                });
                drop(tx);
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

/// A rank of how long a method's plan usually takes: `auto` runs the improved method and may
/// then run the guided one, the improved method solves LQ problems, the guided one fewer along
/// its guide, the traditional APF none.
fn expected_cost(method: super::spec::Method) -> u8 {
    use super::spec::Method;
    match method {
        Method::Auto => 3,
        Method::Improved => 2,
        Method::Guided => 1,
        Method::Traditional => 0,
    }
}

fn write_plan(dir: &Path, name: &str, plan: &planner::Plan) -> Result<(), folder::OutputError> {
    folder::write_file(&dir.join(name), apfplan::output::plan_csv(plan).as_bytes())
}
