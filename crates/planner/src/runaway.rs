//! Plans that run away: a sample that is not finite or flies faster than the field allows.
//!
//! With `mu dt <= m` the explicit step keeps `|v(k)| <= max(|v(0)|, (F + m u_m)/mu)`, `F` the
//! largest force the field can exert (`k_a` plus every obstacle's and the ground's largest
//! repulsion `eps l`, a bound of the theorem's `C1 + C2` that costs one pass over the
//! obstacles): `v(k+1) = (1 - mu dt/m) v(k) + dt (f + m u)/m` with `|f| <= F`. Without damping,
//! `|v(k)| <= |v(0)| + k dt (F/m + u_m)`. A plan whose speed exceeds [`SPEED_FACTOR`] times
//! that bound is no flight of the model but an unstable discretisation (`mu dt > 2 m`: the
//! velocity is multiplied by `|1 - mu dt/m| > 1` every step) or an overflow, and is reported
//! as [`Status::Diverged`] up to its last sane sample, never as a plan.
//!
//! # Flying out of the scene
//! The speed bound is loose for a stiff repulsion (a large `eps l`): an explicit step that
//! lands deep in such a zone throws the particle out at a speed below the bound but far beyond
//! anything the field could do in continuous time. So a plan also runs away when it flies
//! farther than [`REACH_FACTOR`] times the scene's size from the scene ([`Reach`]): the
//! smallest box around the start, the target, every obstacle and a terrain, grown by the
//! longest range of repulsion. Outside that box no repulsion acts and the attraction pulls
//! back, so a flight of the model overshoots it by no more than its stopping distance
//! `m v/mu`; the cap is [`REACH_FACTOR`] times the box's diagonal plus that distance at the
//! speed `(k_a + m u_m sqrt 3)/mu + |v(0)|`. Without damping there is no such cap. The rollouts
//! stop at the first step beyond it, so a runaway plan costs a few steps, never a flight across
//! astronomical distances (where each query of a terrain costs more).

use apf_field::Bounds;
use nalgebra::Vector3;

use crate::Settings;
use crate::metrics;
use crate::model::Model;
use crate::result::{Plan, Status};
use crate::traditional::final_sample;

/// How far above the model's speed bound a sample may fly before the plan counts as running
/// away: the bound holds exactly for `mu dt <= m`; for `m < mu dt < 2 m` the velocity
/// oscillates about it with amplitude up to `mu dt / (2 m - mu dt)` times it (9 at
/// `mu dt = 1.8 m`).
pub(crate) const SPEED_FACTOR: f64 = 10.0;

/// How many times the scene's size a plan may fly beyond the scene before it counts as running
/// away (see the module doc).
pub(crate) const REACH_FACTOR: f64 = 10.0;

/// The region no sane plan leaves: a box around the scene and the distance allowed beyond it.
#[derive(Clone, Copy)]
pub(crate) struct Reach {
    /// The scene: the start, the target, the obstacles and a terrain, grown by the longest
    /// range of repulsion.
    scene: Bounds,
    /// How far beyond `scene` a sane plan can fly, m (infinite without damping).
    beyond: f64,
}

impl Reach {
    /// The reach of plans of `model` from `start` (see the module doc).
    pub(crate) fn new(model: &Model<'_>, settings: &Settings, start: Vector3<f64>) -> Reach {
        let field = model.field();
        let point = |p: Vector3<f64>| Bounds { min: p, max: p };
        let mut scene = point(start).union(&point(model.target()));
        let mut range: f64 = 0.0;
        for o in field.obstacles() {
            scene = scene.union(&o.bounds());
            range = range.max(o.repulsion().safety_distance);
        }
        if let Some(g) = field.ground() {
            if let Some(b) = g.bounds() {
                scene = scene.union(&b);
            }
            range = range.max(g.repulsion().safety_distance);
        }
        let scene = scene.inflated(range);
        let (m, mu) = (model.mass(), model.damping());
        let beyond = if mu > 0.0 {
            let speed = (model.attraction_gain() + m * settings.u_max * 3f64.sqrt()) / mu
                + settings.start_velocity.norm();
            REACH_FACTOR * ((scene.max - scene.min).norm() + m * speed / mu)
        } else {
            f64::INFINITY
        };
        Reach { scene, beyond }
    }

