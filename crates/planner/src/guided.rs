//! Guided planning: the attraction follows the global guide ([`crate::guide`]) through
//! subgoals switched on arrival, and the terminal condition is at the real target.
//!
//! # The legs
//! The guide's points after the start are the subgoals `g_1, ..., g_N = p_t`. Leg `i` plans
//! from the state the previous leg ended in (position and velocity) in the field whose
//! attraction points at `g_i`, `F_y = k_a (g_i - p)/|g_i - p|`, with the same obstacles, ground
//! and damping: the improved method ([`plan`]) or the traditional APF ([`traditional`]). An
//! intermediate leg arrives when its plan passes within [`GuideSettings::switch_radius`] of
//! `g_i` (velocity free); the plan then continues from the end of that step, so every step of
//! the guided plan is a whole `dt` (if that full step would enter an obstacle, the step is
//! dropped and the next leg starts where it began). Only the last step of the plan can be a
//! fraction of `dt` (the arrival at the real target). A plan that runs away is cut and
//! reported as [`Status::Diverged`] (see `runaway.rs`). The last leg is
//! the planner's own problem: attraction, terminal condition `p(n) = p_t` (and `v(n) = 0` if
//! asked) and arrival tolerance of the real target. Each leg's step budget is what the
//! earlier legs left of `max_steps`; each leg chooses its own horizon (`Horizon::Auto`).
//!
//! # What a guided plan's samples mean
//! `a(k) = r_i(p(k), v(k)) + u(k)` where `r_i` is the field of the leg's subgoal and `u(k)`
//! the additional control, `|u(k)| <= u_m` exactly as in the improved method. Every field
//! `r_i` has the same repulsion bound `C1` and attraction bound `C2 = k_a` as the real one, so
//! the appendix theorem ([`crate::theorem::theorem_for`] on the real field) bounds the speed
//! and the acceleration of a guided plan too.
//!
//! # The space
//! With [`Settings::space`] the guide's lattice covers the space (its intersection with
//! [`GuideSettings::bounds`] where they meet) and keeps the margin from its faces, so the
//! guide lies in it. The legs are not bounded by it one by one (the last one is, so that its
//! reason says where it left); the joined plan is checked as every plan is
//! ([`crate::space`]): one that reaches the target with a sample outside is
//! [`Status::LeftSpace`].
//!
//! # The last leg
//! A last leg that stops short of the target is planned again with longer fixed horizons
//! (1.5, 2 and 3 times its steps; see `last_leg`).
//!
//! # No path
//! When the guide finds no path at any margin of its schedule ([`crate::guide`]), the plan is
//! the start alone with status [`Status::Stuck`] and the guide's reason ("no path at margin
//! 15 m (lattice 5 m) nor at 7.5, ... m (lattices ...): the target is enclosed ..."). The
//! reason of a plan along a guide names the margin the guide kept. A leg that does not arrive ends the plan with that leg's status and
//! reason.

use std::time::Instant;

use apf_field::{Bounds, Field};
use nalgebra::Vector3;

use crate::guide::{self, Guide, GuideSettings, Search};
use crate::model::{Model, step};
use crate::result::{IterationStats, Method, Plan, Sample, Status};
use crate::traditional::final_sample;
use crate::{
    Horizon, PlanError, Settings, TerminalVelocity, improved, memory, metrics, runaway, space,
    traditional as trad,
};

/// Plans with the improved method along the guide (see the module doc).
///
/// # Errors
/// [`PlanError`] for invalid settings or guide settings, a start that is not finite or lies
/// inside an obstacle, or settings whose [`crate::memory::estimate`] exceeds the memory
/// budget.
pub fn plan(
    field: &Field,
    start: Vector3<f64>,
    settings: &Settings,
    guide_settings: &GuideSettings,
) -> Result<Plan, PlanError> {
    follow(field, start, settings, guide_settings, Leg::Improved)
}

/// Plans with the traditional APF (`u = 0`) along the guide, for comparison. The plan's
/// method is [`Method::Traditional`]; its reason says it was guided.
///
/// # Errors
/// As [`plan`].
pub fn traditional(
    field: &Field,
    start: Vector3<f64>,
    settings: &Settings,
    guide_settings: &GuideSettings,
) -> Result<Plan, PlanError> {
    follow(field, start, settings, guide_settings, Leg::Traditional)
}

