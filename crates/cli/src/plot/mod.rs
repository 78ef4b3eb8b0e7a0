//! SVG plots of plans and flights (plotters' SVG backend; text is SVG `<text>`, no font
//! files needed).

use crate::output::{OutputFile, TrackRow};
use crate::scenario::Scenario;

/// The plots of `plan`: plan from above, 3-D view, speed/acceleration/control against time.
pub fn plan_plots(_sc: &Scenario, _plans: &[planner::Plan]) -> Vec<OutputFile> {
    Vec::new()
}

/// The plots of `track`: flown path against the plan, tracking error against time.
pub fn track_plots(_sc: &Scenario, _plan: &planner::Plan, _rows: &[TrackRow]) -> Vec<OutputFile> {
    Vec::new()
}
