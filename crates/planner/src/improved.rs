//! The improved method: the field plus the optimal additional control `u(k)` (method.md
//! sections 3-6 and 10).
//!
//! # The iteration
//! For a horizon `n` and an initial trajectory `x̄(0..=n)`:
//! 1. linearise the field along `x̄` (`linearise.rs`: the Jacobian form by default, the
//!    paper's SDC form as an option) and solve the LQ problem with `ocp-lq`: the exact terminal
//!    condition `e(n) = 0` (and `v(n) = 0` if asked), the bound `|u(k)| <= u_m` solved to
//!    optimality (ball or box), or the unconstrained optimum clipped per component (the paper's
//!    eq. 49, [`ControlBound::PaperClip`]);
//! 2. roll the LQ's affine feedback policy out on the TRUE nonlinear field, with every applied
//!    `u(k)` projected on the bound, and a backtracking step `s` on the change of the
//!    feed-forward (`u = ū + s (K x̄ + k - ū) + K (x - x̄)`) accepted when the merit
//!    `J + rho max(0, |e(n)| - tol/2)` falls (`tol` the arrival tolerance: an error well inside
//!    the arrival sphere costs nothing, one beyond it costs `rho` = 10^4 per metre);
//! 3. re-linearise along the rollout until no planned position up to the arrival moves by more
//!    than `convergence_tolerance`, or the merit falls by less than 10^-4 of itself, or
//!    `max_iterations`.
//!
//! Each LQ solve after the first of a run starts its interior point from the previous
//! solution (`ocp_lq::Solver::solve_warm`): the same optimum in about half the iterations.
//! When the bound and the terminal equality cannot hold together on the linear model
//! (`ocp-lq` proves it with a certificate), that iteration uses an elastic terminal condition (a
//! heavy terminal weight instead of the equality, method.md section 10.5); arrival is judged
//! on the rollout in every case.
//!
//! # Initial trajectories (method.md section 10.2)
//! A symmetric dead point cannot be left from the traditional rollout: every linearised problem
//! is symmetric, so its unique optimum has no lateral control. The iteration therefore starts
//! from trajectories that break the symmetry: the traditional rollout when it arrives, the
//! straight line, detours left, right and over the point where the straight line comes closest
//! to an obstacle (or where the traditional APF got stuck) through the first free waypoint at
//! 10, 20, 40, ... m from it, and steering rollouts towards that waypoint and twice and four
//! times as far (full `u_m` across the heading until the way to the target is clear; dropped
//! if they have not arrived within twice their path's steps at cruise speed, unless no
//! trajectory of controls arrives at all: then those are rolled out again with the whole step
//! budget, since a slow rollout can still be iterated into a good plan). The traditional
//! and steering rollouts are trajectories of the true field with their own `J`: when one of
//! them arrives, the one of least `J` is the only one iterated (`SEED_ITERATIONS`), since after
//! the search over `n` the plans from the others come within about 1 % of its `J` (measured on
//! paper example 1) and each would cost several LQ solves. When none arrives, every initial
//! trajectory is iterated (`EVERY_SEED_ITERATIONS`) and the best kept.
//!
//! # The horizon `n` (method.md section 10.4)
//! "`n` not fixed, minimise `J`" favours ever slower plans, but the speed of this particle is
//! pinned near the cruise speed `k_a/mu` (the bound `u_m` moves it by only `m u_m/mu`), so the
//! rule is: start from the initial trajectory's natural horizon `n0` (`ceil(L / (dt k_a/mu))`
//! for a path of length `L`, the arrival step for a rollout), then search `n` in rounds of two
//! horizons for the least `J` among plans that arrive, and finish the chosen one with up to
//! `max_iterations`. From an arriving plan the first round tries `n0 + delta` and
//! `n0 + 2 delta` (`delta = n0/20`: at its natural horizon the plan flies near cruise speed, and
//! only slower plans can be cheaper), the next `n_b ± delta` around the best `n_b` so far,
//! `delta` halved after a round that found nothing better, down to `n0/40`; two rounds. From a
//! plan that does not arrive the search looks wider: `n_b ± delta` from `delta = n0/10` down to
//! `n0/80`, five rounds. Always within ±25 % of `n0`; each horizon is warm-started from the best
//! plan resampled and re-linearised until its rollout arrives, at most twice. `J` falls with
//! `n` (for a given path `sum |dp|^2 = L^2/n`) until the bound cannot slow the plan further, so
//! the search tends to the slowest plan the bound allows. A fixed horizon (`Horizon::Fixed`)
//! skips the search. While initial trajectories and horizons are compared the interior point
//! stops at a scaled KKT residual of 10^-5; the finishing iterations at 10^-7 (if they find no
//! better plan, the one of the search is returned, from solves at 10^-5).
//!
//! # Two threads
//! The horizons of a round and the initial rollouts are independent: with
//! [`Settings::parallel`] (the default) they run on two threads, each with its own LQ solver.
//! Every piece of work depends only on its own input, so the plan is the same bit for bit on one
//! thread or two.
//!
//! # What is returned
//! The arriving plan of least `J`. If the traditional APF arrives and no plan of the iteration
//! has a lower `J`, the traditional plan itself is returned (it is feasible: `u = 0`), so the
//! improved method is never worse than the traditional one by its own measure. If no plan
//! arrives, the plan that ends closest to the target is returned with status `stuck` and the
//! evidence in its reason: outside the repulsion zones the heading can turn away from the
//! target by at most `asin(m u_m / k_a)` (method.md section 10.3).

use std::time::Instant;

use apf_field::Field;
use nalgebra::{Vector3, Vector6};
use ocp_lq::{InputConstraint, InputMode, Problem, Solver, Status as LqStatus};

