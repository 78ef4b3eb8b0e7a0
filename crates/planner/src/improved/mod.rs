//! The improved method: the field plus the optimal additional control `u(k)` (docs/method.md
//! sections 3-6 and 10).
//!
//! # The iteration
//! For a horizon `n` and an initial trajectory `x̄(0..=n)`:
//! 1. linearise the field along `x̄` (`linearise.rs`: the Jacobian form by default, the
//!    paper's SDC form as an option) and solve the LQ problem with `ocp-lq`: the exact terminal
//!    condition `e(n) = 0` (and `v(n) = 0` if asked), the bound `|u(k)| <= u_m` solved to
//!    optimality (ball or box), or the unconstrained optimum clipped per component (the paper's
//!    eq. 49, [`crate::ControlBound::PaperClip`]);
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
//! solution (`ocp_lq::Solver::solve_warm_once`): the same optimum in fewer iterations
//! (BENCHMARKS.md has the counts). A warm run that ends out of iterations is followed as it
//! is, as a cold run out of iterations is (a cold start after it, as `solve_warm` makes,
//! cost as many iterations again and on these problems ended within the rollout's judgement
//! of the warm one); only a warm run that breaks down or is refused is solved again cold.
//! When the bound and the terminal equality cannot hold together on the linear model
//! (`ocp-lq` proves it with a certificate), when the interior point breaks down on it (its
//! policy is then not meaningful) or when the solver refuses it, that iteration uses an elastic
//! terminal condition (a heavy terminal weight instead of the equality, docs/method.md section
//! 10.5), solved from the cold start with at most `ELASTIC_MAX_ITERATIONS` (15)
//! interior-point iterations; if the elastic problem ends so as well, the run of the iteration
//! stops at the plan it has. Every outcome is counted in [`crate::IterationStats::lq_outcomes`]. Arrival is judged
//! on the rollout in every case.
//!
//! # Initial trajectories (docs/method.md section 10.2)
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
//! the search over `n` the plans from the others come close to its `J` and each
//! would cost several LQ solves. When none arrives, every initial
//! trajectory is iterated (`EVERY_SEED_ITERATIONS`) and the best kept.
//!
//! # The horizon `n` (docs/method.md section 10.4)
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
//! When the traditional plan runs away ([`Status::Diverged`], `runaway.rs`), it is returned
//! as it is and nothing is iterated: the model itself fails.
//! The arriving plan of least `J`. If the traditional APF arrives and no plan of the iteration
//! has a lower `J`, the traditional plan itself is returned (it is feasible: `u = 0`), so the
//! improved method is never worse than the traditional one by its own measure. If no plan
//! arrives, the plan that ends closest to the target is returned with status `stuck` and the
//! evidence in its reason: outside the repulsion zones the heading can turn away from the
//! target by at most `asin(m u_m / k_a)` (docs/method.md section 10.3).
//!
//! With [`crate::TerminalVelocity::Zero`] a plan that reaches the arrival sphere at speed is
//! continued with the braking control until it stops there (`settle.rs`); it is `arrived` only
//! at a speed within [`Settings::stop_tolerance`], else its status and reason say it did not
//! stop. A traditional plan is returned in its place only if it stops too.

mod engine;
mod finish;
mod horizon;
mod iterate;
mod lq;
mod seeds;
pub(crate) mod settle;

use std::time::Instant;

use apf_field::Field;
use nalgebra::Vector3;

use crate::model::Model;
use crate::result::{Method, Plan, Status};
use crate::traditional;
use crate::{Horizon, PlanError, Settings, memory, runaway, space};

use engine::Engine;
use iterate::{Trial, better};
use seeds::SeedKind;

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
/// Interior-point iterations per LQ solve, well above what a warm or a cold solve takes on the
/// shipped scenes (BENCHMARKS.md); one that has not converged by then is a horizon the bound and the terminal
/// condition barely admit, whose policy is still rolled out and judged on the true field.
const LQ_MAX_ITERATIONS: usize = 30;
/// Interior-point iterations of an elastic solve, at most. Started cold against a terminal
/// error of hundreds of metres at weight `ELASTIC_WEIGHT`, the interior point takes steps of
/// 10^-5 to 10^-2 of its direction on such a problem, and 172 of the 196 elastic solves of the
/// 40 generated family scenes ended at the cap of `LQ_MAX_ITERATIONS` (BENCHMARKS.md): their
/// policy is followed as it is (judged by its rollout on the true field), so iterations past
/// this limit buy little; the elastic solves that do converge take 18-30.
const ELASTIC_MAX_ITERATIONS: usize = 15;
/// A steering rollout is dropped when it has not arrived within this many times the steps of
/// its path (start, waypoint, target) at cruise speed, unless no trajectory of controls
/// arrives: then it gets the whole step budget.
const STEER_BUDGET: usize = 2;
/// Clearance a detour waypoint needs, m.
const DETOUR_CLEARANCE: f64 = 15.0;

/// Plans with the improved method from `start` (velocity `settings.start_velocity`).
///
/// # Errors
/// [`PlanError`] for invalid settings, a start that is not finite or lies inside an obstacle,
/// or settings whose [`crate::memory::estimate`] exceeds the memory budget.
pub fn plan(field: &Field, start: Vector3<f64>, settings: &Settings) -> Result<Plan, PlanError> {
    let clock = Instant::now();
    let model = Model::new(field, settings)?;
    model.check_start(start)?;
    memory::check(settings, Method::Improved)?;
    let traditional = traditional::plan(field, start, settings)?;
    let mut engine = Engine::new(&model, settings, start)?;
    // A traditional plan that runs away says the model itself fails (an unstable step, or a
    // repulsion too stiff for it): no trajectory is iterated, each rollout would run away too.
    let seeds = if traditional.status == Status::Diverged {
        Vec::new()
    } else {
        engine.seeds(start, &traditional)
    };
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

    // With `v(n) = 0` asked, the traditional plan counts only if it stops at its arrival.
    let trad_stops = traditional
        .samples
        .last()
        .is_some_and(|s| settings.stops_at(&s.v));
    let trad_cost = (traditional.status == Status::Arrived && trad_stops)
        .then(|| traditional.metrics.cost.total());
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
        // A traditional plan that runs away keeps its status: the model is what fails.
        None if traditional.status == Status::Diverged => {
            let mut p = traditional.clone();
            p.reason = format!(
                "the traditional plan runs away, so no trajectory is iterated: {}",
                p.reason
            );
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
    runaway::contain(&mut plan, &model, settings);
    space::confine(&mut plan, settings);
    plan.iterations = Some(engine.stats);
    plan.plan_time_ms = clock.elapsed().as_secs_f64() * 1e3;
    Ok(plan)
}
