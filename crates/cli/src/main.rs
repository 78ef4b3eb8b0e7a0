//! `apfplan`: plan, track, check and probe UAV paths over TOML scenarios
//! (interfaces.md section 1).
//!
//! Exit status: 0 the run completed (a stuck traditional plan is a result), 2 invalid input
//! (bad flags, an unreadable or invalid scenario, settings the planner rejects, a scenario
//! without `[geo]` given to `export`), 3 `export` found no mission to fly (the improved plan
//! did not arrive, or it passes closer than `--margin` away from its start and target), 1 any
//! other failure. Human-readable tables and progress go to stderr; `--json` puts the summary JSON
//! alone on stdout.

mod engine;

use std::io::{IsTerminal as _, Write as _};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context as _, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use nalgebra::Vector3;

use cli::output::{self, OutputFile, RunSummary, Summary};
use cli::scenario::{self, Scenario, ScenarioError};
use engine::Run;

/// Plan UAV paths with the artificial potential field method improved by optimal control
/// (Chen, Luo, Mei, Yu & Su 2016).
#[derive(Debug, Parser)]
#[command(name = "apfplan", version, about, long_about = None, propagate_version = true)]
#[command(
    after_help = "Examples:\n  apfplan plan\n  apfplan plan scenarios/paper-example1-a.toml --out out/a\n  apfplan check scenarios/paper-example2.toml\n  apfplan probe scenarios/paper-example1-b.toml --at 300,300,40\n  apfplan export scenarios/paper-example1-b.toml --format qgc-plan"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Flags every subcommand has.
#[derive(Debug, Args, Clone, Copy)]
struct Common {
    /// Print the summary JSON on stdout and nothing else there (tables still go to stderr).
    #[arg(long)]
    json: bool,
    /// No tables and no progress on stderr (errors are still printed).
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Plan with the traditional APF and/or the improved method and write CSV, JSON and SVG.
    #[command(
        after_help = "Examples:\n  apfplan plan                       # the built-in paper example 1, start B\n  apfplan plan scenarios/paper-example1-a.toml --method improved --out out/a\n  apfplan plan scenarios/paper-example2.toml --json > summary.json"
    )]
    Plan {
        /// Scenario file (TOML); without it, the built-in paper example 1 from start B.
        scenario: Option<PathBuf>,
        /// Which method(s) to run.
        #[arg(long, value_enum, default_value_t = MethodArg::Both)]
        method: MethodArg,
        /// Output folder [default: out/<scenario name>].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        #[command(flatten)]
        common: Common,
    },
    /// Plan with the improved method, then fly the 6-DOF quadrotor along the plan.
    #[command(
        after_help = "Examples:\n  apfplan track\n  apfplan track scenarios/paper-example2.toml --out out/ex2"
    )]
    Track {
        /// Scenario file (TOML); without it, the built-in paper example 1 from start B.
        scenario: Option<PathBuf>,
        /// Output folder [default: out/<scenario name>].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        #[command(flatten)]
        common: Common,
    },
    /// Plan several scenarios with both methods and print a Markdown table of the results on
    /// stdout (no files are written). An addition to the four commands of the contract.
    #[command(
        after_help = "Examples:\n  apfplan table scenarios/*.toml\n  apfplan table scenarios/paper-example1-a.toml scenarios/paper-example1-b.toml --json"
    )]
    Table {
        /// Scenario files (TOML).
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
        #[command(flatten)]
        common: Common,
    },
    /// Validate a scenario and report the appendix theorem (bounded speed and acceleration).
    #[command(
        after_help = "Examples:\n  apfplan check scenarios/paper-example1-b.toml\n  apfplan check my-scene.toml --json"
    )]
    Check {
        /// Scenario file (TOML).
        scenario: PathBuf,
        #[command(flatten)]
        common: Common,
    },
    /// Plan (improved method by default) and write the mission for the aircraft: waypoints within
    /// --tolerance of the plan and clear of every obstacle by --margin, as a QGroundControl
    /// .plan, a QGC WPL 110 waypoint file or GeoJSON. Needs the scenario's [geo] origin. Exit
    /// status 3 (nothing written) when the plan does not arrive or passes closer than the
    /// margin away from its start and target.
    #[command(
        after_help = "Examples:\n  apfplan export scenarios/paper-example1-b.toml --format qgc-plan          # out/paper-example1-b/mission.plan\n  apfplan export scenarios/paper-example1-b.toml --format waypoints --out b.waypoints\n  apfplan export scenarios/paper-example1-a.toml --format geojson --tolerance 0.5 --margin 3\n  apfplan export scenarios/paper-example2.toml --format qgc-plan --method auto"
    )]
    Export {
        /// Scenario file (TOML) with a [geo] origin.
        scenario: PathBuf,
        /// The file format: qgc-plan (QGroundControl), waypoints (QGC WPL 110: Mission
        /// Planner, MAVSDK), geojson (GIS tools).
        #[arg(long, value_enum)]
        format: FormatArg,
        /// The file to write [default: out/<scenario name>/mission.plan, .waypoints or
        /// .geojson].
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
        /// Largest distance of a plan point from its waypoint segment, m (> 0).
        #[arg(long, value_name = "M", default_value_t = 1.0, value_parser = parse_positive)]
        tolerance: f64,
        /// Clearance every waypoint segment keeps from every obstacle and the ground, m (>= 0).
        #[arg(long, value_name = "M", default_value_t = 2.0, value_parser = parse_non_negative)]
        margin: f64,
        /// Which planner makes the plan (an addition: guided and auto leave dead points the
        /// improved method cannot).
        #[arg(long, value_enum, default_value_t = ExportMethodArg::Improved)]
        method: ExportMethodArg,
        #[command(flatten)]
        common: Common,
    },
    /// The field at one point: attraction, each obstacle's nearest point, distance, inside
    /// flag and repulsion, damping, total.
    #[command(
        after_help = "Examples:\n  apfplan probe scenarios/paper-example1-b.toml --at 300,300,40\n  apfplan probe scenarios/paper-example1-b.toml --at 300,300,40 --velocity 2,1,0 --json"
    )]
    Probe {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// The position, m.
        #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
        at: Vec3Arg,
        /// The velocity (for the damping term), m/s.
        #[arg(long, value_name = "VX,VY,VZ", value_parser = parse_vec3, allow_hyphen_values = true, default_value = "0,0,0")]
        velocity: Vec3Arg,
        #[command(flatten)]
        common: Common,
    },
}

