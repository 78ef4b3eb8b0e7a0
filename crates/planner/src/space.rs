//! The operating space: no plan that leaves it is returned as arrived.
//!
//! [`Settings::space`] is the box a user allows the vehicle to fly in (a scenario's
//! `[space]`). The planners do not steer by it: the field has no wall term and the LQ problem
//! no state constraint, so the paper's plans are computed exactly as before. Every finished
//! plan is checked against it instead, sample by sample (the space is a box, so a polyline
//! whose vertices lie in it lies in it too):
//!
//! * [`crate::Metrics::space_excursion_m`] is the largest distance of any sample from the
//!   space (0 for a plan inside it), for every method: the traditional APF reports so that it
//!   left, whatever its status;
//! * a plan that reached the target with a sample outside is [`Status::LeftSpace`], its reason
//!   saying where it first left and how far it went; [`crate::guided::auto`] then falls back
//!   to the guided planner, whose guide lies in the space
//!   ([`crate::guide::GuideSettings::bounds`]);
//! * a plan that did not arrive keeps its status; its reason adds where it left (a guided plan
//!   whose last leg left the space is [`Status::LeftSpace`] already, and says so).
//!
//! The arrival point of a plan that arrived (its last sample, the closest approach to the
//! target within the arrival tolerance) is not bounded: the target lies in the space, and one
//! on its boundary (the paper's example 1 ends at the space's corner `(600, 600)`) has half
//! its arrival sphere outside, so the plan's end may lie up to the tolerance beyond the
//! boundary there, as [`crate::Metrics::min_clearance_m`] does not count the arrival point
//! either. A sample counts as outside when it lies more than [`SLACK`] beyond the box (the
//! rounding of a plan along a boundary).

use apf_field::Bounds;
use nalgebra::Vector3;

use crate::Settings;
use crate::result::{Plan, Sample, Status};

/// How far beyond the space a sample may lie and still count as inside, m: the rounding of a
/// plan's end at a target on the boundary (about 1e-7 m on the paper's scenes).
pub const SLACK: f64 = 1e-6;

/// The distance from `p` to the box `b`, m (0 inside it).
pub fn distance_outside(b: &Bounds, p: &Vector3<f64>) -> f64 {
    let below = b.min - p;
    let above = p - b.max;
    below.sup(&above).sup(&Vector3::zeros()).norm()
}

/// The samples the space bounds: all of a plan's but, for a plan that arrived, its final
/// point, the arrival within the tolerance of the target (see the module doc).
fn bounded(samples: &[Sample], status: Status) -> &[Sample] {
    if status == Status::Arrived {
        &samples[..samples.len().saturating_sub(1)]
    } else {
        samples
    }
}

/// The largest distance from the space of the samples it bounds (all but the arrival point of
/// a plan with `status` arrived), m: 0 when each lies within [`SLACK`] of it or there is no
/// space.
pub(crate) fn excursion(samples: &[Sample], status: Status, space: Option<&Bounds>) -> f64 {
    let Some(b) = space else {
        return 0.0;
    };
    let far = bounded(samples, status)
        .iter()
        .map(|s| distance_outside(b, &s.p))
        .fold(0.0, f64::max);
    if far > SLACK { far } else { 0.0 }
}

/// Applies the space to a finished plan (see the module doc): an arrived plan with a sample
/// outside becomes [`Status::LeftSpace`]; any other plan that left says so in its reason.
pub(crate) fn confine(plan: &mut Plan, settings: &Settings) {
    let Some(b) = settings.space.as_ref() else {
        return;
    };
    if plan.status == Status::LeftSpace {
        // Already said (a guided plan whose last leg left the space).
        return;
    }
    let Some(first) = bounded(&plan.samples, plan.status)
        .iter()
        .find(|s| distance_outside(b, &s.p) > SLACK)
    else {
        return;
    };
    let axis = (0..3)
        .max_by(|&i, &j| {
            let out = |k: usize| (b.min[k] - first.p[k]).max(first.p[k] - b.max[k]);
            out(i).total_cmp(&out(j))
        })
        .unwrap_or(0);
    let (name, bound) = if first.p[axis] > b.max[axis] {
        (["x", "y", "z"][axis], format!("max {}", b.max[axis]))
    } else {
        (["x", "y", "z"][axis], format!("min {}", b.min[axis]))
    };
    let left = format!(
        "left the space at step {} ({:.1}, {:.1}, {:.1}), beyond {name} {bound} m, and went up \
         to {:.2} m outside it",
        first.k, first.p.x, first.p.y, first.p.z, plan.metrics.space_excursion_m
    );
    if plan.status == Status::Arrived {
        plan.status = Status::LeftSpace;
        plan.reason = format!("it {left} on its way to the target ({})", plan.reason);
    } else {
        plan.reason = format!("{}; it {left}", plan.reason);
    }
}
