//! Online replanning for the closed loop (docs/method.md, "A world that moves"): from the
//! measured state at time `t0`, a plan over a fixed window of `window_steps` steps in the
//! world the vehicle knows (typically [`apf_field::Field::sensed`]: the map and the sensed
//! movers at constant-velocity prediction), warm-started from the previous plan shifted to
//! `t0`.
//!
//! # The form: the sequential improved method over the window
//! Each replan runs the improved method's sequential LQ iteration over the window: the field
//! linearised at stage `k` against the obstacles' predicted poses at `t0 + k dt`, the bound
//! `|u| <= u_m` solved to optimality, every policy rolled out on the nonlinear field with the
//! moving segment checks. The target is usually beyond the window, so the terminal equality
//! `e(n) = 0` is replaced by a terminal cost, the cost-to-go of flying the rest of the way at
//! the cruise speed `v_c = k_a/mu`: `c |e(n)|` with `c = alpha v_c dt / 2` (each step of
//! `v_c dt` costs `alpha/2 (v_c dt)^2`; at cruise the field's acceleration vanishes), given to
//! the LQ as `q/2 |e(n)|^2` with the same gradient at the trajectory's end (`q = c/|ē(n)|`).
//! (Twice that slope, the marginal cost of a metre at cruise, makes the field's own flight
//! the LQ's optimum in free space, the bound inactive and the replan cheaper, but a window
//! then no longer brakes against the bound, and the paper's example 2 flown as a swarm
//! stalls in the ridge's trap: every UAV of six, against five arriving with this slope.)
//! A window that reaches the target ends at its arrival (and with `v(n) = 0` asked, brakes to
//! a stop as the improved method does); a re-linearisation along a rollout that arrives at
//! step `k_a` is an LQ over its first `k_a + 1` stages only, the terminal cost at the state
//! after the arrival step (stages linearised past the arrival, where the rollout holds its
//! last state, would model a vehicle flying on past the target against the bound).
//!
//! Each LQ problem whose warm start keeps every input well inside the bound is solved first
//! without it (one Riccati pass); when that optimum keeps the bound it is the exact one (a
//! convex problem whose unconstrained minimiser is feasible) and the interior point is
//! skipped.
//!
//! Why not the receding-horizon form ([`crate::receding`]): it freezes one linearisation at
//! the current state for the whole window, a time-invariant model that cannot see where a
//! moving obstacle will be at stage `k`, only where it is now; and it applies the
//! unconstrained optimum projected on the bound. The sequential form is time-varying by
//! construction, so the plan avoids the predicted poses, and its cost is bounded: at most
//! [`Replanner::ITERATIONS`] re-linearisations from a cold start and
//! [`Replanner::WARM_ITERATIONS`] from the previous plan (the closed loop iterates on at every
//! replan, a real-time iteration), [`Replanner::EVASIVE_ITERATIONS`] from an evasive start,
//! each one LQ solve warm-started from the last, the interior point stopped at a
//! scaled residual of 1e-5 or 15 iterations (its last iterate's policy is still followed and
//! judged by the rollout).
//!
//! # Starts
//! The iteration starts from the previous plan's controls shifted to `t0` (padded with
//! zeros), or from the field's own flight (`u = 0`) without a previous plan or when the
//! shifted one collides and the field's own flight is better (by merit). From a start within
//! a step's reach of the target (`v_c dt` plus the arrival tolerance), a previous plan that
//! arrived is tracked by its LQ policy's feedback gains, `u(k) + K(k) (x - x(k))`, rather
//! than replayed open loop (when the replan falls a whole number of steps after it and aims
//! at the same target):
//! replayed from a measured state a few centimetres off the plan, the open-loop controls
//! miss the arrival ball the plan grazed and the window orbits again (the terminal cost does
//! not break the orbit that the constant-magnitude attraction, stepped at `dt`, holds around
//! the target; that orbit is not cured, docs/method.md 13.6). The LQ's interior
//! point starts from the previous solution shifted likewise, its inputs padded with the last
//! one and its multipliers with the last stage's (the bound is usually active at the end of
//! a window: a zero input there is a point deep inside the ball that the interior point
//! spends iterations leaving; the optimum is the same, to the solver's tolerance, from any
//! start). When the result still collides in the predicted world, it starts again from
//! evasive rollouts (the full `u_m` left, right, up, down, braking, speeding up), iterates the
//! best of them and keeps the better. A window in which every start collides is
//! [`WindowStatus::Blocked`]; its plan is the one that collides latest.
//!
//! [`BoundSolve::Projected`] solves each LQ problem without the bound (one Riccati pass) and
//! enforces the bound by projecting every applied control, the receding form's real-time
//! reading, for a tighter compute budget.
//!
//! # Methods
//! [`Method::Improved`] (the default) as above; [`Method::Traditional`] the reactive APF
//! (`u = 0` over the window, no LQ). [`Method::Guided`] needs a global guide, a search over
//! the whole map that does not fit in a replan: the replanner refuses it
//! ([`Replanner::with_method`]); a caller plans guided flight by building the guide once over
//! the map ([`apf_field::Field::map`], [`crate::guide::build`]) and giving each replan a
//! field attracting to the guide's next point ([`apf_field::Field::with_target`],
//! [`subgoal`]).
//!
//! # Determinism
//! The plan depends only on the settings, the field, `(t0, p, v)` and the previous plan: the
//! same calls give the same plans bit for bit. The wall clock is read only for
//! [`WindowPlan::compute_ns`].

