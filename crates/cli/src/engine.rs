//! The binary's calls into the planner and the quadrotor.

use anyhow::{Result, bail};

use cli::output::{TrackRow, TrackingSummary};
use cli::scenario::Scenario;

/// A flown plan: the rows of `track.csv`, the summary figures and a note for a person.
pub struct Flight {
    pub rows: Vec<TrackRow>,
    pub summary: TrackingSummary,
    pub note: Option<String>,
}

/// Plans `sc` with `method`.
pub fn plan(_sc: &Scenario, method: planner::Method) -> Result<planner::Plan> {
    bail!("the {method} planner is not available in this build")
}

/// Flies the quadrotor along the plan's samples.
pub fn track(_plan: &planner::Plan, _pb: &indicatif::ProgressBar) -> Result<Flight> {
    bail!("the quadrotor tracker is not available in this build")
}
