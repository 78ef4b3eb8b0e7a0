//! Priority planning of a swarm: one UAV after the other, each against the earlier UAVs'
//! tracks as known moving obstacles (docs/method.md, "Many UAVs").
//!
//! Holding first ([`SwarmSettings::hold_first`]): where the earlier UAVs block a UAV's
//! traditional rollout at its start time, the improved method would leave it only by its
//! detours and iterate every one of them, ten times the work of a plan seeded by an arriving
//! rollout (the antipodal swap of 32: 14 of its UAVs took 95 to 800 ms each that way, the
//! others 3 to 65 ms). A UAV is therefore first held at its start (later starts, `delay_step_s`
//! apart, up to `hold_delays` of them) until its traditional rollout arrives clear of the
//! earlier tracks, a ground delay, and planned from there; its plan is checked exactly as
//! every plan is.
//!
//! A UAV that no hold clears is planned in full at no more than
//! [`SwarmSettings::fallback_starts`] starts, at each first by the right-hand rule (`side.rs`:
//! two improved plans through a point beside the middle of its straight line, which breaks
//! the head-on meeting of two UAVs swapping places) and then by the detours and the guide
//! ([`guided::auto`]); the work a blocked UAV takes is so capped (at 64 UAVs each full plan
//! costs up to a second).
//!
//! The order ([`priority_order`]) puts a UAV whose start another UAV's target lies on right
//! after that UAV: it must leave before the other arrives and stays, and it does so best
//! while the air is still free. After a reorder (the deadlock rule, module doc of `swarm`)
//! every later UAV whose arrived plan still keeps the separation from all the tracks now
//! before it keeps that plan; only the others are planned again (at 64 UAVs planning every
//! later UAV again after each of 15 reorders was four fifths of the time).

use std::time::Instant;

use apf_field::{Field, FieldError, FieldParams, Motion, Obstacle, Repulsion};
use nalgebra::Vector3;

use super::side;
use super::track::{
    Deadlock, PairApproach, SwarmError, Track, closest_approach, deadlock, min_separation,
    pair_approaches,
};
use crate::guide::GuideSettings;
use crate::{Plan, PlanError, Settings, Status, guided};

/// One UAV of a swarm, as the planner sees it.
#[derive(Clone, Debug, PartialEq)]
pub struct Agent {
    /// Start position, m.
    pub start: Vector3<f64>,
    /// Target, m.
    pub target: Vector3<f64>,
    /// Its planner settings, with its `start_time`, `start_velocity` and vehicle bounds.
    pub settings: Settings,
    /// Its mass, kg (the field's gains are the scene's).
    pub mass: f64,
}

/// How a swarm is planned by priority.
#[derive(Clone, Debug, PartialEq)]
pub struct SwarmSettings {
    /// The least distance between any two UAVs' centres, m (finite, `> 0`).
    pub separation: f64,
    /// The repulsion of an earlier UAV's ball on a later UAV.
    pub repulsion: Repulsion,
    /// The UAVs planned first, in that order (indices, each at most once); the others follow
    /// longest straight line first, a UAV whose start another one lands on right after it
    /// ([`priority_order`]).
    pub order: Vec<usize>,
    /// The guide of the improved method's fallback ([`guided::auto`]).
    pub guide: GuideSettings,
    /// The deadlock test's window, s (default 30), and progress, m (default 1).
    pub deadlock_window_s: f64,
    /// See `deadlock_window_s`.
    pub deadlock_progress_m: f64,
    /// How many times a plan that grazes an earlier UAV is planned again with the ball grown
    /// by a quarter (default 3).
    pub regrow: usize,
    /// Threads of the pairwise separation check (the result does not depend on it).
    pub threads: usize,
    /// A UAV that does not arrive, or grazes an earlier one, is planned again starting
    /// `delay_step_s` later (it holds at its start meanwhile), up to `max_delays` times
    /// (defaults 5 s and 12).
    pub delay_step_s: f64,
    /// See `delay_step_s`.
    pub max_delays: usize,
    /// With [`SwarmSettings::hold_first`]: how many later starts of `delay_step_s` the
    /// traditional rollout alone is tried at, beyond `max_delays` where it is larger
    /// (default 24, two minutes: a rollout costs milliseconds).
    pub hold_delays: usize,
    /// How many starts a UAV whose rollout clears at none of its `hold_delays` starts (or
    /// whose plan from the clear start fails) is planned at in full, the detours and the
    /// guide, among its own start time and the later ones of `delay_step_s` up to
    /// `max_delays` (default 4): each such plan costs up to a second against many balls, so
    /// a blocked UAV's work is capped.
    pub fallback_starts: usize,
    /// How far to the right of the middle of its straight line a UAV that is planned by the
    /// right-hand rule passes, m (default 15, half the balls' default safety distance; see
    /// `side.rs`).
    pub side_offset_m: f64,
    /// Hold at the start before detouring (default true): a UAV whose traditional rollout
    /// (the cheap first trajectory of the improved method) does not arrive clear of the
    /// earlier UAVs at its own start time is first tried at the later starts of
    /// `delay_step_s` by that rollout alone, and planned from the first start where it
    /// arrives clear (a ground delay, as air traffic is deconflicted); only when no start
    /// clears it is it planned at its own start time by the improved method's detours and
    /// the guide. Off: every UAV is planned at its own start time first.
    pub hold_first: bool,
}

