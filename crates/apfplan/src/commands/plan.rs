//! `apfplan plan`: the traditional APF and/or the improved method, written as CSV, JSON and
//! SVG.

use std::path::PathBuf;

use anyhow::{Context as _, Result};
use clap::{Args, ValueEnum};

use apfplan::output::{self, OutputFile};

use super::console::{say, spinner, warn, wrote};
use super::{Common, load, out_dir};
use crate::engine::{self, Run};
use crate::folder;
use crate::summary::Summary;

/// The flags of `apfplan plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// Scenario file (TOML); without it, the built-in paper example 1 from start B.
    scenario: Option<PathBuf>,
    /// Which method(s) to run.
    #[arg(long, value_enum, default_value_t = MethodArg::Both)]
    method: MethodArg,
    /// Output folder [default: out/<scenario name>].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Also write view.html: the run in 3-D and in time, one page that opens from disk.
    #[arg(long)]
    view: bool,
    #[command(flatten)]
    pub(super) common: Common,
}

/// `--method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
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
    /// The runs, in the order run.
    pub fn methods(self) -> Vec<Run> {
        match self {
            MethodArg::Traditional => vec![Run::Traditional],
            MethodArg::Improved => vec![Run::Improved],
            MethodArg::Both => vec![Run::Traditional, Run::Improved],
            MethodArg::Guided => vec![Run::Guided],
            MethodArg::Auto => vec![Run::Auto],
        }
    }
}

/// Plans, then writes `<method>.csv`, `summary.json` and the plan plots.
pub fn run(args: PlanArgs) -> Result<()> {
    let PlanArgs {
        scenario,
        method,
        out,
        view,
        common,
    } = args;
    let sc = load(scenario.as_deref())?;
    let dir = out_dir(out, &sc);
    if let Some(s) = &sc.swarm {
        if s.coordination == apfplan::scenario::Coordination::Decentralized {
            return Err(super::InputError(
                "a swarm with decentralized coordination replans in flight: fly it with \
                 `apfplan fly` (or plan it by priority with `[swarm] coordination = \
                 \"priority\"`)"
                    .into(),
            )
            .into());
        }
        return run_swarm(&sc, &dir, view, common);
    }
    let mut plans = Vec::new();
    for m in method.methods() {
        let pb = spinner(common, &format!("planning ({m})"));
        let plan = engine::plan(&sc, m, common.memory_budget_bytes());
        pb.finish_and_clear();
        plans.push(plan.with_context(|| format!("the {m} planner failed"))?);
    }
    let summary = Summary {
        scenario: sc.name.clone(),
        runs: plans
            .iter()
            .map(|p| engine::run_summary(&sc, p))
            .collect::<Result<_>>()?,
        tracking: None,
        warnings: crate::report::warnings(&sc),
    };
    let mut files: Vec<OutputFile> = plans
        .iter()
        .map(|p| OutputFile::text(format!("{}.csv", p.method), output::plan_csv(p)))
        .collect();
    let json = summary.to_json();
    files.push(OutputFile::text("summary.json", json.clone()));
    files.extend(apfplan::plot::plan_plots(&sc, &plans)?);
    if view {
        files.push(apfplan::view::view_file(&sc, &files)?);
    }
    folder::write_run(&dir, &files)?;
    warn(common, &summary.warnings);
    say(common, &crate::report::runs_table(&sc, &summary));
    wrote(common, files.len(), &dir, &json)
}

/// A swarm scenario: every UAV planned by priority (the improved method, guided where it does
/// not arrive, whatever `--method` says), each UAV's files in `OUT/<uav>/`, the swarm's
/// summary in `OUT/swarm/` (with `--view`, the page read back from them:
/// `OUT/swarm/view.html`).
fn run_swarm(
    sc: &apfplan::scenario::Scenario,
    dir: &std::path::Path,
    view: bool,
    common: Common,
) -> Result<()> {
    let pb = spinner(common, "planning the swarm (priority)");
    let plan = crate::swarm::plan(sc, common.memory_budget_bytes());
    pb.finish_and_clear();
    let plan = plan.context("the swarm planner failed")?;
    let report = crate::swarm::report(sc, &plan);
    let mut count = crate::swarm::write(dir, sc, &plan, &report)?;
    if view {
        super::view::write_swarm_view(dir, sc)?;
        count += 1;
    }
    let s = &report.swarm;
    say(
        common,
        &format!(
            "swarm: {} of {} arrived, min separation {} (required {} m), makespan {:.1} s, \
             planned in {:.0} ms",
            s.arrived,
            s.of,
            s.min_separation_m
                .map_or_else(|| "-".to_owned(), |d| format!("{d:.3} m")),
            s.separation_m,
            s.makespan_s,
            s.plan_ms
        ),
    );
    wrote(common, count, dir, &report.to_json())
}
