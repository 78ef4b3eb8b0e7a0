//! `apfplan check`: a scenario validated, with the appendix theorem's report.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use apfplan::scenario;

use super::Common;
use super::console::{emit_json, say};

/// The flags of `apfplan check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    #[command(flatten)]
    pub(super) common: Common,
}

/// Loads the scenario and reports the theorem.
pub fn run(args: &CheckArgs) -> Result<()> {
    let sc = scenario::load(&args.scenario)?;
    let report = crate::report::check_report(&sc)?;
    say(args.common, &report.to_text());
    if args.common.json {
        emit_json(&report.to_json())?;
    }
    Ok(())
}
