//! Arriving and stopping: with `terminal_velocity = "zero"` a plan that reaches the arrival
//! sphere at speed has not arrived. The attraction has the constant magnitude `k_a` up to the
//! target, so the bound `|u| <= u_m` (`m u_m < k_a`) cannot brake the particle before it: it
//! passes the target and swings about it, the damping `mu` shrinking the swing. The plan is
//! continued from the end of its arriving step with the braking control `u = -u_m v/|v|` (the
//! most the bound takes out of the motion per step) until a step passes within the arrival
//! tolerance at a speed of at most [`crate::Settings::stop_tolerance`]: that is the arrival. A
//! collision or the end of the step budget first ends the plan unarrived, with the reason.

use nalgebra::Vector3;

use crate::Settings;
use crate::model::{Model, step};
use crate::result::{Sample, Status};
use crate::traditional::final_sample;

/// How the braking tail ended: the samples from the tail's start (`k0`) on, the last one the
/// final state, the status and the reason.
pub(crate) struct Tail {
    pub samples: Vec<Sample>,
    pub status: Status,
    pub reason: String,
}

/// Continues from `(p, v)` at step `k0` (time `k0 dt`) with the braking control until the plan
/// stops within the arrival tolerance (see the module doc).
pub(crate) fn brake(
    model: &Model<'_>,
    settings: &Settings,
    k0: usize,
    p: Vector3<f64>,
    v: Vector3<f64>,
) -> Tail {
    let dt = settings.dt;
    let (mut p, mut v) = (p, v);
    let mut samples = Vec::new();
    let mut k = k0;
    let speed_at_entry = v.norm();
    while k < settings.max_steps {
        let speed = v.norm();
        let u = if speed > 0.0 {
            settings.project(-v * (settings.u_max / speed))
        } else {
            Vector3::zeros()
        };
        let a = model.acceleration(p, v, model.time(k)) + u;
        if let Some(tau) = model.arrival_on_step(p, v, a, dt) {
            let (pe, ve) = step(p, v, a, tau * dt);
            if settings.stops_at(&ve) {
                samples.push(Sample {
                    k,
                    t: k as f64 * dt,
                    p,
                    v,
                    a,
                    u,
                });
                samples.push(final_sample(k + 1, (k as f64 + tau) * dt, pe, ve));
                return Tail {
                    samples,
                    status: Status::Arrived,
                    reason: format!(
                        "reached the target within {} m and stopped (|v| = {:.3} <= {} m/s), \
                         braking with |u| = u_m from step {k0}",
                        settings.arrive_tolerance,
                        ve.norm(),
                        settings.stop_tolerance
                    ),
                };
            }
        }
        samples.push(Sample {
            k,
            t: k as f64 * dt,
            p,
            v,
            a,
            u,
        });
        let (p1, v1) = step(p, v, a, dt);
        if let Some(hit) = model.collision_on_segment(p, p1, model.time(k), model.time(k + 1)) {
            samples.push(final_sample(k + 1, (k + 1) as f64 * dt, p1, v1));
            return Tail {
                samples,
                status: Status::Collided,
                reason: format!("braking to stop at the target, the plan {hit}"),
            };
        }
        p = p1;
        v = v1;
        k += 1;
    }
    samples.push(final_sample(k, k as f64 * dt, p, v));
    Tail {
        samples,
        status: Status::MaxSteps,
        reason: format!(
            "the plan reached the target at {speed_at_entry:.2} m/s and the step budget of {} \
             steps ran out before it stopped there (terminal_velocity = zero: |v| <= {} m/s \
             within {} m; it ends at {:.2} m/s, {:.2} m away)",
            settings.max_steps,
            settings.stop_tolerance,
            settings.arrive_tolerance,
            v.norm(),
            (p - model.target()).norm()
        ),
    }
}

/// A note for a plan that ends within the arrival tolerance of `target` but faster than the
/// stop tolerance, `None` otherwise.
pub(crate) fn unstopped(
    settings: &Settings,
    target: Vector3<f64>,
    p: Vector3<f64>,
    v: Vector3<f64>,
) -> Option<String> {
    ((p - target).norm() <= settings.arrive_tolerance && !settings.stops_at(&v)).then(|| {
        format!(
            "the plan is within {} m of the target but at {:.2} m/s, above the stop tolerance \
             {} m/s of terminal_velocity = zero",
            settings.arrive_tolerance,
            v.norm(),
            settings.stop_tolerance
        )
    })
}

/// The braking tail after a step `k` from `(p, v)` under `a` that arrives at the fraction `tau`
/// at speed, from the end of that whole step; `None` when the plan stops at that arrival. If
/// the whole step collides, the tail is that step's end, collided.
pub(crate) fn after(
    model: &Model<'_>,
    settings: &Settings,
    k: usize,
    (p, v, a): (Vector3<f64>, Vector3<f64>, Vector3<f64>),
    tau: f64,
) -> Option<Tail> {
    let dt = settings.dt;
    if settings.stops_at(&step(p, v, a, tau * dt).1) {
        return None;
    }
    let (p1, v1) = step(p, v, a, dt);
    Some(
        match model.collision_on_segment(p, p1, model.time(k), model.time(k + 1)) {
            None => brake(model, settings, k + 1, p1, v1),
            Some(hit) => Tail {
                samples: vec![final_sample(k + 1, (k + 1) as f64 * dt, p1, v1)],
                status: Status::Collided,
                reason: format!("passing the target at speed, the plan {hit}"),
            },
        },
    )
}