use crate::linearise::{self, Nu, Nx, state};
use crate::model::{Model, StepCheck, step};
use crate::result::{IterationStats, Method, Plan, Sample, Status};
use crate::traditional::{self, final_sample};
use crate::{ControlBound, Horizon, PlanError, Settings, TerminalVelocity, ceil_steps, metrics};

/// Weight of the terminal error in the line-search merit
/// `J + rho max(0, |e(n)| - DEAD_ZONE tol)`, per metre.
const MERIT_RHO: f64 = 1e4;
/// Fraction of the arrival tolerance within which the terminal error is not penalised.
const DEAD_ZONE: f64 = 0.5;
/// Terminal weight of the elastic fallback.
const ELASTIC_WEIGHT: f64 = 1e4;
/// Waypoint offsets of the detour trajectories, m.
const DETOUR_OFFSETS: [f64; 8] = [10.0, 20.0, 40.0, 80.0, 160.0, 320.0, 640.0, 1280.0];
/// Re-linearisations of the initial trajectory chosen by its own rollout.
const SEED_ITERATIONS: usize = 2;
/// Re-linearisations per initial trajectory when every one is iterated (none arrives alone).
const EVERY_SEED_ITERATIONS: usize = 4;
/// Rounds of the search over `n` (two horizons each) from a plan that arrives.
const SEARCH_ROUNDS: usize = 2;
/// Rounds of the search over `n` from a plan that does not arrive.
const WIDE_SEARCH_ROUNDS: usize = 5;
/// Re-linearisations per horizon during the search over `n`, at most: it stops at the first
/// rollout that arrives.
const SEARCH_ITERATIONS: usize = 2;
/// The iteration also stops when the merit falls by less than this fraction of itself.
const MERIT_STALL: f64 = 1e-4;
/// Tolerance of the interior point (`ocp_lq::Settings::tolerance`) while initial trajectories
/// and horizons are compared: their plans are judged by their rollouts on the true field, and
/// the iteration re-linearises anyway.
const SEARCH_LQ_TOLERANCE: f64 = 1e-5;
/// Tolerance of the interior point for the plan that is returned.
const LQ_TOLERANCE: f64 = 1e-7;
/// Interior-point iterations per LQ solve: a warm-started solve takes 4 to 10, a cold one
/// 11 to 22 (paper example 1); one that has not converged by then is a horizon the bound and the terminal
/// condition barely admit, whose policy is still rolled out and judged on the true field.
const LQ_MAX_ITERATIONS: usize = 30;
/// A steering rollout is dropped when it has not arrived within this many times the steps of
/// its path (start, waypoint, target) at cruise speed, unless no trajectory of controls
/// arrives: then it gets the whole step budget.
const STEER_BUDGET: usize = 2;
/// Clearance a detour waypoint needs, m.
const DETOUR_CLEARANCE: f64 = 15.0;

/// Plans with the improved method from `start` (velocity `settings.start_velocity`).
///
/// # Errors
/// [`PlanError`] for invalid settings or a start that is not finite or lies inside an obstacle.
pub fn plan(field: &Field, start: Vector3<f64>, settings: &Settings) -> Result<Plan, PlanError> {
    let clock = Instant::now();
    let model = Model::new(field, settings)?;
    model.check_start(start)?;
    let traditional = traditional::plan(field, start, settings)?;
    let mut engine = Engine::new(&model, settings, start)?;
    let seeds = engine.seeds(start, &traditional);
    engine.stats.candidates_tried = seeds.len();

    // The trajectories of controls are rollouts on the true field already: when one arrives,
    // the best of them by its own J is the only one iterated (after the search over `n` the
    // others end within a few per mille of its J, and each would cost several LQ solves).
    let mut raw: Option<(Trial, String)> = None;
    for seed in &seeds {
        if let SeedKind::Controls(trial) = &seed.kind
            && trial.arrived()
            && better(trial, raw.as_ref().map(|b| &b.0))
        {
            raw = Some((trial.clone(), seed.name.clone()));
        }
    }
    let mut best = raw.and_then(|(first, name)| {
        engine
            .iterate_rollout(first, true, SEED_ITERATIONS)
            .map(|t| (t, name))
    });
    if best.is_none() {
        // Otherwise (or if that one could not be followed) every initial trajectory is
        // iterated, on two threads, and the best kept.
        let results = engine.map_parallel(seeds.iter().collect(), |engine, seed| {
            engine.iterate_seed(seed, &model)
        });
        for (seed, r) in seeds.iter().zip(results) {
            if let Some(trial) = r
                && better(&trial, best.as_ref().map(|b| &b.0))
            {
                best = Some((trial, seed.name.clone()));
            }
        }
    }
    if let Some((trial, name)) = best.take() {
        let trial = if settings.horizon == Horizon::Auto {
            engine.search_horizon(trial)
        } else {
            trial
        };
        best = Some((engine.polish(trial), name));
    }

    let trad_cost =
        (traditional.status == Status::Arrived).then(|| traditional.metrics.cost.total());
    let mut plan = match best {
        Some((trial, name)) if trial.arrived() || trad_cost.is_some() => {
            if !trial.arrived() || trad_cost.is_some_and(|tc| tc <= trial.cost) {
                engine.stats.candidate = "traditional".into();
                let mut p = traditional.clone();
                p.reason = "arrived; no plan with additional control had a lower J than the \
                            traditional plan (u = 0), which is returned"
                    .into();
                p
            } else {
                engine.stats.candidate = name;
                engine.finish(&trial, Status::Arrived, String::new())
            }
        }
        Some((trial, name)) => {
            engine.stats.candidate = name;
            let reason = engine.no_arrival_reason(&trial);
            engine.finish(&trial, Status::Stuck, reason)
        }
        // No trajectory could be followed: the traditional plan, arrived or not.
        None if trad_cost.is_some() => {
            engine.stats.candidate = "traditional".into();
            let mut p = traditional.clone();
            p.reason = "arrived; no plan with additional control could be followed without \
                        collision, so the traditional plan (u = 0) is returned"
                .into();
            p
        }
        None => {
            let mut p = traditional.clone();
            p.status = Status::Stuck;
            p.reason = "no initial trajectory could be followed without collision".into();
            p
        }
    };
    plan.method = Method::Improved;
    plan.iterations = Some(engine.stats);
    plan.plan_time_ms = clock.elapsed().as_secs_f64() * 1e3;
    Ok(plan)
}

