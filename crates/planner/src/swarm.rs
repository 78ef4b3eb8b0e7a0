//! Many UAVs in one airspace: the exact closest approach of piecewise-linear trajectories,
//! deadlock detection and priority planning (docs/method.md, "Many UAVs").
//!
//! * A [`Track`] is a UAV's centre over world time: piecewise linear through its samples,
//!   holding at its first point before its first time and at its last point after its last
//!   time (a UAV waits at its start until it starts, and stays where its plan ends).
//! * [`closest_approach`] is exact in continuous time: on every interval between two
//!   consecutive breakpoints of either track both move linearly, so their difference
//!   `r(s) = r0 + s d` (`s` in `[0, 1]`) is linear and `|r(s)|^2` a quadratic, least at
//!   `s* = clamp(-(r0 . d) / (d . d), 0, 1)`. The minimum over the intervals (and the two
//!   holds, which are the ends of the first and last interval) is the minimum over all time.
//! * [`plan_priority`] plans the UAVs one after the other, each against the scene plus the
//!   earlier UAVs' tracks as known moving obstacles: a ball of radius `separation` keyframed
//!   through the earlier track ([`Track::motion`]). The planner keeps the UAV's centre out of
//!   the ball, so the centres stay `separation` apart; every plan is then checked by
//!   [`closest_approach`] against every earlier track, the ball grown and the UAV replanned
//!   if the sampled check missed a graze. A UAV that does not arrive, or cannot keep the
//!   separation, is checked for a deadlock ([`deadlock`]); the rule that breaks it is
//!   deterministic: the blocked UAV is planned again just before the UAV that blocks it
//!   (each UAV moved up at most once), and every plan from there on is planned again.
//!   A UAV that still does not arrive is reported as not arrived, never as arrived.

use std::time::Instant;

use apf_field::{Field, FieldError, FieldParams, Motion, Obstacle, Repeat, Repulsion};
use nalgebra::Vector3;

use crate::guide::GuideSettings;
use crate::{Plan, PlanError, Settings, Status, guided};

/// A UAV's centre over world time, piecewise linear through its points, holding before the
/// first and after the last.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    times: Vec<f64>,
    points: Vec<Vector3<f64>>,
}

/// Bad input to the swarm functions.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum SwarmError {
    /// A track without points, with non-finite values or times that do not increase, or a
    /// swarm setting out of range.
    #[error("invalid swarm input: {0}")]
    Invalid(String),
    /// A field for one UAV could not be built.
    #[error("the field of uav {uav} could not be built")]
    Field {
        /// The UAV's index.
        uav: usize,
        /// Why.
        #[source]
        source: FieldError,
    },
    /// A planner refused its input (not a failure to arrive: that is a plan's status).
    #[error("the plan of uav {uav} could not start")]
    Plan {
        /// The UAV's index.
        uav: usize,
        /// Why.
        #[source]
        source: PlanError,
    },
}

impl Track {
    /// A track through `(times[k], points[k])`.
    ///
    /// # Errors
    /// [`SwarmError::Invalid`] for no point, lengths that differ, a non-finite value or times
    /// that do not strictly increase.
    pub fn new(times: Vec<f64>, points: Vec<Vector3<f64>>) -> Result<Self, SwarmError> {
        if times.is_empty() || times.len() != points.len() {
            return Err(SwarmError::Invalid(format!(
                "a track needs as many times as points, at least one ({} and {})",
                times.len(),
                points.len()
            )));
        }
        if times.iter().any(|t| !t.is_finite())
            || points.iter().any(|p| !p.iter().all(|x| x.is_finite()))
        {
            return Err(SwarmError::Invalid(
                "a track's values must be finite".into(),
            ));
        }
        if times.windows(2).any(|w| w[1] <= w[0]) {
            return Err(SwarmError::Invalid(
                "a track's times must strictly increase".into(),
            ));
        }
        Ok(Self { times, points })
    }

