//! `apfplan fly` on a swarm with decentralized coordination (docs/method.md section 14.4):
//! every UAV is a quadrotor at the physics rate tracking its committed plan; every period
//! each UAV replans online ([`planner::online::Replanner`], warm-started from its committed
//! plan) against the world it knows and the other UAVs' last received broadcasts, broadcasts
//! its proposal, and adopts it at the commit time (the period's start plus the latency) only
//! when [`planner::swarm::decentralized::commit`] passes.
//!
//! The UAVs of one period replan in parallel (rayon): each replan reads only its own UAV and
//! the broadcasts received before the period, and the results are gathered in UAV order, so
//! a flight is bit-identical on one thread or many. Drops come from a hash of the seed, the
//! period and the pair ([`planner::swarm::decentralized::delivered`]), never from the order
//! of the work. Nothing but the reported compute times reads the clock. Deadlocks: [`deadlock`].

mod deadlock;

use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context as _, Result};
use nalgebra::Vector3;
use planner::online::{WindowPlan, WindowStatus};
use planner::swarm::Agent;
use planner::swarm::decentralized::{
    Broadcast, DecentralizedSettings, Intent, Verdict, commit, delivered, replan_field,
};
use quadrotor::{Controller, ControllerSettings, Mixer, Reference, State, VehicleParams};
use rayon::prelude::*;

pub use deadlock::DeadlockEvent;
use deadlock::detect_deadlocks;

use super::clearance::{Contact, Monitor};
use super::replan::{TRACKING_MARGIN, known_field, reference_of};
use super::sim::{FlyStatus, Row, steps};
use super::world::World;
use apfplan::scenario::{Scenario, SwarmKeys};

/// A window ending this near its target ends at its target: the intent's tail goes there
/// and rests, m.
const APPROACH_M: f64 = 10.0;

/// What one UAV did.
pub struct UavFlight {
    /// How it ended.
    pub status: FlyStatus,
    /// Why.
    pub reason: String,
    /// Its rows, every [`super::sim::RECORD_INTERVAL`].
    pub rows: Vec<Row>,
    /// Its first contact with an obstacle, if any.
    pub contact: Option<Contact>,
    /// The certified clearance to the obstacles and its obstacle, m.
    pub min_clearance: Option<(f64, Option<usize>)>,
    /// The smallest clearance at a physics step, m.
    pub min_sampled: Option<f64>,
    /// Exact distance queries of its clearance check.
    pub queries: u64,
    /// The samples of its first adopted plan (times from its start), empty if none.
    pub first_window: Vec<planner::Sample>,
    /// The status and reason of its first replan.
    pub first_status: (String, String),
    /// Replans made.
    pub replans: usize,
    /// Replans the planner refused or that ended blocked (no proposal).
    pub failures: usize,
    /// Proposals adopted.
    pub commits: usize,
    /// Proposals the check before commit refused (a conflict), the committed plan kept.
    pub conflicts: usize,
    /// Proposals not adopted because a broadcast of this period was not heard.
    pub unheard: usize,
    /// Each replan's compute time, ms (the field built and the replan).
    pub replan_ms: Vec<f64>,
    /// When it arrived, s.
    pub arrived_at: Option<f64>,
    /// When its first plan was adopted, s.
    pub first_commit: Option<f64>,
    /// The largest distance between its centre and its reference, m.
    pub max_tracking_error: f64,
    /// The least tracking margin any of its pairs counts on, m
    /// ([`DecentralizedSettings::pair_margin`]): its flown separation is guaranteed while
    /// its tracking error stays within it.
    pub tracking_budget: f64,
    /// The length of its flown path, m.
    pub path_m: f64,
}

/// What a decentralized flight produced.
pub struct SwarmFlight {
    /// Per UAV, in file order.
    pub uavs: Vec<UavFlight>,
    /// The least distance between two centres over every physics step, m, the pair and when
    /// (`None` for one UAV).
    pub min_separation: Option<(f64, (usize, usize), f64)>,
    /// The deadlocks found, in the order they were found.
    pub deadlocks: Vec<DeadlockEvent>,
    /// The settings of the check.
    pub settings: DecentralizedSettings,
    /// The period, s.
    pub period: f64,
    /// The latency, s.
    pub latency: f64,
    /// Simulated time, s.
    pub duration: f64,
    /// Wall-clock time of the whole simulation, s.
    pub wall_s: f64,
    /// The physics rate, Hz.
    pub physics_rate: f64,
    /// The method of every replan.
    pub method: planner::Method,
}

