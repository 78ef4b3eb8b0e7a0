//! The sequential LQ iteration over one fixed window (docs/method.md, "A world that moves"):
//! the field linearised at stage `k` against the obstacles' predicted poses at
//! `t0 + k dt`, a terminal cost towards the target in place of the terminal equality, every
//! policy rolled out on the (sensed) nonlinear field with the moving segment checks.

use nalgebra::{Matrix3x6, Matrix6, Vector3, Vector6};
use ocp_lq::{Problem, Solver, Terminal, WarmStart};

use crate::linearise::{self, Nu, Nx, state};
use crate::lq_outcome::{self, Verdict};
use crate::model::{Model, StepCheck, step};
use crate::result::LqOutcomes;
use crate::{ControlBound, Settings};

/// The merit of a colliding rollout per step of the window it does not fly clear.
const COLLISION_PENALTY: f64 = 1e12;
/// Line-search steps per re-linearisation.
const LINE_SEARCH: usize = 4;
/// A warm start whose inputs all lie within this fraction of the bound has the bound
/// inactive everywhere, likely so in the next problem too: solve it without the bound first.
const WELL_INSIDE: f64 = 0.99;

/// The inputs and the bound's multipliers of an LQ solution (a warm start).
pub(super) type WarmLq = (Vec<Vector3<f64>>, Vec<f64>);

/// An LQ warm start `(u, z)` (`m = z.len() / u.len()` multipliers per stage) from its stage
/// `skip` on, fitted to `n` stages: cut, or padded with its last input and its last stage's
/// multipliers (the bound is usually active at the end of a window: a zero input there is a
/// point deep inside the ball that the interior point spends iterations leaving).
pub(super) fn fit_warm(u: &[Vector3<f64>], z: &[f64], skip: usize, n: usize) -> WarmLq {
    let m = z.len() / u.len().max(1);
    let mut us: Vec<Vector3<f64>> = u.iter().skip(skip).take(n).copied().collect();
    us.resize(n, u.last().copied().unwrap_or_else(Vector3::zeros));
    let mut zs: Vec<f64> = z.iter().skip(skip * m).take(n * m).copied().collect();
    let tail = &z[z.len().saturating_sub(m)..];
    while zs.len() < n * m && !tail.is_empty() {
        zs.extend_from_slice(tail);
    }
    zs.truncate(n * m);
    (us, zs)
}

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
    /// The feedback gains `K(0..n)` of the policy it followed, `None` for an open-loop one.
    pub(super) gains: Option<Vec<Matrix3x6<f64>>>,
}

/// An affine policy `u = K x + k` over the window.
pub(super) struct Policy {
    pub(super) gains: Vec<Matrix3x6<f64>>,
    pub(super) offsets: Vec<Vector3<f64>>,
    pub(super) lq: WarmLq,
}

impl Policy {
    /// The policy that tracks the trajectory `x` (error coordinates) flown with the controls
    /// `u` by the feedback gains `gains`: `u(k) + K(k) (x - x(k))`, as [`Window::rollout`]
    /// reads it with `xbar = x`, `ubar = u` and the step 1.
    pub(super) fn tracking(
        x: &[Vector6<f64>],
        u: &[Vector3<f64>],
        gains: Vec<Matrix3x6<f64>>,
    ) -> Self {
        let offsets = u
            .iter()
            .zip(x)
            .zip(&gains)
            .map(|((u, x), k)| u - k * x)
            .collect();
        Policy {
            gains,
            offsets,
            lq: (Vec::new(), Vec::new()),
        }
    }

    /// The open-loop policy of the controls `u`.
    pub(super) fn open_loop(u: &[Vector3<f64>]) -> Self {
        Policy {
            gains: vec![Matrix3x6::zeros(); u.len()],
            offsets: u.to_vec(),
            lq: (Vec::new(), Vec::new()),
        }
    }
}

