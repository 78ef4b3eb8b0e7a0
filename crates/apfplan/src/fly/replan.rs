//! One replan of a flight: from the measured state, on what the planner knows, to the
//! reference the tracker follows next. Two replanners:
//!
//! * **window** ([`planner::online::Replanner`]): the sequential improved method (or the
//!   reactive APF with `--method traditional`) over a window of `[fly] window_steps` steps in
//!   the world the vehicle knows, each seen obstacle predicted at constant velocity, stage `k`
//!   linearised against the predicted poses at `t0 + k dt`, warm-started from the previous
//!   window. It avoids where the obstacles will be. Its clearance margin is the vehicle's
//!   radius plus [`TRACKING_MARGIN`].
//! * **whole** (the frozen world): the chosen method (`--method`, as for `plan`) over a static
//!   field, the map and every seen obstacle frozen at its predicted pose at the replan time,
//!   from the measured state all the way to the target, over the remaining horizon of the
//!   plan being flown when it arrives (so a replan from a state on the plan keeps its route).
//!   In a world that stands still and is wholly known its first replan is exactly
//!   `apfplan plan`'s plan; in a world that moves it
//!   avoids where the obstacles are, not where they will be: the baseline the window
//!   replanner is measured against. Guided and auto flights always replan so (a guide is a
//!   search over the whole map).
//!
//! A window flight remembers every static obstacle it has seen and, when it stops making
//! progress, attracts its windows to the points of a guide over what it knows
//! ([`super::escape`]).
//!
//! By default ([`Mode::Auto`]) a flight replans whole when nothing moves and no sensor limits
//! what is known, and by windows otherwise; an offline flight's one plan is whole (the plan
//! made before take-off, flown blind).

use std::time::Instant;

use anyhow::{Context as _, Result};
use apf_field::{Field, Motion};
use nalgebra::Vector3;
use quadrotor::{Reference, ReferenceSample};

use super::escape::Escape;
use super::world::{Seen, World};
use crate::engine::{self, Run};

/// What the window replanner keeps clear beyond the vehicle's radius, m: the tracking error
/// and the prediction's error within a replan period.
pub const TRACKING_MARGIN: f64 = 2.0;

/// Which replanner a flight uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Whole plans in a still, wholly known world (and for guided and auto); windows
    /// otherwise.
    Auto,
    /// The window replanner.
    Window,
    /// Whole plans over the frozen world.
    Whole,
}

/// What one replan produced.
pub struct Replanned {
    /// The reference from the replan's time (the plan's samples in flight time).
    pub reference: Reference,
    /// Its wall-clock compute time, ms (the one measurement that is not deterministic).
    pub compute_ms: f64,
    /// The whole plan (its times from 0 at the replan), for a whole replan.
    pub plan: Option<planner::Plan>,
    /// The samples (times from 0 at the replan).
    pub samples: Vec<planner::Sample>,
    /// How the plan ends: the plan's or the window's status.
    pub status: String,
    /// Why, for a person.
    pub reason: String,
}

#[allow(
    clippy::large_enum_variant,
    reason = "one per flight, never moved in a loop"
)]
enum Inner {
    Whole {
        run: Run,
        settings: planner::Settings,
        guide: planner::guide::GuideSettings,
        /// When the latest plan arrives (flight time, s), if it does.
        arrival: Option<f64>,
    },
    Window {
        online: Box<planner::online::Replanner>,
        world: Field,
        window_s: f64,
        escape: Escape,
    },
}

/// The replanner of a flight.
pub struct Replanner {
    inner: Inner,
}

impl Replanner {
    /// A replanner with `run` over `world`'s scenario in `mode` (an `offline` flight's one
    /// plan is whole in [`Mode::Auto`]), with a memory budget of `memory_budget` bytes.
    ///
    /// # Errors
    /// Settings the online replanner refuses, or the moving world's field cannot be built.
    pub fn new(
        world: &World<'_>,
        run: Run,
        mode: Mode,
        offline: bool,
        memory_budget: u64,
    ) -> Result<Self> {
        let sc = world.sc;
        let settings = planner::Settings {
            memory_budget,
            ..sc.settings()
        };
        let guides = matches!(run, Run::Guided | Run::Auto);
        let window = match mode {
            Mode::Auto => {
                !guides && !offline && (world.moving.iter().any(|m| *m) || sc.sensor.is_some())
            }
            Mode::Window => {
                anyhow::ensure!(
                    !guides,
                    "the window replanner flies the improved method or the traditional APF; \
                     guided and auto flights replan whole plans"
                );
                true
            }
            Mode::Whole => false,
        };
        let inner = if window {
            let method = match run {
                Run::Traditional => planner::Method::Traditional,
                _ => planner::Method::Improved,
            };
            let online = planner::online::Replanner::new(settings.clone(), sc.fly.window_steps)?
                .with_method(method)?
                .with_margin(sc.vehicle.radius + TRACKING_MARGIN)?;
            let motions = world.motions.iter().map(|m| (*m).clone()).collect();
            Inner::Window {
                online: Box::new(online),
                world: sc.field().clone().with_motions(motions)?,
                window_s: sc.fly.window_steps as f64 * settings.dt,
                escape: Escape::new(sc.field().target(), settings.stuck_window_s),
            }
        } else {
            Inner::Whole {
                run,
                settings,
                guide: engine::guide_settings(sc),
                arrival: None,
            }
        };
        Ok(Replanner { inner })
    }

