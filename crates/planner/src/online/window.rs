//! The sequential LQ iteration over one fixed window (docs/method.md, "A world that moves"):
//! the field linearised at stage `k` against the obstacles' predicted poses at
//! `t0 + k dt`, a terminal cost towards the target in place of the terminal equality, every
//! policy rolled out on the (sensed) nonlinear field with the moving segment checks.

use nalgebra::{Matrix3x6, Matrix6, Vector3, Vector6};
use ocp_lq::{Problem, Solver, Terminal, WarmStart};

use crate::Settings;
use crate::linearise::{self, Nu, Nx, state};
use crate::lq_outcome::{self, Verdict};
use crate::model::{Model, StepCheck, step};
use crate::result::LqOutcomes;

/// The merit of a colliding rollout per step of the window it does not fly clear.
const COLLISION_PENALTY: f64 = 1e12;
/// Line-search steps per re-linearisation.
const LINE_SEARCH: usize = 4;

/// The inputs and the bound's multipliers of an LQ solution (a warm start).
pub(super) type WarmLq = (Vec<Vector3<f64>>, Vec<f64>);

/// One rollout of controls over the window on the field.
#[derive(Clone)]
pub(super) struct Rollout {
    /// States `x(0..=n)` in error coordinates (held after an arrival or a runaway).
    pub(super) x: Vec<Vector6<f64>>,
    /// Applied controls `u(0..n)`.
    pub(super) u: Vec<Vector3<f64>>,
    /// Total accelerations `a(0..n)`.
    pub(super) a: Vec<Vector3<f64>>,
    /// The step and fraction of the arrival, if the window reaches the target.
    pub(super) arrival: Option<(usize, f64)>,
    /// `J` over the window (up to the arrival) plus the terminal cost `c |e(n)|` when it does
    /// not arrive; when it collides at step `k_c`, `COLLISION_PENALTY (n - k_c) + J`.
    pub(super) merit: f64,
    /// The first collision, a sentence naming the obstacle.
    pub(super) collision: Option<String>,
    /// The inputs and multipliers of the LQ solution it followed (for the warm start).
    pub(super) lq: Option<WarmLq>,
}

/// An affine policy `u = K x + k` over the window.
pub(super) struct Policy {
    pub(super) gains: Vec<Matrix3x6<f64>>,
    pub(super) offsets: Vec<Vector3<f64>>,
    pub(super) lq: WarmLq,
}

impl Policy {
    /// The open-loop policy of the controls `u`.
    pub(super) fn open_loop(u: &[Vector3<f64>]) -> Self {
        Policy {
            gains: vec![Matrix3x6::zeros(); u.len()],
            offsets: u.to_vec(),
            lq: (Vec::new(), Vec::new()),
        }
    }
}

/// The window's solver, model and statistics for one replan.
pub(super) struct Window<'a, 'f> {
    pub(super) model: &'a Model<'f>,
    pub(super) settings: &'a Settings,
    pub(super) solver: &'a mut Solver<Nx, Nu>,
    pub(super) outcomes: &'a mut LqOutcomes,
    /// The measured state in error coordinates.
    pub(super) x0: Vector6<f64>,
    /// The window's steps.
    pub(super) n: usize,
    /// The slope `c` (J/m) of the terminal cost `c |e(n)|`, the cost-to-go of flying the rest
    /// of the way at cruise speed.
    pub(super) terminal_slope: f64,
    /// A step ending nearer than this (m) to an obstacle counts as a collision (0: off).
    pub(super) margin: f64,
    /// Whether the LQ is solved without the bound (one Riccati pass), the bound enforced by
    /// projecting every applied control.
    pub(super) projected: bool,
}