impl SwarmSettings {
    /// The defaults at `separation` (the balls repel as [`Repulsion::default`]: the paper's
    /// `eps` 30, `l` 0.1 1/m, `d0` 30 m, so a later UAV turns early).
    pub fn new(separation: f64) -> Self {
        Self {
            separation,
            repulsion: Repulsion::default(),
            order: Vec::new(),
            guide: GuideSettings::default(),
            deadlock_window_s: 30.0,
            deadlock_progress_m: 1.0,
            regrow: 2,
            threads: 1,
            delay_step_s: 5.0,
            max_delays: 12,
            hold_delays: 24,
            fallback_starts: 4,
            side_offset_m: 15.0,
            hold_first: true,
        }
    }
}

/// What happened to one UAV.
#[derive(Clone, Debug, PartialEq)]
pub struct AgentOutcome {
    /// Its final plan.
    pub plan: Plan,
    /// Its track (world times).
    pub track: Track,
    /// True only when its plan arrived and it keeps the separation from every UAV planned
    /// before it.
    pub arrived: bool,
    /// The radius of the balls it was planned against, m (`separation`, or grown).
    pub ball_radius: f64,
    /// The deadlock found on its first failed plan, if any.
    pub deadlock: Option<Deadlock>,
    /// How long it waited at its start beyond its own start time, s (a multiple of
    /// [`SwarmSettings::delay_step_s`]).
    pub delay_s: f64,
    /// Wall-clock time of all its plans, ms.
    pub plan_ms: f64,
}

/// A swarm planned by priority.
#[derive(Clone, Debug, PartialEq)]
pub struct SwarmPlan {
    /// The order the final plans were made in (indices).
    pub order: Vec<usize>,
    /// Per UAV (input order).
    pub outcomes: Vec<AgentOutcome>,
    /// Every pair's closest approach ([`pair_approaches`]).
    pub approaches: Vec<PairApproach>,
    /// The closest pair, `None` for one UAV.
    pub closest: Option<PairApproach>,
    /// Deadlocks broken by moving a UAV up the order, in the order they happened.
    pub reorders: Vec<Deadlock>,
    /// Wall-clock time of the whole planning, ms.
    pub plan_ms: f64,
}

impl SwarmPlan {
    /// How many UAVs arrived.
    pub fn arrived(&self) -> usize {
        self.outcomes.iter().filter(|o| o.arrived).count()
    }

    /// The least closest approach between two UAVs that both arrived, m (infinite for fewer
    /// than two): every such pair keeps the separation, while a UAV that did not arrive may
    /// sit where another passes.
    pub fn least_between_arrived(&self) -> f64 {
        self.approaches
            .iter()
            .filter(|p| self.outcomes[p.pair.0].arrived && self.outcomes[p.pair.1].arrived)
            .map(|p| p.approach.distance)
            .fold(f64::INFINITY, f64::min)
    }
}

