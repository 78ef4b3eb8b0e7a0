//! The receding-horizon form of the improved method (the paper's "real-time control" reading,
//! docs/method.md section 6).
//!
//! At every step `k`: freeze the linearisation `r ~ H x + w` at the current state (the same
//! [`Linearisation`](crate::Linearisation) as the sequential method), solve the
//! time-invariant LQ problem over the [`Window`], apply the first control `u(0)` projected on
//! the bound `|u| <= u_m`, and step the TRUE nonlinear field. The LQ problems here are solved
//! without the input constraint (one exact Riccati solve per step, so a step costs `O(window)`)
//! and only the applied control is projected: this is the real-time reading, not the
//! constrained optimum of the sequential method.

use std::time::Instant;

use apf_field::Field;
use nalgebra::{Matrix6, Vector3};
use ocp_lq::{InputConstraint, Problem, Solver};

use crate::linearise::{self, Nu, Nx, state};
use crate::lq_outcome::{self, Verdict};
use crate::model::{Model, step};
use crate::result::{IterationStats, LqOutcomes, Method, Plan, Sample, Status};
use crate::traditional::final_sample;
use crate::{Horizon, PlanError, Settings, TerminalVelocity, ceil_steps, memory, metrics, runaway};

/// The horizon of each step's LQ problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Window {
    /// The remaining horizon `n - k` with the exact terminal condition `e(n) = 0`; `n` is the
    /// fixed horizon of the settings, or for `Horizon::Auto` the straight-line time
    /// `ceil(|p_t - p_s| / (dt k_a/mu))` plus a quarter.
    Shrinking,
    /// A window of this many steps with the terminal cost `alpha/2 |e|^2` in place of the
    /// equality; the run ends on arrival or at `max_steps`.
    Fixed(usize),
}

/// One receding-horizon controller: the LQ solver allocated once and reused at every step.
pub struct Controller<'f> {
    model: Model<'f>,
    settings: Settings,
    solver: Solver<Nx, Nu>,
    /// How its LQ solves ended.
    outcomes: LqOutcomes,
}

impl<'f> Controller<'f> {
    /// A controller over `field` with `settings`.
    ///
    /// # Errors
    /// [`PlanError::InvalidSetting`] if the settings do not validate.
    pub fn new(field: &'f Field, settings: &Settings) -> Result<Self, PlanError> {
        let model = Model::new(field, settings)?;
        let solver = Solver::new(
            nalgebra::Const::<6>,
            nalgebra::Const::<3>,
            128,
            ocp_lq::Settings::default(),
        )
        .map_err(PlanError::Lq)?;
        Ok(Controller {
            model,
            settings: settings.clone(),
            solver,
            outcomes: LqOutcomes::default(),
        })
    }

    /// [`Controller::control_at`] at the settings' start time.
    pub fn control(
        &mut self,
        p: Vector3<f64>,
        v: Vector3<f64>,
        steps: usize,
        exact: bool,
    ) -> Option<Vector3<f64>> {
        self.control_at(p, v, self.settings.start_time, steps, exact)
    }

    /// The control to apply at the state `(p, v)` at the world time `t` with `steps` steps
    /// left in the window: linearise at `(p, v)` against the obstacles' poses at `t`, solve the time-invariant LQ problem over `steps` stages with the exact
    /// terminal condition (`exact`) or the terminal cost `alpha/2 |e|^2`, project `u(0)` on the
    /// bound. `None` if `steps` is 0, or the LQ solve is refused or ends in a status whose
    /// policy is not followed (infeasible, a numerical breakdown).
    pub fn control_at(
        &mut self,
        p: Vector3<f64>,
        v: Vector3<f64>,
        t: f64,
        steps: usize,
        exact: bool,
    ) -> Option<Vector3<f64>> {
        let settings = &self.settings;
        let target = self.model.target();
        let lin = linearise::linearise(&self.model, p, v, t, settings.linearisation);
        let stage = linearise::stage(&lin, settings.dt, settings.alpha, settings.beta);
        let zero_v = settings.terminal_velocity == TerminalVelocity::Zero;
        let terminal = if exact {
            linearise::terminal_equality(zero_v)
        } else {
            let mut q = Matrix6::zeros();
            for i in 0..3 {
                q[(i, i)] = settings.alpha.max(1e-6);
            }
            ocp_lq::Terminal::new(q)
        };
        let problem = Problem {
            horizon: steps,
            x0: state(p, v, target),
            stages: vec![stage],
            terminal,
            input_constraint: InputConstraint::None,
        };
        if steps == 0 {
            return None;
        }
        let result = self.solver.solve(&problem);
        let outcome = result.as_ref().map(|s| s.status);
        self.outcomes.count(outcome);
        // No terminal equality to relax here (the fixed window has none already): a solve
        // whose policy is not worth following ends the run.
        if lq_outcome::verdict(outcome, false) != Verdict::Follow {
            return None;
        }
        let u = *result.ok()?.u.first()?;
        Some(self.settings.project(u))
    }
}