/// The improved method, falling back to guided planning when its plan does not arrive. The
/// plan's method says which ran ([`Method::Improved`] or [`Method::Guided`]) and its reason
/// why: "improved arrived: ..." or "improved did not arrive (stuck: ...); guided: ...".
/// `plan_time_ms` counts both runs.
///
/// # Errors
/// As [`plan`].
pub fn auto(
    field: &Field,
    start: Vector3<f64>,
    settings: &Settings,
    guide_settings: &GuideSettings,
) -> Result<Plan, PlanError> {
    guide_settings.validate()?;
    let mut first = improved::plan(field, start, settings)?;
    if first.status == Status::Arrived {
        first.reason = format!("improved arrived: {}", first.reason);
        return Ok(first);
    }
    let mut second = plan(field, start, settings, guide_settings)?;
    second.reason = format!(
        "improved did not arrive ({}: {}); guided: {}",
        first.status, first.reason, second.reason
    );
    second.plan_time_ms += first.plan_time_ms;
    Ok(second)
}

/// Which planner flies each leg.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Leg {
    Improved,
    Traditional,
}

impl Leg {
    fn run(
        self,
        field: &Field,
        start: Vector3<f64>,
        settings: &Settings,
    ) -> Result<Plan, PlanError> {
        match self {
            Leg::Improved => improved::plan(field, start, settings),
            Leg::Traditional => trad::plan(field, start, settings),
        }
    }

    fn method(self) -> Method {
        match self {
            Leg::Improved => Method::Guided,
            Leg::Traditional => Method::Traditional,
        }
    }

    /// The reason as the plan carries it: a guided traditional plan says it was guided (its
    /// method is `traditional`).
    fn label(self, reason: String) -> String {
        match self {
            Leg::Improved => reason,
            Leg::Traditional => format!("guided traditional APF: {reason}"),
        }
    }
}

/// The field of one leg: the same obstacles, ground and parameters, attracting to `goal`,
/// under the goal-aware repulsion about `goal` (docs/method.md 1.1), so that a goal beside an
/// obstacle is still the leg's equilibrium. The obstacles keep their motions. A field that
/// cannot be built is [`PlanError::InvalidSetting`] named `name`, its reason naming `what`
/// the goal is.
pub(crate) fn leg_field(
    field: &Field,
    goal: Vector3<f64>,
    name: &'static str,
    what: &str,
) -> Result<Field, PlanError> {
    field
        .clone()
        .with_target(goal)
        .and_then(|f| f.with_repulsion_law(field.repulsion_law().to_goal_aware()))
        .map_err(|e| PlanError::InvalidSetting {
            name,
            reason: format!("the field of {what} could not be built: {e}"),
        })
}

fn describe_guide(g: &Guide) -> String {
    let narrowed = if g.failed_margins.is_empty() {
        String::new()
    } else {
        let tried: Vec<String> = g.failed_margins.iter().map(|m| format!("{m}")).collect();
        format!(", no path at margin {} m", tried.join(", "))
    };
    format!(
        "a guide of {} legs, {:.1} m (margin {} m{narrowed}, lattice {} m, {} of {} lattice \
         points evaluated)",
        g.points.len() - 1,
        g.length_m,
        g.margin,
        g.resolution,
        g.evaluated,
        g.cells
    )
}

/// The guide's lattice box with an operating space: the space, or its intersection with the
/// guide's own bounds where they meet (the space alone where they do not), so that the guide
/// never leaves the space.
fn lattice_in_space(space: &Bounds, bounds: Option<&Bounds>) -> Bounds {
    let Some(b) = bounds else {
        return *space;
    };
    let both = Bounds {
        min: b.min.sup(&space.min),
        max: b.max.inf(&space.max),
    };
    if (0..3).all(|i| both.min[i] < both.max[i]) {
        both
    } else {
        *space
    }
}

/// Adds the statistics of a leg to the total.
fn add_stats(total: &mut IterationStats, leg: Option<&IterationStats>) {
    if let Some(s) = leg {
        total.absorb(s);
        total.relinearisations += s.relinearisations;
    }
}