    /// A plan's samples at world times `start_time + t` (a sample not after the previous one
    /// is dropped), or the single point `at` when the plan has no sample.
    pub fn from_plan(plan: &Plan, start_time: f64, at: Vector3<f64>) -> Self {
        let mut times = Vec::with_capacity(plan.samples.len());
        let mut points = Vec::with_capacity(plan.samples.len());
        for s in &plan.samples {
            let t = start_time + s.t;
            if times.last().is_none_or(|&last| t > last) && t.is_finite() {
                times.push(t);
                points.push(s.p);
            }
        }
        if times.is_empty() {
            times.push(start_time);
            points.push(at);
        }
        Self { times, points }
    }

    /// A UAV that stays at `p` for ever.
    pub fn still(p: Vector3<f64>) -> Self {
        Self {
            times: vec![0.0],
            points: vec![p],
        }
    }

    /// The breakpoints' times, s.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The breakpoints' positions, m.
    pub fn points(&self) -> &[Vector3<f64>] {
        &self.points
    }

    /// The first time, s (the UAV holds at its first point before it).
    pub fn start_time(&self) -> f64 {
        self.times[0]
    }

    /// The last time, s (the UAV holds at its last point after it).
    pub fn end_time(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// The position at time `t`: linear between breakpoints, held outside them.
    pub fn at(&self, t: f64) -> Vector3<f64> {
        let n = self.times.len();
        if t <= self.times[0] {
            return self.points[0];
        }
        if t >= self.times[n - 1] {
            return self.points[n - 1];
        }
        // times[k - 1] < t < times[k] for k in 1..n.
        let k = self.times.partition_point(|&x| x <= t);
        let (t0, t1) = (self.times[k - 1], self.times[k]);
        let s = (t - t0) / (t1 - t0);
        self.points[k - 1] + (self.points[k] - self.points[k - 1]) * s
    }

    /// The length of the path, m.
    pub fn length(&self) -> f64 {
        self.points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
    }

    /// The track as the motion of an obstacle placed at its first point: keyframed
    /// displacements `points[k] - points[0]` at `times[k]`, held before and after.
    ///
    /// # Errors
    /// A time beyond [`Motion::TIME_LIMIT`].
    pub fn motion(&self) -> Result<Motion, FieldError> {
        let frames: Vec<(f64, Vector3<f64>)> = self
            .times
            .iter()
            .zip(&self.points)
            .map(|(&t, p)| (t, p - self.points[0]))
            .collect();
        Motion::keyframes(&frames, Repeat::Stop)
    }
}

/// The least distance between two tracks and when.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Approach {
    /// The least distance between the centres over all time, m.
    pub distance: f64,
    /// The first time it is reached, s.
    pub t: f64,
}

/// The exact closest approach of `a` and `b` over all time (module doc): `O(n_a + n_b)`.
pub fn closest_approach(a: &Track, b: &Track) -> Approach {
    // The merged breakpoints, walked with one cursor per track.
    let mut best = Approach {
        distance: f64::INFINITY,
        t: f64::NAN,
    };
    let (mut i, mut j) = (0usize, 0usize);
    let mut prev: Option<(f64, Vector3<f64>)> = None;
    loop {
        let next = match (a.times.get(i), b.times.get(j)) {
            (None, None) => break,
            (Some(&ta), None) => ta,
            (None, Some(&tb)) => tb,
            (Some(&ta), Some(&tb)) => ta.min(tb),
        };
        let r1 = a.at(next) - b.at(next);
        match prev {
            None => consider(&mut best, next, r1.norm()),
            Some((t0, r0)) => {
                let d = r1 - r0;
                let dd = d.norm_squared();
                let s = if dd > 0.0 {
                    (-r0.dot(&d) / dd).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                consider(&mut best, t0 + s * (next - t0), (r0 + d * s).norm());
            }
        }
        prev = Some((next, r1));
        while a.times.get(i).is_some_and(|&t| t <= next) {
            i += 1;
        }
        while b.times.get(j).is_some_and(|&t| t <= next) {
            j += 1;
        }
    }
    best
}

fn consider(best: &mut Approach, t: f64, distance: f64) {
    if distance < best.distance {
        *best = Approach { distance, t };
    }
}

/// The closest approach of one pair of a swarm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairApproach {
    /// The two UAVs' indices, `i < j`.
    pub pair: (usize, usize),
    /// Their closest approach.
    pub approach: Approach,
}