    /// `window` or `whole`.
    pub fn name(&self) -> &'static str {
        match self.inner {
            Inner::Whole { .. } => "whole",
            Inner::Window { .. } => "window",
        }
    }

    /// The flight's progress measure at `p`, `dist` from the target: `(generation, to go)`,
    /// see [`Escape::progress`] (a whole replanner's is always `(0, dist)`).
    pub fn progress(&self, p: &Vector3<f64>, dist: f64) -> (usize, f64) {
        match &self.inner {
            Inner::Whole { .. } => (0, dist),
            Inner::Window { escape, .. } => escape.progress(p, dist),
        }
    }

    /// Plans at `t0` from the measured `(p, v)` with what `seen` holds.
    ///
    /// # Errors
    /// The planner's error (for a whole plan, a measured position inside a predicted
    /// obstacle is one: the caller keeps its previous reference).
    pub fn replan(
        &mut self,
        world: &World<'_>,
        t0: f64,
        p: Vector3<f64>,
        v: Vector3<f64>,
        seen: &[Seen],
    ) -> Result<Replanned> {
        match &mut self.inner {
            Inner::Whole {
                run,
                settings,
                guide,
                arrival,
            } => {
                let clock = Instant::now();
                let field = world.frozen_field(t0, seen)?;
                // The remaining horizon of the plan being flown, so that a replan from a
                // state on it keeps its route (the principle of optimality); the automatic
                // horizon of a fresh plan would choose another trade-off.
                let horizon = match *arrival {
                    Some(t_end) if t_end - t0 >= settings.dt => {
                        let n = ((t_end - t0) / settings.dt).round();
                        // Whole steps within max_steps (validated to fit a usize).
                        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
                        let n = (n as usize).clamp(1, settings.max_steps);
                        planner::Horizon::Fixed(n)
                    }
                    _ => settings.horizon,
                };
                let settings = planner::Settings {
                    start_velocity: v,
                    horizon,
                    ..settings.clone()
                };
                let plan = engine::plan_on(&field, p, &settings, *run, guide)?;
                *arrival = (plan.status == planner::Status::Arrived)
                    .then(|| t0 + plan.samples.last().map_or(0.0, |s| s.t));
                Ok(Replanned {
                    reference: reference_of(&plan.samples, t0)?,
                    compute_ms: clock.elapsed().as_secs_f64() * 1e3,
                    samples: plan.samples.clone(),
                    status: plan.status.to_string(),
                    reason: plan.reason.clone(),
                    plan: Some(plan),
                })
            }
            Inner::Window {
                online,
                world: true_world,
                window_s,
                escape,
            } => {
                let clock = Instant::now();
                let seen = escape.known(world, seen);
                let (goal, adopted) = escape.goal(world, t0, p, &seen)?;
                let mut known = known_field(world, true_world, t0, &seen, *window_s)?;
                if goal != known.target() {
                    known = known.with_target(goal)?;
                }
                let w = online.replan(&known, t0, p, v)?;
                let reason = match adopted {
                    Some(escape) => format!("{escape}; {}", w.reason),
                    None => w.reason,
                };
                Ok(Replanned {
                    reference: reference_of(&w.samples, t0)?,
                    compute_ms: clock.elapsed().as_secs_f64() * 1e3,
                    plan: None,
                    status: w.status.to_string(),
                    reason,
                    samples: w.samples,
                })
            }
        }
    }
}

/// The field the window replanner plans on at `t0`: the true world's obstacles, the map at
/// its motions (still), every seen obstacle at the constant-velocity prediction from its
/// look, the others absent; the movers' broad phase swept over the window.
pub(super) fn known_field(
    world: &World<'_>,
    true_world: &Field,
    t0: f64,
    seen: &[Seen],
    window_s: f64,
) -> Result<Field> {
    let mut next = seen.iter().peekable();
    let mut motions = Vec::with_capacity(world.rest.len());
    for (i, m) in world.motions.iter().enumerate() {
        motions.push(if world.mapped[i] {
            (*m).clone()
        } else if let Some(s) = next.next_if(|s| s.index == i) {
            Motion::linear(s.t, s.displacement, s.velocity)?
        } else {
            Motion::absent()
        });
    }
    true_world
        .clone()
        .with_motions(motions)?
        .with_time_window(t0, t0 + window_s)
        .context("the known world's swept broad phase")
}

/// Plan samples (times from 0) as a cubic Hermite reference from `t0` (one sample is held
/// for a second).
///
/// # Errors
/// Samples that are not a valid reference.
pub fn reference_of(plan: &[planner::Sample], t0: f64) -> Result<Reference> {
    let mut samples: Vec<ReferenceSample> = plan
        .iter()
        .map(|s| ReferenceSample {
            t: t0 + s.t,
            position: s.p,
            velocity: s.v,
            acceleration: s.a,
        })
        .collect();
    if samples.len() == 1 {
        let mut hold = samples[0];
        hold.t += 1.0;
        hold.velocity = Vector3::zeros();
        hold.acceleration = Vector3::zeros();
        samples.push(hold);
    }
    Ok(Reference::cubic(samples)?)
}