/// An initial trajectory: a polyline flown at constant speed, or a trajectory of states.
struct Seed {
    name: String,
    kind: SeedKind,
    /// Its natural horizon `n0`.
    horizon: usize,
}

enum SeedKind {
    /// A geometric path flown at constant speed: only a place to linearise at.
    Polyline(Vec<Vector3<f64>>),
    /// Controls applied open-loop from the start, with their rollout on the true field: a
    /// trajectory consistent with the field, so the iteration starts from a feasible point.
    Controls(Trial),
}

/// When [`Engine::iterate`] stops, besides running out of line-search steps.
#[derive(Clone, Copy)]
enum Budget {
    /// When converged (see [`Engine::iterate`]), at most this many re-linearisations.
    Converge(usize),
    /// As soon as the rollout arrives, at most this many (a horizon of the search over `n`).
    Arrive(usize),
}

/// What a [`Rollout`] gave.
enum Rolled {
    /// The rollout of the controls on the true field (open loop).
    Trial(Box<Trial>),
    /// The steering rollout hit an obstacle.
    Collided,
    /// The steering rollout had not arrived when its budget of steps ran out.
    OutOfSteps,
}

/// How a steering rollout ended without arriving.
enum Ended {
    Collided,
    OutOfSteps,
}

/// A rollout that makes an initial trajectory of controls.
#[derive(Clone, Copy)]
enum Rollout {
    /// `u = 0` for this many steps (the traditional plan).
    Zeros(usize),
    /// The steering rollout towards this waypoint, within this many steps.
    Steer(Vector3<f64>, usize),
}

impl Seed {
    /// The seed's positions and velocities at `n + 1` uniform times, `x̄(0)` at the start.
    fn states(&self, n: usize, model: &Model<'_>, settings: &Settings) -> Vec<Vector6<f64>> {
        let target = model.target();
        match &self.kind {
            SeedKind::Polyline(points) => {
                let lengths: Vec<f64> = points.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
                let total: f64 = lengths.iter().sum();
                let speed = total / (n as f64 * settings.dt);
                let mut out = Vec::with_capacity(n + 1);
                for k in 0..=n {
                    let mut s = total * k as f64 / n as f64;
                    let mut seg = 0;
                    while seg + 1 < lengths.len() && s > lengths[seg] {
                        s -= lengths[seg];
                        seg += 1;
                    }
                    let dir = (points[seg + 1] - points[seg]) / lengths[seg].max(1e-12);
                    let p = points[seg] + dir * s.min(lengths[seg]);
                    let v = if k == 0 {
                        settings.start_velocity
                    } else {
                        dir * speed
                    };
                    out.push(state(p, v, target));
                }
                out
            }
            SeedKind::Controls(_) => Vec::new(),
        }
    }
}

/// One rollout of a policy on the true field.
#[derive(Clone)]
struct Trial {
    /// States `x(0..=n)` in error coordinates.
    x: Vec<Vector6<f64>>,
    /// Applied controls `u(0..n)`.
    u: Vec<Vector3<f64>>,
    /// Total accelerations `a(0..n)`.
    a: Vec<Vector3<f64>>,
    /// `J` on the rollout, up to the arrival if it arrives.
    cost: f64,
    /// The distance to the target at the arrival, else `|e(n)|`, m.
    terminal_error: f64,
    /// The first step whose arc passes within the tolerance, and the fraction of it.
    arrival: Option<(usize, f64)>,
    /// `J + rho max(0, |e(n)| - DEAD_ZONE tol)`, infinite for a colliding rollout.
    merit: f64,
    /// A sentence naming the obstacle hit, if any.
    collision: Option<String>,
    /// The LQ solution the rollout followed (none for an open-loop rollout).
    lq: Option<LqStart>,
    /// Re-linearisations of the run of [`Engine::iterate`] that made it (0: a rollout).
    relinearisations: usize,
}

impl Trial {
    fn arrived(&self) -> bool {
        self.collision.is_none() && self.arrival.is_some()
    }
}

/// The fixed horizon of the settings, else `natural`.
fn fixed_or(horizon: Horizon, natural: usize) -> usize {
    match horizon {
        Horizon::Fixed(n) => n,
        Horizon::Auto => natural,
    }
}

/// Prefer arriving plans, then the lower `J`; among plans that do not arrive, the smaller
/// terminal error.
fn better(a: &Trial, b: Option<&Trial>) -> bool {
    let Some(b) = b else {
        return a.merit.is_finite();
    };
    match (a.arrived(), b.arrived()) {
        (true, false) => true,
        (false, true) => false,
        (true, true) => a.cost < b.cost,
        (false, false) => a.merit < b.merit,
    }
}

struct Engine<'m, 'f> {
    model: &'m Model<'f>,
    settings: &'m Settings,
    solver: Solver<Nx, Nu>,
    x0: Vector6<f64>,
    stats: IterationStats,
}