/// The closest approach of every pair `i < j`, in the order `(0, 1), (0, 2), .., (1, 2), ..`,
/// computed on up to `threads` threads (the result does not depend on it).
pub fn pair_approaches(tracks: &[Track], threads: usize) -> Vec<PairApproach> {
    let pairs: Vec<(usize, usize)> = (0..tracks.len())
        .flat_map(|i| (i + 1..tracks.len()).map(move |j| (i, j)))
        .collect();
    let one = |&(i, j): &(usize, usize)| PairApproach {
        pair: (i, j),
        approach: closest_approach(&tracks[i], &tracks[j]),
    };
    let threads = threads.clamp(1, 64);
    if threads == 1 || pairs.len() < 64 {
        return pairs.iter().map(one).collect();
    }
    let chunk = pairs.len().div_ceil(threads);
    std::thread::scope(|scope| {
        let handles: Vec<_> = pairs
            .chunks(chunk)
            .map(|c| scope.spawn(move || c.iter().map(one).collect::<Vec<_>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_default())
            .collect()
    })
}

/// The pair that comes closest (the first such pair in [`pair_approaches`]' order), `None`
/// for fewer than two tracks.
pub fn min_separation(approaches: &[PairApproach]) -> Option<PairApproach> {
    approaches.iter().copied().fold(None, |best, p| match best {
        Some(b) if b.approach.distance <= p.approach.distance => Some(b),
        _ => Some(p),
    })
}

/// A UAV that makes no progress towards its target while another blocks it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Deadlock {
    /// The UAV that is blocked.
    pub uav: usize,
    /// The UAV nearest to it at the end of its track, within `near` of it.
    pub blocker: usize,
    /// The end of the blocked UAV's track, s.
    pub t: f64,
}

/// Whether UAV `uav` is in a deadlock: over the last `window` seconds of its track its
/// distance to `target` fell by less than `progress` m, it ends farther than `progress` from
/// the target, and another track comes within `near` m of its end point during that window
/// (the nearest such one is the blocker). A UAV held by the scene alone (a dead point of the
/// field, no UAV near) is no deadlock.
pub fn deadlock(
    tracks: &[Track],
    uav: usize,
    target: &Vector3<f64>,
    window: f64,
    progress: f64,
    near: f64,
) -> Option<Deadlock> {
    let own = tracks.get(uav)?;
    let t1 = own.end_time();
    let t0 = t1 - window;
    let end = own.at(t1);
    let gained = (own.at(t0) - target).norm() - (end - target).norm();
    if gained >= progress || (end - target).norm() <= progress {
        return None;
    }
    let here = Track::new(vec![t0, t1], vec![end, end]).ok()?;
    let window_track = |o: &Track| {
        // The other UAV over [t0, t1] only.
        let mut times = vec![t0];
        let mut points = vec![o.at(t0)];
        for (&t, p) in o.times.iter().zip(&o.points) {
            if t > t0 && t < t1 {
                times.push(t);
                points.push(*p);
            }
        }
        times.push(t1);
        points.push(o.at(t1));
        Track { times, points }
    };
    tracks
        .iter()
        .enumerate()
        .filter(|&(j, _)| j != uav)
        .map(|(j, o)| (j, closest_approach(&here, &window_track(o)).distance))
        .filter(|&(_, d)| d <= near)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(blocker, _)| Deadlock {
            uav,
            blocker,
            t: t1,
        })
}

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
    /// longest straight line first (ties by index).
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
}