    /// How far `p` lies beyond the allowed region, if it does (m).
    pub(crate) fn exceeded(&self, p: &Vector3<f64>) -> Option<f64> {
        let outside = (self.scene.min - p)
            .sup(&(p - self.scene.max))
            .sup(&Vector3::zeros());
        let d = outside.norm();
        (d > self.beyond).then_some(d)
    }

    /// A sentence saying that `p` flew `d` m from the scene.
    pub(crate) fn describe(&self, d: f64) -> String {
        format!(
            "it flies {d:.3e} m from the scene, beyond the {:.3e} m any flight of the model \
             could reach ({REACH_FACTOR} times the scene's size)",
            self.beyond
        )
    }
}

/// The speed no sane plan of `model` exceeds, m/s: [`SPEED_FACTOR`] times the bound of the
/// module doc over the whole step budget.
pub(crate) fn speed_limit(model: &Model<'_>, settings: &Settings) -> f64 {
    let m = model.mass();
    let mu = model.damping();
    let u = settings.u_max * 3f64.sqrt();
    let force = model.attraction_gain() + model.largest_repulsion();
    let v0 = settings.start_velocity.norm();
    let drift = if mu > 0.0 {
        (force + m * u) / mu
    } else {
        (force / m + u) * settings.dt * settings.max_steps as f64
    };
    SPEED_FACTOR * (v0 + drift)
}

/// The first sample of `plan` that is not finite, faster than `limit` or beyond `reach`, and
/// why.
fn first_runaway(plan: &Plan, limit: f64, reach: &Reach) -> Option<(usize, String)> {
    plan.samples.iter().enumerate().find_map(|(i, s)| {
        let finite =
            s.p.iter()
                .chain(&s.v)
                .chain(&s.a)
                .chain(&s.u)
                .all(|c| c.is_finite());
        let speed = s.v.norm();
        if !finite {
            Some((i, format!("step {} (t = {} s) is not finite", s.k, s.t)))
        } else if speed > limit {
            Some((
                i,
                format!(
                    "at step {} (t = {} s) its speed {speed:.3e} m/s exceeds {limit:.3e} m/s, \
                     {SPEED_FACTOR} times the most the field allows",
                    s.k, s.t
                ),
            ))
        } else {
            reach.exceeded(&s.p).map(|d| {
                (
                    i,
                    format!("at step {} (t = {} s) {}", s.k, s.t, reach.describe(d)),
                )
            })
        }
    })
}

/// Cuts a plan that runs away at its last sane sample, with status [`Status::Diverged`] and
/// the evidence in its reason; leaves any other plan as it is.
pub(crate) fn contain(plan: &mut Plan, model: &Model<'_>, settings: &Settings) {
    let limit = speed_limit(model, settings);
    let Some(start) = plan.samples.first().map(|s| s.p) else {
        return;
    };
    let reach = Reach::new(model, settings, start);
    let Some((bad, why)) = first_runaway(plan, limit, &reach) else {
        return;
    };
    // The start is finite and no faster than the limit (a validated start velocity is
    // finite and the limit is at least ten times its speed), so `bad >= 1`.
    let keep = bad.max(1);
    plan.samples.truncate(keep);
    if let Some(last) = plan.samples.last_mut() {
        *last = final_sample(last.k, last.t, last.p, last.v);
    }
    let (m, mu, dt) = (model.mass(), model.damping(), settings.dt);
    let unstable = if mu * dt > 2.0 * m {
        format!(
            "; the explicit step is unstable for this vehicle: mu dt = {:.3e} > 2 m = {:.3e}, \
             so the velocity grows by |1 - mu dt/m| = {:.3e} every step",
            mu * dt,
            2.0 * m,
            (1.0 - mu * dt / m).abs()
        )
    } else {
        String::new()
    };
    plan.status = Status::Diverged;
    plan.reason = format!(
        "the plan runs away: {why}{unstable}; the plan is cut at step {} (was: {})",
        keep - 1,
        plan.reason
    );
    plan.metrics = metrics::compute(&plan.samples, model, settings, Status::Diverged);
}

