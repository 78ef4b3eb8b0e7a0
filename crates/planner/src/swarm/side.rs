//! The right-hand rule of priority planning: a UAV that meets an earlier one head-on on its
//! straight line (the antipodal swap's pairs, two UAVs swapping places) is planned by the
//! right of that line, through a side point beside its middle.
//!
//! Head-on, the earlier UAV's ball repels along the line itself, so neither the traditional
//! rollout nor the improved method's detours (seeded where the ball is at the start time,
//! often on the target) leave the line, and the guide finds the target enclosed by that
//! ball. Two legs break the symmetry, deterministically and the same way for every UAV: the
//! improved method to the side point `w = (p_s + p_t) / 2 + offset * right` (`right` the
//! horizontal unit vector to the right of the heading `p_t - p_s`; east for a vertical
//! line), its arrival within [`SIDE_SWITCH_RADIUS`] with the velocity free, then the improved
//! method from the state it ends in to the target. Each leg keeps `|u| <= u_m`; the joined
//! plan is checked against every earlier track as every plan is.

use apf_field::Field;
use nalgebra::Vector3;

use crate::model::Model;
use crate::{Horizon, Method, Plan, PlanError, Settings, Status, TerminalVelocity, improved};

/// How near the side point the first leg ends, m (the guide's default switch radius).
pub const SIDE_SWITCH_RADIUS: f64 = 5.0;

/// The side point of a UAV from `start` to `target`, `offset` m to the right of the middle of
/// its straight line (module doc).
pub fn side_point(start: &Vector3<f64>, target: &Vector3<f64>, offset: f64) -> Vector3<f64> {
    let heading = target - start;
    let up = Vector3::z();
    let right = heading.cross(&up);
    let right = if right.norm() > 1e-9 * heading.norm().max(1.0) {
        right.normalize()
    } else {
        Vector3::x()
    };
    (start + target) / 2.0 + right * offset
}

/// Plans from `start` by the right of the straight line to the field's target (module doc).
/// A first leg that does not reach the side point ends the plan with its status.
///
/// # Errors
/// [`PlanError`] from either leg's planner (an invalid start among them).
pub fn plan_by_the_right(
    field: &Field,
    start: Vector3<f64>,
    settings: &Settings,
    offset: f64,
) -> Result<Plan, PlanError> {
    let target = field.target();
    let w = side_point(&start, &target, offset);
    let side_field = crate::guided::leg_field(field, w, "side point", "the side point")?;
    let to_side = Settings {
        arrive_tolerance: SIDE_SWITCH_RADIUS,
        terminal_velocity: TerminalVelocity::Free,
        horizon: Horizon::Auto,
        space: None,
        ..settings.clone()
    };
    let first = improved::plan(&side_field, start, &to_side)?;
    let via = format!("by the right, via ({:.1}, {:.1}, {:.1})", w.x, w.y, w.z);
    if first.status != Status::Arrived {
        return Ok(Plan {
            method: Method::Guided,
            reason: format!("{via}: the leg to the side point: {}", first.reason),
            ..first
        });
    }
    let Some(&end) = first.samples.last() else {
        return Ok(first);
    };
    let to_target = Settings {
        start_velocity: end.v,
        start_time: settings.start_time + end.t,
        max_steps: settings.max_steps.saturating_sub(end.k).max(1),
        horizon: Horizon::Auto,
        ..settings.clone()
    };
    let second = improved::plan(field, end.p, &to_target)?;
    let mut samples = first.samples;
    samples.pop();
    samples.extend(second.samples.iter().map(|s| crate::Sample {
        k: s.k + end.k,
        t: s.t + end.t,
        ..*s
    }));
    let model = Model::new(field, settings)?;
    let metrics = crate::metrics::compute(&samples, &model, settings, second.status);
    let mut plan = Plan {
        method: Method::Guided,
        status: second.status,
        reason: format!("{via}: {}", second.reason),
        samples,
        metrics,
        plan_time_ms: first.plan_time_ms + second.plan_time_ms,
        iterations: None,
    };
    crate::space::confine(&mut plan, settings);
    Ok(plan)
}
