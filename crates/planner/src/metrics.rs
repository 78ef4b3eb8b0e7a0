//! The summary figures of a sampled plan (docs/formats.md section 3.1).

use crate::Settings;
use crate::model::Model;
use crate::result::{Cost, Metrics, Sample, Status};

/// Computes every figure of [`Metrics`] from the samples.
///
/// `cost.distance = alpha/2 sum_k |p(k+1) - p(k)|^2` and `cost.accel = beta/2 sum_k |a(k)|^2`
/// over the applied steps (every sample but the last); the clearance is taken at every sample
/// but the start, and but the last when the plan arrived (see [`Metrics::min_clearance_m`]): a
/// plan that collided reports the depth of its last point.
pub(crate) fn compute(
    samples: &[Sample],
    model: &Model<'_>,
    settings: &Settings,
    status: Status,
) -> Metrics {
    let mut path = 0.0;
    let mut dist2 = 0.0;
    let mut acc2 = 0.0;
    for w in samples.windows(2) {
        let dp = w[1].p - w[0].p;
        path += dp.norm();
        dist2 += dp.norm_squared();
        acc2 += w[0].a.norm_squared();
    }
    let counted = if status == Status::Arrived {
        samples.len().saturating_sub(1)
    } else {
        samples.len()
    };
    let min_clearance = samples
        .iter()
        .take(counted)
        .skip(1)
        .map(|s| model.clearance(s.p, model.world_time(s.t)))
        .fold(f64::INFINITY, f64::min);
    let max_of = |f: &dyn Fn(&Sample) -> f64| samples.iter().map(f).fold(0.0, f64::max);
    let last = samples.last();
    Metrics {
        steps: samples.len().saturating_sub(1),
        flight_time_s: last.map_or(0.0, |s| s.t),
        path_length_m: path,
        final_distance_m: last.map_or(f64::INFINITY, |s| (s.p - model.target()).norm()),
        min_clearance_m: min_clearance,
        max_speed_mps: max_of(&|s| s.v.norm()),
        max_accel_mps2: max_of(&|s| s.a.norm()),
        max_control_mps2: max_of(&|s| s.u.norm()),
        cost: Cost {
            distance: 0.5 * settings.alpha * dist2,
            accel: 0.5 * settings.beta * acc2,
        },
    }
}