fn follow(
    field: &Field,
    start: Vector3<f64>,
    settings: &Settings,
    guide_settings: &GuideSettings,
    leg: Leg,
) -> Result<Plan, PlanError> {
    let clock = Instant::now();
    let model = Model::new(field, settings)?;
    model.check_start(start)?;
    memory::check(settings, leg.method())?;
    let in_space;
    let guide_settings = match settings.space {
        Some(space) => {
            in_space = GuideSettings {
                bounds: Some(lattice_in_space(&space, guide_settings.bounds.as_ref())),
                ..guide_settings.clone()
            };
            &in_space
        }
        None => guide_settings,
    };
    let guide = match guide::build(field, start, guide_settings)? {
        Search::Found(g) => g,
        Search::NoPath(np) => {
            let samples = vec![final_sample(0, 0.0, start, settings.start_velocity)];
            let metrics = metrics::compute(&samples, &model, settings, Status::Stuck);
            return Ok(Plan {
                method: leg.method(),
                status: Status::Stuck,
                reason: leg.label(np.reason),
                samples,
                metrics,
                plan_time_ms: clock.elapsed().as_secs_f64() * 1e3,
                iterations: None,
            });
        }
    };
    let Legs {
        mut samples,
        mut stats,
        flown,
        outcome,
    } = fly_legs(field, &model, start, settings, guide_settings, &guide, leg)?;
    let (status, reason) = outcome.unwrap_or_else(|| {
        (
            Status::Arrived,
            format!(
                "reached the target within {} m along {}",
                settings.arrive_tolerance,
                describe_guide(&guide)
            ),
        )
    });
    let reason = if status == Status::Arrived {
        reason
    } else {
        format!("along {}: {reason}", describe_guide(&guide))
    };
    if samples.is_empty() {
        samples.push(final_sample(0, 0.0, start, settings.start_velocity));
    }
    let metrics = metrics::compute(&samples, &model, settings, status);
    stats.candidate = format!("guided: {flown} legs");
    let mut plan = Plan {
        method: leg.method(),
        status,
        reason: leg.label(format!(
            "{reason}; legs on the {} repulsion",
            field.repulsion_law().to_goal_aware().describe()
        )),
        samples,
        metrics,
        plan_time_ms: 0.0,
        iterations: None,
    };
    runaway::contain(&mut plan, &model, settings);
    space::confine(&mut plan, settings);
    stats.horizon = plan.metrics.steps;
    plan.iterations = (leg == Leg::Improved).then_some(stats);
    plan.plan_time_ms = clock.elapsed().as_secs_f64() * 1e3;
    Ok(plan)
}

/// What flying the legs produced.
struct Legs {
    samples: Vec<Sample>,
    stats: IterationStats,
    flown: usize,
    /// `None` when the last leg arrived.
    outcome: Option<(Status, String)>,
}

/// A last leg that passes the target at speed does not meet `v(n) = 0` (the improved leg
/// brakes to a stop itself; a traditional one does not): it has not arrived.
fn require_stop(settings: &Settings, plan: &mut Plan) {
    if plan.status == Status::Arrived
        && let Some(end) = plan.samples.last()
        && !settings.stops_at(&end.v)
    {
        plan.status = Status::Stuck;
        plan.reason = format!(
            "it reached the target at {:.2} m/s, above the stop tolerance {} m/s of \
             terminal_velocity = zero",
            end.v.norm(),
            settings.stop_tolerance
        );
    }
}

/// The settings of a leg from velocity `v` at time `t0` after `k0` steps (the world time
/// follows the plan: `start_time + t0`): the step budget left, the
/// automatic horizon, and for an intermediate leg the switch radius as its tolerance, the
/// velocity free.
fn leg_settings(
    settings: &Settings,
    guide_settings: &GuideSettings,
    (v, t0): (Vector3<f64>, f64),
    k0: usize,
    last: bool,
) -> Settings {
    let mut sub = settings.clone();
    sub.start_velocity = v;
    sub.start_time = settings.start_time + t0;
    sub.max_steps = settings.max_steps - k0;
    sub.horizon = Horizon::Auto;
    if !last {
        // The space bounds the whole plan, checked once it is joined (`follow`); the last
        // leg is checked on its own too (its reason then says where it left).
        sub.space = None;
        sub.arrive_tolerance = guide_settings.switch_radius;
        sub.terminal_velocity = TerminalVelocity::Free;
    }
    sub
}

/// The horizons the last leg is planned again with when it stops short, as multiples of the
/// steps of its first plan (see [`last_leg`]).
const LAST_LEG_STRETCH: [f64; 3] = [1.5, 2.0, 3.0];

/// The last leg: planned with the automatic horizon, and when that plan stops short of the
/// target (stuck or out of steps, not collided, diverged or out of the space), planned again
/// with the fixed horizons [`LAST_LEG_STRETCH`] times its steps (within the step budget), the
/// first that arrives (and stops, with `terminal_velocity = zero`) kept.
///
/// The leg starts at the last subgoal with the velocity of the leg before, which can point
/// well away from the target; the automatic horizon searches within 25 % of the natural
/// horizon of its initial trajectories (`improved`), and a straight one underestimates how
/// long the turn takes, so the plan that ends closest can end metres short at speed. A longer
/// horizon gives the turn its time.
fn last_leg(
    leg: Leg,
    field: &Field,
    p: Vector3<f64>,
    sub: &Settings,
    stats: &mut IterationStats,
) -> Result<Plan, PlanError> {
    let first = leg.run(field, p, sub)?;
    add_stats(stats, first.iterations.as_ref());
    let short = matches!(first.status, Status::Stuck | Status::MaxSteps);
    if leg != Leg::Improved || !short {
        return Ok(first);
    }
    let steps = first.metrics.steps.max(1) as f64;
    let mut tried = first.metrics.steps;
    for stretch in LAST_LEG_STRETCH {
        let n = crate::ceil_steps(stretch * steps, sub.max_steps);
        if n <= tried {
            continue;
        }
        tried = n;
        let longer = Settings {
            horizon: Horizon::Fixed(n),
            ..sub.clone()
        };
        let plan = leg.run(field, p, &longer)?;
        add_stats(stats, plan.iterations.as_ref());
        let stops = plan.samples.last().is_some_and(|s| sub.stops_at(&s.v));
        if plan.status == Status::Arrived && stops {
            return Ok(plan);
        }
    }
    Ok(first)
}

