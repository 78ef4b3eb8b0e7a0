//! The binary's calls into the planner and the quadrotor.

use anyhow::{Context as _, Result};

use apfplan::output::TrackRow;
use apfplan::scenario::Scenario;

use crate::summary::{
    CollisionSummary, MovingRunSummary, RunSummary, TrackClearanceSummary, TrackingSummary,
};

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

/// Plans `sc` with `run` from its start, on its field with the obstacles' motions
/// ([`apfplan::timed::planning_field`]: step `k` of the plan meets every obstacle at its pose
/// at `k dt`; the guide of guided and auto searches the world at `t = 0`), with its settings
/// and a memory budget of `memory_budget` bytes.
pub fn plan(sc: &Scenario, run: Run, memory_budget: u64) -> Result<planner::Plan> {
    let settings = planner::Settings {
        memory_budget,
        ..sc.settings()
    };
    let field = apfplan::timed::planning_field(sc)
        .context("the field of the moving obstacles could not be built")?;
    Ok(plan_on(
        &field,
        sc.mission.start,
        &settings,
        run,
        &guide_settings(sc),
    )?)
}

/// The summary of a plan of `sc`: [`RunSummary::of`], and for a scenario with moving
/// obstacles its closest approach to them at its times ([`apfplan::timed::mover_clearance`]).
///
/// # Errors
/// The field of the movers cannot be built, or the plan's samples are not finite.
pub fn run_summary(sc: &Scenario, plan: &planner::Plan) -> Result<RunSummary> {
    let mut run = RunSummary::of(plan);
    let movers = apfplan::timed::movers(sc);
    if movers.is_empty() {
        return Ok(run);
    }
    let samples: Vec<_> = plan.samples.iter().map(|s| (s.t, s.p)).collect();
    let c = apfplan::timed::mover_clearance(sc, &samples)
        .context("the plan's clearance to the moving obstacles")?;
    run.moving = Some(MovingRunSummary {
        obstacles: movers.len(),
        min_clearance_m: c.map(|c| c.distance),
        min_clearance_bound_m: c.map(|c| c.lower_bound),
        obstacle: c.map(|c| sc.obstacles[c.obstacle].name.clone()),
        t_s: c.map(|c| c.t),
    });
    Ok(run)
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
/// the note. With moving obstacles in `sc`, the flight's clearance to every obstacle at its
/// pose at each physics step (the plan's clock: the flight starts at `t = 0`) is checked as
/// `fly` checks it ([`tracked_clearance`]).
pub fn track(sc: &Scenario, plan: &planner::Plan, pb: &indicatif::ProgressBar) -> Result<Flight> {
    use quadrotor::FlightStatus;
    let reference =
        apfplan::flight::reference(plan).context("the plan is not a valid reference")?;
    let moving = !apfplan::timed::movers(sc).is_empty();
    let tracker = if moving {
        apfplan::flight::every_step_tracker()
    } else {
        apfplan::flight::default_tracker()
    }
    .context("the quadrotor's settings are invalid")?;
    let mut progress = |fraction: f64| {
        // fraction is in (0, 1].
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        pb.set_position((fraction.clamp(0.0, 1.0) * 1000.0) as u64);
    };
    let flight = tracker
        .fly(&reference, None, Some(&mut progress))
        .context("the quadrotor could not fly the plan")?;
    let (flight, clearance) = if moving {
        let (thinned, every_step) = apfplan::flight::thin_to_default(flight);
        (thinned, Some(tracked_clearance(sc, &every_step)))
    } else {
        (flight, None)
    };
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
            moving: clearance,
        },
        note,
    })
}

/// The clearance of a tracked flight (`samples` at every physics step, the plan's clock) to
/// every obstacle of `sc` at its true pose: `fly`'s [`Monitor`] (a certified bound on the
/// segments between steps, the vehicle's radius taken off) and its first contact.
///
/// [`Monitor`]: crate::fly::clearance::Monitor
pub fn tracked_clearance(
    sc: &Scenario,
    samples: &[quadrotor::TrackSample],
) -> TrackClearanceSummary {
    use crate::fly::clearance::{Contact, Monitor};
    use crate::fly::world::World;
    let world = World::new(sc);
    let Some(first) = samples.first() else {
        return TrackClearanceSummary {
            min_clearance_m: None,
            min_clearance_obstacle: None,
            min_clearance_sampled_m: None,
            collided_with: None,
            collision: None,
        };
    };
    let mut monitor = Monitor::new(&world, sc.vehicle.radius, first.t, &first.position);
    let mut contact: Option<Contact> = None;
    for w in samples.windows(2) {
        let (s0, s1) = (&w[0], &w[1]);
        let inside = monitor.step(&world, s1.t, s1.t - s0.t, &s1.position);
        Contact::note(&mut contact, s1.t, inside);
    }
    TrackClearanceSummary {
        min_clearance_m: monitor.least().map(|(c, _)| c),
        min_clearance_obstacle: monitor.min_obstacle.map(|i| world.name(i).to_owned()),
        min_clearance_sampled_m: monitor.least_sampled(),
        collided_with: contact.as_ref().map(|c| world.name(c.index).to_owned()),
        collision: contact
            .as_ref()
            .map(|c| CollisionSummary::of(c, |i| world.name(i).to_owned())),
    }
}
