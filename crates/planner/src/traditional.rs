//! The traditional APF: the damped particle integrated in the field with `u = 0` (eq. 5-7).
//!
//! The run ends with the first of:
//! * **arrived**: the step's segment passes within `arrive_tolerance` of the target (the
//!   plan then ends at the closest approach on that segment, a fractional last step);
//! * **collided**: a step's segment enters an obstacle or the ground (clearance below zero);
//! * **stuck**: a dead point, by window means over the last `W = stuck_window_s / dt` steps
//!   (docs/method.md section 10.6), in one of two forms, both only while the repulsion acting on the
//!   particle is at least half the attraction on average over the window (so a UAV
//!   oscillating about the target in free space is never a dead point):
//!   - *at rest*: the particle moved less than `max(arrive_tolerance, 1% of W dt k_a/mu)` over
//!     the window and the mean net field force was below a fifth of the attraction (the field
//!     is balanced);
//!   - *trapped*: its least distance to the target has not improved by `arrive_tolerance` in
//!     `10 W` steps. The explicit step (eq. 5-6) pumps energy into the stiff repulsion near
//!     walls, so inside a concave obstacle the particle may circle for ever instead of coming
//!     to rest; a slide along a wall that leads somewhere improves the distance in time;
//! * **max_steps**: the step budget ran out;
//! * **diverged**: a step flies out of the scene by far more than any flight of the model
//!   could (`runaway.rs`); the plan is then cut as every runaway plan is.
//!
//! It never hangs: every path through the loop advances `k` towards `max_steps`.

use std::time::Instant;

use apf_field::Field;
use nalgebra::Vector3;

use crate::model::{Model, StepCheck, step};
use crate::result::{Method, Plan, Sample, Status};
use crate::{PlanError, Settings, memory, metrics, runaway, space};

/// Plans with the traditional APF from `start` (velocity `settings.start_velocity`).
///
/// # Errors
/// [`PlanError`] for invalid settings, a start that is not finite or lies inside an obstacle,
/// or settings whose [`crate::memory::estimate`] exceeds the memory budget.
pub fn plan(field: &Field, start: Vector3<f64>, settings: &Settings) -> Result<Plan, PlanError> {
    let clock = Instant::now();
    let model = Model::new(field, settings)?;
    model.check_start(start)?;
    memory::check(settings, Method::Traditional)?;
    let (samples, status, reason) = rollout(&model, start, settings);
    let metrics = metrics::compute(&samples, &model, settings, status);
    let mut plan = Plan {
        method: Method::Traditional,
        status,
        reason,
        samples,
        metrics,
        plan_time_ms: 0.0,
        iterations: None,
    };
    runaway::contain(&mut plan, &model, settings);
    space::confine(&mut plan, settings);
    plan.plan_time_ms = clock.elapsed().as_secs_f64() * 1e3;
    Ok(plan)
}

/// Window statistics for the dead-point rule.
#[derive(Clone, Copy, Default)]
struct WindowTerms {
    repulsion: f64,
    net: f64,
}

/// How step `k` from the state `(p, v)` with acceleration `a` ends the rollout, if it does: in
/// an arrival (whose part of the step must be clear too: a long step can cross an obstacle on
/// its way to the target), out of the scene's reach or in a collision. The last sample, the
/// status and the reason.
fn step_end(
    model: &Model<'_>,
    steps: &mut StepCheck,
    reach: &runaway::Reach,
    settings: &Settings,
    k: usize,
    (p, v, a): (Vector3<f64>, Vector3<f64>, Vector3<f64>),
) -> Option<(Sample, Status, String)> {
    let dt = settings.dt;
    let (p1, v1) = step(p, v, a, dt);
    if let Some(tau) = model.arrival_on_step(p, v, a, dt) {
        let (pe, ve) = step(p, v, a, tau * dt);
        let end = final_sample(k + 1, (k as f64 + tau) * dt, pe, ve);
        let t_end = model.time_at(k as f64 + tau);
        let (status, why) = match steps.check(model, p, pe, model.time(k), t_end) {
            Some(hit) => (Status::Collided, hit),
            None => (
                Status::Arrived,
                format!("reached the target within {} m", settings.arrive_tolerance),
            ),
        };
        return Some((end, status, why));
    }
    let end = final_sample(k + 1, (k + 1) as f64 * dt, p1, v1);
    if reach.exceeded(&p1).is_some() {
        // Cut by `runaway::contain` at this sample, with the evidence.
        let why = format!("the rollout stopped at step {}, out of reach", k + 1);
        return Some((end, Status::Diverged, why));
    }
    steps
        .check(model, p, p1, model.time(k), model.time(k + 1))
        .map(|hit| (end, Status::Collided, hit))
}