impl<'m, 'f> Engine<'m, 'f> {
    fn new(
        model: &'m Model<'f>,
        settings: &'m Settings,
        start: Vector3<f64>,
    ) -> Result<Self, PlanError> {
        let mut lq = ocp_lq::Settings::default();
        if settings.control_bound == ControlBound::PaperClip {
            lq.input_mode = InputMode::Clip;
        }
        lq.tolerance = SEARCH_LQ_TOLERANCE;
        lq.max_iterations = LQ_MAX_ITERATIONS;
        let solver =
            Solver::new(nalgebra::Const::<6>, nalgebra::Const::<3>, 256, lq).map_err(|e| {
                PlanError::InvalidSetting {
                    name: "lq",
                    reason: e.to_string(),
                }
            })?;
        Ok(Engine {
            model,
            settings,
            solver,
            x0: state(start, settings.start_velocity, model.target()),
            stats: IterationStats::default(),
        })
    }

    /// Sets the interior point's tolerance (valid: both constants are in `ocp-lq`'s range).
    fn set_lq_tolerance(&mut self, tolerance: f64) {
        let settings = ocp_lq::Settings {
            tolerance,
            ..*self.solver.settings()
        };
        if self.solver.set_settings(settings).is_err() {
            debug_assert!(false, "tolerance {tolerance} out of ocp-lq's range");
        }
    }

    /// A second engine for another thread: the same model, settings and start, its own LQ
    /// solver, zero statistics.
    fn fork(&self) -> Self {
        Engine {
            model: self.model,
            settings: self.settings,
            solver: self.solver.clone(),
            x0: self.x0,
            stats: IterationStats::default(),
        }
    }

    /// `f` over `jobs`, on two threads when the settings allow it (jobs of even index here,
    /// odd on a fork); the results in job order. Every job is independent of the others and
    /// of the order they run in, so the results are the same on one thread or two.
    fn map_parallel<J: Send, R: Send>(
        &mut self,
        jobs: Vec<J>,
        f: impl Fn(&mut Self, J) -> R + Sync,
    ) -> Vec<R> {
        if !self.settings.parallel || jobs.len() < 2 {
            return jobs.into_iter().map(|j| f(self, j)).collect();
        }
        let mut other = self.fork();
        let (mut here, mut there) = (Vec::new(), Vec::new());
        for (i, j) in jobs.into_iter().enumerate() {
            if i % 2 == 0 {
                here.push(j);
            } else {
                there.push(j);
            }
        }
        let f = &f;
        let (mine, theirs) = std::thread::scope(|scope| {
            let worker = scope.spawn(|| {
                there
                    .into_iter()
                    .map(|j| f(&mut other, j))
                    .collect::<Vec<_>>()
            });
            let mine: Vec<R> = here.into_iter().map(|j| f(self, j)).collect();
            let theirs = worker
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
            (mine, theirs)
        });
        self.stats.absorb(&other.stats);
        let mut out = Vec::with_capacity(mine.len() + theirs.len());
        let mut theirs = theirs.into_iter();
        for r in mine {
            out.push(r);
            out.extend(theirs.next());
        }
        out
    }

    /// One initial trajectory iterated `EVERY_SEED_ITERATIONS` times at its natural (or the
    /// fixed) horizon.
    fn iterate_seed(&mut self, seed: &Seed, model: &Model<'_>) -> Option<Trial> {
        let settings = self.settings;
        match &seed.kind {
            SeedKind::Polyline(_) => {
                let n = fixed_or(settings.horizon, seed.horizon);
                let x = seed.states(n, model, settings);
                self.iterate(
                    &x,
                    None,
                    n,
                    None,
                    None,
                    Budget::Converge(EVERY_SEED_ITERATIONS),
                )
            }
            SeedKind::Controls(first) => {
                self.iterate_rollout(first.clone(), false, EVERY_SEED_ITERATIONS)
            }
        }
    }

    /// A trajectory of controls (its rollout `first`) iterated `iterations` times at its own
    /// (or the fixed) horizon, from the rollout itself when the horizon is its own; with
    /// `warm` the interior point starts from its controls.
    fn iterate_rollout(&mut self, first: Trial, warm: bool, iterations: usize) -> Option<Trial> {
        let n = fixed_or(self.settings.horizon, first.u.len());
        let (x, u) = (resample(&first.x, n), resample3(&first.u, n));
        let warm = warm.then(|| LqStart {
            u: u.clone(),
            ..LqStart::default()
        });
        let initial = (n == first.u.len()).then_some(first);
        self.iterate(&x, Some(&u), n, initial, warm, Budget::Converge(iterations))
    }