impl Window<'_, '_> {
    /// Rolls the policy out from `x0` with step `s` on the feed-forward change from `ubar`
    /// (`u = ubar + s (K xbar + k - ubar) + K (x - xbar)`, projected on the bound).
    pub(super) fn rollout(
        &self,
        pol: &Policy,
        xbar: &[Vector6<f64>],
        ubar: &[Vector3<f64>],
        s: f64,
    ) -> Rollout {
        let model = self.model;
        let settings = self.settings;
        let dt = settings.dt;
        let target = model.target();
        let n = self.n;
        let mut x = Vec::with_capacity(n + 1);
        let mut us = Vec::with_capacity(n);
        let mut acc = Vec::with_capacity(n);
        let mut p: Vector3<f64> = self.x0.fixed_rows::<3>(0) + target;
        let mut v: Vector3<f64> = self.x0.fixed_rows::<3>(3).into();
        let mut cost = 0.0;
        let mut arrival = None;
        let mut collision = None;
        let mut collision_step = None;
        let mut steps = StepCheck::default();
        x.push(self.x0);
        for k in 0..n {
            let xk = state(p, v, target);
            let planned = pol.gains[k] * xbar[k] + pol.offsets[k];
            let raw = ubar[k] + s * (planned - ubar[k]) + pol.gains[k] * (xk - xbar[k]);
            let u = settings.project(raw);
            let (t, t1) = (model.time(k), model.time(k + 1));
            let a = steps.acceleration(model, p, v, t) + u;
            us.push(u);
            acc.push(a);
            if let Some(tau) = model.arrival_on_step(p, v, a, dt) {
                let (pe, _) = step(p, v, a, tau * dt);
                cost += 0.5 * settings.alpha * (pe - p).norm_squared()
                    + 0.5 * settings.beta * a.norm_squared();
                if let Some(hit) = steps.check(model, p, pe, t, model.time_at(k as f64 + tau)) {
                    collision = Some(hit);
                    collision_step = Some(k);
                }
                arrival = Some((k, tau));
                let (p1, v1) = step(p, v, a, dt);
                x.push(state(p1, v1, target));
                break;
            }
            let (p1, v1) = step(p, v, a, dt);
            cost += 0.5 * settings.alpha * (p1 - p).norm_squared()
                + 0.5 * settings.beta * a.norm_squared();
            if collision.is_none()
                && let Some(hit) = steps.check(model, p, p1, t, t1).or_else(|| {
                    (self.margin > 0.0)
                        .then(|| model.within_margin(p1, t1, self.margin))
                        .flatten()
                })
            {
                collision = Some(hit);
                collision_step = Some(k);
            }
            p = p1;
            v = v1;
            x.push(state(p, v, target));
            if !p.iter().chain(v.iter()).all(|c| c.is_finite()) {
                collision.get_or_insert_with(|| "the rollout ran away".into());
                collision_step.get_or_insert(k);
                break;
            }
        }
        // After an arrival (or a runaway) the window holds the last state.
        let last = *x.last().unwrap_or(&self.x0);
        x.resize(n + 1, last);
        us.resize(n, Vector3::zeros());
        acc.resize(n, Vector3::zeros());
        let e = last.fixed_rows::<3>(0).norm();
        let merit = if let Some(kc) = collision_step {
            // A later collision is better than an earlier one, any clear rollout better
            // than both.
            COLLISION_PENALTY * (n - kc) as f64 + cost
        } else if arrival.is_some() {
            cost
        } else {
            cost + self.terminal_slope * e
        };
        Rollout {
            x,
            u: us,
            a: acc,
            arrival,
            merit,
            collision,
            lq: None,
        }
    }

    /// Linearises along `xbar` (stage `k` at the world time of step `k`) and solves the LQ
    /// problem with the terminal cost, warm-started from `warm`; the policy, or `None` when
    /// the solve ends in a status whose policy is not followed.
    fn solve(&mut self, xbar: &[Vector6<f64>], warm: Option<&WarmLq>) -> Option<Policy> {
        let stages = linearise::stages_along(self.model, &xbar[..self.n], self.settings);
        // The terminal cost `c |e|` as the quadratic `q/2 |e|^2` with the same gradient at
        // the trajectory's end, `q = c / |ē(n)|` (at least 1 m).
        let end = xbar[self.n].fixed_rows::<3>(0).norm().max(1.0);
        let mut q = Matrix6::zeros();
        for i in 0..3 {
            q[(i, i)] = self.terminal_slope / end;
        }
        let input_constraint = if self.projected {
            ocp_lq::InputConstraint::None
        } else {
            linearise::input_constraint(self.settings)
        };
        let problem = Problem {
            horizon: self.n,
            x0: self.x0,
            stages,
            terminal: Terminal::new(q),
            input_constraint,
        };
        let result = match warm.filter(|w| w.0.len() == self.n) {
            Some((u, z)) => self.solver.solve_warm(
                &problem,
                &WarmStart {
                    u,
                    input_multipliers: z,
                    terminal_multiplier: &[],
                },
            ),
            None => self.solver.solve(&problem),
        };
        let outcome = result.as_ref().map(|s| s.status);
        self.outcomes.count(outcome);
        if lq_outcome::verdict(outcome, false) != Verdict::Follow {
            return None;
        }
        let sol = result.ok()?;
        Some(Policy {
            gains: sol.gains.clone(),
            offsets: sol.offsets.clone(),
            lq: (sol.u.clone(), sol.input_multipliers.clone()),
        })
    }

    /// The sequential LQ iteration from `start` (a rollout), at most `iterations`
    /// re-linearisations: each policy is rolled out with a backtracking step on the
    /// feed-forward change and accepted when the merit falls; it stops when no planned
    /// position moves by more than the convergence tolerance or no step helps.
    pub(super) fn iterate(
        &mut self,
        start: Rollout,
        warm: Option<WarmLq>,
        iterations: usize,
    ) -> Rollout {
        let mut best = start;
        let mut warm = warm;
        for _ in 0..iterations {
            let Some(pol) = self.solve(&best.x, warm.as_ref().or(best.lq.as_ref())) else {
                break;
            };
            let mut s = 1.0;
            let mut found = None;
            for _ in 0..LINE_SEARCH {
                let trial = self.rollout(&pol, &best.x, &best.u, s);
                if trial.merit < best.merit {
                    found = Some(trial);
                    break;
                }
                s *= 0.5;
            }
            let Some(mut trial) = found else {
                break;
            };
            trial.lq = Some(pol.lq);
            warm = None;
            let change = trial
                .x
                .iter()
                .zip(&best.x)
                .map(|(a, b)| (a.fixed_rows::<3>(0) - b.fixed_rows::<3>(0)).norm())
                .fold(0.0, f64::max);
            best = trial;
            if change < self.settings.convergence_tolerance {
                break;
            }
        }
        best
    }
}