/// Flies the legs of the guide in turn (see the module doc).
fn fly_legs(
    field: &Field,
    model: &Model<'_>,
    start: Vector3<f64>,
    settings: &Settings,
    guide_settings: &GuideSettings,
    guide: &Guide,
    leg: Leg,
) -> Result<Legs, PlanError> {
    let dt = settings.dt;
    let goals = &guide.points[1..];
    let mut samples: Vec<Sample> = Vec::new();
    let mut stats = IterationStats::default();
    let (mut p, mut v) = (start, settings.start_velocity);
    let (mut k0, mut t0) = (0usize, 0.0f64);
    let mut flown = 0;
    let mut outcome: Option<(Status, String)> = None;
    for (i, &goal) in goals.iter().enumerate() {
        let last = i + 1 == goals.len();
        if !last && (goal - p).norm() <= guide_settings.switch_radius {
            continue;
        }
        if k0 >= settings.max_steps {
            samples.push(final_sample(k0, t0, p, v));
            outcome = Some((
                Status::MaxSteps,
                format!(
                    "the step budget of {} steps ran out on leg {}",
                    settings.max_steps,
                    i + 1
                ),
            ));
            break;
        }
        let sub_field;
        // The last leg attracts to the target: the given field serves if it is goal-aware.
        let leg_field_ref =
            if last && field.repulsion_law() == field.repulsion_law().to_goal_aware() {
                field
            } else {
                sub_field = leg_field(field, goal, "guide", "a subgoal")?;
                &sub_field
            };
        let sub = leg_settings(settings, guide_settings, (v, t0), k0, last);
        let leg_plan = if last {
            last_leg(leg, leg_field_ref, p, &sub, &mut stats)?
        } else {
            let plan = leg.run(leg_field_ref, p, &sub)?;
            add_stats(&mut stats, plan.iterations.as_ref());
            plan
        };
        flown += 1;
        let shift = |s: &Sample| Sample {
            k: s.k + k0,
            t: s.t + t0,
            ..*s
        };
        let n = leg_plan.samples.len();
        let mut leg_plan = leg_plan;
        if last {
            require_stop(settings, &mut leg_plan);
        }
        if leg_plan.status != Status::Arrived || last {
            samples.extend(leg_plan.samples.iter().map(shift));
            if leg_plan.status != Status::Arrived {
                outcome = Some((
                    leg_plan.status,
                    format!(
                        "leg {} of {} towards ({:.1}, {:.1}, {:.1}) ended {}: {}",
                        i + 1,
                        goals.len(),
                        goal.x,
                        goal.y,
                        goal.z,
                        leg_plan.status,
                        leg_plan.reason
                    ),
                ));
            }
            break;
        }
        if n < 2 {
            // Nothing was flown (the plan started at its subgoal).
            continue;
        }
        // An intermediate leg arrived: keep its applied steps and continue from the end of the
        // whole arriving step; when that step would collide, the arriving step is dropped and
        // the next leg starts from its beginning. Legs join on whole steps either way.
        let last_applied = leg_plan.samples[n - 2];
        let (p1, v1) = step(last_applied.p, last_applied.v, last_applied.a, dt);
        let at = t0 + last_applied.t;
        if model.collision_on_step(last_applied.p, p1, at).is_none() {
            samples.extend(leg_plan.samples[..n - 1].iter().map(shift));
            p = p1;
            v = v1;
            k0 += n - 1;
            t0 += last_applied.t + dt;
        } else {
            samples.extend(leg_plan.samples[..n - 2].iter().map(shift));
            p = last_applied.p;
            v = last_applied.v;
            k0 += n - 2;
            t0 += last_applied.t;
        }
    }
    Ok(Legs {
        samples,
        stats,
        flown,
        outcome,
    })
}