/// The default order: `given` first, then the rest longest straight line first (ties by
/// index), except that a UAV whose start lies within `2 * separation` of the target of the UAV
/// just placed comes right after it (the nearest such start, ties by index). That UAV's start
/// is where the other one ends and stays: it has to leave before the other arrives, and it
/// does so best while few UAVs are planned before it (the antipodal swap, where every target
/// is another UAV's start, is planned pair by pair).
pub fn priority_order(agents: &[Agent], given: &[usize], separation: f64) -> Vec<usize> {
    let mut order: Vec<usize> = given.to_vec();
    let mut rest: Vec<usize> = (0..agents.len()).filter(|i| !given.contains(i)).collect();
    let len = |i: usize| (agents[i].target - agents[i].start).norm();
    rest.sort_by(|&a, &b| len(b).total_cmp(&len(a)).then(a.cmp(&b)));
    let reach = 2.0 * separation;
    while !rest.is_empty() {
        let landing = order.last().map(|&i| agents[i].target).and_then(|target| {
            rest.iter()
                .enumerate()
                .map(|(k, &j)| (k, j, (agents[j].start - target).norm()))
                .filter(|&(_, _, d)| d < reach)
                .min_by(|a, b| a.2.total_cmp(&b.2).then(a.1.cmp(&b.1)))
                .map(|(k, _, _)| k)
        });
        order.push(rest.remove(landing.unwrap_or(0)));
    }
    order
}

/// The field of one agent: `scene`'s obstacles (with their motions), ground, gains and law,
/// its own mass and target, and a ball of radius `radius` moving along each of `others`.
///
/// # Errors
/// [`FieldError`] from building the field.
pub fn agent_field(
    scene: &Field,
    agent: &Agent,
    others: &[&Track],
    radius: f64,
    repulsion: Repulsion,
) -> Result<Field, FieldError> {
    let mut obstacles: Vec<Obstacle> = scene.obstacles().to_vec();
    let mut motions: Vec<Motion> = (0..obstacles.len())
        .map(|i| scene.motion(i).clone())
        .collect();
    for (k, t) in others.iter().enumerate() {
        obstacles.push(
            Obstacle::ball(t.points()[0], radius)?
                .with_repulsion(repulsion)
                .with_name(format!("uav-ball-{k}")),
        );
        motions.push(t.motion()?);
    }
    let params = FieldParams {
        mass: agent.mass,
        ..*scene.params()
    };
    Field::new(params, agent.target, obstacles, scene.ground().cloned())?
        .with_repulsion_law(scene.repulsion_law())?
        .with_motions(motions)
}

