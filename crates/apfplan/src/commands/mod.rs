//! The subcommands of `apfplan`, one module each, the flags they share ([`Common`]) and the
//! exit status of each class of error ([`ErrorClass`]).

mod batch;
mod check;
mod console;
mod export;
mod fly;
mod generate;
mod plan;
mod probe;
mod table;
mod track;
mod view;

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::{Args, Parser, Subcommand};

use apfplan::scenario::{self, Scenario, ScenarioError};

/// Plan UAV paths with the artificial potential field method improved by optimal control
/// (Chen, Luo, Mei, Yu & Su 2016).
#[derive(Debug, Parser)]
#[command(name = "apfplan", version, propagate_version = true)]
#[command(
    after_help = "Examples:\n  apfplan plan\n  apfplan plan scenarios/paper-example1-a.toml --out out/a\n  apfplan check scenarios/paper-example2.toml\n  apfplan probe scenarios/paper-example1-b.toml --at 300,300,40\n  apfplan export scenarios/paper-example1-b.toml --format qgc-plan\n  apfplan generate trap --seed 2026 --count 100 --out scenes/traps\n  apfplan batch scenes/traps --sweep vehicle.u_max=0.1,1 --out out/study"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Flags every subcommand has.
#[derive(Debug, Args, Clone, Copy)]
pub struct Common {
    /// Print the result as JSON alone on stdout (the report for a person still goes to
    /// stderr); a failed run prints an error object there instead.
    #[arg(long)]
    pub json: bool,
    /// No tables and no progress on stderr (errors are still printed).
    #[arg(long, short)]
    pub quiet: bool,
    /// The memory a plan may need, GiB: a scene whose estimate is larger is refused before
    /// anything is allocated (exit 2, the estimate in the message).
    #[arg(
        long,
        value_name = "GIB",
        default_value_t = 2.0,
        value_parser = parse_budget,
        allow_negative_numbers = true
    )]
    pub memory_budget: f64,
}

impl Common {
    /// `--memory-budget` in bytes.
    pub fn memory_budget_bytes(self) -> u64 {
        // Within [1/1024, 2^20] GiB by the parser, so the product is a whole number of bytes
        // far below 2^63.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let bytes = (self.memory_budget * f64::from(1u32 << 30)).round() as u64;
        bytes
    }
}

