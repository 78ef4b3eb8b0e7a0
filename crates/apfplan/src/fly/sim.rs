//! The closed loop: physics, control, sensing, replanning, the world moving on, and how the
//! flight ended.

use std::time::Instant;

use anyhow::{Context as _, Result};
use nalgebra::Vector3;
use quadrotor::{Controller, ControllerSettings, State, VehicleParams};

use super::clearance::{Contact, Monitor};
use super::replan::{Mode, Replanned, Replanner, TRACKING_MARGIN};
use super::world::{Seen, World};
use crate::engine::Run;
use apfplan::scenario::{Scenario, steps_of};

/// The interval between recorded rows of `fly.csv`, s.
pub const RECORD_INTERVAL: f64 = 0.1;

/// The longest a contact is flown on to measure its depth, s.
const CONTACT_SPAN: f64 = 2.0;

/// How `apfplan fly` flies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlyOptions {
    /// The planner.
    pub run: Run,
    /// The replan period, s (`None`: the scenario's `[fly] replan_period`).
    pub replan_period: Option<f64>,
    /// Fly the first plan blind: no replan after the start.
    pub offline: bool,
    /// The planner's memory budget, bytes.
    pub memory_budget: u64,
    /// Which replanner.
    pub mode: Mode,
}

/// How a flight ended (a result, not an error).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FlyStatus {
    /// The vehicle's centre came within the arrival tolerance of the target.
    Arrived,
    /// The vehicle's sphere entered an obstacle at its true pose.
    Collided,
    /// `[fly] max_time` ran out.
    Timeout,
    /// No progress: the distance to the target did not shrink by a metre over the planner's
    /// `stuck_window_s` (or the state stopped being finite).
    Stuck,
}

impl FlyStatus {
    /// `arrived`, `collided`, `timeout` or `stuck`.
    pub fn as_str(self) -> &'static str {
        match self {
            FlyStatus::Arrived => "arrived",
            FlyStatus::Collided => "collided",
            FlyStatus::Timeout => "timeout",
            FlyStatus::Stuck => "stuck",
        }
    }
}

/// One recorded instant of the flight (a row of `fly.csv`).
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Time, s.
    pub t: f64,
    /// Position, m.
    pub p: Vector3<f64>,
    /// Velocity, m/s.
    pub v: Vector3<f64>,
    /// Reference position, m.
    pub p_ref: Vector3<f64>,
    /// Reference velocity, m/s.
    pub v_ref: Vector3<f64>,
    /// Commanded thrust vector over the mass minus gravity (the acceleration asked), m/s^2.
    pub a_cmd: Vector3<f64>,
    /// The nearest present obstacle and the vehicle's clearance to it, m.
    pub nearest: Option<(usize, f64)>,
    /// The summed compute time of the replans made since the previous row, ms.
    pub replan_ms: Option<f64>,
}

/// Everything a flight produced.
pub struct Outcome {
    /// How it ended.
    pub status: FlyStatus,
    /// Why, for a person.
    pub reason: String,
    /// Its rows, every [`RECORD_INTERVAL`].
    pub rows: Vec<Row>,
    /// The first contact, if any.
    pub contact: Option<Contact>,
    /// The certified lower bound of the clearance, m (`None` with no obstacle), and its
    /// obstacle.
    pub min_clearance: Option<(f64, Option<usize>)>,
    /// The smallest clearance at a physics step, m.
    pub min_sampled: Option<f64>,
    /// The first replan (the plan from the start).
    pub first: Replanned,
    /// Replans made (the first included).
    pub replans: usize,
    /// Replans the planner refused (the previous reference was kept).
    pub replan_failures: usize,
    /// Whole replans skipped because nothing was new: the known world the one planned on,
    /// the vehicle within [`TRACKING_MARGIN`] of the reference.
    pub replans_kept: usize,
    /// Each replan's compute time, ms.
    pub replan_ms: Vec<f64>,
    /// Simulated time, s.
    pub duration: f64,
    /// Wall-clock time of the whole simulation, s.
    pub wall_s: f64,
    /// The replan period, s.
    pub replan_period: f64,
    /// The replanner: `window` or `whole`.
    pub replanner: &'static str,
    /// Exact distance queries of the clearance check.
    pub queries: u64,
}