/// Plans every agent by priority (module doc).
///
/// # Errors
/// [`SwarmError::Invalid`] for a separation that is not finite and `> 0`, a delay step that is
/// not finite and `>= 0`, or an order index
/// out of range or repeated; [`SwarmError::Field`] when a field cannot be built;
/// [`SwarmError::Plan`] when a planner refuses its settings.
pub fn plan_priority(
    scene: &Field,
    agents: &[Agent],
    settings: &SwarmSettings,
) -> Result<SwarmPlan, SwarmError> {
    let clock = Instant::now();
    let sep = settings.separation;
    if !(sep.is_finite() && sep > 0.0) {
        return Err(SwarmError::Invalid(format!(
            "the separation must be finite and > 0, got {sep}"
        )));
    }
    if !(settings.delay_step_s.is_finite() && settings.delay_step_s >= 0.0) {
        return Err(SwarmError::Invalid(format!(
            "the delay step must be finite and >= 0, got {}",
            settings.delay_step_s
        )));
    }
    for (k, &i) in settings.order.iter().enumerate() {
        if i >= agents.len() || settings.order[..k].contains(&i) {
            return Err(SwarmError::Invalid(format!(
                "order[{k}] = {i} is out of range or repeated"
            )));
        }
    }
    let mut order = priority_order(agents, &settings.order, sep);
    let mut done: Vec<Option<AgentOutcome>> = vec![None; agents.len()];
    // The arrived plans made before a reorder, kept where they still keep the separation.
    let mut before: Vec<Option<AgentOutcome>> = vec![None; agents.len()];
    let mut moved_up = vec![false; agents.len()];
    let mut reorders = Vec::new();
    let mut pos = 0;
    while pos < order.len() {
        let i = order[pos];
        let earlier: Vec<usize> = order[..pos].to_vec();
        let outcome = match before[i].take() {
            Some(kept) if keeps_apart(&kept.track, &earlier_tracks(&earlier, &done), sep) => kept,
            _ => plan_one(scene, agents, i, &earlier, &done, settings)?,
        };
        if !outcome.arrived
            && !moved_up[i]
            && let Some(d) = outcome.deadlock
            && let Some(q) = order[..pos].iter().position(|&o| o == d.blocker)
        {
            // The deterministic rule: the blocked UAV goes just before its blocker.
            moved_up[i] = true;
            reorders.push(d);
            order.remove(pos);
            order.insert(q, i);
            // The UAVs after it are checked again, in order, against every track now
            // before them: a plan that keeps the separation from all of them is kept, the
            // others are planned again.
            for &o in &order[q..] {
                if let Some(d) = done[o].take() {
                    before[o] = Some(d).filter(|d| d.arrived);
                }
            }
            pos = q;
            continue;
        }
        done[i] = Some(outcome);
        pos += 1;
    }
    let outcomes: Vec<AgentOutcome> = done.into_iter().flatten().collect();
    let tracks: Vec<Track> = outcomes.iter().map(|o| o.track.clone()).collect();
    let approaches = pair_approaches(&tracks, settings.threads);
    Ok(SwarmPlan {
        order,
        closest: min_separation(&approaches),
        outcomes,
        approaches,
        reorders,
        plan_ms: clock.elapsed().as_secs_f64() * 1e3,
    })
}

/// The agent at its start time delayed by `k` steps of [`SwarmSettings::delay_step_s`].
fn delayed(agent: &Agent, k: usize, settings: &SwarmSettings) -> (Agent, f64) {
    #[allow(clippy::cast_precision_loss, reason = "k <= max_delays, a small count")]
    let delay = k as f64 * settings.delay_step_s;
    let mut agent = agent.clone();
    agent.settings.start_time += delay;
    (agent, delay)
}

/// The tracks of the outcomes of `earlier`, in order.
fn earlier_tracks<'a>(earlier: &[usize], done: &'a [Option<AgentOutcome>]) -> Vec<&'a Track> {
    earlier
        .iter()
        .filter_map(|&o| done[o].as_ref().map(|d| &d.track))
        .collect()
}

/// Whether `track` keeps at least `separation` from every one of `others` over all time.
fn keeps_apart(track: &Track, others: &[&Track], separation: f64) -> bool {
    others
        .iter()
        .all(|o| closest_approach(track, o).distance >= separation)
}

