//! `apfplan batch`: scenarios x sweep points x methods planned on every core, resumable and
//! shardable, into `results.csv`, `summary.md` and plots (docs/formats.md section 7); with
//! `--merge`, the shards' results joined into one.

use std::collections::{HashMap, HashSet};
use std::fs::File;
use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result};
use clap::Args;

use super::console::{bar, emit_json, say, warn};
use super::{Common, InputError};
use crate::batch::exec::Exec;
use crate::batch::job::Input;
use crate::batch::results::{self, Journal};
use crate::batch::row::{Key, Row};
use crate::batch::spec::{self, Method, Plan, Shard, Sweep};
use crate::batch::{check_failed, write_reports};

/// The flags of `apfplan batch`.
#[derive(Debug, Args)]
pub struct BatchArgs {
    /// Scenario files and folders (a folder's *.toml files, sorted by name); with --merge,
    /// the output folders (or results.csv files) of the shards.
    #[arg(required = true, value_name = "SCENARIO_OR_DIR")]
    inputs: Vec<PathBuf>,
    /// The methods, comma-separated, each row in this order.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "traditional,improved",
        conflicts_with = "merge"
    )]
    method: Vec<Method>,
    /// A dotted scenario key and its values (TOML: 0.5, 200, "sdc"), set in the file before it
    /// is validated; several --sweep flags make their Cartesian product.
    #[arg(long, value_name = "KEY=V1,V2,...", value_parser = spec::parse_sweep, conflicts_with = "merge")]
    sweep: Vec<Sweep>,
    /// Output folder (results.csv, summary.md, arrival.svg, j-ratio.svg, plans/).
    #[arg(long, value_name = "DIR", default_value = "out/batch")]
    out: PathBuf,
    /// Run only the jobs whose index is I modulo N (0 <= I < N), for a job array.
    #[arg(long, value_name = "I/N", value_parser = spec::parse_shard, conflicts_with = "merge")]
    shard: Option<Shard>,
    /// Join the results of shards (the inputs are their output folders) into --out.
    #[arg(long)]
    merge: bool,
    /// Also write each plan's samples as plans/<scenario>-p<point>-<method>.csv.
    #[arg(long, conflicts_with = "merge")]
    keep: bool,
    /// Threads [default: every core].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    jobs: Option<u16>,
    #[command(flatten)]
    pub(super) common: Common,
}

/// What a finished batch did, printed with `--json`.
#[derive(serde::Serialize)]
struct Report<'a> {
    out: &'a str,
    rows: usize,
    ran: usize,
    skipped: usize,
    failed: usize,
}

/// Runs the batch (or the merge).
pub fn run(args: &BatchArgs) -> Result<()> {
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create the output folder `{}`", args.out.display()))?;
    let _lock = lock(&args.out)?;
    if args.merge {
        return merge(args);
    }
    let files = spec::scenario_files(&args.inputs).map_err(InputError)?;
    let plan = Plan::new(files, args.sweep.clone(), &dedup(&args.method));
    let keys = plan.keys();
    let csv = args.out.join("results.csv");
    let held = held_rows(args, &csv, &keys)?;
    let inputs: Vec<Input> = plan.files.iter().map(|p| Input::read(p)).collect();
    let key_of = |j: &spec::Job| -> Key {
        let i = &inputs[j.file];
        (
            i.shown.clone(),
            i.hash.clone(),
            plan.points[j.point].clone(),
            j.method.name().to_owned(),
        )
    };
    let index: HashMap<Key, usize> = plan.jobs.iter().map(|j| (key_of(j), j.index)).collect();
    let held_rows = drop_stale(args, held, &inputs);
    // Rows that ran are kept; a failed row is run again (its cause may be gone).
    let done: HashSet<Key> = held_rows
        .iter()
        .filter(|r| !r.failed())
        .map(Row::key)
        .collect();
    let todo: Vec<&spec::Job> = plan
        .jobs
        .iter()
        .filter(|j| args.shard.is_none_or(|s| s.holds(j.index)))
        .filter(|j| !done.contains(&key_of(j)))
        .collect();
    let rerun: HashSet<Key> = todo.iter().map(|j| key_of(j)).collect();
    let kept: Vec<Row> = held_rows
        .into_iter()
        .filter(|r| !rerun.contains(&r.key()))
        .collect();
    let skipped = kept.iter().filter(|r| index.contains_key(&r.key())).count();
    if skipped > 0 {
        say(
            args.common,
            &format!(
                "{} already in `{}`: skipped",
                crate::report::count(skipped, "row", "rows"),
                csv.display()
            ),
        );
    }
    let mut journal = Journal::start(&csv, &keys, &kept)?;
    let keep = args.keep.then(|| args.out.join("plans"));
    let threads = args.jobs.map_or_else(
        || std::thread::available_parallelism().map_or(1, std::num::NonZero::get),
        usize::from,
    );
    let pb = progress(args.common, todo.len());
    let exec = Exec {
        plan: &plan,
        inputs: &inputs,
        threads,
        memory_budget: args.common.memory_budget_bytes(),
        keep,
    };
    let new = exec.run(&todo, &mut journal, &pb)?;
    pb.finish_and_clear();
    drop(journal);
    let ran = new.len();
    let rows = study_order(kept.into_iter().chain(new).collect(), &index);
    finish(args, &keys, &rows, ran, skipped)
}

