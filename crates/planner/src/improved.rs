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
//!    `J + rho |e(n)|` falls;
//! 3. re-linearise along the rollout until no planned position moves by more than
//!    `convergence_tolerance`, or `max_iterations`.
//!
//! When the bound and the terminal equality cannot hold together on the linear model
//! (`ocp-lq` proves it with a certificate), that iteration uses an elastic terminal condition (a
//! heavy terminal weight instead of the equality, method.md section 10.5); arrival is judged
//! on the rollout in every case.
//!
//! # Initial trajectories (method.md section 10.2)
//! A symmetric dead point cannot be left from the traditional rollout: every linearised problem
//! is symmetric, so its unique optimum has no lateral control. The iteration therefore starts
//! from several trajectories and keeps the best: the traditional rollout when it arrives, the
//! straight line, and detours left, right and over the point where the straight line comes
//! closest to an obstacle (or where the traditional APF got stuck), through the first free
//! waypoint at 10, 20, 40, ... m from it.
//!
//! # The horizon `n` (method.md section 10.4)
//! "`n` not fixed, minimise `J`" favours ever slower plans, but the speed of this particle is
//! pinned near the cruise speed `k_a/mu` (the bound `u_m` moves it by only `m u_m/mu`), so the
//! rule is: start each initial trajectory at its natural horizon (`ceil(L / (dt k_a/mu))` for a
//! path of length `L`, the arrival step for a rollout), iterate each a few times, keep the
//! best, then search `n` around it (steps of `n0/10`, halved down to `n0/80`, within ±25 % of
//! `n0`, at most 8 horizons, each warm-started from the best plan resampled) for the least `J`
//! among plans that arrive, and finish the chosen one with the full `max_iterations`. Because
//! `J` falls with `n` (for a given path `sum |dp|^2 = L^2/n`), the search tends to the slowest
//! plan the window and the bound allow. A fixed horizon (`Horizon::Fixed`) skips the search.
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
use crate::model::{Model, step};
use crate::result::{IterationStats, Method, Plan, Sample, Status};
use crate::traditional::{self, final_sample};
use crate::{ControlBound, Horizon, PlanError, Settings, TerminalVelocity, ceil_steps, metrics};