/// With [`SwarmSettings::hold_first`]: the first number of delay steps at which the
/// traditional rollout of agent `i` arrives and keeps the separation from every earlier
/// track (`Some(0)` when it does at its own start time), `None` when no start up to
/// `max_delays` steps does. Each rollout gets at most twice the steps of its straight line
/// at cruise speed, plus 20.
fn first_clear_start(
    scene: &Field,
    agents: &[Agent],
    i: usize,
    others: &[&Track],
    settings: &SwarmSettings,
) -> Result<Option<usize>, SwarmError> {
    let field = agent_field(
        scene,
        &agents[i],
        others,
        settings.separation,
        settings.repulsion,
    )
    .map_err(|source| SwarmError::Field { uav: i, source })?;
    let steps = if settings.delay_step_s > 0.0 {
        settings.max_delays.max(settings.hold_delays)
    } else {
        0
    };
    // A rollout that takes more than twice its straight line at cruise speed (`k_a / mu`),
    // plus 20 steps, is cut: it is no cheap clear start (a stuck one would run on for the
    // whole stuck window).
    let a = &agents[i];
    let cruise = scene.params().attraction_gain / scene.params().damping;
    let straight = (a.target - a.start).norm() / (cruise * a.settings.dt);
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "a finite, non-negative count of steps, capped below max_steps"
    )]
    let cap = (2.0 * straight.ceil() + 20.0).min(a.settings.max_steps as f64) as usize;
    for k in 0..=steps {
        let (mut agent, _) = delayed(a, k, settings);
        agent.settings.max_steps = cap.max(1);
        let plan = match crate::traditional::plan(&field, agent.start, &agent.settings) {
            Ok(p) => p,
            Err(PlanError::InvalidStart(_)) => continue,
            Err(source) => return Err(SwarmError::Plan { uav: i, source }),
        };
        if plan.status != Status::Arrived {
            continue;
        }
        let track = Track::from_plan(&plan, agent.settings.start_time, agent.start);
        if keeps_apart(&track, others, settings.separation) {
            return Ok(Some(k));
        }
    }
    Ok(None)
}

/// Plans agent `i` against the outcomes of `earlier` (module doc): with
/// [`SwarmSettings::hold_first`] from the first start that clears its traditional rollout;
/// where there is none, or the plan from it fails, in full at up to
/// [`SwarmSettings::fallback_starts`] starts spread evenly over its own start time and the
/// later ones up to `max_delays` steps ([`fallback_starts`]); the first outcome (with its
/// deadlock) when none arrives.
fn plan_one(
    scene: &Field,
    agents: &[Agent],
    i: usize,
    earlier: &[usize],
    done: &[Option<AgentOutcome>],
    settings: &SwarmSettings,
) -> Result<AgentOutcome, SwarmError> {
    let clock = Instant::now();
    let clear = if settings.hold_first {
        let others = earlier_tracks(earlier, done);
        first_clear_start(scene, agents, i, &others, settings)?
    } else {
        None
    };
    let mut first: Option<AgentOutcome> = None;
    // At each fallback start: by the right of the straight line first (two improved plans,
    // cheap where the way is clear), then the detours and the guide.
    let fallback = fallback_starts(settings)
        .into_iter()
        .filter(|&k| Some(k) != clear)
        .flat_map(|k| [(k, Way::Right), (k, Way::Auto)]);
    for (k, way) in clear.map(|k| (k, Way::Auto)).into_iter().chain(fallback) {
        let (agent, delay) = delayed(&agents[i], k, settings);
        let mut outcome = plan_at(scene, &agent, i, earlier, done, settings, way)?;
        outcome.delay_s = delay;
        if outcome.arrived {
            outcome.plan_ms = clock.elapsed().as_secs_f64() * 1e3;
            return Ok(outcome);
        }
        // The first failure that found a deadlock (it can be broken by the order), else the
        // first failure.
        if first
            .as_ref()
            .is_none_or(|f| f.deadlock.is_none() && outcome.deadlock.is_some())
        {
            first = Some(outcome);
        }
    }
    let mut outcome = first.ok_or_else(|| SwarmError::Invalid("no plan was made".into()))?;
    outcome.plan_ms = clock.elapsed().as_secs_f64() * 1e3;
    Ok(outcome)
}

/// The delay steps a UAV is planned at in full when holding does not clear it: up to
/// [`SwarmSettings::fallback_starts`] of `0..=max_delays`, spread evenly, the first at `0`
/// and the last at `max_delays` (only `0` with a zero delay step).
fn fallback_starts(settings: &SwarmSettings) -> Vec<usize> {
    let steps = if settings.delay_step_s > 0.0 {
        settings.max_delays
    } else {
        0
    };
    let n = settings.fallback_starts.clamp(1, steps + 1);
    let mut ks: Vec<usize> = (0..n)
        .map(|j| {
            if n == 1 {
                0
            } else {
                (j * steps + (n - 1) / 2) / (n - 1)
            }
        })
        .collect();
    ks.dedup();
    ks
}

