//! SVG plots of plans and flights, drawn with plotters' SVG backend.
//!
//! Text is written as SVG `<text>` elements and laid out by plotters' built-in size estimate,
//! so no font file or system library is needed; the viewer renders the text.
//!
//! Files (docs/formats.md section 4):
//! * `plan-top.svg`: the plans over the obstacles seen from above, x and y to one scale
//!   (footprints of cuboids with their rotation, balls, cylinders, compound parts, hulls,
//!   meshes; terrain shaded by height inside the planning space), start and target marked, a
//!   stuck plan's dead point marked over every path, a plan on an identical one dashed;
//! * `plan-3d.svg`: the same in 3-D (wireframes, cuboids as shaded faces drawn far to near,
//!   names, stuck markers), with each path's ground shadow and drop lines to it as depth cues;
//! * `profiles.svg`: speed `|v|`, acceleration `|a| = |r + u|` (`r` the field's acceleration)
//!   and control `|u|` against time, with the bound `u_max`;
//! * after `track`, `track.svg`: the flown path (a thin line) on the plan (a pale band) from
//!   above to scale with the legend beside the map, the altitude against time, and the tracking
//!   error against time;
//! * after `fly`, `fly-top.svg`: the flight from above, the moving obstacles' tracks and
//!   their footprints at five marked times (the vehicle marked at the same times), and
//!   `fly-profiles.svg`: the clearance to the nearest obstacle with the safety distance, the
//!   speed and the commanded acceleration against time.
//!
//! * for a swarm, in `OUT/swarm/`: `plan-top.svg`, every UAV's path from above in a colour
//!   of its own with the closest approach marked, and `profiles.svg`, the distance of the
//!   closest pairs against time with the separation ([`swarm_plots`]).
//!
//! One file per figure; `scene` draws the obstacles and terrain of a top view, `legend`
//! the legends, and `common` the pieces the figures share.

mod common;
mod fly;
mod geometry;
mod legend;
mod movers;
mod plan_3d;
mod plan_top;
mod profiles;
mod scene;
mod swarm;
mod track;

pub use common::{FLOWN, IMPROVED, TRADITIONAL};
pub use fly::{FlyPoint, FlyTrace};
pub use geometry::{footprint, hull2, wireframe};

use plotters::prelude::DrawingAreaErrorKind;

use crate::output::{OutputFile, TrackRow};
use crate::scenario::Scenario;

/// A plot could not be drawn (an internal failure: the backend writes to memory).
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The backend failed while drawing the file.
    #[error("cannot draw the plot `{file}`")]
    Draw {
        /// The plot's file name.
        file: &'static str,
        /// The backend's error.
        #[source]
        source: DrawingAreaErrorKind<std::io::Error>,
    },
}

fn named(file: &'static str, r: common::Res<String>) -> Result<OutputFile, PlotError> {
    r.map(|s| OutputFile::text(file, s))
        .map_err(|source| PlotError::Draw { file, source })
}

/// The plots of `plan`: `plan-top.svg`, `plan-3d.svg`, `profiles.svg`.
///
/// # Errors
/// [`PlotError`] if the backend fails (it draws into memory, so this is an internal error).
pub fn plan_plots(sc: &Scenario, plans: &[planner::Plan]) -> Result<Vec<OutputFile>, PlotError> {
    Ok(vec![
        named("plan-top.svg", plan_top::plan_top(sc, plans))?,
        named("plan-3d.svg", plan_3d::plan_3d(sc, plans))?,
        named("profiles.svg", profiles::profiles(sc, plans))?,
    ])
}

/// The plots of a swarm planned by priority: `plan-top.svg` and `profiles.svg` (module doc).
/// `names[i]` names `tracks[i]`.
///
/// # Errors
/// [`PlotError`] if the backend fails.
pub fn swarm_plots(
    sc: &Scenario,
    names: &[String],
    plan: &planner::swarm::SwarmPlan,
    separation: f64,
) -> Result<Vec<OutputFile>, PlotError> {
    let tracks: Vec<planner::swarm::Track> =
        plan.outcomes.iter().map(|o| o.track.clone()).collect();
    swarm_track_plots(
        sc,
        names,
        &tracks,
        &plan.approaches,
        plan.closest.as_ref(),
        separation,
    )
}

/// The plots of a swarm's `tracks` (planned or flown): `plan-top.svg` with the pair
/// `closest` marked, and `profiles.svg` of the closest of `approaches` (module doc).
///
/// # Errors
/// [`PlotError`] if the backend fails.
pub fn swarm_track_plots(
    sc: &Scenario,
    names: &[String],
    tracks: &[planner::swarm::Track],
    approaches: &[planner::swarm::PairApproach],
    closest: Option<&planner::swarm::PairApproach>,
    separation: f64,
) -> Result<Vec<OutputFile>, PlotError> {
    Ok(vec![
        named("plan-top.svg", swarm::swarm_top(sc, names, tracks, closest))?,
        named(
            "profiles.svg",
            swarm::separation_profiles(sc, names, tracks, approaches, separation),
        )?,
    ])
}

/// The plot of `track`: `track.svg`.
///
/// # Errors
/// [`PlotError`] if the backend fails.
pub fn track_plots(
    sc: &Scenario,
    plan: &planner::Plan,
    rows: &[TrackRow],
) -> Result<Vec<OutputFile>, PlotError> {
    Ok(vec![named("track.svg", track::track_plot(sc, plan, rows))?])
}

/// The plots of `fly`: `fly-top.svg` and `fly-profiles.svg`.
///
/// # Errors
/// [`PlotError`] if the backend fails.
pub fn fly_plots(sc: &Scenario, trace: &FlyTrace<'_>) -> Result<Vec<OutputFile>, PlotError> {
    Ok(vec![
        named("fly-top.svg", fly::fly_top(sc, trace))?,
        named("fly-profiles.svg", fly::fly_profiles(sc, trace))?,
    ])
}

#[cfg(test)]
mod tests;