/// Weight of the terminal error in the line-search merit `J + rho |e(n)|`, per metre.
const MERIT_RHO: f64 = 1e4;
/// Terminal weight of the elastic fallback.
const ELASTIC_WEIGHT: f64 = 1e4;
/// Waypoint offsets of the detour trajectories, m.
const DETOUR_OFFSETS: [f64; 8] = [10.0, 20.0, 40.0, 80.0, 160.0, 320.0, 640.0, 1280.0];
/// Re-linearisations per initial trajectory before the best one is chosen.
const SEED_ITERATIONS: usize = 4;
/// Horizons evaluated by the search over `n`.
const MAX_HORIZONS: usize = 8;
/// Re-linearisations per horizon during the search over `n`.
const SEARCH_ITERATIONS: usize = 2;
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

    let mut best: Option<(Trial, String)> = None;
    for seed in &seeds {
        let r = match &seed.kind {
            SeedKind::Polyline(_) => {
                let n = match settings.horizon {
                    Horizon::Fixed(n) => n,
                    Horizon::Auto => seed.horizon,
                };
                engine.iterate(
                    &seed.states(n, &model, settings),
                    None,
                    n,
                    None,
                    SEED_ITERATIONS,
                )
            }
            SeedKind::Controls(controls) => {
                let first = engine.open_loop(controls);
                let (x, u) = (first.x.clone(), first.u.clone());
                let n = u.len();
                engine.iterate(&x, Some(&u), n, Some(first), SEED_ITERATIONS)
            }
        };
        if let Some(trial) = r
            && better(&trial, best.as_ref().map(|b| &b.0))
        {
            best = Some((trial, seed.name.clone()));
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
    /// Controls applied open-loop from the start: a trajectory consistent with the true
    /// field, so the iteration starts from a feasible point.
    Controls(Vec<Vector3<f64>>),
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
    /// `J + rho |e(n)|`, infinite for a colliding rollout.
    merit: f64,
    /// A sentence naming the obstacle hit, if any.
    collision: Option<String>,
}

impl Trial {
    fn arrived(&self) -> bool {
        self.collision.is_none() && self.arrival.is_some()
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
        lq.tolerance = 1e-7;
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

    /// The initial trajectories (see the module doc).
    fn seeds(&mut self, start: Vector3<f64>, traditional: &Plan) -> Vec<Seed> {
        let model = self.model;
        let settings = self.settings;
        let target = model.target();
        let cruise = model.cruise_speed() * settings.dt;
        let horizon_for = |len: f64| ceil_steps(len / cruise, settings.max_steps);
        let mut seeds = Vec::new();
        if traditional.status == Status::Arrived {
            seeds.push(Seed {
                name: "traditional".into(),
                horizon: traditional.metrics.steps,
                kind: SeedKind::Controls(vec![Vector3::zeros(); traditional.metrics.steps]),
            });
        }
        let direct = target - start;
        seeds.push(Seed {
            name: "straight".into(),
            horizon: horizon_for(direct.norm()),
            kind: SeedKind::Polyline(vec![start, target]),
        });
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
        let Some(q) = blocking else { return seeds };
        let axis = direct.try_normalize(1e-9).unwrap_or_else(Vector3::x);
        let lateral = Vector3::z()
            .cross(&axis)
            .try_normalize(1e-9)
            .unwrap_or_else(Vector3::y);
        let over = axis
            .cross(&lateral)
            .try_normalize(1e-9)
            .unwrap_or_else(Vector3::z);
        let budget = settings.max_steps;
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
            seeds.push(Seed {
                name: format!("detour-{name}-{offset:.0}m"),
                horizon: horizon_for(len),
                kind: SeedKind::Polyline(vec![start, w, target]),
            });
            for scale in [1.0, 2.0, 4.0] {
                let w = q + dir * (offset * scale);
                if let Some(controls) = self.guided(w, budget) {
                    seeds.push(Seed {
                        name: format!("steer-{name}-{:.0}m", offset * scale),
                        horizon: controls.len(),
                        kind: SeedKind::Controls(controls),
                    });
                }
            }
        }
        seeds
    }

    /// A closed-loop steering rollout on the true field: the full control `u_m` across the
    /// heading towards the waypoint `w` until the straight segment to the target is clear by
    /// 10 m (or `w` is within 10 m), then `u = 0`. The controls up to the arrival, or
    /// `None` if it does not arrive within `budget` steps.
    fn guided(&mut self, w: Vector3<f64>, budget: usize) -> Option<Vec<Vector3<f64>>> {
        let model = self.model;
        let settings = self.settings;
        let target = model.target();
        let mut p = self.x0.fixed_rows::<3>(0) + target;
        let mut v: Vector3<f64> = self.x0.fixed_rows::<3>(3).into();
        let mut steering = true;
        let mut controls = Vec::new();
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
            if model.collision_on_segment(p, p1).is_some() {
                return None;
            }
            if arrived {
                return Some(controls);
            }
            p = p1;
            v = v1;
        }
        None
    }

    /// The rollout of the open-loop controls `u(0..n)` on the true field.
    fn open_loop(&mut self, controls: &[Vector3<f64>]) -> Trial {
        let n = controls.len();
        let pol = LqPolicy {
            gains: vec![nalgebra::Matrix3x6::zeros(); n],
            offsets: controls.to_vec(),
        };
        let xbar = vec![Vector6::zeros(); n + 1];
        self.rollout(&pol, &xbar, controls, 1.0)
    }

    /// The sequential LQ iteration from `xbar` (and `ubar`, zero if `None`) with horizon `n`.
    fn iterate(
        &mut self,
        xbar: &[Vector6<f64>],
        ubar: Option<&[Vector3<f64>]>,
        n: usize,
        initial: Option<Trial>,
        max_iterations: usize,
    ) -> Option<Trial> {
        let mut xbar = xbar.to_vec();
        let mut ubar = ubar.map_or_else(|| vec![Vector3::zeros(); n], <[_]>::to_vec);
        let mut current: Option<Trial> = initial;
        for it in 0..max_iterations {
            let Some(sol) = self.solve_lq(&xbar, n) else {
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
            let Some(trial) = accepted else { break };
            self.stats.relinearisations = it + 1;
            let change = trial
                .x
                .iter()
                .zip(&xbar)
                .map(|(a, b)| (a.fixed_rows::<3>(0) - b.fixed_rows::<3>(0)).norm())
                .fold(0.0, f64::max);
            xbar.clone_from(&trial.x);
            ubar.clone_from(&trial.u);
            let done = change < self.settings.convergence_tolerance;
            current = Some(trial);
            if done {
                break;
            }
        }
        current.filter(|t| t.merit.is_finite())
    }

    /// Linearises along `xbar` and solves the LQ problem; `None` if the solver fails.
    fn solve_lq(&mut self, xbar: &[Vector6<f64>], n: usize) -> Option<LqPolicy> {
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
        let mut result = self.solver.solve(&problem).map(|s| (s.status, policy(s)));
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
                collision = model.collision_on_segment(p, p1);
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
            cost + MERIT_RHO * terminal_error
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
        }
    }

    /// Searches the horizon around the trial's `n` (see the module doc).
    fn search_horizon(&mut self, best: Trial) -> Trial {
        let n0 = best.u.len();
        let lo = (n0 * 3 / 4).max(1);
        let hi = (n0 * 5 / 4).min(self.settings.max_steps).max(n0);
        let mut best = best;
        let mut delta = (n0 / 10).max(1);
        let min_delta = (n0 / 80).max(1);
        let mut evaluations = 0;
        while evaluations < MAX_HORIZONS {
            let n_best = best.u.len();
            let mut moved = false;
            for n in [n_best + delta, n_best.saturating_sub(delta)] {
                if n < lo || n > hi || n == n_best {
                    continue;
                }
                self.stats.horizons_tried += 1;
                evaluations += 1;
                let xbar = resample(&best.x, n);
                let ubar = resample3(&best.u, n);
                if let Some(trial) = self.iterate(&xbar, Some(&ubar), n, None, SEARCH_ITERATIONS)
                    && trial.arrived()
                    && (!best.arrived() || trial.cost < best.cost)
                {
                    best = trial;
                    moved = true;
                    break;
                }
            }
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
        let (x, u, n) = (best.x.clone(), best.u.clone(), best.u.len());
        let start = best.clone();
        match self.iterate(&x, Some(&u), n, Some(start), self.settings.max_iterations) {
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
}

fn policy(sol: &ocp_lq::Solution<Nx, Nu>) -> LqPolicy {
    LqPolicy {
        gains: sol.gains.clone(),
        offsets: sol.offsets.clone(),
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