/// `--method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum MethodArg {
    /// The traditional APF (u = 0).
    Traditional,
    /// The improved method (optimal additional control).
    Improved,
    /// Both, traditional first.
    Both,
    /// The improved method along a global guide through free space (leaves dead points the
    /// improved method cannot).
    Guided,
    /// The improved method, falling back to guided when it does not arrive.
    Auto,
}

impl MethodArg {
    fn methods(self) -> Vec<Run> {
        match self {
            MethodArg::Traditional => vec![Run::Traditional],
            MethodArg::Improved => vec![Run::Improved],
            MethodArg::Both => vec![Run::Traditional, Run::Improved],
            MethodArg::Guided => vec![Run::Guided],
            MethodArg::Auto => vec![Run::Auto],
        }
    }
}

/// `--method` of `export`: the planners whose plan can be flown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ExportMethodArg {
    /// The improved method (optimal additional control).
    Improved,
    /// The improved method along a global guide through free space.
    Guided,
    /// The improved method, falling back to guided when it does not arrive.
    Auto,
}

impl ExportMethodArg {
    fn run(self) -> Run {
        match self {
            ExportMethodArg::Improved => Run::Improved,
            ExportMethodArg::Guided => Run::Guided,
            ExportMethodArg::Auto => Run::Auto,
        }
    }
}

/// `--format` of `export`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum FormatArg {
    /// QGroundControl's .plan JSON.
    QgcPlan,
    /// A QGC WPL 110 text file (Mission Planner, MAVSDK, QGroundControl).
    Waypoints,
    /// GeoJSON: the path as a LineString with altitudes, the obstacles as polygons.
    #[value(name = "geojson")]
    GeoJson,
}

impl FormatArg {
    fn format(self) -> cli::export::Format {
        match self {
            FormatArg::QgcPlan => cli::export::Format::QgcPlan,
            FormatArg::Waypoints => cli::export::Format::Waypoints,
            FormatArg::GeoJson => cli::export::Format::GeoJson,
        }
    }
}

fn parse_finite(s: &str) -> Result<f64, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("`{s}` is not finite"))
    }
}

fn parse_positive(s: &str) -> Result<f64, String> {
    let x = parse_finite(s)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(format!("must be > 0, got {x}"))
    }
}

fn parse_non_negative(s: &str) -> Result<f64, String> {
    let x = parse_finite(s)?;
    if x >= 0.0 {
        Ok(x)
    } else {
        Err(format!("must be >= 0, got {x}"))
    }
}

/// Three finite numbers from the command line.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Vec3Arg(Vector3<f64>);

fn parse_vec3(s: &str) -> Result<Vec3Arg, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("expected three numbers X,Y,Z, got `{s}`"));
    }
    let mut v = Vector3::zeros();
    for (i, p) in parts.iter().enumerate() {
        let x: f64 = p.parse().map_err(|_| format!("`{p}` is not a number"))?;
        if !x.is_finite() {
            return Err(format!("`{p}` is not finite"));
        }
        v[i] = x;
    }
    Ok(Vec3Arg(v))
}