/// One UAV in flight.
struct Flyer {
    target: Vector3<f64>,
    tolerance: f64,
    start_time: f64,
    agent: Agent,
    online: planner::online::Replanner,
    state: State,
    controller: Controller,
    w_cmd: nalgebra::Vector4<f64>,
    reference: Reference,
    pending: Option<(usize, Reference)>,
    committed: Intent,
    monitor: Monitor,
    inbox: Vec<Option<Arc<Broadcast>>>,
    detour: Option<(f64, Vector3<f64>)>,
    /// Its position at every period, for the deadlock test.
    trail: Vec<(f64, Vector3<f64>)>,
    pending_ms: Option<f64>,
    collided: bool,
    out: UavFlight,
}

/// What one UAV's replan of a period gave.
struct Proposal {
    intent: Option<Intent>,
    window: Option<WindowPlan>,
    /// The replanner as it was before the replan (restored when the proposal is not
    /// adopted, so the next replan starts warm from the committed plan).
    backup: Option<planner::online::Replanner>,
    ms: f64,
}

/// The check's settings of a swarm.
pub fn settings_of(s: &SwarmKeys) -> DecentralizedSettings {
    DecentralizedSettings {
        repulsion: apf_field::Repulsion {
            epsilon: s.repulsion.epsilon,
            decay: s.repulsion.decay,
            safety_distance: s.repulsion.safety_distance,
        },
        drop_rate: s.comms.drop_rate,
        seed: s.comms.seed,
        ..DecentralizedSettings::new(s.separation)
    }
}