mod window;

use std::time::Instant;

use apf_field::Field;
use nalgebra::{Matrix3, Vector3};
use ocp_lq::Solver;

use crate::linearise::{Nu, Nx, state};
use crate::model::{Model, step};
use crate::result::{LqOutcomes, Method, Sample};
use crate::traditional::final_sample;
use crate::{PlanError, Settings};

use window::{Policy, Rollout, WarmLq, Window};

/// Tolerance of the interior point (`ocp_lq::Settings::tolerance`): every policy is judged by
/// its rollout on the field, and the next replan iterates again.
const LQ_TOLERANCE: f64 = 1e-5;
/// Interior-point iterations per LQ solve, at most (the last iterate's policy is still
/// followed and judged by its rollout).
const LQ_MAX_ITERATIONS: usize = 15;

/// A plan's states (error coordinates) and its policy's feedback gains, to track it by.
type Track = (Vec<nalgebra::Vector6<f64>>, Vec<nalgebra::Matrix3x6<f64>>);

/// The previous plan shifted to a new start.
struct Shifted {
    /// Its controls.
    u: Vec<Vector3<f64>>,
    /// Its LQ warm start.
    lq: Option<WarmLq>,
    /// Its states (error coordinates) and its policy's feedback gains, when it followed an LQ
    /// policy and the new start lies a whole number of steps after its own.
    track: Option<Track>,
}

/// How each replan's LQ problems treat the bound `|u| <= u_m`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BoundSolve {
    /// Solved to optimality by the interior point (ball or box, as the settings say),
    /// warm-started: the improved method's reading. Default.
    #[default]
    Exact,
    /// Solved without the bound (one Riccati pass), the bound enforced by projecting every
    /// applied control in the rollouts: the receding-horizon form's real-time reading, a few
    /// times cheaper per re-linearisation (BENCHMARKS.md).
    Projected,
}

/// How a window plan ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum WindowStatus {
    /// The window reaches the target (within the arrival tolerance; with `v(n) = 0` asked,
    /// stopped there).
    Arrived,
    /// The window flies clear of every predicted obstacle and ends short of the target.
    Underway,
    /// Every start collides in the predicted world within the window; the plan is the one
    /// that collides latest, and the reason names the obstacle.
    Blocked,
}

impl WindowStatus {
    /// `arrived`, `underway` or `blocked`.
    pub fn as_str(self) -> &'static str {
        match self {
            WindowStatus::Arrived => "arrived",
            WindowStatus::Underway => "underway",
            WindowStatus::Blocked => "blocked",
        }
    }
}

impl std::fmt::Display for WindowStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One replan: the plan over the window from the measured state.
#[derive(Clone, Debug, PartialEq)]
pub struct WindowPlan {
    /// The world time of its first sample, s.
    pub t0: f64,
    /// The step, s.
    pub dt: f64,
    /// The method that planned it.
    pub method: Method,
    /// One sample per step from the measured state (`t` relative to `t0`: world time
    /// `t0 + t`), with the control `u` and the total acceleration `a` applied from it; the
    /// last sample is the state at the end (its `u` and `a` zero). It ends at the window's
    /// end, or at the arrival (a fractional last step, and the braking tail with `v(n) = 0`).
    pub samples: Vec<Sample>,
    /// How it ends.
    pub status: WindowStatus,
    /// Why, in a sentence.
    pub reason: String,
    /// Wall-clock time of the replan, ns (reporting only: nothing in the plan depends on it).
    pub compute_ns: u64,
    /// How its LQ solves ended.
    pub lq_outcomes: LqOutcomes,
    /// Re-linearisations made.
    pub relinearisations: usize,
}

