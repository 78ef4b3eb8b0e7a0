//! The binary's calls into the planner and the quadrotor.

use anyhow::{Context as _, Result};

use apfplan::output::TrackRow;
use apfplan::scenario::Scenario;

use crate::summary::TrackingSummary;

/// A flown plan: the rows of `track.csv`, the summary figures and a note for a person.
pub struct Flight {
    pub rows: Vec<TrackRow>,
    pub summary: TrackingSummary,
    pub note: Option<String>,
}

/// Which planner a run uses (`--method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Run {
    /// The traditional APF.
    Traditional,
    /// The improved method.
    Improved,
    /// The improved method along a global guide through free space.
    Guided,
    /// The improved method, falling back to the guided one when it does not arrive; the
    /// plan's method and reason say which ran and why.
    Auto,
}

impl std::fmt::Display for Run {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Run::Traditional => "traditional",
            Run::Improved => "improved",
            Run::Guided => "guided",
            Run::Auto => "auto",
        })
    }
}

/// The guide's settings for a scenario: its `[guide]` margins and resolution (the floor the
/// vehicle's radius by default), the lattice over its `[space]`, the rest at the defaults.
pub fn guide_settings(sc: &Scenario) -> planner::guide::GuideSettings {
    planner::guide::GuideSettings {
        margin: sc.guide.margin,
        min_margin: sc.guide.min_margin,
        resolution: sc.guide.resolution,
        bounds: Some(apf_field::Bounds {
            min: sc.space.min,
            max: sc.space.max,
        }),
        ..planner::guide::GuideSettings::default()
    }
}

/// Plans `sc` with `run` from its start, on its field, with its settings and a memory budget
/// of `memory_budget` bytes.
pub fn plan(sc: &Scenario, run: Run, memory_budget: u64) -> Result<planner::Plan> {
    let settings = planner::Settings {
        memory_budget,
        ..sc.settings()
    };
    Ok(plan_on(
        sc.field(),
        sc.mission.start,
        &settings,
        run,
        &guide_settings(sc),
    )?)
}

/// Plans with `run` from `start` on `field` (not necessarily the scenario's: `fly` plans on
/// the world it knows at each replan).
///
/// # Errors
/// The planner's [`planner::PlanError`].
pub fn plan_on(
    field: &apf_field::Field,
    start: nalgebra::Vector3<f64>,
    settings: &planner::Settings,
    run: Run,
    guide: &planner::guide::GuideSettings,
) -> Result<planner::Plan, planner::PlanError> {
    match run {
        Run::Traditional => planner::traditional::plan(field, start, settings),
        Run::Improved => planner::improved::plan(field, start, settings),
        Run::Guided => planner::guided::plan(field, start, settings, guide),
        Run::Auto => planner::guided::auto(field, start, settings, guide),
    }
}

/// Flies the default quadrotor ([`quadrotor::VehicleParams::default`], the 1 kg class, with its
/// default controller) along the plan's samples (cubic Hermite reference through `p`, `v`),
/// recording every 0.1 s. A reference the vehicle cannot follow is still flown and reported in
/// the note.
pub fn track(plan: &planner::Plan, pb: &indicatif::ProgressBar) -> Result<Flight> {
    use quadrotor::FlightStatus;
    let reference =
        apfplan::flight::reference(plan).context("the plan is not a valid reference")?;
    let tracker =
        apfplan::flight::default_tracker().context("the quadrotor's settings are invalid")?;
    let mut progress = |fraction: f64| {
        // fraction is in (0, 1].
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        pb.set_position((fraction.clamp(0.0, 1.0) * 1000.0) as u64);
    };
    let flight = tracker
        .fly(&reference, None, Some(&mut progress))
        .context("the quadrotor could not fly the plan")?;
    let rows = flight
        .samples
        .iter()
        .map(|s| TrackRow {
            t: s.t,
            reference: [s.reference.x, s.reference.y, s.reference.z],
            position: [s.position.x, s.position.y, s.position.z],
            attitude_deg: [
                s.roll.to_degrees(),
                s.pitch.to_degrees(),
                s.yaw.to_degrees(),
            ],
            error: s.error,
        })
        .collect();
    let m = flight.metrics;
    let note = match flight.status {
        FlightStatus::Completed => None,
        FlightStatus::Infeasible(inf) => Some(format!(
            "note: the plan asks more than the quadrotor gives from t = {:.1} s ({:?}); it was \
             flown with the controller saturating",
            inf.t, inf.kind
        )),
        FlightStatus::Diverged { t } => Some(format!(
            "note: the simulation diverged at t = {t:.1} s; the flight stops there"
        )),
    };
    Ok(Flight {
        rows,
        summary: TrackingSummary {
            max_error_m: m.max_error_m,
            rms_error_m: m.rms_error_m,
            max_tilt_deg: m.max_tilt_rad.to_degrees(),
            saturated_time_s: m.saturated_time_s,
        },
        note,
    })
}