#[cfg(test)]
mod tests {
    use apf_field::{Field, FieldParams, Obstacle, Repulsion};
    use nalgebra::Vector3;

    use super::*;
    use crate::guide::GuideSettings;
    use crate::{guided, traditional};

    /// A ball between the start and the target, the vehicle `mass` kg.
    fn scene(mass: f64) -> Field {
        let params = FieldParams {
            mass,
            ..FieldParams::default()
        };
        let ball = Obstacle::ball(Vector3::new(100.0, 0.0, 20.0), 15.0)
            .expect("valid ball")
            .with_repulsion(Repulsion::new(30.0, 0.1, 30.0).expect("valid repulsion"));
        Field::new(params, Vector3::new(200.0, 0.0, 20.0), vec![ball], None).expect("valid field")
    }

    /// Every sample finite and no faster than the limit; every time a whole step but the last.
    fn assert_sane(plan: &Plan, limit: f64, dt: f64) {
        let (last, body) = plan.samples.split_last().expect("a sample");
        for s in &plan.samples {
            let values = s.p.iter().chain(&s.v).chain(&s.a).chain(&s.u);
            assert!(values.copied().all(f64::is_finite), "{s:?}");
            assert!(s.v.norm() <= limit, "{s:?} faster than {limit}");
        }
        for s in body {
            let whole = s.k as f64 * dt;
            assert!(
                (s.t - whole).abs() <= 1e-9 * whole,
                "{s:?} is not on a whole step"
            );
        }
        assert!(last.t <= last.k as f64 * dt);
    }

    #[test]
    fn a_vehicle_too_light_for_its_time_step_is_reported_as_diverged_not_as_a_plan() {
        // mu dt = 0.2 > 2 m = 2e-6: the velocity is multiplied by about -2e5 every step.
        let field = scene(1e-6);
        let settings = Settings::default();
        let model = Model::new(&field, &settings).expect("valid");
        let limit = speed_limit(&model, &settings);
        let start = Vector3::new(0.0, 0.0, 20.0);
        let plan = traditional::plan(&field, start, &settings).expect("valid input");
        assert_eq!(plan.status, Status::Diverged, "{}", plan.reason);
        assert!(plan.reason.contains("unstable"), "{}", plan.reason);
        assert_sane(&plan, limit, settings.dt);
        assert_eq!(plan.metrics.steps + 1, plan.samples.len());

        let guided =
            guided::plan(&field, start, &settings, &GuideSettings::default()).expect("valid input");
        assert_eq!(guided.status, Status::Diverged, "{}", guided.reason);
        assert_sane(&guided, limit, settings.dt);
    }

    #[test]
    fn a_vehicle_the_step_suits_is_not_cut() {
        let field = scene(1.0);
        let settings = Settings::default();
        let model = Model::new(&field, &settings).expect("valid");
        let limit = speed_limit(&model, &settings);
        let start = Vector3::new(0.0, 0.0, 20.0);
        let plan =
            guided::plan(&field, start, &settings, &GuideSettings::default()).expect("valid input");
        assert_eq!(plan.status, Status::Arrived, "{}", plan.reason);
        assert_sane(&plan, limit, settings.dt);
        // The field's own bound, (k_a + eps l)/mu = 20 m/s here, holds with room to spare.
        let fastest = plan.samples.iter().map(|s| s.v.norm()).fold(0.0, f64::max);
        assert!(fastest <= limit / SPEED_FACTOR, "{fastest} m/s");
    }
}