/// The steps of the run: the step budget for a fixed window, else the horizon (see
/// [`Window::Shrinking`]).
fn total_steps(
    model: &Model<'_>,
    settings: &Settings,
    start: Vector3<f64>,
    window: Window,
) -> usize {
    match (window, settings.horizon) {
        (Window::Fixed(_), _) => settings.max_steps,
        (Window::Shrinking, Horizon::Fixed(n)) => n,
        (Window::Shrinking, Horizon::Auto) => {
            let n0 = ceil_steps(
                (model.target() - start).norm() / (settings.dt * model.cruise_speed()),
                settings.max_steps,
            );
            (n0 + n0 / 4).clamp(1, settings.max_steps)
        }
    }
}

/// Plans with the receding-horizon form from `start`.
///
/// # Errors
/// [`PlanError`] for invalid settings, a zero window, a start that is not finite or lies
/// inside an obstacle, or settings over the memory budget (by the improved method's estimate,
/// which bounds this form's samples and its one LQ solver).
pub fn plan(
    field: &Field,
    start: Vector3<f64>,
    settings: &Settings,
    window: Window,
) -> Result<Plan, PlanError> {
    let clock = Instant::now();
    let model = Model::new(field, settings)?;
    model.check_start(start)?;
    memory::check(settings, Method::Improved)?;
    if window == Window::Fixed(0) {
        return Err(PlanError::InvalidSetting {
            name: "window",
            reason: "must be at least 1 step".into(),
        });
    }
    let mut ctl = Controller::new(field, settings)?;
    let dt = settings.dt;
    let target = model.target();
    let n_total = total_steps(&model, settings, start, window);
    let mut stats = IterationStats {
        horizon: n_total,
        ..IterationStats::default()
    };
    let mut samples: Vec<Sample> = Vec::with_capacity(n_total + 1);
    let mut p = start;
    let mut v = settings.start_velocity;
    let mut closed = false;
    let mut end = (
        Status::MaxSteps,
        format!("the horizon of {n_total} steps ran out"),
    );
    for k in 0..n_total {
        let (steps, exact) = match window {
            Window::Shrinking => (n_total - k, true),
            Window::Fixed(w) => (w, false),
        };
        let t_lq = Instant::now();
        let Some(u) = ctl.control_at(p, v, model.time(k), steps, exact) else {
            end = (
                Status::Stuck,
                "the LQ problem of a step could not be solved".into(),
            );
            break;
        };
        stats.lq_time_ms += t_lq.elapsed().as_secs_f64() * 1e3;
        let a = model.acceleration(p, v, model.time(k)) + u;
        stats.field_evaluations += 2;
        samples.push(Sample {
            k,
            t: k as f64 * dt,
            p,
            v,
            a,
            u,
        });
        let (p1, v1) = step(p, v, a, dt);
        if let Some(tau) = model.arrival_on_step(p, v, a, dt) {
            // Arrived at speed with `v(n) = 0` asked: the braking tail (`improved/settle.rs`).
            if let Some(t) = crate::improved::settle::after(&model, settings, k, (p, v, a), tau) {
                samples.extend(t.samples);
                closed = true;
                end = (t.status, t.reason);
                break;
            }
            (p, v) = step(p, v, a, tau * dt);
            samples.push(final_sample(k + 1, (k as f64 + tau) * dt, p, v));
            closed = true;
            end = (
                Status::Arrived,
                format!("reached the target within {} m", settings.arrive_tolerance),
            );
            break;
        }
        if let Some(hit) = model.collision_on_segment(p, p1, model.time(k), model.time(k + 1)) {
            samples.push(final_sample(k + 1, (k + 1) as f64 * dt, p1, v1));
            closed = true;
            end = (Status::Collided, hit);
            break;
        }
        p = p1;
        v = v1;
    }
    if !closed {
        let k = samples.len();
        samples.push(final_sample(k, k as f64 * dt, p, v));
        if let Some(note) = crate::improved::settle::unstopped(settings, target, p, v) {
            end.1 = format!("{}; {note}", end.1);
        }
    }
    let metrics = metrics::compute(&samples, &model, settings, end.0);
    stats.lq_solves = ctl.outcomes.total();
    stats.lq_outcomes = ctl.outcomes;
    let mut plan = Plan {
        method: Method::Improved,
        status: end.0,
        reason: end.1,
        samples,
        metrics,
        plan_time_ms: clock.elapsed().as_secs_f64() * 1e3,
        iterations: Some(stats),
    };
    runaway::contain(&mut plan, &model, settings);
    Ok(plan)
}