    /// The initial trajectories (see the module doc). The rollouts of the trajectories of
    /// controls (the traditional one, the steering ones) run on two threads.
    fn seeds(&mut self, start: Vector3<f64>, traditional: &Plan) -> Vec<Seed> {
        let model = self.model;
        let settings = self.settings;
        let target = model.target();
        let cruise = model.cruise_speed() * settings.dt;
        let horizon_for = |len: f64| ceil_steps(len / cruise, settings.max_steps);
        // In seed order: a polyline, or a rollout still to be made (its name and job).
        let mut pending: Vec<Result<Seed, (String, Rollout)>> = Vec::new();
        if traditional.status == Status::Arrived {
            let job = Rollout::Zeros(traditional.metrics.steps);
            pending.push(Err(("traditional".into(), job)));
        }
        let direct = target - start;
        pending.push(Ok(Seed {
            name: "straight".into(),
            horizon: horizon_for(direct.norm()),
            kind: SeedKind::Polyline(vec![start, target]),
        }));
        // The blocking point: where the traditional APF stopped, else where the straight line
        // comes closest to an obstacle.
        let blocking = if traditional.status == Status::Arrived {
            let samples = 200;
            (1..samples)
                .map(|i| start + direct * (f64::from(i) / f64::from(samples)))
                .map(|p| (p, model.clearance(p)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(p, _)| p)
        } else {
            traditional.samples.last().map(|s| s.p)
        };
        if let Some(q) = blocking {
            let axis = direct.try_normalize(1e-9).unwrap_or_else(Vector3::x);
            let lateral = Vector3::z()
                .cross(&axis)
                .try_normalize(1e-9)
                .unwrap_or_else(Vector3::y);
            let over = axis
                .cross(&lateral)
                .try_normalize(1e-9)
                .unwrap_or_else(Vector3::z);
            for (name, dir) in [("left", lateral), ("right", -lateral), ("over", over)] {
                let Some(offset) = DETOUR_OFFSETS.iter().copied().find(|&o| {
                    let w = q + dir * o;
                    model.clearance(w) >= DETOUR_CLEARANCE
                        && model.collision_on_segment(start, w).is_none()
                        && model.collision_on_segment(w, target).is_none()
                }) else {
                    continue;
                };
                let w = q + dir * offset;
                let len = (w - start).norm() + (target - w).norm();
                pending.push(Ok(Seed {
                    name: format!("detour-{name}-{offset:.0}m"),
                    horizon: horizon_for(len),
                    kind: SeedKind::Polyline(vec![start, w, target]),
                }));
                for scale in [1.0, 2.0, 4.0] {
                    let name = format!("steer-{name}-{:.0}m", offset * scale);
                    let w = q + dir * (offset * scale);
                    // A rollout slower than twice its path at cruise speed is no seed.
                    let len = (w - start).norm() + (target - w).norm();
                    let budget = horizon_for(len)
                        .saturating_mul(STEER_BUDGET)
                        .min(settings.max_steps);
                    pending.push(Err((name, Rollout::Steer(w, budget))));
                }
            }
        }
        let jobs: Vec<Rollout> = pending
            .iter()
            .filter_map(|p| p.as_ref().err().map(|(_, job)| *job))
            .collect();
        let mut rolled = self.roll_all(&jobs).into_iter();
        let mut seeds = Vec::new();
        for p in pending {
            match p {
                Ok(seed) => seeds.push(seed),
                Err((name, _)) => {
                    if let Some(Rolled::Trial(trial)) = rolled.next() {
                        seeds.push(Seed {
                            name,
                            horizon: trial.u.len(),
                            kind: SeedKind::Controls(*trial),
                        });
                    }
                }
            }
        }
        seeds
    }

    /// The rollouts of `jobs` (on two threads). When no trajectory of controls arrives within
    /// its budget, the steering rollouts that ran out of steps get the whole step budget: a
    /// slow rollout is a poor plan, but the iteration can make a good one of it.
    fn roll_all(&mut self, jobs: &[Rollout]) -> Vec<Rolled> {
        let mut rolled = self.map_parallel(jobs.to_vec(), Self::roll);
        if !rolled
            .iter()
            .any(|r| matches!(r, Rolled::Trial(t) if t.arrived()))
        {
            let retry: Vec<usize> = (0..jobs.len())
                .filter(|&i| matches!(rolled[i], Rolled::OutOfSteps))
                .collect();
            let longer = retry
                .iter()
                .map(|&i| match jobs[i] {
                    Rollout::Steer(w, _) => Rollout::Steer(w, self.settings.max_steps),
                    job @ Rollout::Zeros(_) => job,
                })
                .collect();
            for (i, r) in retry.into_iter().zip(self.map_parallel(longer, Self::roll)) {
                rolled[i] = r;
            }
        }
        rolled
    }

    /// The rollout of a job on the true field.
    fn roll(&mut self, job: Rollout) -> Rolled {
        match job {
            Rollout::Zeros(n) => {
                Rolled::Trial(Box::new(self.open_loop(&vec![Vector3::zeros(); n])))
            }
            Rollout::Steer(w, budget) => match self.guided(w, budget) {
                Ok(controls) => Rolled::Trial(Box::new(self.open_loop(&controls))),
                Err(Ended::Collided) => Rolled::Collided,
                Err(Ended::OutOfSteps) => Rolled::OutOfSteps,
            },
        }
    }

    /// A closed-loop steering rollout on the true field: the full control `u_m` across the
    /// heading towards the waypoint `w` until the straight segment to the target is clear by
    /// 10 m (or `w` is within 10 m), then `u = 0`. The controls up to the arrival, or how it
    /// ended without one (after `budget` steps: [`Ended::OutOfSteps`]).
    fn guided(&mut self, w: Vector3<f64>, budget: usize) -> Result<Vec<Vector3<f64>>, Ended> {
        let model = self.model;
        let settings = self.settings;
        let target = model.target();
        let mut p = self.x0.fixed_rows::<3>(0) + target;
        let mut v: Vector3<f64> = self.x0.fixed_rows::<3>(3).into();
        let mut steering = true;
        let mut controls = Vec::new();
        let mut steps = StepCheck::default();
        for k in 0..budget {
            if steering
                && ((w - p).norm() < 10.0 || (k % 5 == 0 && model.segment_clear(p, target, 10.0)))
            {
                steering = false;
            }
            let u = if steering {
                let heading = v
                    .try_normalize(1e-6)
                    .or_else(|| (target - p).try_normalize(1e-9))
                    .unwrap_or_else(Vector3::x);
                let to_w = w - p;
                let across = to_w - heading * heading.dot(&to_w);
                across.try_normalize(1e-9).map_or_else(Vector3::zeros, |d| {
                    self.settings.project(d * settings.u_max)
                })
            } else {
                Vector3::zeros()
            };
            let a = model.acceleration(p, v) + u;
            self.stats.field_evaluations += 1;
            controls.push(u);
            let arrived = model.arrival_on_step(p, v, a, settings.dt).is_some();
            let (p1, v1) = step(p, v, a, settings.dt);
            if steps.check(model, p, p1).is_some() {
                return Err(Ended::Collided);
            }
            if arrived {
                return Ok(controls);
            }
            p = p1;
            v = v1;
        }
        Err(Ended::OutOfSteps)
    }

    /// The rollout of the open-loop controls `u(0..n)` on the true field.
    fn open_loop(&mut self, controls: &[Vector3<f64>]) -> Trial {
        let n = controls.len();
        let pol = LqPolicy {
            gains: vec![nalgebra::Matrix3x6::zeros(); n],
            offsets: controls.to_vec(),
            start: LqStart::default(),
        };
        let xbar = vec![Vector6::zeros(); n + 1];
        self.rollout(&pol, &xbar, controls, 1.0)
    }

    /// The sequential LQ iteration from `xbar` (and `ubar`, zero if `None`) with horizon `n`,
    /// the first interior point started from `warm` (the LQ solution of a nearby problem).
    /// It stops when no planned position up to the arrival moves by more than the
    /// convergence tolerance, when the merit falls by less than `MERIT_STALL` of itself, when
    /// no step of the line search lowers the merit, or after `max_iterations`.
    fn iterate(
        &mut self,
        xbar: &[Vector6<f64>],
        ubar: Option<&[Vector3<f64>]>,
        n: usize,
        initial: Option<Trial>,
        warm: Option<LqStart>,
        budget: Budget,
    ) -> Option<Trial> {
        let (max_iterations, until_arrival) = match budget {
            Budget::Converge(n) => (n, false),
            Budget::Arrive(n) => (n, true),
        };
        let mut xbar = xbar.to_vec();
        let mut ubar = ubar.map_or_else(|| vec![Vector3::zeros(); n], <[_]>::to_vec);
        let mut current: Option<Trial> = initial;
        let mut warm = warm;
        for it in 0..max_iterations {
            let Some(sol) = self.solve_lq(&xbar, n, warm.as_ref()) else {
                break;
            };
            let accepted = match &current {
                // From a seed there is no applied control to step from: take the full policy.
                None => Some(self.rollout(&sol, &xbar, &ubar, 1.0)),
                Some(c) => {
                    let mut s = 1.0;
                    let mut found = None;
                    for _ in 0..6 {
                        let trial = self.rollout(&sol, &xbar, &ubar, s);
                        if trial.merit < c.merit {
                            found = Some(trial);
                            break;
                        }
                        s *= 0.5;
                    }
                    found
                }
            };
            let Some(mut trial) = accepted else {
                // No step helps: the trial stays, and the solution at it is the warm start of
                // whatever comes next (the search over `n`).
                if let Some(c) = current.as_mut()
                    && c.lq.is_none()
                {
                    c.lq = Some(sol.start);
                }
                break;
            };
            trial.lq = Some(sol.start);
            warm.clone_from(&trial.lq);
            trial.relinearisations = it + 1;
            // The plan ends at its arrival: what the rollout does after it changes nothing.
            let end = trial.arrival.map_or(trial.x.len(), |(k, _)| k + 2);
            let change = trial.x[..end]
                .iter()
                .zip(&xbar)
                .map(|(a, b)| (a.fixed_rows::<3>(0) - b.fixed_rows::<3>(0)).norm())
                .fold(0.0, f64::max);
            let stalled = current
                .as_ref()
                .is_some_and(|c| c.merit - trial.merit <= MERIT_STALL * trial.merit.abs());
            xbar.clone_from(&trial.x);
            ubar.clone_from(&trial.u);
            let done = change < self.settings.convergence_tolerance
                || stalled
                || (until_arrival && trial.arrived());
            current = Some(trial);
            if done {
                break;
            }
        }
        current.filter(|t| t.merit.is_finite())
    }

    /// Linearises along `xbar` and solves the LQ problem; `None` if the solver fails.
    fn solve_lq(
        &mut self,
        xbar: &[Vector6<f64>],
        n: usize,
        warm: Option<&LqStart>,
    ) -> Option<LqPolicy> {
        let settings = self.settings;
        let target = self.model.target();
        let t0 = Instant::now();
        let stages: Vec<_> = xbar[..n]
            .iter()
            .map(|x| {
                let p = x.fixed_rows::<3>(0) + target;
                let lin = linearise::linearise(self.model, p, settings.linearisation);
                linearise::stage(&lin, settings.dt, settings.alpha, settings.beta)
            })
            .collect();
        self.stats.field_evaluations += n;
        self.stats.field_time_ms += t0.elapsed().as_secs_f64() * 1e3;
        let zero_v = settings.terminal_velocity == TerminalVelocity::Zero;
        // The paper's clip is the box, solved unconstrained and clipped (InputMode::Clip).
        let um = settings.u_max;
        let input_constraint = match settings.control_bound {
            _ if um <= 0.0 => InputConstraint::None,
            ControlBound::Ball => InputConstraint::Ball { radius: um },
            ControlBound::Box | ControlBound::PaperClip => InputConstraint::Box {
                lower: Vector3::repeat(-um),
                upper: Vector3::repeat(um),
            },
        };
        let mut problem = Problem {
            horizon: n,
            x0: self.x0,
            stages,
            terminal: linearise::terminal_equality(zero_v),
            input_constraint,
        };
        let t1 = Instant::now();
        self.stats.lq_solves += 1;
        let mut result = match warm.filter(|w| w.u.len() == n) {
            Some(w) => {
                let start = ocp_lq::WarmStart {
                    u: &w.u,
                    input_multipliers: &w.z,
                    terminal_multiplier: &w.nu,
                };
                self.solver.solve_warm(&problem, &start)
            }
            None => self.solver.solve(&problem),
        }
        .map(|s| (s.status, policy(s)));
        if matches!(result, Ok((LqStatus::Infeasible, _)) | Err(_)) {
            problem.terminal = linearise::terminal_penalty(zero_v, ELASTIC_WEIGHT);
            self.stats.lq_solves += 1;
            result = self.solver.solve(&problem).map(|s| (s.status, policy(s)));
        }
        self.stats.lq_time_ms += t1.elapsed().as_secs_f64() * 1e3;
        match result {
            Ok((_, p)) => Some(p),
            Err(_) => None,
        }
    }

    /// Rolls the policy out on the true field with step `s` on the feed-forward change.
    fn rollout(
        &mut self,
        pol: &LqPolicy,
        xbar: &[Vector6<f64>],
        ubar: &[Vector3<f64>],
        s: f64,
    ) -> Trial {
        let t0 = Instant::now();
        let model = self.model;
        let settings = self.settings;
        let dt = settings.dt;
        let target = model.target();
        let n = pol.gains.len();
        let mut x = Vec::with_capacity(n + 1);
        let mut us = Vec::with_capacity(n);
        let mut acc = Vec::with_capacity(n);
        let mut p = self.x0.fixed_rows::<3>(0) + target;
        let mut v: Vector3<f64> = self.x0.fixed_rows::<3>(3).into();
        let mut cost = 0.0;
        let mut arrival = None;
        let mut arrival_cost = 0.0;
        let mut arrival_error = 0.0;
        let mut collision = None;
        let mut steps = StepCheck::default();
        x.push(self.x0);
        for k in 0..n {
            let xk = state(p, v, target);
            let planned = pol.gains[k] * xbar[k] + pol.offsets[k];
            let raw = ubar[k] + s * (planned - ubar[k]) + pol.gains[k] * (xk - xbar[k]);
            let u = self.settings.project(raw);
            let a = model.acceleration(p, v) + u;
            let (p1, v1) = step(p, v, a, dt);
            if arrival.is_none()
                && let Some(tau) = model.arrival_on_step(p, v, a, dt)
            {
                // The plan ends at the closest approach: the cost of the partial step.
                let (pe, _) = step(p, v, a, tau * dt);
                arrival = Some((k, tau));
                arrival_cost = cost
                    + 0.5 * settings.alpha * (pe - p).norm_squared()
                    + 0.5 * settings.beta * a.norm_squared();
                arrival_error = (pe - target).norm();
            }
            cost += 0.5 * settings.alpha * (p1 - p).norm_squared()
                + 0.5 * settings.beta * a.norm_squared();
            if collision.is_none() {
                collision = steps.check(model, p, p1);
            }
            us.push(u);
            acc.push(a);
            p = p1;
            v = v1;
            x.push(state(p, v, target));
        }
        self.stats.field_evaluations += 2 * n;
        self.stats.rollout_time_ms += t0.elapsed().as_secs_f64() * 1e3;
        // An arriving plan ends at its arrival: its J and its error are taken there.
        let (cost, terminal_error) = if arrival.is_some() {
            (arrival_cost, arrival_error)
        } else {
            (cost, (p - target).norm())
        };
        let merit = if collision.is_some() {
            f64::INFINITY
        } else {
            cost + MERIT_RHO
                * (terminal_error - self.settings.arrive_tolerance * DEAD_ZONE).max(0.0)
        };
        Trial {
            x,
            u: us,
            a: acc,
            cost,
            terminal_error,
            arrival,
            merit,
            collision,
            lq: None,
            relinearisations: 0,
        }
    }

    /// Searches the horizon around the trial's `n` (see the module doc): rounds of two
    /// horizons (evaluated at once, on two threads), `n0 + delta` and `n0 + 2 delta` first
    /// from an arriving trial, then `n_b ± delta` around the best `n_b` so far, `delta` halved
    /// after a round that found nothing better. From an arriving trial `delta` goes from
    /// `n0/20` to `n0/40` in `SEARCH_ROUNDS` rounds; from one that does not arrive the search
    /// looks wider, from `n0/10` to `n0/80` in `WIDE_SEARCH_ROUNDS`.
    fn search_horizon(&mut self, best: Trial) -> Trial {
        let n0 = best.u.len();
        let lo = (n0 * 3 / 4).max(1);
        let hi = (n0 * 5 / 4).min(self.settings.max_steps).max(n0);
        let arrived = best.arrived();
        let (first, last, rounds) = if arrived {
            (20, 40, SEARCH_ROUNDS)
        } else {
            (10, 80, WIDE_SEARCH_ROUNDS)
        };
        let mut best = best;
        let mut delta = (n0 / first).max(1);
        let min_delta = (n0 / last).max(1);
        let mut tried = vec![n0];
        let mut round = 0;
        while round < rounds {
            let nb = best.u.len();
            // From an arriving plan at its natural horizon (near cruise speed) only slower
            // plans can be cheaper: the first round looks up twice.
            let pattern = if round == 0 && arrived {
                [nb + delta, nb + 2 * delta]
            } else {
                [nb + delta, nb.saturating_sub(delta)]
            };
            let probes: Vec<usize> = pattern
                .into_iter()
                .filter(|n| (lo..=hi).contains(n) && !tried.contains(n))
                .collect();
            let mut moved = false;
            if !probes.is_empty() {
                round += 1;
                tried.extend(&probes);
                self.stats.horizons_tried += probes.len();
                let from = &best;
                let trials = self.map_parallel(probes, |engine, n| {
                    let xbar = resample(&from.x, n);
                    let ubar = resample3(&from.u, n);
                    let warm = from.lq.as_ref().map(|w| w.resampled(n));
                    let budget = Budget::Arrive(SEARCH_ITERATIONS);
                    engine.iterate(&xbar, Some(&ubar), n, None, warm, budget)
                });
                for trial in trials.into_iter().flatten() {
                    if trial.arrived() && better(&trial, Some(&best)) {
                        best = trial;
                        moved = true;
                    }
                }
            }
            // A step that helped is tried again; one that did not (or found every horizon
            // tried already) is halved.
            if !moved {
                if delta <= min_delta {
                    break;
                }
                delta = (delta / 2).max(min_delta);
            }
        }
        best
    }

    /// Finishes a trial with the full number of re-linearisations, keeping it if nothing
    /// better comes of it.
    fn polish(&mut self, best: Trial) -> Trial {
        self.set_lq_tolerance(LQ_TOLERANCE);
        let (x, u, n) = (best.x.clone(), best.u.clone(), best.u.len());
        let warm = best.lq.clone();
        let start = best.clone();
        let max = self.settings.max_iterations;
        match self.iterate(&x, Some(&u), n, Some(start), warm, Budget::Converge(max)) {
            Some(trial) if better(&trial, Some(&best)) => trial,
            _ => best,
        }
    }

    /// Turns the trial into samples (ending at the first arrival) and a plan.
    fn finish(&mut self, trial: &Trial, status: Status, reason: String) -> Plan {
        let settings = self.settings;
        let target = self.model.target();
        let dt = settings.dt;
        let split = |x: &Vector6<f64>| -> (Vector3<f64>, Vector3<f64>) {
            (x.fixed_rows::<3>(0) + target, x.fixed_rows::<3>(3).into())
        };
        // Applied steps 0..last, then the final state: at the arrival's closest approach, or
        // at the end of the horizon.
        let arrival = trial.arrival.filter(|_| status == Status::Arrived);
        let (last, end) = if let Some((k, tau)) = arrival {
            let (p, v) = split(&trial.x[k]);
            let (pe, ve) = step(p, v, trial.a[k], tau * dt);
            (k + 1, final_sample(k + 1, (k as f64 + tau) * dt, pe, ve))
        } else {
            let n = trial.u.len();
            let (p, v) = split(&trial.x[n]);
            (n, final_sample(n, n as f64 * dt, p, v))
        };
        let mut samples: Vec<Sample> = (0..last)
            .map(|k| {
                let (p, v) = split(&trial.x[k]);
                Sample {
                    k,
                    t: k as f64 * dt,
                    p,
                    v,
                    a: trial.a[k],
                    u: trial.u[k],
                }
            })
            .collect();
        samples.push(end);
        let reason = if status == Status::Arrived {
            format!("reached the target within {} m", settings.arrive_tolerance)
        } else {
            reason
        };
        self.stats.horizon = trial.u.len();
        self.stats.relinearisations = trial.relinearisations;
        let metrics = metrics::compute(&samples, self.model, settings, status);
        Plan {
            method: Method::Improved,
            status,
            reason,
            samples,
            metrics,
            plan_time_ms: 0.0,
            iterations: None,
        }
    }

    /// The evidence for a plan that does not arrive (method.md section 10.3).
    fn no_arrival_reason(&self, trial: &Trial) -> String {
        let m = self.model.mass();
        let ka = self.model.attraction_gain();
        let um = self.settings.u_max;
        let turn = if ka > 0.0 {
            (m * um / ka).min(1.0).asin().to_degrees()
        } else {
            90.0
        };
        let hit = trial
            .collision
            .as_ref()
            .map_or(String::new(), |c| format!(" (it {c})"));
        format!(
            "no plan found with |u| <= {um} m/s^2 that reaches the target: the best ends {:.1} m \
             away{hit}; outside the repulsion zones the heading can turn from the target bearing \
             by at most asin(m u_m / k_a) = {turn:.1} deg, which bounds how wide a detour any plan \
             can make",
            trial.terminal_error
        )
    }
}

/// The affine policy of an LQ solution.
struct LqPolicy {
    gains: Vec<nalgebra::Matrix3x6<f64>>,
    offsets: Vec<Vector3<f64>>,
    /// The solution's inputs and multipliers.
    start: LqStart,
}

/// The inputs and multipliers of an LQ solution: the warm start of the interior point in the
/// next solve of a nearby problem (the next re-linearisation, a neighbouring horizon).
#[derive(Clone, Default)]
struct LqStart {
    u: Vec<Vector3<f64>>,
    /// Multipliers of the bound, `m` per stage (as `Solution::input_multipliers`).
    z: Vec<f64>,
    /// The terminal multiplier.
    nu: Vec<f64>,
}

impl LqStart {
    /// Resampled from its horizon to `n` stages (the nearest earlier stage, as [`resample3`]).
    fn resampled(&self, n: usize) -> LqStart {
        let n0 = self.u.len();
        if n0 == 0 || n == n0 {
            return self.clone();
        }
        let m = self.z.len() / n0;
        let at = |k: usize| (k * n0 / n).min(n0 - 1);
        LqStart {
            u: resample3(&self.u, n),
            z: (0..n)
                .flat_map(|k| self.z[at(k) * m..(at(k) + 1) * m].iter().copied())
                .collect(),
            nu: self.nu.clone(),
        }
    }
}

fn policy(sol: &ocp_lq::Solution<Nx, Nu>) -> LqPolicy {
    LqPolicy {
        gains: sol.gains.clone(),
        offsets: sol.offsets.clone(),
        start: LqStart {
            u: sol.u.clone(),
            z: sol.input_multipliers.clone(),
            nu: sol.terminal_multiplier.as_slice().to_vec(),
        },
    }
}

/// Resamples `n0 + 1` states to `n + 1` by linear interpolation in time.
fn resample(x: &[Vector6<f64>], n: usize) -> Vec<Vector6<f64>> {
    let n0 = x.len() - 1;
    (0..=n)
        .map(|k| {
            if n0 == 0 {
                return x[0];
            }
            // Integer division gives the sample at or before t = k n0 / n.
            let i = (k * n0 / n).min(n0 - 1);
            let f = (k * n0) as f64 / n as f64 - i as f64;
            x[i] * (1.0 - f) + x[i + 1] * f
        })
        .collect()
}

/// Resamples `n0` controls to `n` (nearest earlier sample).
fn resample3(u: &[Vector3<f64>], n: usize) -> Vec<Vector3<f64>> {
    let n0 = u.len();
    (0..n).map(|k| u[(k * n0 / n).min(n0 - 1)]).collect()
}