/// How one plan of a UAV is made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Way {
    /// [`guided::auto`]: the improved method, the guide where it does not arrive.
    Auto,
    /// By the right of the straight line ([`side::plan_by_the_right`]).
    Right,
}

/// Plans `agent` (UAV `i`) against the outcomes of `earlier` the `way` given: the ball grown
/// while the exact check finds a graze.
fn plan_at(
    scene: &Field,
    agent: &Agent,
    i: usize,
    earlier: &[usize],
    done: &[Option<AgentOutcome>],
    settings: &SwarmSettings,
    way: Way,
) -> Result<AgentOutcome, SwarmError> {
    let others = earlier_tracks(earlier, done);
    let mut radius = settings.separation;
    let mut attempt = 0;
    loop {
        let field = agent_field(scene, agent, &others, radius, settings.repulsion)
            .map_err(|source| SwarmError::Field { uav: i, source })?;
        let planned = match way {
            Way::Auto => guided::auto(&field, agent.start, &agent.settings, &settings.guide),
            Way::Right => side::plan_by_the_right(
                &field,
                agent.start,
                &agent.settings,
                settings.side_offset_m,
            ),
        };
        let plan = match planned {
            Ok(p) => p,
            // An earlier UAV over the start when it starts: the UAV does not get away.
            Err(PlanError::InvalidStart(reason)) => held_plan(agent, &reason),
            Err(source) => return Err(SwarmError::Plan { uav: i, source }),
        };
        let track = Track::from_plan(&plan, agent.settings.start_time, agent.start);
        let keeps = keeps_apart(&track, &others, settings.separation);
        let arrived = plan.status == Status::Arrived && keeps;
        if arrived || attempt >= settings.regrow || keeps {
            let deadlock = if arrived {
                None
            } else {
                let mut all: Vec<Track> = others.iter().map(|&t| t.clone()).collect();
                all.push(track.clone());
                let me = all.len() - 1;
                deadlock(
                    &all,
                    me,
                    &agent.target,
                    settings.deadlock_window_s,
                    settings.deadlock_progress_m,
                    settings.separation + settings.repulsion.safety_distance,
                )
                .map(|d| Deadlock {
                    uav: i,
                    blocker: earlier_index(earlier, done, d.blocker),
                    t: d.t,
                })
            };
            return Ok(AgentOutcome {
                plan,
                track,
                arrived,
                ball_radius: radius,
                deadlock,
                delay_s: 0.0,
                plan_ms: 0.0,
            });
        }
        attempt += 1;
        radius *= 1.25;
    }
}

/// The UAV index of entry `k` of the tracks of `earlier` that have an outcome.
fn earlier_index(earlier: &[usize], done: &[Option<AgentOutcome>], k: usize) -> usize {
    earlier
        .iter()
        .copied()
        .filter(|&o| done[o].is_some())
        .nth(k)
        .unwrap_or(usize::MAX)
}

/// The plan of a UAV that cannot leave its start: its one sample there, stuck.
fn held_plan(agent: &Agent, reason: &str) -> Plan {
    let sample = crate::Sample {
        k: 0,
        t: 0.0,
        p: agent.start,
        v: agent.settings.start_velocity,
        a: Vector3::zeros(),
        u: Vector3::zeros(),
    };
    Plan {
        method: crate::Method::Improved,
        status: Status::Stuck,
        reason: format!("the start is blocked by another UAV: {reason}"),
        samples: vec![sample],
        metrics: crate::Metrics {
            steps: 0,
            flight_time_s: 0.0,
            path_length_m: 0.0,
            final_distance_m: (agent.target - agent.start).norm(),
            min_clearance_m: f64::INFINITY,
            max_speed_mps: agent.settings.start_velocity.norm(),
            max_accel_mps2: 0.0,
            max_control_mps2: 0.0,
            cost: crate::Cost::default(),
            space_excursion_m: crate::space::excursion(
                std::slice::from_ref(&sample),
                Status::Stuck,
                agent.settings.space.as_ref(),
            ),
        },
        plan_time_ms: 0.0,
        iterations: None,
    }
}