/// `--memory-budget`: a finite number of GiB in [1/1024, 2^20] (1 MiB to 1 PiB).
fn parse_budget(s: &str) -> Result<f64, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if x.is_finite() && (1.0 / 1024.0..=f64::from(1u32 << 20)).contains(&x) {
        Ok(x)
    } else {
        Err(format!(
            "must be a number of GiB from 1/1024 (1 MiB) to 1048576, got `{s}`"
        ))
    }
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Plan with the traditional APF and/or the improved method and write CSV, JSON and SVG.
    #[command(
        after_help = "Examples:\n  apfplan plan                       # the built-in paper example 1, start B\n  apfplan plan scenarios/paper-example1-a.toml --method improved --out out/a\n  apfplan plan scenarios/paper-example2.toml --json > summary.json"
    )]
    Plan(plan::PlanArgs),
    /// Plan with the improved method, then fly the 6-DOF quadrotor along the plan.
    #[command(
        after_help = "Examples:\n  apfplan track\n  apfplan track scenarios/paper-example2.toml --out out/ex2"
    )]
    Track(track::TrackArgs),
    /// Plan several scenarios with both methods and print one Markdown table of the results.
    ///
    /// The table goes to stdout and no file is written.
    #[command(
        mut_arg("json", |a| a.help(
            "Print the runs' summaries as one JSON list on stdout instead of the table (nothing \
             else is printed there; a failed run prints an error object instead)"
        )),
        mut_arg("quiet", |a| a.help(
            "No progress on stderr (the table or JSON on stdout and errors are still printed)"
        )),
        after_help = "Examples:\n  apfplan table scenarios/*.toml\n  apfplan table scenarios/paper-example1-a.toml scenarios/paper-example1-b.toml --json"
    )]
    Table(table::TableArgs),
    /// Validate a scenario and report whether its speed and acceleration are guaranteed bounded.
    ///
    /// The appendix theorem of the paper (docs/method.md section 7): its constants, each
    /// hypothesis, and the largest admissible u_max (or why there is none).
    #[command(
        after_help = "Examples:\n  apfplan check scenarios/paper-example1-b.toml\n  apfplan check my-scene.toml --json"
    )]
    Check(check::CheckArgs),
    /// Plan, then write the mission file for the aircraft (QGroundControl .plan, waypoints or
    /// GeoJSON).
    ///
    /// The plan (improved method by default) becomes waypoints within --tolerance of it and
    /// clear of every obstacle and the ground by --margin. Needs the scenario's [geo] origin.
    /// Exit status 3, and nothing written, when the plan does not arrive or passes closer than
    /// the margin away from its start and target.
    #[command(
        after_help = "Examples:\n  apfplan export scenarios/paper-example1-b.toml --format qgc-plan          # out/paper-example1-b/mission.plan\n  apfplan export scenarios/paper-example1-b.toml --format waypoints --out b.waypoints\n  apfplan export scenarios/paper-example1-a.toml --format geojson --tolerance 0.5 --margin 3\n  apfplan export scenarios/paper-example2.toml --format qgc-plan --method auto"
    )]
    Export(export::ExportArgs),
    /// Fly the quadrotor in closed loop through a world that moves, replanning from its
    /// measured state.
    ///
    /// Physics at the scenario's [fly] physics_rate; every replan period the planner replans
    /// with what the [sensor] sees; the tracker follows the newest plan. Writes fly.csv,
    /// obstacles.csv, summary.json and plots. A collision, a timeout or a stuck flight is a
    /// result (exit 0).
    #[command(
        after_help = "Examples:\n  apfplan fly scenarios/moving-crossing.toml\n  apfplan fly scenarios/moving-crossing.toml --method traditional --out out/reactive\n  apfplan fly scenarios/moving-crossing.toml --offline\n  apfplan fly scenarios/moving-popup.toml --replan-period 0.1"
    )]
    Fly(fly::FlyArgs),
    /// Show the field at one point: attraction, each obstacle's repulsion, damping and total.
    ///
    /// Per obstacle (and the ground): its nearest point, the signed distance, whether the point
    /// is inside and whether the repulsion acts.
    #[command(
        after_help = "Examples:\n  apfplan probe scenarios/paper-example1-b.toml --at 300,300,40\n  apfplan probe scenarios/paper-example1-b.toml --at 300,300,40 --velocity 2,1,0 --json"
    )]
    Probe(probe::ProbeArgs),
    /// Write seeded scenario files of a scene family, each with a certificate that a free path
    /// exists.
    ///
    /// The certificate is in the file's comments and what it proves in `description`: for a
    /// static family a polyline from the start to the target, clear by construction; for
    /// traffic a timed path clear of every mover at its true pose; for a swarm a schedule
    /// that flies the UAVs one at a time, each clear of the others waiting. Family options
    /// (`--size`, `--buildings`, `--movers`, `--uavs`, ...) are listed below. The same
    /// family, seed and options give the same bytes.
    #[command(
        after_help = "Examples:\n  apfplan generate trap --seed 2026 --count 100 --out scenes/traps\n  apfplan generate city --seed 1 --count 5 --first 5 --out scenes/city"
    )]
    Generate(generate::GenerateArgs),
    /// Plan many scenarios x sweep points x methods on every core into results.csv,
    /// summary.md and plots; resumable, shardable, mergeable.
    ///
    /// A scenario that does not load or a planner that fails is a row with its error, never
    /// the end of the batch; the exit status is then 4. A rerun skips the rows results.csv
    /// already holds (failed rows are run again).
    #[command(
        mut_arg("memory_budget", |a| a.help(
            "The memory one plan may need, GiB: a plan whose estimate is larger is not run and \
             its row fails with the estimate in its reason"
        )),
        after_help = "Examples:\n  apfplan batch scenes/traps --method traditional,improved,guided,auto --sweep vehicle.u_max=0.1,1 --out out/study\n  apfplan batch scenes/traps --shard 0/4 --out out/shard0      # one task of a job array\n  apfplan batch --merge out/shard0 out/shard1 out/shard2 out/shard3 --out out/study"
    )]
    Batch(batch::BatchArgs),
    /// Write view.html into a run's folder: the scene, the plans and any flight in 3-D and in
    /// time, one self-contained page that opens from disk in a browser.
    ///
    /// Reads summary.json and the CSV files of `plan` or `track` (and of a moving world,
    /// fly.csv and obstacles.csv, where present). The scenario is needed for the scene.
    #[command(
        after_help = "Examples:\n  apfplan plan && apfplan view out/paper-example1-b\n  apfplan view out/ex2 --scenario scenarios/paper-example2.toml\n  apfplan plan scenarios/paper-example1-a.toml --view   # the same in one go"
    )]
    View(view::ViewArgs),
}

/// Runs the subcommand the command line names.
///
/// # Errors
/// The subcommand's error; [`ErrorClass::of`] tells its class.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Plan(args) => plan::run(args),
        Command::Track(args) => track::run(args),
        Command::Check(args) => check::run(&args),
        Command::Table(args) => table::run(&args),
        Command::Probe(args) => probe::run(&args),
        Command::Export(args) => export::run(args),
        Command::Generate(args) => generate::run(&args),
        Command::Batch(args) => batch::run(&args),
        Command::View(args) => view::run(&args),
        Command::Fly(args) => fly::run(args),
    }
}