/// Invalid input found after parsing the flags (exit 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct InputError(String);

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let mut err = std::io::stderr().lock();
            let _ = writeln!(err, "error: {e}");
            for cause in e.chain().skip(1) {
                let _ = writeln!(err, "  caused by: {cause}");
            }
            if is_input_error(&e) {
                ExitCode::from(2)
            } else if is_unflyable(&e) {
                ExitCode::from(3)
            } else {
                ExitCode::from(1)
            }
        }
    }
}

fn is_input_error(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.is::<ScenarioError>()
            || c.is::<InputError>()
            || c.downcast_ref::<planner::PlanError>()
                .is_some_and(|p| !matches!(p, planner::PlanError::Lq(_)))
    })
}

/// `export` found no mission to fly (exit 3).
fn is_unflyable(e: &anyhow::Error) -> bool {
    e.chain()
        .any(<dyn std::error::Error>::is::<cli::export::Unflyable>)
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Plan {
            scenario,
            method,
            out,
            common,
        } => plan(scenario.as_deref(), method, out, common),
        Command::Track {
            scenario,
            out,
            common,
        } => track(scenario.as_deref(), out, common),
        Command::Check { scenario, common } => check(&scenario, common),
        Command::Table { scenarios, common } => table(&scenarios, common),
        Command::Probe {
            scenario,
            at,
            velocity,
            common,
        } => probe(&scenario, at.0, velocity.0, common),
        Command::Export {
            scenario,
            format,
            out,
            tolerance,
            margin,
            method,
            common,
        } => export(
            &scenario,
            cli::export::ExportSettings {
                format: format.format(),
                tolerance,
                margin,
            },
            method.run(),
            out,
            common,
        ),
    }
}

fn load(path: Option<&Path>) -> Result<Scenario> {
    Ok(match path {
        Some(p) => scenario::load(p)?,
        None => scenario::builtin_default()?,
    })
}

/// Progress shows on stderr only when it is a terminal and neither `--quiet` nor `--json` is
/// given.
fn shows_progress(common: Common) -> bool {
    !common.quiet && !common.json && std::io::stderr().is_terminal()
}

