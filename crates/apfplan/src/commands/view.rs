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
    /// The run's folder (written by `plan` or `track`).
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

/// The files of `INPUTS` that `dir` holds.
fn read_inputs(dir: &Path) -> Result<Vec<OutputFile>> {
    let mut files = Vec::new();
    for name in INPUTS {
        let path = dir.join(name);
        match std::fs::read(&path) {
            Ok(bytes) => files.push(OutputFile {
                name: (*name).to_owned(),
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

/// Reads the run's files, builds the page and writes `DIR/view.html` atomically.
pub fn run(args: &ViewArgs) -> Result<()> {
    let files = read_inputs(&args.dir)?;
    let summary = files
        .iter()
        .find(|f| f.name == "summary.json")
        .ok_or_else(|| {
            InputError(format!(
                "`{}` holds no summary.json: not the folder of a run of apfplan plan or track",
                args.dir.display()
            ))
        })?;
    let recorded = view::series::summary_scenario(&summary.bytes)?;
    let sc = scenario_of(args.scenario.as_deref(), &recorded)?;
    let data = ViewData::from_files(&sc, &files)?;
    let path = args.dir.join(view::VIEW_FILE);
    folder::write_file(&path, data.to_html().as_bytes())?;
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