/// Flies the swarm of `sc` decentralized, each replan by `method` (improved or
/// traditional) with a memory budget of `memory_budget` bytes.
///
/// # Errors
/// A scenario without a swarm, settings the replanner or the quadrotor refuses.
#[allow(clippy::too_many_lines, reason = "one loop, its steps in order")]
pub fn fly(sc: &Scenario, method: planner::Method, memory_budget: u64) -> Result<SwarmFlight> {
    let clock = Instant::now();
    let swarm = sc
        .swarm
        .as_ref()
        .context("the scenario has no [[uav]] tables")?;
    let world = World::new(sc);
    let ds = settings_of(swarm);
    ds.validate()?;
    let period = swarm.comms.period;
    let vehicle = VehicleParams::default();
    let csettings = ControllerSettings::for_vehicle(&vehicle);
    let st = steps(sc, period, &csettings)?;
    let latency_steps = if swarm.comms.latency > 0.0 {
        apfplan::scenario::steps_of(swarm.comms.latency, sc.fly.physics_rate)
            .context("the latency is not a whole number of physics steps")?
    } else {
        0
    };
    let latency = latency_steps as f64 * st.h;
    let model = quadrotor::Model::new(vehicle.clone())?;
    let mixer = Mixer::new(&model)?;
    let range = sc.sensor.and_then(|s| s.range);
    let window_s = sc.fly.window_steps as f64 * sc.planner.dt;
    let n = swarm.uavs.len();
    let true_world = sc
        .field()
        .clone()
        .with_motions(world.motions.iter().map(|m| (*m).clone()).collect())?;

    let mut flyers = Vec::with_capacity(n);
    for (i, u) in swarm.uavs.iter().enumerate() {
        let mut settings = sc.uav_settings(i).context("a uav")?;
        settings.memory_budget = memory_budget;
        let online = planner::online::Replanner::new(settings.clone(), sc.fly.window_steps)?
            .with_method(method)?
            .with_margin(u.vehicle.radius + TRACKING_MARGIN)?;
        let start = u.mission.start;
        let committed = Intent::hold(start, 0.0);
        let reference = reference_of(&committed.samples, 0.0)?;
        let r0 = reference.eval(0.0);
        flyers.push(Flyer {
            target: u.mission.target,
            tolerance: u.mission.arrive_tolerance,
            start_time: u.start_time,
            agent: Agent {
                start,
                target: u.mission.target,
                settings,
                mass: u.vehicle.mass,
            },
            online,
            state: State::trimmed(model.params(), &r0, 0.0),
            controller: Controller::new(csettings.clone(), model.params(), 0.0)?,
            w_cmd: nalgebra::Vector4::zeros(),
            reference,
            pending: None,
            committed,
            monitor: Monitor::new(&world, u.vehicle.radius, 0.0, &start),
            inbox: vec![None; n],
            detour: None,
            trail: Vec::new(),
            pending_ms: None,
            collided: false,
            out: UavFlight {
                status: FlyStatus::Timeout,
                reason: format!("max_time {} s ran out", swarm.comms.max_time),
                rows: Vec::new(),
                contact: None,
                min_clearance: None,
                min_sampled: None,
                queries: 0,
                first_window: Vec::new(),
                first_status: ("none".into(), "no replan was made".into()),
                replans: 0,
                failures: 0,
                commits: 0,
                conflicts: 0,
                unheard: 0,
                replan_ms: Vec::new(),
                arrived_at: None,
                first_commit: None,
                max_tracking_error: 0.0,
                tracking_budget: ds.tracking_margin,
                path_m: 0.0,
            },
        });
        let f = flyers.last_mut().context("a flyer")?;
        f.w_cmd = f.state.rotor_speeds;
    }
    // What sets each pair's threshold: the nearer of their starts' and targets' distances.
    let floors: Vec<Vec<f64>> = swarm
        .uavs
        .iter()
        .map(|a| {
            swarm
                .uavs
                .iter()
                .map(|b| {
                    (a.mission.start - b.mission.start)
                        .norm()
                        .min((a.mission.target - b.mission.target).norm())
                })
                .collect()
        })
        .collect();
    for (i, f) in flyers.iter_mut().enumerate() {
        f.out.tracking_budget = floors[i]
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, &d)| ds.pair_margin(d))
            .fold(ds.tracking_margin, f64::min);
    }

    let n_max = (swarm.comms.max_time / st.h).ceil().max(1.0);
    // A whole number of steps, at most a day at 100 kHz.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let n_max = n_max as usize;
    let mut min_sep: Option<(f64, (usize, usize), f64)> = None;
    let mut deadlocks: Vec<DeadlockEvent> = Vec::new();
    let mut k_end = n_max;
    for f in &mut flyers {
        let r = f.reference.eval(0.0);
        let row = record(f, &world, &vehicle, 0.0, &r);
        f.out.rows.push(row);
    }
    for k in 0..n_max {
        let t = k as f64 * st.h;
        if k.is_multiple_of(st.replan) {
            let p = (k / st.replan) as u64;
            let t_c = t + latency;
            // Every UAV's replan, in parallel; each reads only its own flyer.
            let proposals: Vec<Proposal> = flyers
                .par_iter_mut()
                .enumerate()
                .map(|(i, f)| {
                    propose(
                        f,
                        i,
                        (t, t_c),
                        latency_steps == 0,
                        &world,
                        &true_world,
                        range,
                        window_s,
                        &floors[i],
                        &ds,
                    )
                })
                .collect();
            let broadcasts: Vec<Arc<Broadcast>> = flyers
                .iter()
                .zip(&proposals)
                .enumerate()
                .map(|(i, (f, pr))| {
                    Arc::new(Broadcast {
                        sender: i,
                        period: p,
                        committed: f.committed.clone(),
                        proposal: pr.intent.clone(),
                    })
                })
                .collect();
            let heard: Vec<Vec<Option<&Broadcast>>> = (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| delivered(ds.seed, ds.drop_rate, p, j, i).then(|| &*broadcasts[j]))
                        .collect()
                })
                .collect();
            let verdicts: Vec<Option<Verdict>> = proposals
                .par_iter()
                .enumerate()
                .map(|(i, pr)| {
                    pr.intent
                        .as_ref()
                        .map(|pi| commit(i, pi, t_c, &heard[i], &floors[i], &ds))
                })
                .collect();
            for (i, ((f, pr), v)) in flyers.iter_mut().zip(proposals).zip(verdicts).enumerate() {
                for j in 0..n {
                    if j != i && heard[i][j].is_some() {
                        f.inbox[j] = Some(Arc::clone(&broadcasts[j]));
                    }
                }
                settle(f, pr, v, k + latency_steps, t_c)?;
            }
            detect_deadlocks(&mut flyers, t, &ds, &mut deadlocks);
        }
        let k1 = k + 1;
        let t1 = k1 as f64 * st.h;
        let mut all_done = true;
        for f in &mut flyers {
            if f.collided {
                continue;
            }
            step_one(f, k, t, &st, &model, &mixer, &csettings);
            let p = f.state.position;
            let r = f.reference.eval(t1);
            f.out.max_tracking_error = f.out.max_tracking_error.max((r.position - p).norm());
            if !f.state.is_finite() {
                f.collided = true;
                f.out.status = FlyStatus::Stuck;
                f.out.reason = format!("the simulation diverged at t = {t1:.3} s");
                continue;
            }
            let inside = f.monitor.step(&world, t1, st.h, &p);
            if let Some((i, depth)) = inside {
                let c = f.out.contact.get_or_insert(Contact {
                    index: i,
                    t: t1,
                    depth,
                });
                c.depth = c.depth.max(depth);
                if f.out.status != FlyStatus::Collided {
                    f.out.status = FlyStatus::Collided;
                    f.out.reason = format!("hit `{}` at t = {t1:.2} s", world.name(i));
                }
                f.collided = true;
            }
            if k1.is_multiple_of(st.record) {
                let row = record(f, &world, &vehicle, t1, &r);
                f.out.rows.push(row);
            }
            if f.out.arrived_at.is_none()
                && f.out.status != FlyStatus::Collided
                && (f.target - p).norm() <= f.tolerance
            {
                f.out.arrived_at = Some(t1);
                f.out.status = FlyStatus::Arrived;
                f.out.reason = format!("arrived at t = {t1:.2} s");
            }
            all_done &= f.out.arrived_at.is_some() || f.collided;
        }
        for i in 0..n {
            for j in i + 1..n {
                let d = (flyers[i].state.position - flyers[j].state.position).norm();
                if min_sep.is_none_or(|(m, _, _)| d < m) {
                    min_sep = Some((d, (i, j), t1));
                }
            }
        }
        if all_done {
            k_end = k1;
            break;
        }
    }
    let duration = k_end as f64 * st.h;
    let uavs = flyers
        .into_iter()
        .map(|mut f| {
            if f.out.rows.last().is_none_or(|r| r.t < duration) {
                let r = f.reference.eval(duration);
                let row = record(&mut f, &world, &vehicle, duration, &r);
                f.out.rows.push(row);
            }
            f.out.min_clearance = f.monitor.least();
            f.out.min_sampled = f.monitor.least_sampled();
            f.out.queries = f.monitor.queries;
            f.out.path_m = f
                .out
                .rows
                .windows(2)
                .map(|w| (w[1].p - w[0].p).norm())
                .sum();
            f.out
        })
        .collect::<Vec<_>>();
    for d in &mut deadlocks {
        d.broken = uavs[d.deadlock.uav]
            .arrived_at
            .is_some_and(|t| t > d.deadlock.t);
    }
    Ok(SwarmFlight {
        uavs,
        min_separation: min_sep,
        deadlocks,
        settings: ds,
        period,
        latency,
        duration,
        wall_s: clock.elapsed().as_secs_f64(),
        physics_rate: sc.fly.physics_rate,
        method,
    })
}