/// A spinner on stderr (see [`shows_progress`]).
fn spinner(common: Common, message: &str) -> indicatif::ProgressBar {
    if !shows_progress(common) {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new_spinner();
    if let Ok(style) = indicatif::ProgressStyle::with_template("{spinner} {msg} [{elapsed}]") {
        pb.set_style(style);
    }
    pb.set_message(message.to_owned());
    pb.enable_steady_tick(Duration::from_millis(100));
    pb
}

/// A progress bar (0..=1000) on stderr (see [`shows_progress`]).
fn bar(common: Common, message: &str) -> indicatif::ProgressBar {
    if !shows_progress(common) {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(1000);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {percent}% [{elapsed}]")
    {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(message.to_owned());
    pb
}

/// Human output on stderr unless `--quiet`.
fn say(common: Common, text: &str) {
    if !common.quiet {
        let _ = writeln!(std::io::stderr().lock(), "{text}");
    }
}

fn emit_json(json: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(json.as_bytes())
        .and_then(|()| out.flush())
        .context("cannot write to stdout")
}

fn out_dir(out: Option<PathBuf>, sc: &Scenario) -> PathBuf {
    out.unwrap_or_else(|| Path::new("out").join(&sc.name))
}

fn plan(
    path: Option<&Path>,
    method: MethodArg,
    out: Option<PathBuf>,
    common: Common,
) -> Result<()> {
    let sc = load(path)?;
    let dir = out_dir(out, &sc);
    let mut plans = Vec::new();
    for m in method.methods() {
        let pb = spinner(common, &format!("planning ({m})"));
        let plan = engine::plan(&sc, m);
        pb.finish_and_clear();
        plans.push(plan.with_context(|| format!("the {m} planner failed"))?);
    }
    let summary = Summary {
        scenario: sc.name.clone(),
        runs: plans.iter().map(RunSummary::of).collect(),
        tracking: None,
    };
    let mut files: Vec<OutputFile> = plans
        .iter()
        .map(|p| OutputFile::text(format!("{}.csv", p.method), output::plan_csv(p)))
        .collect();
    let json = summary.to_json();
    files.push(OutputFile::text("summary.json", json.clone()));
    files.extend(cli::plot::plan_plots(&sc, &plans)?);
    output::write_all(&dir, &files)?;
    say(common, &cli::report::runs_table(&sc, &summary));
    say(
        common,
        &format!("wrote {} files to {}", files.len(), dir.display()),
    );
    if common.json {
        emit_json(&json)?;
    }
    Ok(())
}

fn track(path: Option<&Path>, out: Option<PathBuf>, common: Common) -> Result<()> {
    let sc = load(path)?;
    let dir = out_dir(out, &sc);
    let pb = spinner(common, "planning (improved)");
    let plan = engine::plan(&sc, Run::Improved);
    pb.finish_and_clear();
    let plan = plan.context("the improved planner failed")?;
    let pb = bar(common, "flying the quadrotor");
    let flight = engine::track(&plan, &pb);
    pb.finish_and_clear();
    let flight = flight.context("tracking failed")?;
    let summary = Summary {
        scenario: sc.name.clone(),
        runs: vec![RunSummary::of(&plan)],
        tracking: Some(flight.summary),
    };
    let json = summary.to_json();
    let mut files = vec![
        OutputFile::text("improved.csv", output::plan_csv(&plan)),
        OutputFile::text("track.csv", output::track_csv(&flight.rows)),
        OutputFile::text("summary.json", json.clone()),
    ];
    files.extend(cli::plot::plan_plots(&sc, std::slice::from_ref(&plan))?);
    files.extend(cli::plot::track_plots(&sc, &plan, &flight.rows)?);
    output::write_all(&dir, &files)?;
    say(common, &cli::report::runs_table(&sc, &summary));
    if let Some(note) = &flight.note {
        say(common, note);
    }
    say(
        common,
        &format!("wrote {} files to {}", files.len(), dir.display()),
    );
    if common.json {
        emit_json(&json)?;
    }
    Ok(())
}

fn table(paths: &[PathBuf], common: Common) -> Result<()> {
    let mut summaries = Vec::with_capacity(paths.len());
    for path in paths {
        let sc = scenario::load(path)?;
        let mut runs = Vec::new();
        for m in MethodArg::Both.methods() {
            let pb = spinner(common, &format!("planning {} ({m})", sc.name));
            let plan = engine::plan(&sc, m);
            pb.finish_and_clear();
            let plan = plan.with_context(|| format!("{}: the {m} planner failed", sc.name))?;
            runs.push(RunSummary::of(&plan));
        }
        summaries.push(Summary {
            scenario: sc.name.clone(),
            runs,
            tracking: None,
        });
    }
    if common.json {
        let mut s = serde_json::to_string_pretty(&summaries).context("cannot encode JSON")?;
        s.push('\n');
        emit_json(&s)
    } else {
        emit_json(&cli::report::markdown_table(&summaries))
    }
}

fn check(path: &Path, common: Common) -> Result<()> {
    let sc = scenario::load(path)?;
    let report = cli::report::check_report(&sc);
    say(common, &report.to_text());
    if common.json {
        emit_json(&report.to_json())?;
    }
    Ok(())
}

fn probe(path: &Path, at: Vector3<f64>, velocity: Vector3<f64>, common: Common) -> Result<()> {
    let sc = scenario::load(path)?;
    let report = cli::report::probe_report(&sc, at, velocity)
        .map_err(|e| InputError(format!("--at/--velocity: {e}")))?;
    say(common, &report.to_text());
    if common.json {
        emit_json(&report.to_json())?;
    }
    Ok(())
}

fn export(
    path: &Path,
    settings: cli::export::ExportSettings,
    run: Run,
    out: Option<PathBuf>,
    common: Common,
) -> Result<()> {
    let sc = scenario::load(path)?;
    // Without [geo] there is nothing to export: fail before planning.
    cli::export::require_geo(&sc)?;
    let file = out.unwrap_or_else(|| {
        Path::new("out")
            .join(&sc.name)
            .join(settings.format.default_file_name())
    });
    let Some(name) = file.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return Err(InputError(format!("--out `{}` names no file", file.display())).into());
    };
    let dir = match file.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let pb = spinner(common, &format!("planning ({run})"));
    let plan = engine::plan(&sc, run);
    pb.finish_and_clear();
    let plan = plan.with_context(|| format!("the {run} planner failed"))?;
    // The two classes the exit status tells apart are kept as the error itself, so that
    // `main` finds them in the chain.
    let exported = cli::export::export(&sc, &plan, &settings).map_err(|e| match e {
        cli::export::ExportError::Scenario(s) => anyhow::Error::new(s),
        cli::export::ExportError::Unflyable(u) => anyhow::Error::new(u),
        other @ cli::export::ExportError::Mission(_) => anyhow::Error::new(other),
    })?;
    output::write_all(&dir, &[OutputFile::text(name, exported.text)])?;
    say(common, &exported.report.to_text());
    say(
        common,
        &format!("wrote {} ({})", file.display(), settings.format),
    );
    if common.json {
        emit_json(&exported.report.to_json())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory as _;

    #[test]
    fn cli_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn vec3_arguments() {
        assert_eq!(
            parse_vec3("1,-2, 3.5").unwrap().0,
            Vector3::new(1.0, -2.0, 3.5)
        );
        assert!(parse_vec3("1,2").is_err());
        assert!(parse_vec3("1,2,nan").is_err());
        assert!(parse_vec3("1,2,x").is_err());
    }
}