impl WindowPlan {
    /// The planned state `(p, v)` and acceleration at the world time `t`: within a step
    /// from sample `k`, `p + h v + h^2/2 a`, `v + h a` (`h = t - t0 - t_k`); before the
    /// window its first state, after it the last (with zero acceleration).
    pub fn reference(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let rel = t - self.t0;
        let i = self
            .samples
            .partition_point(|s| s.t <= rel)
            .saturating_sub(1);
        let Some(s) = self.samples.get(i) else {
            return (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
        };
        if i + 1 == self.samples.len() {
            return (s.p, s.v, Vector3::zeros());
        }
        let h = (rel - s.t).max(0.0);
        let (p, v) = step(s.p, s.v, s.a, h);
        (p, v, s.a)
    }
}

/// What the replanner keeps of its last plan for the warm start.
#[derive(Clone)]
struct Previous {
    t0: f64,
    u: Vec<Vector3<f64>>,
    lq: Option<WarmLq>,
    /// The states `x(0..=n)` of its rollout (error coordinates, from `target`).
    x: Vec<nalgebra::Vector6<f64>>,
    /// The target its error coordinates are measured from.
    target: Vector3<f64>,
    /// The feedback gains of the LQ policy it followed, if any.
    gains: Option<Vec<nalgebra::Matrix3x6<f64>>>,
}

/// The online replanner: settings, a window, an LQ solver allocated once, the last plan.
#[derive(Clone)]
pub struct Replanner {
    settings: Settings,
    window_steps: usize,
    method: Method,
    margin: f64,
    bound: BoundSolve,
    solver: Solver<Nx, Nu>,
    previous: Option<Previous>,
}

impl Replanner {
    /// Most re-linearisations of a cold replan (no previous plan).
    pub const ITERATIONS: usize = 4;
    /// Most re-linearisations of a replan warm-started from the previous plan: one, as in
    /// a real-time iteration, since the closed loop iterates on at every replan.
    pub const WARM_ITERATIONS: usize = 1;
    /// Most re-linearisations from the best evasive start.
    pub const EVASIVE_ITERATIONS: usize = 2;

    /// A replanner with `settings` over windows of `window_steps` steps of `settings.dt`,
    /// planning with the improved method. `settings.start_time` and `start_velocity` are
    /// replaced by each replan's measured state; `horizon` and `max_steps` are not used (the
    /// braking tail with `v(n) = 0` is bounded by `max_steps`).
    ///
    /// # Errors
    /// [`PlanError::InvalidSetting`] for invalid settings or a window of 0 steps or more than
    /// `max_steps`; [`PlanError::Lq`] if the solver cannot be allocated.
    pub fn new(settings: Settings, window_steps: usize) -> Result<Self, PlanError> {
        settings.validate()?;
        if window_steps == 0 || window_steps > settings.max_steps {
            return Err(PlanError::InvalidSetting {
                name: "window_steps",
                reason: format!(
                    "must be in 1..={} (max_steps), got {window_steps}",
                    settings.max_steps
                ),
            });
        }
        let mut lq = ocp_lq::Settings {
            tolerance: LQ_TOLERANCE,
            max_iterations: LQ_MAX_ITERATIONS,
            ..ocp_lq::Settings::default()
        };
        if settings.control_bound == crate::ControlBound::PaperClip {
            lq.input_mode = ocp_lq::InputMode::Clip;
        }
        let solver = Solver::new(nalgebra::Const::<6>, nalgebra::Const::<3>, window_steps, lq)
            .map_err(PlanError::Lq)?;
        Ok(Replanner {
            settings,
            window_steps,
            method: Method::Improved,
            margin: 0.0,
            bound: BoundSolve::Exact,
            solver,
            previous: None,
        })
    }

    /// The same replanner with another method: [`Method::Improved`] or
    /// [`Method::Traditional`] (module doc).
    ///
    /// # Errors
    /// [`PlanError::InvalidSetting`] for [`Method::Guided`], which needs a guide over the
    /// whole map (module doc: how to fly guided with this replanner).
    pub fn with_method(mut self, method: Method) -> Result<Self, PlanError> {
        if method == Method::Guided {
            return Err(PlanError::InvalidSetting {
                name: "method",
                reason: "guided replanning needs a guide over the whole map: build it once \
                         (guide::build over Field::map) and replan towards its next point \
                         (Field::with_target, online::subgoal)"
                    .into(),
            });
        }
        self.method = method;
        Ok(self)
    }