/// One UAV's replan of a period at `t`, planned from its measured state (`measured`, no
/// latency) or from its committed reference at the commit time `t_c`.
#[allow(clippy::too_many_arguments, reason = "the period's shared inputs")]
fn propose(
    f: &mut Flyer,
    i: usize,
    (t, t_c): (f64, f64),
    measured: bool,
    world: &World<'_>,
    true_world: &apf_field::Field,
    range: Option<f64>,
    window_s: f64,
    floors: &[f64],
    ds: &DecentralizedSettings,
) -> Proposal {
    let idle = Proposal {
        intent: None,
        window: None,
        backup: None,
        ms: 0.0,
    };
    // A UAV near its target whose committed intent ends at rest there flies it to the end: a
    // new plan would only choose another way to the same point.
    let homing = (f.state.position - f.target).norm() <= APPROACH_M
        && f.committed
            .samples
            .last()
            .is_some_and(|s| (s.p - f.target).norm() <= 0.5 * f.tolerance);
    if f.collided || f.out.arrived_at.is_some() || t < f.start_time || homing {
        return idle;
    }
    let clock = Instant::now();
    let (p0, v0) = if measured {
        (f.state.position, f.state.velocity)
    } else {
        let r = current(f).eval(t_c);
        (r.position, r.velocity)
    };
    f.trail.push((t, f.state.position));
    let seen = world.look(t, &f.state.position, range);
    let mut agent = f.agent.clone();
    if let Some((until, goal)) = f.detour {
        if t < until {
            agent.target = goal;
        } else {
            f.detour = None;
        }
    }
    let received: Vec<Option<&Broadcast>> = f.inbox.iter().map(|b| b.as_deref()).collect();
    let field = known_field(world, true_world, t_c, &seen, window_s).and_then(|known| {
        Ok(replan_field(
            &known,
            &agent,
            i,
            &f.committed,
            (t_c, p0),
            &received,
            floors,
            f.online.margin(),
            ds,
        )?
        .with_time_window(t_c, t_c + window_s)?)
    });
    let backup = f.online.clone();
    let window = field
        .ok()
        .and_then(|field| f.online.replan(&field, t_c, p0, v0).ok());
    f.out.replans += 1;
    if f.out.replans == 1 {
        f.out.first_status = window.as_ref().map_or_else(
            || ("failed".into(), "the replanner refused its input".into()),
            |w| (w.status.to_string(), w.reason.clone()),
        );
    }
    let intent = window
        .as_ref()
        .filter(|w| w.status != WindowStatus::Blocked)
        .and_then(|w| Intent::of_window(w, ds.horizon, ds.brake, Some((f.target, APPROACH_M))).ok())
        .filter(|intent| ds.trackable(intent));
    if intent.is_none() {
        f.out.failures += 1;
    }
    Proposal {
        intent,
        window,
        backup: Some(backup),
        ms: clock.elapsed().as_secs_f64() * 1e3,
    }
}