/// The periods of the loops, in physics steps.
pub(super) struct Steps {
    pub(super) h: f64,
    pub(super) position: usize,
    pub(super) attitude: usize,
    pub(super) record: usize,
    pub(super) replan: usize,
    sense: Option<usize>,
}

/// The loops' periods of `sc` with the replan period `period`.
pub(super) fn steps(sc: &Scenario, period: f64, controller: &ControllerSettings) -> Result<Steps> {
    let rate = sc.fly.physics_rate;
    let every = |what: &str, p: f64| {
        steps_of(p, rate).with_context(|| {
            format!("the {what} {p} s is not a whole multiple of the physics step 1/{rate} s")
        })
    };
    Ok(Steps {
        h: 1.0 / rate,
        position: every("position-loop period", controller.position_period)?,
        attitude: every("attitude-loop period", controller.attitude_period)?,
        record: every("record interval", RECORD_INTERVAL)?,
        replan: every("replan period", period)?,
        sense: match sc.sensor.and_then(|s| s.rate) {
            Some(r) => Some(every("sensor period", 1.0 / r)?),
            None => None,
        },
    })
}

/// Flies `sc` with `opts` (the replan period already checked against the physics step).
///
/// # Errors
/// The first plan failed, or the quadrotor's settings are invalid.
#[allow(clippy::too_many_lines, reason = "one loop, its steps in order")]
pub fn fly(sc: &Scenario, opts: &FlyOptions) -> Result<Outcome> {
    let clock = Instant::now();
    let world = World::new(sc);
    let vehicle = VehicleParams::default();
    let csettings = ControllerSettings::for_vehicle(&vehicle);
    let period = opts.replan_period.unwrap_or(sc.fly.replan_period);
    let st = steps(sc, period, &csettings)?;
    let model = quadrotor::Model::new(vehicle.clone())?;
    let mixer = quadrotor::Mixer::new(&model)?;
    let range = sc.sensor.and_then(|s| s.range);
    let mut replanner = Replanner::new(
        &world,
        opts.run,
        opts.mode,
        opts.offline,
        opts.memory_budget,
    )?;
    let (start, target) = (sc.mission.start, sc.mission.target);

    let mut seen: Vec<Seen> = world.look(0.0, &start, range);
    let mut planned_on = seen.clone();
    let mut kept = 0usize;
    let first = replanner
        .replan(&world, 0.0, start, sc.mission.start_velocity, &seen)
        .context("the first plan failed")?;
    let mut reference = first.reference.clone();
    let r0 = reference.eval(0.0);
    let mut state = State::trimmed(model.params(), &r0, 0.0);
    let mut controller = Controller::new(csettings.clone(), model.params(), 0.0)?;
    let mut monitor = Monitor::new(&world, sc.vehicle.radius, 0.0, &start);
    let mut replan_ms = vec![first.compute_ms];
    let mut pending_ms = Some(first.compute_ms);
    let (mut replans, mut failures) = (1usize, 0usize);
    let mut pending: Option<(usize, Replanned)> = None;

    let mut rows = Vec::new();
    let record = |t: f64,
                  s: &State,
                  r: &quadrotor::ReferencePoint,
                  c: &Controller,
                  m: &Monitor,
                  ms: Option<f64>| Row {
        t,
        p: s.position,
        v: s.velocity,
        p_ref: r.position,
        v_ref: r.velocity,
        a_cmd: c.command().thrust_vector / vehicle.mass - Vector3::new(0.0, 0.0, vehicle.gravity),
        nearest: m.nearest(&world, t, &s.position),
        replan_ms: ms,
    };
    rows.push(record(
        0.0,
        &state,
        &r0,
        &controller,
        &monitor,
        pending_ms.take(),
    ));

    let n_max = (sc.fly.max_time / st.h).ceil().max(1.0);
    // A whole number of steps, at most a day at 100 kHz.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let n_max = n_max as usize;
    let stuck_steps = steps_of(sc.settings().stuck_window_s, sc.fly.physics_rate)
        .unwrap_or(usize::MAX / 2)
        .max(1);
    let mut best = (target - start).norm();
    let mut best_k = 0usize;
    let mut best_generation = 0usize;
    let mut contact: Option<Contact> = None;
    let mut w_cmd = state.rotor_speeds;
    let mut status = FlyStatus::Timeout;
    let mut reason = format!("max_time {} s ran out", sc.fly.max_time);
    let mut k_end = n_max;
    for k in 0..n_max {
        let t = k as f64 * st.h;
        if k % st.position == 0 {
            if let Some((from, _)) = &pending
                && k > *from
                && let Some((_, p)) = pending.take()
            {
                reference = p.reference;
            }
            let r = reference.eval(t);
            controller.update_position(&state, &r, csettings.position_period);
        }
        if k % st.attitude == 0 {
            let (thrust, torque) = controller.update_attitude(&state);
            w_cmd = mixer.mix(thrust, &torque).rotor_speeds;
        }
        model.step(&mut state, &w_cmd, st.h);
        let k1 = k + 1;
        let t1 = k1 as f64 * st.h;
        if !state.is_finite() {
            (status, reason, k_end) = (
                FlyStatus::Stuck,
                format!("the simulation diverged at t = {t1:.3} s"),
                k1,
            );
            break;
        }
        let p = state.position;
        let inside = monitor.step(&world, t1, st.h, &p);
        Contact::note(&mut contact, t1, inside);
        if k1 % st.record == 0 {
            let r = reference.eval(t1);
            rows.push(record(
                t1,
                &state,
                &r,
                &controller,
                &monitor,
                pending_ms.take(),
            ));
        }
        if let Some(c) = &contact {
            let over = inside.is_none_or(|(i, _)| i != c.index) || t1 - c.t >= CONTACT_SPAN;
            if over {
                (status, k_end) = (FlyStatus::Collided, k1);
                reason = format!(
                    "hit `{}` at t = {:.2} s, {:.3} m deep",
                    world.name(c.index),
                    c.t,
                    c.depth
                );
                break;
            }
            continue;
        }
        let dist = (target - p).norm();
        if dist <= sc.mission.arrive_tolerance {
            (status, k_end) = (FlyStatus::Arrived, k1);
            reason = format!("arrived at t = {t1:.2} s");
            break;
        }
        // Progress towards the target, or along an escape's guide (fly::escape).
        let (generation, to_go) = replanner.progress(&p, dist);
        if generation != best_generation {
            (best_generation, best, best_k) = (generation, to_go, k1);
        } else if to_go < best - 1.0 {
            (best, best_k) = (to_go, k1);
        } else if k1 - best_k >= stuck_steps {
            (status, k_end) = (FlyStatus::Stuck, k1);
            reason = format!(
                "no progress for {} s: {dist:.1} m from the target at t = {t1:.1} s",
                sc.settings().stuck_window_s
            );
            break;
        }
        if let Some(every) = st.sense
            && k1 % every == 0
        {
            seen = world.look(t1, &p, range);
        }
        if !opts.offline && k1 % st.replan == 0 {
            if st.sense.is_none() {
                seen = world.look(t1, &p, range);
            }
            // A whole replan learns nothing when the known world is the one planned on and
            // the vehicle is where the plan said: it keeps the plan (a fresh one would only
            // choose another trade-off, its route not being time-consistent).
            let current = pending.as_ref().map_or(&reference, |(_, r)| &r.reference);
            let on_plan = (current.eval(t1).position - p).norm() <= TRACKING_MARGIN;
            if replanner.name() == "whole" && on_plan && seen == planned_on {
                kept += 1;
            } else {
                match replanner.replan(&world, t1, p, state.velocity, &seen) {
                    Ok(r) => {
                        replan_ms.push(r.compute_ms);
                        *pending_ms.get_or_insert(0.0) += r.compute_ms;
                        pending = Some((k1, r));
                        planned_on.clone_from(&seen);
                    }
                    Err(_) => failures += 1,
                }
                replans += 1;
            }
        }
    }
    let duration = k_end as f64 * st.h;
    if rows.last().is_none_or(|r| r.t < duration) {
        let r = reference.eval(duration);
        rows.push(record(
            duration,
            &state,
            &r,
            &controller,
            &monitor,
            pending_ms.take(),
        ));
    }
    Ok(Outcome {
        status,
        reason,
        rows,
        contact,
        min_clearance: monitor.least(),
        min_sampled: monitor.least_sampled(),
        first,
        replans,
        replan_failures: failures,
        replans_kept: kept,
        replan_ms,
        duration,
        wall_s: clock.elapsed().as_secs_f64(),
        replan_period: period,
        replanner: replanner.name(),
        queries: monitor.queries,
    })
}