    /// The same replanner with a clearance margin (m, default 0): a rollout whose step ends
    /// nearer than `margin` to an obstacle at its predicted pose counts as colliding (checked
    /// at the steps' ends; the segments between are checked for collision as always). A
    /// closed loop sets it to what the prediction and the tracking may be off by.
    ///
    /// # Errors
    /// [`PlanError::InvalidSetting`] unless `margin` is finite and `>= 0`.
    pub fn with_margin(mut self, margin: f64) -> Result<Self, PlanError> {
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(PlanError::InvalidSetting {
                name: "margin",
                reason: format!("must be finite and >= 0, got {margin}"),
            });
        }
        self.margin = margin;
        Ok(self)
    }

    /// The same replanner with another treatment of the bound in its LQ problems (default
    /// [`BoundSolve::Exact`]).
    #[must_use]
    pub fn with_bound(mut self, bound: BoundSolve) -> Self {
        self.bound = bound;
        self
    }

    /// How the LQ problems treat the bound.
    pub fn bound(&self) -> BoundSolve {
        self.bound
    }

    /// The clearance margin, m.
    pub fn margin(&self) -> f64 {
        self.margin
    }

    /// The method.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The window, steps.
    pub fn window_steps(&self) -> usize {
        self.window_steps
    }

    /// The settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Forgets the last plan: the next replan starts cold.
    pub fn reset(&mut self) {
        self.previous = None;
    }

    /// Plans over the window from the measured state `(p, v)` at the world time `t0` in
    /// `field` (module doc), warm-started from the last plan shifted to `t0`.
    ///
    /// # Errors
    /// [`PlanError::InvalidStart`] for a non-finite `t0`, `p` or `v`.
    pub fn replan(
        &mut self,
        field: &Field,
        t0: f64,
        p: Vector3<f64>,
        v: Vector3<f64>,
    ) -> Result<WindowPlan, PlanError> {
        let clock = Instant::now();
        if !(t0.is_finite() && p.iter().chain(v.iter()).all(|c| c.is_finite())) {
            return Err(PlanError::InvalidStart(
                "the measured state and its time must be finite".into(),
            ));
        }
        let settings = Settings {
            start_time: t0,
            start_velocity: v,
            ..self.settings.clone()
        };
        let model = Model::new(field, &settings)?;
        let n = self.window_steps;
        let shifted = self
            .previous
            .as_ref()
            .map(|prev| prev.shifted(t0, settings.dt, n, &model.target()));
        let mut outcomes = LqOutcomes::default();
        let mut window = Window {
            model: &model,
            settings: &settings,
            solver: &mut self.solver,
            outcomes: &mut outcomes,
            x0: state(p, v, model.target()),
            n,
            terminal_slope: 0.5 * settings.alpha * model.cruise_speed() * settings.dt,
            margin: self.margin,
            projected: self.bound == BoundSolve::Projected,
        };
        let zeros = vec![Vector3::zeros(); n];
        let xbar0 = vec![window.x0; n + 1];
        let best = match self.method {
            Method::Traditional => window.rollout(&Policy::open_loop(&zeros), &xbar0, &zeros, 1.0),
            _ => improve(&mut window, shifted, &xbar0, &zeros),
        };
        let relinearisations = outcomes.total();
        self.previous = Some(Previous {
            t0,
            u: best.u.clone(),
            lq: best.lq.clone(),
            x: best.x.clone(),
            target: model.target(),
            gains: best.gains.clone().filter(|_| best.arrival.is_some()),
        });
        let (samples, status, reason) = finish(&model, &settings, &best);
        Ok(WindowPlan {
            t0,
            dt: settings.dt,
            method: self.method,
            samples,
            status,
            reason,
            compute_ns: u64::try_from(clock.elapsed().as_nanos()).unwrap_or(u64::MAX),
            lq_outcomes: outcomes,
            relinearisations,
        })
    }
}