/// The reference the UAV follows next: the pending one when there is one.
fn current(f: &Flyer) -> &Reference {
    f.pending.as_ref().map_or(&f.reference, |(_, r)| r)
}

/// Applies the verdict on a UAV's proposal: adopted from physics step `k_c` on (commit
/// time `t_c`), or the committed plan kept and the replanner restored.
fn settle(
    f: &mut Flyer,
    pr: Proposal,
    verdict: Option<Verdict>,
    k_c: usize,
    t_c: f64,
) -> Result<()> {
    if pr.backup.is_some() {
        f.out.replan_ms.push(pr.ms);
        *f.pending_ms.get_or_insert(0.0) += pr.ms;
    }
    match (pr.intent, verdict) {
        (Some(intent), Some(Verdict::Adopt)) => {
            if f.out.first_commit.is_none() {
                f.out.first_commit = Some(t_c);
                f.out.first_window = pr.window.map(|w| w.samples).unwrap_or_default();
            }
            f.out.commits += 1;
            f.pending = Some((k_c, reference_of(&intent.samples, intent.t0)?));
            f.committed = intent;
        }
        (_, verdict) => {
            match verdict {
                Some(Verdict::Conflict { .. }) => f.out.conflicts += 1,
                Some(Verdict::Unheard { .. }) => f.out.unheard += 1,
                _ => {}
            }
            if let Some(b) = pr.backup {
                f.online = b;
            }
        }
    }
    Ok(())
}

/// One physics step of one UAV from step `k` (time `t`): the newest reference from the next
/// position tick, the loops, the model.
fn step_one(
    f: &mut Flyer,
    k: usize,
    t: f64,
    st: &super::sim::Steps,
    model: &quadrotor::Model,
    mixer: &Mixer,
    csettings: &ControllerSettings,
) {
    if k.is_multiple_of(st.position) {
        if let Some((from, _)) = &f.pending
            && k > *from
            && let Some((_, r)) = f.pending.take()
        {
            f.reference = r;
        }
        let r = f.reference.eval(t);
        f.controller
            .update_position(&f.state, &r, csettings.position_period);
    }
    if k.is_multiple_of(st.attitude) {
        let (thrust, torque) = f.controller.update_attitude(&f.state);
        f.w_cmd = mixer.mix(thrust, &torque).rotor_speeds;
    }
    model.step(&mut f.state, &f.w_cmd, st.h);
}

/// The row of a UAV at `t` with its reference point `r`.
fn record(
    f: &mut Flyer,
    world: &World<'_>,
    vehicle: &VehicleParams,
    t: f64,
    r: &quadrotor::ReferencePoint,
) -> Row {
    Row {
        t,
        p: f.state.position,
        v: f.state.velocity,
        p_ref: r.position,
        v_ref: r.velocity,
        a_cmd: f.controller.command().thrust_vector / vehicle.mass
            - Vector3::new(0.0, 0.0, vehicle.gravity),
        nearest: f.monitor.nearest(world, t, &f.state.position),
        replan_ms: f.pending_ms.take(),
    }
}
