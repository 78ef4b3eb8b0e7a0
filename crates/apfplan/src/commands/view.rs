//! `apfplan view`: `view.html` for a run's folder, read back from its files.

use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result};
use clap::Args;

use apfplan::output::OutputFile;
use apfplan::scenario::{self, Scenario};
use apfplan::view::{self, ViewData, ViewError};

use super::console::{emit_json, say};
use super::{Common, InputError};
use crate::folder;

/// The flags of `apfplan view`.
#[derive(Debug, Args)]
pub struct ViewArgs {
    /// The run's folder (written by `plan`, `track` or `fly`; for a swarm, the output folder
    /// holding `swarm/` and a folder per UAV, or its `swarm/` folder).
    dir: PathBuf,
    /// The scenario the run planned [default: the built-in paper example 1 from start B, when
    /// summary.json names it; else required, since summary.json records only the name].
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    #[command(flatten)]
    pub(super) common: Common,
}

/// The files of a run's folder the view reads, where present.
const INPUTS: &[&str] = &[
    "summary.json",
    "traditional.csv",
    "improved.csv",
    "guided.csv",
    "track.csv",
    "fly.csv",
    "obstacles.csv",
];

/// The files of `names` (paths inside `dir`) that `dir` holds.
fn read_inputs<S: AsRef<str>>(dir: &Path, names: &[S]) -> Result<Vec<OutputFile>> {
    let mut files = Vec::new();
    for name in names {
        let name = name.as_ref();
        let path = dir.join(name);
        match std::fs::read(&path) {
            Ok(bytes) => files.push(OutputFile {
                name: name.to_owned(),
                bytes,
            }),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => {
                return Err(e).with_context(|| format!("cannot read `{}`", path.display()));
            }
        }
    }
    Ok(files)
}

/// The scenario of the run: `--scenario` (which must carry the name summary.json records), or
/// the built-in default when summary.json names it.
fn scenario_of(path: Option<&Path>, recorded: &str) -> Result<Scenario> {
    let sc = if let Some(p) = path {
        scenario::load(p)?
    } else {
        let builtin = scenario::builtin_default()?;
        if builtin.name != recorded {
            return Err(InputError(format!(
                "summary.json records the scenario `{recorded}` by its name only: give its \
                 file with --scenario FILE"
            ))
            .into());
        }
        builtin
    };
    if sc.name != recorded {
        return Err(InputError(format!(
            "the scenario `{}` is not the one the run planned (`{recorded}` in summary.json)",
            sc.name
        ))
        .into());
    }
    Ok(sc)
}

/// The output folder of a swarm's run when `dir` is one (it holds `swarm/summary.json`) or is
/// its `swarm/` folder; else `None`.
fn swarm_root(dir: &Path) -> Option<PathBuf> {
    if dir.join(view::swarm::SWARM_SUMMARY).is_file() {
        return Some(dir.to_path_buf());
    }
    let parent = dir.parent()?;
    (dir.file_name()? == view::swarm::SWARM_FOLDER
        && parent.join(view::swarm::SWARM_SUMMARY).is_file())
    .then(|| parent.to_path_buf())
}

/// The page of a swarm's run in `out` (`sc` its scenario), read back from the folders `plan`
/// or `fly` wrote, as `out/swarm/view.html`; its path and data.
///
/// # Errors
/// A file that cannot be read, a [`ViewError`], or a page that cannot be written.
pub fn write_swarm_view(out: &Path, sc: &Scenario) -> Result<(PathBuf, ViewData)> {
    let files = read_inputs(out, &view::swarm::input_names(sc))?;
    let data = ViewData::from_swarm_files(sc, &files)?;
    let path = out.join(view::swarm::SWARM_FOLDER).join(view::VIEW_FILE);
    folder::write_file(&path, data.to_html().as_bytes())?;
    Ok((path, data))
}

/// The recorded scenario name of a summary's bytes.
fn recorded_name(files: &[OutputFile], name: &str, dir: &Path) -> Result<String> {
    let summary = files.iter().find(|f| f.name == name).ok_or_else(|| {
        InputError(format!(
            "`{}` holds no {name}: not the folder of a run of apfplan plan, track or fly",
            dir.display()
        ))
    })?;
    Ok(view::series::summary_scenario(&summary.bytes)?)
}

/// Reads the run's files, builds the page and writes `DIR/view.html` atomically (for a swarm,
/// `OUT/swarm/view.html`).
pub fn run(args: &ViewArgs) -> Result<()> {
    let (path, data) = if let Some(out) = swarm_root(&args.dir) {
        let files = read_inputs(&out, &[view::swarm::SWARM_SUMMARY])?;
        let recorded = recorded_name(&files, view::swarm::SWARM_SUMMARY, &out)?;
        let sc = scenario_of(args.scenario.as_deref(), &recorded)?;
        if sc.swarm.is_none() {
            return Err(InputError(format!(
                "the scenario `{}` has no [[uav]] tables, and `{}` is a swarm's run",
                sc.name,
                out.display()
            ))
            .into());
        }
        write_swarm_view(&out, &sc)?
    } else {
        let files = read_inputs(&args.dir, INPUTS)?;
        let recorded = recorded_name(&files, "summary.json", &args.dir)?;
        let sc = scenario_of(args.scenario.as_deref(), &recorded)?;
        let data = ViewData::from_files(&sc, &files)?;
        let path = args.dir.join(view::VIEW_FILE);
        folder::write_file(&path, data.to_html().as_bytes())?;
        (path, data)
    };
    let common = args.common;
    say(
        common,
        &format!(
            "wrote {} ({} obstacles, {} plans, {} UAVs, {} moving obstacles)",
            path.display(),
            data.obstacles.len(),
            data.plans.len(),
            data.uavs.len(),
            data.movers.len()
        ),
    );
    if common.json {
        let json = serde_json::json!({
            "view": path.display().to_string(),
            "scenario": data.scenario,
            "obstacles": data.obstacles.len(),
            "plans": data.plans.iter().map(|p| p.method.as_str()).collect::<Vec<_>>(),
            "uavs": data.uavs.iter().map(|u| u.name.as_str()).collect::<Vec<_>>(),
            "movers": data.movers.len(),
        });
        emit_json(&format!("{json:#}\n"))?;
    }
    Ok(())
}

/// `ViewError` is invalid input (exit 2): a folder whose files are not a run's.
pub fn is_view_error(e: &(dyn std::error::Error + 'static)) -> bool {
    e.is::<ViewError>()
}
