//! `apfplan table`: several scenarios planned with both methods, as one Markdown table.

use std::path::PathBuf;

use anyhow::{Context as _, Result};
use clap::Args;

use apfplan::scenario;

use super::Common;
use super::console::{emit_json, say, spinner};
use super::plan::MethodArg;
use crate::engine;
use crate::summary::{RunSummary, Summary};

/// The flags of `apfplan table`.
#[derive(Debug, Args)]
pub struct TableArgs {
    /// Scenario files (TOML).
    #[arg(required = true)]
    scenarios: Vec<PathBuf>,
    #[command(flatten)]
    pub(super) common: Common,
}

/// Plans every scenario with both methods; prints the table (or the summaries as JSON).
pub fn run(args: &TableArgs) -> Result<()> {
    let common = args.common;
    let mut summaries = Vec::with_capacity(args.scenarios.len());
    for path in &args.scenarios {
        let sc = scenario::load(path)?;
        if sc.swarm.is_some() {
            say(
                common,
                &format!(
                    "{}: a swarm, not tabulated (`apfplan plan` summarises it)",
                    sc.name
                ),
            );
            continue;
        }
        let mut runs = Vec::new();
        for m in MethodArg::Both.methods() {
            let pb = spinner(common, &format!("planning {} ({m})", sc.name));
            let plan = engine::plan(&sc, m, common.memory_budget_bytes());
            pb.finish_and_clear();
            let plan = plan.with_context(|| format!("{}: the {m} planner failed", sc.name))?;
            runs.push(RunSummary::of(&plan));
        }
        summaries.push(Summary {
            scenario: sc.name.clone(),
            runs,
            tracking: None,
            warnings: crate::report::warnings(&sc),
        });
    }
    if common.json {
        let mut s = serde_json::to_string_pretty(&summaries).context("cannot encode JSON")?;
        s.push('\n');
        emit_json(&s)
    } else {
        emit_json(&crate::report::markdown_table(&summaries))
    }
}