/// The default order: `given` first, then the rest longest straight line first (ties by
/// index).
pub fn priority_order(agents: &[Agent], given: &[usize]) -> Vec<usize> {
    let mut order: Vec<usize> = given.to_vec();
    let mut rest: Vec<usize> = (0..agents.len()).filter(|i| !given.contains(i)).collect();
    let len = |i: usize| (agents[i].target - agents[i].start).norm();
    rest.sort_by(|&a, &b| len(b).total_cmp(&len(a)).then(a.cmp(&b)));
    order.extend(rest);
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
            Obstacle::ball(t.points[0], radius)?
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
    let mut order = priority_order(agents, &settings.order);
    let mut done: Vec<Option<AgentOutcome>> = vec![None; agents.len()];
    let mut moved_up = vec![false; agents.len()];
    let mut reorders = Vec::new();
    let mut pos = 0;
    while pos < order.len() {
        let i = order[pos];
        let earlier: Vec<usize> = order[..pos].to_vec();
        let outcome = plan_one(scene, agents, i, &earlier, &done, settings)?;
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
            for &o in &order[q..] {
                done[o] = None;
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

/// Plans agent `i` against the outcomes of `earlier` (module doc): its start delayed step by
/// step while it does not arrive; the first outcome (with its deadlock) when no delay helps.
fn plan_one(
    scene: &Field,
    agents: &[Agent],
    i: usize,
    earlier: &[usize],
    done: &[Option<AgentOutcome>],
    settings: &SwarmSettings,
) -> Result<AgentOutcome, SwarmError> {
    let clock = Instant::now();
    let mut first: Option<AgentOutcome> = None;
    for k in 0..=settings.max_delays {
        #[allow(clippy::cast_precision_loss, reason = "k <= max_delays, a small count")]
        let delay = k as f64 * settings.delay_step_s;
        let mut agent = agents[i].clone();
        agent.settings.start_time += delay;
        let mut outcome = plan_at(scene, &agent, i, earlier, done, settings)?;
        outcome.delay_s = delay;
        if outcome.arrived {
            outcome.plan_ms = clock.elapsed().as_secs_f64() * 1e3;
            return Ok(outcome);
        }
        first.get_or_insert(outcome);
        if settings.delay_step_s <= 0.0 {
            break;
        }
    }
    let mut outcome = first.ok_or_else(|| SwarmError::Invalid("no plan was made".into()))?;
    outcome.plan_ms = clock.elapsed().as_secs_f64() * 1e3;
    Ok(outcome)
}

/// Plans `agent` (UAV `i`) against the outcomes of `earlier`: the ball grown while the exact
/// check finds a graze.
fn plan_at(
    scene: &Field,
    agent: &Agent,
    i: usize,
    earlier: &[usize],
    done: &[Option<AgentOutcome>],
    settings: &SwarmSettings,
) -> Result<AgentOutcome, SwarmError> {
    let others: Vec<&Track> = earlier
        .iter()
        .filter_map(|&o| done[o].as_ref().map(|d| &d.track))
        .collect();
    let mut radius = settings.separation;
    let mut attempt = 0;
    loop {
        let field = agent_field(scene, agent, &others, radius, settings.repulsion)
            .map_err(|source| SwarmError::Field { uav: i, source })?;
        let plan = match guided::auto(&field, agent.start, &agent.settings, &settings.guide) {
            Ok(p) => p,
            // An earlier UAV over the start when it starts: the UAV does not get away.
            Err(PlanError::InvalidStart(reason)) => held_plan(agent, &reason),
            Err(source) => return Err(SwarmError::Plan { uav: i, source }),
        };
        let track = Track::from_plan(&plan, agent.settings.start_time, agent.start);
        let keeps = others
            .iter()
            .all(|o| closest_approach(&track, o).distance >= settings.separation);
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
