//! `apfplan export`: an arriving plan written as a mission file for the aircraft.

use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result};
use clap::{Args, ValueEnum};

use apfplan::scenario;

use super::console::{emit_json, say, spinner, warn};
use super::{Common, InputError};
use crate::engine::{self, Run};
use crate::folder;
use crate::swarm::export::{SwarmExportError, export_swarm};
use apfplan::export::{ExportError, ExportSettings, Format, MissionOptions};

/// The flags of `apfplan export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// Scenario file (TOML) with a [geo] origin.
    scenario: PathBuf,
    /// The file format: qgc-plan (QGroundControl), waypoints (QGC WPL 110: Mission
    /// Planner, MAVSDK), geojson (GIS tools).
    #[arg(long, value_enum)]
    format: FormatArg,
    /// The file to write [default: out/<scenario name>/mission.plan, .waypoints or
    /// .geojson]; for a swarm ([[uav]] tables) the folder of its files <uav>.plan,
    /// .waypoints or .geojson [default: out/<scenario name>/missions].
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Largest distance of a plan point from its waypoint segment, m (> 0).
    #[arg(long, value_name = "M", default_value_t = 1.0, value_parser = parse_positive, allow_negative_numbers = true)]
    tolerance: f64,
    /// Clearance every waypoint segment keeps from every obstacle and the ground, m (>= 0).
    #[arg(long, value_name = "M", default_value_t = 2.0, value_parser = parse_non_negative, allow_negative_numbers = true)]
    margin: f64,
    /// Which planner makes the plan (guided and auto also leave dead points the improved
    /// method cannot); a swarm is planned by priority whatever it says, as by `plan`.
    #[arg(long, value_enum, default_value_t = ExportMethodArg::Improved)]
    method: ExportMethodArg,
    /// Height of the take-off climb above home, m (>= 0.5) [default: the altitude of the
    /// first waypoint that keeps the margin].
    #[arg(long, value_name = "M", value_parser = parse_takeoff, allow_negative_numbers = true)]
    takeoff_alt: Option<f64>,
    /// The items' yaw (param 4): none leaves it unset (NaN: the autopilot's own heading),
    /// follow faces along each leg.
    #[arg(long, value_enum, default_value_t = YawArg::None)]
    yaw: YawArg,
    #[command(flatten)]
    pub(super) common: Common,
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

/// `--yaw` of `export`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum YawArg {
    /// Unset: the autopilot keeps its own heading policy.
    None,
    /// The heading of the leg from each item to the next.
    Follow,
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
    fn format(self) -> Format {
        match self {
            FormatArg::QgcPlan => Format::QgcPlan,
            FormatArg::Waypoints => Format::Waypoints,
            FormatArg::GeoJson => Format::GeoJson,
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

fn parse_takeoff(s: &str) -> Result<f64, String> {
    let x = parse_finite(s)?;
    if x >= mission::MIN_TAKEOFF_ALTITUDE {
        Ok(x)
    } else {
        Err(format!(
            "must be >= {} m, got {x}",
            mission::MIN_TAKEOFF_ALTITUDE
        ))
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

/// The mission options of the flags.
fn mission_options(args: &ExportArgs) -> MissionOptions {
    MissionOptions {
        takeoff_altitude: args.takeoff_alt,
        yaw: match args.yaw {
            YawArg::None => mission::Yaw::Unset,
            YawArg::Follow => mission::Yaw::FollowLeg,
        },
    }
}

/// The two classes the exit status tells apart are kept as the error itself, so that
/// `ErrorClass::of` finds them in the chain.
fn export_error(e: ExportError) -> anyhow::Error {
    match e {
        ExportError::Scenario(s) => anyhow::Error::new(s),
        ExportError::Unflyable(u) => anyhow::Error::new(u),
        other @ ExportError::Mission(_) => anyhow::Error::new(other),
    }
}

/// Plans, checks and simplifies the plan, then writes the mission file (for a swarm, one
/// per UAV).
pub fn run(args: ExportArgs) -> Result<()> {
    let settings = ExportSettings {
        format: args.format.format(),
        tolerance: args.tolerance,
        margin: args.margin,
    };
    let options = mission_options(&args);
    let (run, common) = (args.method.run(), args.common);
    let sc = scenario::load(&args.scenario)?;
    // Without [geo] there is nothing to export: fail before planning.
    apfplan::export::require_geo(&sc)?;
    if sc.swarm.is_some() {
        return run_swarm(&sc, args.out, &settings, &options, common);
    }
    let file = args.out.unwrap_or_else(|| {
        Path::new("out")
            .join(&sc.name)
            .join(settings.format.default_file_name())
    });
    if file.file_name().is_none() {
        return Err(InputError(format!("--out `{}` names no file", file.display())).into());
    }
    let pb = spinner(common, &format!("planning ({run})"));
    let plan = engine::plan(&sc, run, common.memory_budget_bytes());
    pb.finish_and_clear();
    let plan = plan.with_context(|| format!("the {run} planner failed"))?;
    let mut exported =
        apfplan::export::export_with(&sc, &plan, &settings, &options).map_err(export_error)?;
    exported.report.warnings = crate::report::warnings(&sc);
    folder::write_file(&file, exported.text.as_bytes())?;
    warn(common, &exported.report.warnings);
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

/// A swarm: planned by priority as `plan` plans it, every UAV's mission checked as a single
/// export, then all the files of the format written at once into the folder `out`.
fn run_swarm(
    sc: &scenario::Scenario,
    out: Option<PathBuf>,
    settings: &ExportSettings,
    options: &MissionOptions,
    common: Common,
) -> Result<()> {
    let dir = out.unwrap_or_else(|| {
        Path::new("out")
            .join(&sc.name)
            .join(folder::MISSIONS_FOLDER)
    });
    let pb = spinner(common, "planning the swarm (priority)");
    let plan = crate::swarm::plan(sc, common.memory_budget_bytes());
    pb.finish_and_clear();
    let plan = plan.context("the swarm planner failed")?;
    let report = crate::swarm::report(sc, &plan);
    let mut exported =
        export_swarm(sc, &plan, &report, settings, options).map_err(|e| match e {
            SwarmExportError::Uav(u) => anyhow::Error::new(u),
            SwarmExportError::Export(e) => export_error(e),
        })?;
    exported.report.warnings = crate::report::warnings(sc);
    folder::write_missions(&dir, settings.format.extension(), &exported.files)?;
    warn(common, &exported.report.warnings);
    say(common, &exported.report.to_text());
    say(
        common,
        &format!(
            "wrote {} files to {} ({})",
            exported.files.len(),
            dir.display(),
            settings.format
        ),
    );
    if common.json {
        emit_json(&exported.report.to_json())?;
    }
    Ok(())
}
