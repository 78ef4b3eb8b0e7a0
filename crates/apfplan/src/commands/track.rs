//! `apfplan track`: the improved plan flown by the 6-DOF quadrotor.

use std::path::PathBuf;

use anyhow::{Context as _, Result};
use clap::Args;

use apfplan::output::{self, OutputFile};

use super::console::{bar, say, spinner, warn, wrote};
use super::{Common, load, out_dir};
use crate::engine::{self, Run};
use crate::folder;
use crate::summary::Summary;

/// The flags of `apfplan track`.
#[derive(Debug, Args)]
pub struct TrackArgs {
    /// Scenario file (TOML); without it, the built-in paper example 1 from start B.
    scenario: Option<PathBuf>,
    /// Output folder [default: out/<scenario name>].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Also write view.html: the run in 3-D and in time, one page that opens from disk.
    #[arg(long)]
    view: bool,
    #[command(flatten)]
    pub(super) common: Common,
}

/// Plans with the improved method, flies it, then writes `improved.csv`, `track.csv`,
/// `summary.json`, the plan plots and `track.svg`.
pub fn run(args: TrackArgs) -> Result<()> {
    let TrackArgs {
        scenario,
        out,
        view,
        common,
    } = args;
    let sc = load(scenario.as_deref())?;
    let dir = out_dir(out, &sc);
    let pb = spinner(common, "planning (improved)");
    let plan = engine::plan(&sc, Run::Improved, common.memory_budget_bytes());
    pb.finish_and_clear();
    let plan = plan.context("the improved planner failed")?;
    let pb = bar(common, "flying the quadrotor");
    let flight = engine::track(&sc, &plan, &pb);
    pb.finish_and_clear();
    let flight = flight.context("tracking failed")?;
    let summary = Summary {
        scenario: sc.name.clone(),
        runs: vec![engine::run_summary(&sc, &plan)?],
        tracking: Some(flight.summary),
        warnings: crate::report::warnings(&sc),
    };
    let json = summary.to_json();
    let mut files = vec![
        OutputFile::text("improved.csv", output::plan_csv(&plan)),
        OutputFile::text("track.csv", output::track_csv(&flight.rows)),
        OutputFile::text("summary.json", json.clone()),
    ];
    files.extend(apfplan::plot::plan_plots(&sc, std::slice::from_ref(&plan))?);
    files.extend(apfplan::plot::track_plots(&sc, &plan, &flight.rows)?);
    if view {
        files.push(apfplan::view::view_file(&sc, &files)?);
    }
    folder::write_run(&dir, &files)?;
    warn(common, &summary.warnings);
    say(common, &crate::report::runs_table(&sc, &summary));
    if let Some(note) = &flight.note {
        say(common, note);
    }
    wrote(common, files.len(), &dir, &json)
}