/// The rows `csv` holds (none when it does not exist), refused when they are of a study with
/// other sweep keys; a torn last line is left out with a warning.
fn held_rows(args: &BatchArgs, csv: &Path, keys: &[String]) -> Result<Vec<Row>> {
    let held = results::read(csv).map_err(InputError)?.unwrap_or_default();
    if !held.rows.is_empty() && held.keys != keys {
        return Err(InputError(format!(
            "`{}` holds a study with the sweep keys {:?}, not {:?}; choose another --out",
            csv.display(),
            held.keys,
            keys
        ))
        .into());
    }
    if held.ignored > 0 {
        warn(
            args.common,
            &[format!(
                "{} of `{}` held no whole row (a killed run's last line): run again",
                crate::report::count(held.ignored, "line", "lines"),
                csv.display()
            )],
        );
    }
    Ok(held.rows)
}

/// `rows` without those of a scenario file of this study that has changed since they ran
/// (they are stale: their jobs run again), with a warning.
fn drop_stale(args: &BatchArgs, rows: Vec<Row>, inputs: &[Input]) -> Vec<Row> {
    let hashes: HashMap<&str, &str> = inputs
        .iter()
        .map(|i| (i.shown.as_str(), i.hash.as_str()))
        .collect();
    let (stale, fresh): (Vec<Row>, Vec<Row>) = rows.into_iter().partition(|r| {
        hashes
            .get(r.scenario.as_str())
            .is_some_and(|h| *h != r.hash)
    });
    if !stale.is_empty() {
        warn(
            args.common,
            &[format!(
                "dropped {} of scenario files changed since they ran; their jobs run again",
                crate::report::count(stale.len(), "row", "rows")
            )],
        );
    }
    fresh
}

/// The progress bar of `len` rows, with the elapsed time and an ETA (hidden unless stderr
/// is a terminal and neither `--quiet` nor `--json` is given).
fn progress(common: Common, len: usize) -> indicatif::ProgressBar {
    let pb = bar(common, "planning");
    pb.set_length(len as u64);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{msg} [{bar:40}] {pos}/{len} rows [{elapsed}, ETA {eta}]",
    ) {
        pb.set_style(style.progress_chars("=> "));
    }
    pb
}

/// Writes the reports, says what was done and fails with exit 4 if a row failed.
fn finish(
    args: &BatchArgs,
    keys: &[String],
    rows: &[Row],
    ran: usize,
    skipped: usize,
) -> Result<()> {
    let files = write_reports(&args.out, keys, rows)?;
    let failed = rows.iter().filter(|r| r.failed()).count();
    say(
        args.common,
        &format!(
            "{} ({ran} run, {skipped} skipped, {failed} failed); wrote {} to {}",
            crate::report::count(rows.len(), "row", "rows"),
            crate::report::count(files, "file", "files"),
            args.out.display()
        ),
    );
    if args.common.json && failed == 0 {
        let out = args.out.display().to_string();
        let report = Report {
            out: &out,
            rows: rows.len(),
            ran,
            skipped,
            failed,
        };
        let mut s = serde_json::to_string_pretty(&report).context("cannot encode JSON")?;
        s.push('\n');
        emit_json(&s)?;
    }
    check_failed(&args.out, rows)
}

/// The rows of this study first, by their job index in it; then rows a previous run recorded
/// for jobs this study does not name, in their recorded order.
fn study_order(rows: Vec<Row>, index: &HashMap<Key, usize>) -> Vec<Row> {
    let (mut ours, theirs): (Vec<Row>, Vec<Row>) =
        rows.into_iter().partition(|r| index.contains_key(&r.key()));
    for r in &mut ours {
        r.job = index[&r.key()];
    }
    ours.sort_by_key(|r| r.job);
    ours.extend(theirs);
    ours
}

/// `--merge`: every input's `results.csv` (the same sweep keys) joined, in the study's order.
fn merge(args: &BatchArgs) -> Result<()> {
    let mut keys: Option<Vec<String>> = None;
    let mut rows = Vec::new();
    for input in &args.inputs {
        let csv = if input.is_dir() {
            input.join("results.csv")
        } else {
            input.clone()
        };
        let held = results::read(&csv)
            .map_err(InputError)?
            .ok_or_else(|| InputError(format!("`{}` does not exist", csv.display())))?;
        match &keys {
            Some(k) if *k != held.keys => {
                return Err(InputError(format!(
                    "`{}` has the sweep keys {:?}, the first shard {k:?}: shards of one study \
                     have the same",
                    csv.display(),
                    held.keys
                ))
                .into());
            }
            _ => keys = Some(held.keys.clone()),
        }
        rows.extend(held.rows);
    }
    let keys = keys.unwrap_or_default();
    let rows = results::ordered(rows);
    finish(args, &keys, &rows, 0, 0)
}

/// The methods without repeats, in the order given.
fn dedup(methods: &[Method]) -> Vec<Method> {
    let mut out = Vec::new();
    for &m in methods {
        if !out.contains(&m) {
            out.push(m);
        }
    }
    out
}

/// An exclusive lock on `out/.apfplan-batch-lock` for the whole run: two batches into one
/// folder would mix their rows.
fn lock(out: &Path) -> Result<File> {
    let path = out.join(".apfplan-batch-lock");
    let file = File::options()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .with_context(|| format!("cannot open `{}`", path.display()))?;
    match file.try_lock() {
        Ok(()) => Ok(file),
        Err(std::fs::TryLockError::WouldBlock) => Err(InputError(format!(
            "another batch is writing to `{}`; wait for it or choose another --out",
            out.display()
        ))
        .into()),
        Err(std::fs::TryLockError::Error(e)) => {
            Err(anyhow::Error::from(e).context(format!("cannot lock `{}`", path.display())))
        }
    }
}