impl Previous {
    /// The controls and LQ warm start shifted to start at `t0` (by the whole steps between
    /// the two starts), padded to `n` stages: the controls with zeros, the LQ's inputs with
    /// its last input and its multipliers with the last stage's (module doc, "Starts"); when
    /// `t0` lies a whole number of steps after the plan's start, its states (padded with the
    /// last) and feedback gains (padded with zeros) too, if its target is `target` (its
    /// states are error coordinates from its own target: towards another, such as the next
    /// vertex of a guide, they would feed back a bogus offset).
    fn shifted(&self, t0: f64, dt: f64, n: usize, target: &Vector3<f64>) -> Shifted {
        let exact = (t0 - self.t0) / dt;
        let steps = exact.round().max(0.0);
        // A shift beyond the window keeps nothing.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let s = steps.min(n as f64) as usize;
        let mut controls: Vec<Vector3<f64>> = self.u.iter().skip(s).copied().collect();
        controls.resize(n, Vector3::zeros());
        let lq = self
            .lq
            .as_ref()
            .filter(|(u, _)| !u.is_empty())
            .map(|(u, z)| window::fit_warm(u, z, s, n));
        let whole = (exact - steps).abs() <= 1e-9 * exact.abs().max(1.0);
        let same_target = self.target == *target;
        let track = self
            .gains
            .as_ref()
            .filter(|_| whole && same_target)
            .map(|gains| {
                let mut x: Vec<_> = self.x.iter().skip(s).copied().collect();
                let last = self.x.last().copied().unwrap_or_default();
                x.resize(n + 1, last);
                let mut k: Vec<_> = gains.iter().skip(s).copied().collect();
                k.resize(n, nalgebra::Matrix3x6::zeros());
                (x, k)
            });
        Shifted {
            u: controls,
            lq,
            track,
        }
    }
}

/// The improved window plan (module doc, "Starts").
fn improve(
    window: &mut Window<'_, '_>,
    shifted: Option<Shifted>,
    xbar0: &[nalgebra::Vector6<f64>],
    zeros: &[Vector3<f64>],
) -> Rollout {
    let still =
        |window: &Window<'_, '_>| window.rollout(&Policy::open_loop(zeros), xbar0, zeros, 1.0);
    let (start, warm, iterations) = match shifted {
        Some(Shifted { u, lq, track }) => {
            // The shifted plan (tracked by its policy's feedback where it has one), unless it
            // collides where the field's own flight does not.
            let warm_start = match track.filter(|_| window.within_reach(&window.x0)) {
                Some((x, gains)) => {
                    let mut r =
                        window.rollout(&Policy::tracking(&x, &u, gains.clone()), &x, &u, 1.0);
                    r.gains = Some(gains);
                    r
                }
                None => window.rollout(&Policy::open_loop(&u), xbar0, zeros, 1.0),
            };
            let start = if warm_start.collision.is_some() {
                let own = still(window);
                if own.merit < warm_start.merit {
                    own
                } else {
                    warm_start
                }
            } else {
                warm_start
            };
            (start, lq, Replanner::WARM_ITERATIONS)
        }
        None => (still(window), None, Replanner::ITERATIONS),
    };
    let mut best = window.iterate(start, warm, iterations);
    if best.collision.is_none() {
        return best;
    }
    // Evasive starts: the full bound across, along and against the heading.
    let settings = window.settings;
    let model = window.model;
    let p: Vector3<f64> = window.x0.fixed_rows::<3>(0) + model.target();
    let v: Vector3<f64> = window.x0.fixed_rows::<3>(3).into();
    let heading = v
        .try_normalize(1e-6)
        .or_else(|| (model.target() - p).try_normalize(1e-9))
        .unwrap_or_else(Vector3::x);
    let lateral = Vector3::z()
        .cross(&heading)
        .try_normalize(1e-9)
        .unwrap_or_else(Vector3::y);
    let up = heading.cross(&lateral);
    let frame = Matrix3::from_columns(&[heading, lateral, up]);
    // Each rolled out; the best of them iterated.
    let mut evasive: Option<Rollout> = None;
    for dir in [
        Vector3::y(),
        -Vector3::y(),
        Vector3::z(),
        -Vector3::z(),
        -Vector3::x(),
        Vector3::x(),
    ] {
        let u = settings.project(frame * dir * settings.u_max);
        let controls = vec![u; window.n];
        let trial = window.rollout(&Policy::open_loop(&controls), xbar0, zeros, 1.0);
        if evasive.as_ref().is_none_or(|e| trial.merit < e.merit) {
            evasive = Some(trial);
        }
    }
    if let Some(e) = evasive {
        let trial = window.iterate(e, None, Replanner::EVASIVE_ITERATIONS);
        if trial.merit < best.merit {
            best = trial;
        }
    }
    best
}