/// Invalid input found after parsing the flags (exit 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct InputError(pub String);

/// The class of a failed run, which sets its exit status and its `kind` in the JSON error
/// object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorClass {
    /// Anything else (exit 1): the system failed, not the input.
    Internal,
    /// Invalid input (exit 2): a [`ScenarioError`], an [`InputError`], a run's folder whose
    /// files `view` cannot read ([`apfplan::view::ViewError`]), bad flags, an output
    /// folder holding files apfplan did not write, a [`planner::PlanError`] other than an LQ
    /// solver failure.
    InvalidInput,
    /// `export` found no mission to fly (exit 3, [`apfplan::export::Unflyable`]).
    Unflyable,
    /// `batch` ran every row but some failed (exit 4, [`crate::batch::RowsFailed`]): their
    /// scenario did not load or their planner failed; every file was written.
    RowsFailed,
}

impl ErrorClass {
    /// The class of an error found after parsing the flags.
    pub fn of(e: &anyhow::Error) -> Self {
        if is_input_error(e) {
            ErrorClass::InvalidInput
        } else if is_unflyable(e) {
            ErrorClass::Unflyable
        } else if e
            .chain()
            .any(<dyn std::error::Error>::is::<crate::batch::RowsFailed>)
        {
            ErrorClass::RowsFailed
        } else {
            ErrorClass::Internal
        }
    }

    /// The exit status: 1, 2, 3 or 4.
    pub fn code(self) -> u8 {
        match self {
            ErrorClass::Internal => 1,
            ErrorClass::InvalidInput => 2,
            ErrorClass::Unflyable => 3,
            ErrorClass::RowsFailed => 4,
        }
    }

    /// `internal`, `invalid_input`, `unflyable` or `rows_failed`.
    pub fn kind(self) -> &'static str {
        match self {
            ErrorClass::Internal => "internal",
            ErrorClass::InvalidInput => "invalid_input",
            ErrorClass::Unflyable => "unflyable",
            ErrorClass::RowsFailed => "rows_failed",
        }
    }

    /// The error object printed on stdout with `--json`:
    /// `{"error": {"kind", "exit_code", "message", "causes": [...]}}`, with a final newline.
    pub fn to_json(self, message: &str, causes: &[String]) -> String {
        #[derive(serde::Serialize)]
        struct Object<'a> {
            error: Body<'a>,
        }
        #[derive(serde::Serialize)]
        struct Body<'a> {
            kind: &'static str,
            exit_code: u8,
            message: &'a str,
            causes: &'a [String],
        }
        let value = Object {
            error: Body {
                kind: self.kind(),
                exit_code: self.code(),
                message,
                causes,
            },
        };
        let mut s = serde_json::to_string_pretty(&value).unwrap_or_default();
        s.push('\n');
        s
    }
}

impl Cli {
    /// `--json` was given.
    pub fn json(&self) -> bool {
        match &self.command {
            Command::Plan(a) => a.common.json,
            Command::Track(a) => a.common.json,
            Command::Check(a) => a.common.json,
            Command::Table(a) => a.common.json,
            Command::Probe(a) => a.common.json,
            Command::Export(a) => a.common.json,
            Command::Generate(a) => a.common.json,
            Command::Batch(a) => a.common.json,
            Command::View(a) => a.common.json,
            Command::Fly(a) => a.common.json,
        }
    }
}

fn is_input_error(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.is::<ScenarioError>()
            || c.is::<InputError>()
            || view::is_view_error(c)
            || c.downcast_ref::<crate::folder::OutputError>()
                .is_some_and(crate::folder::OutputError::is_input)
            || c.downcast_ref::<planner::PlanError>()
                .is_some_and(|p| !matches!(p, planner::PlanError::Lq(_)))
    })
}

/// `export` found no mission to fly (exit 3).
fn is_unflyable(e: &anyhow::Error) -> bool {
    e.chain()
        .any(<dyn std::error::Error>::is::<apfplan::export::Unflyable>)
}

/// The scenario file, or the built-in default without one.
fn load(path: Option<&Path>) -> Result<Scenario> {
    Ok(match path {
        Some(p) => scenario::load(p)?,
        None => scenario::builtin_default()?,
    })
}

/// `--out`, or `out/<scenario name>`.
fn out_dir(out: Option<PathBuf>, sc: &Scenario) -> PathBuf {
    out.unwrap_or_else(|| Path::new("out").join(&sc.name))
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory as _;

    #[test]
    fn cli_definition_is_consistent() {
        Cli::command().debug_assert();
    }
}