/// The affine policy of an LQ solution, padded to `n` stages with `u = 0`.
fn policy(sol: &ocp_lq::Solution<Nx, Nu>, n: usize) -> Policy {
    let mut gains = sol.gains.clone();
    let mut offsets = sol.offsets.clone();
    gains.resize(n, Matrix3x6::zeros());
    offsets.resize(n, Vector3::zeros());
    Policy {
        gains,
        offsets,
        lq: (sol.u.clone(), sol.input_multipliers.clone()),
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
    /// of the way at cruise speed (module doc of `online`).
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
            gains: None,
        }
    }

    /// Linearises along the rollout `along` (stage `k` at the world time of step `k`) and
    /// solves the LQ problem with the terminal cost, warm-started from `warm`; the policy, or
    /// `None` when the solve ends in a status whose policy is not followed.
    ///
    /// A rollout that arrives at step `k_a` is linearised up to its arrival only: the LQ
    /// horizon is `k_a + 1` stages, the terminal cost at the state after the arrival step,
    /// and the policy is padded with `u = 0` beyond it (where a rollout that arrives again
    /// stops). Past the arrival the rollout holds its last state, and stages linearised
    /// there would model a vehicle under the attraction frozen in one direction, flying on
    /// past the target for the rest of the window against a bound that cannot hold it: the
    /// bound active in every stage, multipliers and costs growing along the tail, an LQ the
    /// interior point does not solve in its iterations, and whose optimum the rollout (which
    /// stops at the arrival) never flies.
    fn solve(&mut self, along: &Rollout, warm: Option<&WarmLq>) -> Option<Policy> {
        let xbar = &along.x;
        let h = along.arrival.map_or(self.n, |(k, _)| (k + 1).min(self.n));
        let stages = linearise::stages_along(self.model, &xbar[..h], self.settings);
        // The terminal cost `c |e|` as the quadratic `q/2 |e|^2` with the same gradient at
        // the trajectory's end, `q = c / |ē(h)|` (at least 1 m).
        let end = xbar[h].fixed_rows::<3>(0).norm().max(1.0);
        let mut q = Matrix6::zeros();
        for i in 0..3 {
            q[(i, i)] = self.terminal_slope / end;
        }
        self.solve_problem(h, stages, Terminal::new(q), warm)
    }

    /// Whether the state `x` (error coordinates) lies within a step's reach of the target,
    /// `|e| <= v_c dt + arrive_tolerance`.
    pub(super) fn within_reach(&self, x: &Vector6<f64>) -> bool {
        let reach = self.model.cruise_speed() * self.settings.dt + self.settings.arrive_tolerance;
        x.fixed_rows::<3>(0).norm() <= reach
    }

    /// Solves the LQ problem of `stages` over `h` stages with `terminal`, warm-started from
    /// `warm` (module doc of `online`, "Starts"); the policy, padded to the window with
    /// `u = 0`, or `None` when the solve ends in a status whose policy is not followed.
    ///
    /// With the bound solved exactly and the warm start's inputs all well inside it
    /// ([`WELL_INSIDE`]), the problem is solved first without the bound (one Riccati pass):
    /// if that optimum keeps the bound at every stage it is the bounded problem's optimum
    /// (the problem is convex, and its unconstrained minimiser is feasible), and the interior
    /// point is not needed. Otherwise, and for the paper's clip, the interior point decides.
    fn solve_problem(
        &mut self,
        h: usize,
        stages: Vec<ocp_lq::Stage<Nx, Nu>>,
        terminal: Terminal<Nx>,
        warm: Option<&WarmLq>,
    ) -> Option<Policy> {
        let input_constraint = if self.projected {
            ocp_lq::InputConstraint::None
        } else {
            linearise::input_constraint(self.settings)
        };
        let bounded = !matches!(input_constraint, ocp_lq::InputConstraint::None);
        let mut problem = Problem {
            horizon: h,
            x0: self.x0,
            stages,
            terminal,
            input_constraint: ocp_lq::InputConstraint::None,
        };
        let warm = warm.filter(|w| !w.0.is_empty());
        let free_first = bounded
            && self.settings.control_bound != ControlBound::PaperClip
            && warm.is_some_and(|(u, _)| u.iter().all(|u| self.well_inside(u)));
        if free_first {
            let free = self.solver.solve(&problem);
            if let Ok(sol) = &free
                && lq_outcome::verdict(Ok(sol.status), false) == Verdict::Follow
                && sol.u.iter().all(|u| self.settings.project(*u) == *u)
            {
                self.outcomes.count(Ok(sol.status));
                return Some(policy(sol, self.n));
            }
        }
        problem.input_constraint = input_constraint;
        let result = match warm {
            Some((u, z)) => {
                let (u, z) = fit_warm(u, z, 0, h);
                self.solver.solve_warm(
                    &problem,
                    &WarmStart {
                        u: &u,
                        input_multipliers: &z,
                        terminal_multiplier: &[],
                    },
                )
            }
            None => self.solver.solve(&problem),
        };
        let outcome = result.as_ref().map(|s| s.status);
        self.outcomes.count(outcome);
        if lq_outcome::verdict(outcome, false) != Verdict::Follow {
            return None;
        }
        Some(policy(result.ok()?, self.n))
    }

    /// Whether the input `u` lies well inside the bound (`|u|`, or its largest component for
    /// a box, below [`WELL_INSIDE`] `u_m`).
    fn well_inside(&self, u: &Vector3<f64>) -> bool {
        let size = match self.settings.control_bound {
            ControlBound::Ball => u.norm(),
            ControlBound::Box | ControlBound::PaperClip => u.amax(),
        };
        size < WELL_INSIDE * self.settings.u_max
    }

    /// The rollout of `pol` along `best` with a backtracking step on the feed-forward change
    /// ([`LINE_SEARCH`] steps from 1, halving), the first whose merit falls below `best`'s,
    /// with `pol`'s solution as its warm start.
    fn line_search(&self, pol: Policy, best: &Rollout) -> Option<Rollout> {
        let mut s = 1.0;
        for _ in 0..LINE_SEARCH {
            let mut trial = self.rollout(&pol, &best.x, &best.u, s);
            if trial.merit < best.merit {
                trial.lq = Some(pol.lq);
                trial.gains = Some(pol.gains);
                return Some(trial);
            }
            s *= 0.5;
        }
        None
    }

    /// The sequential LQ iteration from `start` (a rollout), at most `iterations`
    /// re-linearisations with the terminal cost: each policy is rolled out with a
    /// backtracking step ([`Window::line_search`]) and accepted when the merit falls; it
    /// stops when no planned position moves by more than the convergence tolerance or no step
    /// helps.
    pub(super) fn iterate(
        &mut self,
        start: Rollout,
        warm: Option<WarmLq>,
        iterations: usize,
    ) -> Rollout {
        let mut best = start;
        let mut warm = warm;
        for _ in 0..iterations {
            let Some(pol) = self.solve(&best, warm.as_ref().or(best.lq.as_ref())) else {
                break;
            };
            let Some(trial) = self.line_search(pol, &best) else {
                break;
            };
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

#[cfg(test)]
mod tests {
    use apf_field::{Field, FieldParams};
    use nalgebra::Vector3;

    use super::{Policy, Window, fit_warm};
    use crate::linearise::state;
    use crate::model::Model;
    use crate::online::{Replanner, WindowStatus};
    use crate::result::LqOutcomes;
    use crate::{ControlBound, Settings};

    /// A field with nothing but `target` and a replanner over windows of 100 steps of 1 s
    /// (the shipped moving scenes' step, the default bound `u_m = 0.1`).
    fn open_space(target: Vector3<f64>) -> (Field, Replanner) {
        let field = Field::new(FieldParams::default(), target, Vec::new(), None).unwrap();
        let settings = Settings {
            dt: 1.0,
            parallel: false,
            ..Settings::default()
        };
        (field, Replanner::new(settings, 100).unwrap())
    }

    /// Runs `f` on a window of `n` steps over `field` from `(0, 0, 40)` at `v0`, the terminal
    /// slope and the solver's tolerance as the replanner sets them (50 interior-point
    /// iterations), no margin, the bound solved exactly.
    fn with_window<R>(
        field: &Field,
        settings: &Settings,
        n: usize,
        v0: Vector3<f64>,
        f: impl FnOnce(&mut Window<'_, '_>) -> R,
    ) -> R {
        let model = Model::new(field, settings).unwrap();
        let mut solver = ocp_lq::Solver::new(
            nalgebra::Const::<6>,
            nalgebra::Const::<3>,
            n,
            ocp_lq::Settings {
                tolerance: super::super::LQ_TOLERANCE,
                max_iterations: 50,
                ..ocp_lq::Settings::default()
            },
        )
        .unwrap();
        let mut outcomes = LqOutcomes::default();
        let mut window = Window {
            model: &model,
            settings,
            solver: &mut solver,
            outcomes: &mut outcomes,
            x0: state(Vector3::new(0.0, 0.0, 40.0), v0, field.target()),
            n,
            terminal_slope: 0.5 * settings.alpha * model.cruise_speed() * settings.dt,
            margin: 0.0,
            projected: false,
        };
        f(&mut window)
    }

    /// The tracking policy of a rollout flown by an LQ policy, rolled out from the same
    /// start, retraces it (to rounding).
    #[test]
    fn the_tracking_policy_retraces_its_trajectory() {
        let target = Vector3::new(60.0, 20.0, 40.0);
        let field = Field::new(FieldParams::default(), target, Vec::new(), None).unwrap();
        let settings = Settings {
            dt: 1.0,
            parallel: false,
            ..Settings::default()
        };
        let n = 30;
        let (best, again) = with_window(
            &field,
            &settings,
            n,
            Vector3::new(0.0, 3.0, 0.0),
            |window| {
                let x0 = window.x0;
                let zeros = vec![Vector3::zeros(); n];
                let start =
                    window.rollout(&Policy::open_loop(&zeros), &vec![x0; n + 1], &zeros, 1.0);
                let best = window.iterate(start, None, 4);
                let gains = best.gains.clone().expect("an LQ policy was followed");
                let again = window.rollout(
                    &Policy::tracking(&best.x, &best.u, gains),
                    &best.x,
                    &best.u,
                    1.0,
                );
                (best, again)
            },
        );
        let gap = again
            .x
            .iter()
            .zip(&best.x)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(gap <= 1e-9, "{gap:e}");
    }

    /// The unconstrained optimum, when it keeps the bound, is the bounded problem's optimum:
    /// the window's LQ solved by one Riccati pass (warm start well inside the bound) gives the
    /// interior point's inputs (cold) to its tolerance, `1e-6` m/s^2 here.
    #[test]
    fn the_free_optimum_inside_the_bound_is_the_interior_point_optimum() {
        let target = Vector3::new(300.0, 50.0, 40.0);
        let field = Field::new(FieldParams::default(), target, Vec::new(), None).unwrap();
        for bound in [ControlBound::Ball, ControlBound::Box] {
            let settings = Settings {
                dt: 0.5,
                u_max: 5.0,
                control_bound: bound,
                parallel: false,
                ..Settings::default()
            };
            let n = 40;
            let (free, ipm) = with_window(
                &field,
                &settings,
                n,
                Vector3::new(1.0, 0.5, 0.0),
                |window| {
                    let x0 = window.x0;
                    let zeros = vec![Vector3::zeros(); n];
                    let along =
                        window.rollout(&Policy::open_loop(&zeros), &vec![x0; n + 1], &zeros, 1.0);
                    let warm = (zeros.clone(), Vec::new());
                    let free = window.solve(&along, Some(&warm)).unwrap().lq;
                    let ipm = window.solve(&along, None).unwrap().lq;
                    // The warm start took the free path (no input multipliers, no interior
                    // point), the cold one the interior point.
                    assert!(free.1.is_empty(), "{bound:?}: the free path");
                    assert!(!ipm.1.is_empty(), "{bound:?}: the interior point");
                    (free.0, ipm.0)
                },
            );
            let largest = free.iter().map(nalgebra::Matrix::norm).fold(0.0, f64::max);
            assert!(
                largest > 0.05 && largest < 0.99 * settings.u_max,
                "{largest}"
            );
            let gap = free
                .iter()
                .zip(&ipm)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            assert!(gap <= 1e-6, "{bound:?}: {gap:e}");
        }
    }

    /// Windows of 100 steps of 1 s (the shipped moving scenes' step, the default bound
    /// `u_m = 0.1`) that reach the target within the window: every LQ solve of a chain of
    /// replans ends solved within the replanner's iteration cap. (Linearised past the arrival,
    /// where the rollout holds its last state, the LQ modelled a vehicle flying on past the
    /// target with the bound active in every stage, and its interior point ended at the cap
    /// from the first replan on.)
    #[test]
    fn windows_that_arrive_are_solved_within_the_iteration_cap() {
        let (field, mut r) = open_space(Vector3::new(150.0, 0.0, 20.0));
        let (mut p, mut v) = (Vector3::new(0.0, 0.0, 20.0), Vector3::new(5.0, 0.0, 0.0));
        for i in 0..8 {
            let t = f64::from(i) * 2.0;
            let plan = r.replan(&field, t, p, v).unwrap();
            assert_eq!(plan.status, WindowStatus::Arrived, "{}", plan.reason);
            let o = plan.lq_outcomes;
            assert!(o.total() > 0);
            assert_eq!(o.solved, o.total(), "t = {t}: {o:?}");
            (p, v, _) = plan.reference(t + 2.0);
        }
    }

    /// A warm start is cut to a shorter horizon and padded to a longer one with its last
    /// input and its last stage's multipliers, from the stage it is shifted to.
    #[test]
    fn a_warm_start_is_cut_or_padded_with_its_last_stage() {
        let u: Vec<Vector3<f64>> = (0..4).map(|k| Vector3::repeat(f64::from(k))).collect();
        let z: Vec<f64> = (0..4).map(f64::from).collect();
        let (uc, zc) = fit_warm(&u, &z, 1, 2);
        assert_eq!(uc, u[1..3].to_vec());
        assert_eq!(zc, vec![1.0, 2.0]);
        let (up, zp) = fit_warm(&u, &z, 2, 4);
        assert_eq!(up, vec![u[2], u[3], u[3], u[3]]);
        assert_eq!(zp, vec![2.0, 3.0, 3.0, 3.0]);
        let (ua, za) = fit_warm(&u, &z, 9, 2);
        assert_eq!((ua, za), (vec![u[3], u[3]], vec![3.0, 3.0]));
    }
}