/// Integrates `u = 0` from `start` until an end condition; returns the samples, the status and
/// a reason.
fn rollout(
    model: &Model<'_>,
    start: Vector3<f64>,
    settings: &Settings,
) -> (Vec<Sample>, Status, String) {
    let dt = settings.dt;
    let window = settings.stuck_window_steps();
    let k_a = model.attraction_gain();
    let cruise = model.cruise_speed();
    let progress_floor = settings
        .arrive_tolerance
        .max(0.01 * window as f64 * dt * cruise);
    let mut samples: Vec<Sample> = Vec::with_capacity(settings.max_steps.min(1 << 16) + 1);
    let mut steps = StepCheck::default();
    let reach = runaway::Reach::new(model, settings, start);
    let mut terms: Vec<WindowTerms> = Vec::with_capacity(samples.capacity());
    let mut p = start;
    let mut v = settings.start_velocity;
    let mut closest = (p - model.target()).norm();
    let mut closest_step = 0;
    for k in 0..settings.max_steps {
        let parts = model.split_force(p, steps.force(model, p, model.time(k)));
        let a = steps.acceleration(model, p, v, model.time(k));
        samples.push(Sample {
            k,
            t: k as f64 * dt,
            p,
            v,
            a,
            u: Vector3::zeros(),
        });
        terms.push(WindowTerms {
            repulsion: parts.repulsion.norm(),
            net: (parts.attraction + parts.repulsion).norm(),
        });
        let (p1, v1) = step(p, v, a, dt);
        if let Some((last, status, why)) =
            step_end(model, &mut steps, &reach, settings, k, (p, v, a))
        {
            samples.push(last);
            return (samples, status, why);
        }
        let dist = (p1 - model.target()).norm();
        if dist < closest - settings.arrive_tolerance {
            closest = dist;
            closest_step = k + 1;
        }
        if k + 1 >= window {
            let first = &samples[k + 1 - window];
            let moved = (p1 - first.p).norm();
            let recent = &terms[k + 1 - window..=k];
            let n = recent.len() as f64;
            let mean_rep = recent.iter().map(|t| t.repulsion).sum::<f64>() / n;
            let mean_net = recent.iter().map(|t| t.net).sum::<f64>() / n;
            let at_rest = moved < progress_floor && mean_net <= 0.2 * k_a;
            let trapped = k + 1 - closest_step >= 10 * window;
            if mean_rep >= 0.5 * k_a && (at_rest || trapped) {
                samples.push(final_sample(k + 1, (k + 1) as f64 * dt, p1, v1));
                let how = if at_rest {
                    format!(
                        "attraction and repulsion balance (moved {moved:.2} m in the last {:.0} s)",
                        window as f64 * dt
                    )
                } else {
                    format!(
                        "trapped: no progress towards the target in the last {:.0} s",
                        (k + 1 - closest_step) as f64 * dt
                    )
                };
                return (
                    samples,
                    Status::Stuck,
                    format!(
                        "dead point at ({:.1}, {:.1}, {:.1}), {dist:.1} m from the target: {how}",
                        p1.x, p1.y, p1.z
                    ),
                );
            }
        }
        p = p1;
        v = v1;
    }
    let a = Vector3::zeros();
    let k = settings.max_steps;
    samples.push(Sample {
        k,
        t: k as f64 * dt,
        p,
        v,
        a,
        u: a,
    });
    (
        samples,
        Status::MaxSteps,
        format!("the step budget of {} steps ran out", settings.max_steps),
    )
}

/// The last sample of a plan: nothing is applied after it.
pub(crate) fn final_sample(k: usize, t: f64, p: Vector3<f64>, v: Vector3<f64>) -> Sample {
    Sample {
        k,
        t,
        p,
        v,
        a: Vector3::zeros(),
        u: Vector3::zeros(),
    }
}