/// The samples, status and reason of the chosen rollout.
fn finish(
    model: &Model<'_>,
    settings: &Settings,
    best: &Rollout,
) -> (Vec<Sample>, WindowStatus, String) {
    let dt = settings.dt;
    let target = model.target();
    let at = |k: usize| {
        let x = best.x[k];
        (
            x.fixed_rows::<3>(0) + target,
            Vector3::new(x[3], x[4], x[5]),
        )
    };
    let last = best.arrival.map_or(best.u.len(), |(k, _)| k + 1);
    let mut samples = Vec::with_capacity(last + 1);
    for k in 0..last {
        let (p, v) = at(k);
        samples.push(Sample {
            k,
            t: k as f64 * dt,
            p,
            v,
            a: best.a[k],
            u: best.u[k],
        });
    }
    let (status, reason) = if let Some(hit) = &best.collision {
        (
            WindowStatus::Blocked,
            format!("every start collides in the predicted world: the best {hit}"),
        )
    } else if best.arrival.is_some() {
        (
            WindowStatus::Arrived,
            format!("reached the target within {} m", settings.arrive_tolerance),
        )
    } else {
        (
            WindowStatus::Underway,
            format!(
                "clear of every predicted obstacle over {} steps",
                best.u.len()
            ),
        )
    };
    match best.arrival {
        Some((k, tau)) if best.collision.is_none() => {
            let (p, v) = at(k);
            let a = best.a[k];
            if let Some(tail) = crate::improved::settle::after(model, settings, k, (p, v, a), tau) {
                let status = if tail.status == crate::Status::Arrived {
                    WindowStatus::Arrived
                } else if tail.status == crate::Status::Collided {
                    WindowStatus::Blocked
                } else {
                    WindowStatus::Underway
                };
                samples.extend(tail.samples);
                return (samples, status, tail.reason);
            }
            let (pe, ve) = step(p, v, a, tau * dt);
            samples.push(final_sample(k + 1, (k as f64 + tau) * dt, pe, ve));
        }
        Some((k, _)) => {
            let (p, v) = at(k + 1);
            samples.push(final_sample(k + 1, (k + 1) as f64 * dt, p, v));
        }
        None => {
            let (p, v) = at(last);
            samples.push(final_sample(last, last as f64 * dt, p, v));
        }
    }
    (samples, status, reason)
}

/// The world a vehicle at `p` knows at `t0` for a window of `window_s` seconds:
/// [`Field::sensed`]`(t0, p, range)` with the movers' broad phase swept over
/// `[t0, t0 + window_s]` ([`Field::with_time_window`]), what [`Replanner::replan`] is meant
/// to be given.
///
/// # Errors
/// As [`Field::sensed`] and [`Field::with_time_window`] (a non-finite input, a range that is
/// not `> 0`, a negative window).
pub fn known_world(
    world: &Field,
    t0: f64,
    p: &Vector3<f64>,
    range: Option<f64>,
    window_s: f64,
) -> Result<Field, apf_field::FieldError> {
    world
        .sensed(t0, p, range)?
        .with_time_window(t0, t0 + window_s)
}

/// The guide's next point for a window: from the guide's point nearest to `p`, the point
/// `reach` (m) further along the polyline `points`, or its end.
pub fn subgoal(points: &[Vector3<f64>], p: Vector3<f64>, reach: f64) -> Option<Vector3<f64>> {
    let (first, rest) = points.split_first()?;
    // The nearest point on the polyline: segment index and the point.
    let mut nearest = (0, *first, (p - first).norm());
    for (i, w) in points.windows(2).enumerate() {
        let d = w[1] - w[0];
        let len2 = d.norm_squared();
        let s = if len2 > 0.0 {
            ((p - w[0]).dot(&d) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let q = w[0] + d * s;
        let dist = (p - q).norm();
        if dist < nearest.2 {
            nearest = (i, q, dist);
        }
    }
    let (mut i, mut from, _) = nearest;
    let mut left = reach.max(0.0);
    while let Some(next) = points.get(i + 1) {
        let seg = (next - from).norm();
        if seg >= left {
            return Some(from + (next - from) * (left / seg.max(f64::MIN_POSITIVE)));
        }
        left -= seg;
        from = *next;
        i += 1;
    }
    Some(*rest.last().unwrap_or(first))
}
