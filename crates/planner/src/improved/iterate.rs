//! The sequential LQ iteration (docs/method.md sections 5 and 10): re-linearise along the latest
//! rollout, solve the LQ problem, roll its policy out on the true field with a line search on
//! the merit.

use std::time::Instant;

use nalgebra::{Vector3, Vector6};

use super::engine::Engine;
use super::lq::{LqPolicy, LqStart};
use super::{DEAD_ZONE, MERIT_RHO, MERIT_STALL};
use crate::linearise::state;
use crate::model::{StepCheck, step};

/// One rollout of a policy on the true field.
#[derive(Clone)]
pub(super) struct Trial {
    /// States `x(0..=n)` in error coordinates.
    pub(super) x: Vec<Vector6<f64>>,
    /// Applied controls `u(0..n)`.
    pub(super) u: Vec<Vector3<f64>>,
    /// Total accelerations `a(0..n)`.
    pub(super) a: Vec<Vector3<f64>>,
    /// `J` on the rollout, up to the arrival if it arrives.
    pub(super) cost: f64,
    /// The distance to the target at the arrival, else `|e(n)|`, m.
    pub(super) terminal_error: f64,
    /// The first step whose arc passes within the tolerance, and the fraction of it.
    pub(super) arrival: Option<(usize, f64)>,
    /// `J + rho max(0, |e(n)| - DEAD_ZONE tol)`, infinite for a colliding rollout.
    pub(super) merit: f64,
    /// A sentence naming the obstacle hit, if any.
    pub(super) collision: Option<String>,
    /// The LQ solution the rollout followed (none for an open-loop rollout).
    pub(super) lq: Option<LqStart>,
    /// Re-linearisations of the run of [`Engine::iterate`] that made it (0: a rollout).
    pub(super) relinearisations: usize,
}

impl Trial {
    /// Whether it reaches the target without a collision.
    pub(super) fn arrived(&self) -> bool {
        self.collision.is_none() && self.arrival.is_some()
    }
}

/// Prefer arriving plans, then the lower `J`; among plans that do not arrive, the smaller
/// terminal error.
pub(super) fn better(a: &Trial, b: Option<&Trial>) -> bool {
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

/// When [`Engine::iterate`] stops, besides running out of line-search steps.
#[derive(Clone, Copy)]
pub(super) enum Budget {
    /// When converged (see [`Engine::iterate`]), at most this many re-linearisations.
    Converge(usize),
    /// As soon as the rollout arrives, at most this many (a horizon of the search over `n`).
    Arrive(usize),
}

impl Engine<'_, '_> {
    /// The sequential LQ iteration from `xbar` (and `ubar`, zero if `None`) with horizon `n`,
    /// the first interior point started from `warm` (the LQ solution of a nearby problem).
    /// It stops when no planned position up to the arrival moves by more than the
    /// convergence tolerance, when the merit falls by less than `MERIT_STALL` of itself, when
    /// no step of the line search lowers the merit, or after `max_iterations`.
    pub(super) fn iterate(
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

    /// Rolls the policy out on the true field with step `s` on the feed-forward change.
    pub(super) fn rollout(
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
            let a = steps.acceleration(model, p, v, model.time(k)) + u;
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
                collision = steps.check(model, p, p1, model.time(k), model.time(k + 1));
            }
            if let Some(d) = self.reach.exceeded(&p1) {
                // A rollout that runs away is no plan: it stops here (the rest of the
                // trajectory holds this state) and its merit is infinite, like a collision's.
                collision = Some(format!("the rollout runs away: {}", self.reach.describe(d)));
                us.push(u);
                acc.push(a);
                p = p1;
                x.push(state(p, v1, target));
                x.resize(n + 1, state(p, v1, target));
                us.resize(n, u);
                acc.resize(n, a);
                break;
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
}
