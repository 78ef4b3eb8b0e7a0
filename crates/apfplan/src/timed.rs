//! The scenario's world in time for the offline commands (`plan`, `track`, `check`,
//! `export`; docs/method.md section 13.8, "Offline planning against known motions").
//!
//! Obstacle `i` at time `t` is its shape at rest moved by `motion.displacement(t)` and exists
//! while `motion.present(t)` (the [`Motion`] of [`ObstacleSpec::motion`]): the one function
//! `fly`'s simulation and clearance checks use too. A plan's step `k` is at `t = k dt` (the
//! plan starts at `t = 0`); the motions are known exactly offline, so a plan is made in the
//! field at the poses of its own times, with no sensor (`[sensor]` is `fly`'s).
//!
//! * [`planning_field`]: the scenario's field with its motions (the scenario's field itself,
//!   bit for bit, when nothing moves);
//! * [`mover_clearance`]: a plan's closest approach to the moving obstacles at their poses at
//!   the plan's times, on the segments between its samples (apf-field's moving-segment
//!   clearance, a certified lower bound with the point that attains the minimum);
//! * [`swept_field`]: a static field holding every obstacle wherever it is at some time of an
//!   interval: each mover replaced by the box its shape sweeps, for the bounds that must hold
//!   at every time (the appendix theorem's `C1`, a mission flown without a clock).
//!
//! [`Motion`]: apf_field::Motion
//! [`ObstacleSpec::motion`]: crate::scenario::ObstacleSpec::motion

use std::borrow::Cow;

use apf_field::{Bounds, Field, FieldError, Obstacle, Source};
use nalgebra::{UnitQuaternion, Vector3};

use crate::scenario::Scenario;

/// The tolerance (m) of the moving-segment clearance of a plan.
const CLEARANCE_TOLERANCE: f64 = 1e-3;

/// The most clearance evaluations per segment piece of a plan.
const CLEARANCE_EVALUATIONS: usize = 256;

/// The smallest half extent (m) of a clipped swept box kept in a [`swept_field`]: a thinner one
/// only touches the clipping box, so it lies farther than the clipping margin from what the
/// box was grown around.
const THIN: f64 = 1e-6;

/// The scenario's field with the obstacles' motions ([`Field::with_motions`]); the scenario's
/// own field, borrowed, when no obstacle moves, appears or vanishes (the offline commands then
/// plan and check exactly as without motions).
///
/// # Errors
/// [`FieldError`] when the moving field cannot be built.
pub fn planning_field(sc: &Scenario) -> Result<Cow<'_, Field>, FieldError> {
    if movers(sc).is_empty() {
        return Ok(Cow::Borrowed(sc.field()));
    }
    let motions = sc.obstacles.iter().map(|o| o.motion.clone()).collect();
    Ok(Cow::Owned(sc.field().clone().with_motions(motions)?))
}

/// The indices of the scenario's obstacles that move, appear or vanish (increasing): those
/// whose motion is not [`apf_field::Motion::is_static`], which [`Field::moving_obstacles`] of the
/// [`planning_field`] counts.
pub fn movers(sc: &Scenario) -> Vec<usize> {
    (0..sc.obstacles.len())
        .filter(|&i| !sc.obstacles[i].motion.is_static())
        .collect()
}

/// A plan's closest approach to the moving obstacles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MoverClearance {
    /// The smallest clearance found (m, signed: negative inside), attained at `t` and
    /// `position`.
    pub distance: f64,
    /// A proven lower bound of the clearance to every moving obstacle over the whole flight,
    /// m.
    pub lower_bound: f64,
    /// The scenario index of the obstacle of `distance`.
    pub obstacle: usize,
    /// The plan's time of `distance`, s.
    pub t: f64,
    /// The plan's position then, m.
    pub position: Vector3<f64>,
}

/// The closest approach of the plan through `samples` (`(t, p)`, the plan's times and
/// positions in order) to every moving obstacle of `sc` at its pose at the plan's time: on
/// each segment `p(k) -> p(k+1)` flown linearly over `[t(k), t(k+1)]` against the movers
/// alone ([`Field::segment_clearance_moving`], within 1 mm). `None` when nothing moves or no
/// mover exists during the flight.
///
/// # Errors
/// [`FieldError`] when the field of the movers cannot be built or a sample is not finite.
pub fn mover_clearance(
    sc: &Scenario,
    samples: &[(f64, Vector3<f64>)],
) -> Result<Option<MoverClearance>, FieldError> {
    let indices = movers(sc);
    if indices.is_empty() {
        return Ok(None);
    }
    let all = sc.field();
    let obstacles: Vec<Obstacle> = indices
        .iter()
        .map(|&i| all.obstacles()[i].clone())
        .collect();
    let motions = indices
        .iter()
        .map(|&i| sc.obstacles[i].motion.clone())
        .collect();
    let field = Field::new(*all.params(), all.target(), obstacles, None)?.with_motions(motions)?;
    let mut best: Option<MoverClearance> = None;
    for w in samples.windows(2) {
        let ((t0, a), (t1, b)) = (w[0], w[1]);
        let Some(found) = field.segment_clearance_moving(
            &a,
            &b,
            t0,
            t1,
            CLEARANCE_TOLERANCE,
            CLEARANCE_EVALUATIONS,
        )?
        else {
            continue;
        };
        let Source::Obstacle(j) = found.clearance.source else {
            continue;
        };
        let lower = best.map_or(found.lower_bound, |c| c.lower_bound.min(found.lower_bound));
        if best.is_none_or(|c| found.clearance.distance < c.distance) {
            best = Some(MoverClearance {
                distance: found.clearance.distance,
                lower_bound: lower,
                obstacle: indices[j],
                t: t0 + (t1 - t0) * found.t,
                position: found.position,
            });
        } else if let Some(c) = &mut best {
            c.lower_bound = lower;
        }
    }
    Ok(best)
}

/// A static field of everything the scenario's world holds at some time of `[t0, t1]`, and
/// which scenario obstacle each of its obstacles stands for.
pub struct Swept {
    /// The field: the scenario's parameters, target, ground and repulsion law; each obstacle
    /// that never moves as it is, each mover as the cuboid of its box at rest grown by its
    /// displacement range over the times of `[t0, t1]` in which it exists, with its
    /// repulsion and name (a box holds the solid it sweeps, so every clearance to it is at
    /// most the true one at every time).
    pub field: Field,
    /// The scenario index of each of the field's obstacles.
    pub index: Vec<usize>,
    /// Whether each of the field's obstacles is a mover's swept box.
    pub swept: Vec<bool>,
}

/// The [`Swept`] field of `sc` over `[t0, t1]`. With `clip`, each swept box is cut to it and
/// left out when it misses it: within `r` of a point whose ball of radius `r` lies in `clip`
/// the clipped boxes are the whole ones, so clip to a box grown beyond what is checked by more
/// than the margin checked. A mover that never exists in `[t0, t1]` is left out.
///
/// # Errors
/// [`FieldError`] when the moving field or the static one cannot be built.
pub fn swept_field(
    sc: &Scenario,
    t0: f64,
    t1: f64,
    clip: Option<&Bounds>,
) -> Result<Swept, FieldError> {
    let all = sc.field();
    let moving = movers(sc);
    let mut obstacles = Vec::with_capacity(all.obstacles().len());
    let (mut index, mut swept) = (Vec::new(), Vec::new());
    for (i, o) in all.obstacles().iter().enumerate() {
        if moving.binary_search(&i).is_err() {
            obstacles.push(o.clone());
            index.push(i);
            swept.push(false);
            continue;
        }
        let m = &sc.obstacles[i].motion;
        let (from, to) = (t0.max(m.appear()), t1.min(m.vanish()));
        if to < from || (to <= from && !m.present(from)) {
            continue;
        }
        let (lo, hi) = m.displacement_range(from, to);
        let rest = o.bounds();
        let mut b = Bounds {
            min: rest.min + lo,
            max: rest.max + hi,
        };
        if let Some(c) = clip {
            b = Bounds {
                min: b.min.sup(&c.min),
                max: b.max.inf(&c.max),
            };
        }
        let half = (b.max - b.min) / 2.0;
        if half.iter().any(|&h| h < THIN) {
            continue;
        }
        let mut cuboid = Obstacle::cuboid((b.min + b.max) / 2.0, half, UnitQuaternion::identity())?
            .with_repulsion(*o.repulsion());
        if let Some(name) = o.name() {
            cuboid = cuboid.with_name(name);
        }
        obstacles.push(cuboid);
        index.push(i);
        swept.push(true);
    }
    let field = Field::new(
        *all.params(),
        all.target(),
        obstacles,
        all.ground().cloned(),
    )?
    .with_repulsion_law(all.repulsion_law())?
    .with_velocity_repulsion(all.velocity_repulsion())?;
    Ok(Swept {
        field,
        index,
        swept,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A mast beside the route and a ball crossing the x axis at 6 m/s from y = -60 m,
    /// from t = 2 s.
    const SCENE: &str = r#"name = "late-car"
[mission]
target = [200.0, 0.0, 20.0]
start = [0.0, 0.0, 20.0]
[space]
max = [220.0, 80.0, 60.0]
min = [-20.0, -80.0, 0.0]
[[obstacle]]
name = "mast"
kind = "cylinder"
radius = 3.0
half_height = 20.0
center = [60.0, 14.0, 20.0]
[[obstacle]]
name = "car"
kind = "ball"
center = [100.0, -60.0, 22.0]
radius = 4.0
motion = { velocity = [0.0, 6.0, 0.0] }
appear = 2.0
"#;

    fn scene() -> Scenario {
        crate::scenario::from_source(crate::scenario::Source {
            file: "late-car.toml".into(),
            dir: ".".into(),
            text: SCENE.into(),
        })
        .expect("the scene loads")
    }

    /// The car's signed distance from `p` at `t` by its motion, independently of the fields.
    fn car_distance(sc: &Scenario, t: f64, p: &Vector3<f64>) -> Option<f64> {
        let m = &sc.obstacles[1].motion;
        m.present(t)
            .then(|| (p - Vector3::new(100.0, -60.0, 22.0) - m.displacement(t)).norm() - 4.0)
    }

    #[test]
    fn the_planning_field_moves_the_car_and_only_the_car() {
        let sc = scene();
        let f = planning_field(&sc).expect("a field");
        assert!(matches!(f, Cow::Owned(_)));
        assert_eq!(movers(&sc), vec![1]);
        // At t = 10 s the car is at y = 0: 4 m from (100, 0, 18) on its surface.
        let c = f
            .clearance_at(&Vector3::new(100.0, 0.0, 16.0), 10.0)
            .expect("a clearance");
        assert_eq!(c.source, Source::Obstacle(1));
        assert!((c.distance - 2.0).abs() < 1e-9, "{}", c.distance);
    }

    /// A straight flight at 10 m/s that meets the car (it is at x = 100 at t = 10 s, when
    /// the car is on the line) and one at 5 m/s that passes after it left: the clearance is
    /// the minimum of the independent distance sampled every millisecond, within the
    /// tolerance, and its lower bound is below it.
    #[test]
    fn the_mover_clearance_is_the_sampled_minimum_at_the_plan_times() {
        let sc = scene();
        for (speed, meets) in [(10.0, true), (5.0, false)] {
            let samples: Vec<(f64, Vector3<f64>)> = (0..=40)
                .map(|k| {
                    let t = f64::from(k);
                    (t, Vector3::new(speed * t, 0.0, 20.0))
                })
                .collect();
            let c = mover_clearance(&sc, &samples)
                .expect("a query")
                .expect("the car exists");
            let sampled = (0..=40_000)
                .filter_map(|k| {
                    let t = f64::from(k) * 1e-3;
                    car_distance(&sc, t, &Vector3::new(speed * t, 0.0, 20.0))
                })
                .fold(f64::INFINITY, f64::min);
            assert_eq!(c.obstacle, 1);
            assert!(c.lower_bound <= c.distance + 1e-12);
            assert!(
                c.lower_bound <= sampled + 1e-9,
                "{} {sampled}",
                c.lower_bound
            );
            assert!(
                (c.distance - sampled).abs() < 0.05,
                "{} {sampled}",
                c.distance
            );
            assert_eq!(c.distance < 0.0, meets, "{speed} m/s: {}", c.distance);
        }
    }

    /// Over [0, 20] s the car (from t = 2 s) sweeps x in [96, 104], y in [-64 + 12, -56 + 120],
    /// z in [18, 26]; clipped to a box, cut to it; before it appears, left out.
    #[test]
    fn the_swept_field_holds_the_car_wherever_it_is() {
        let sc = scene();
        let s = swept_field(&sc, 0.0, 20.0, None).expect("a field");
        assert_eq!(s.index, vec![0, 1]);
        assert_eq!(s.swept, vec![false, true]);
        let b = s.field.obstacles()[1].bounds();
        let close = |a: Vector3<f64>, b: Vector3<f64>| (a - b).norm() < 1e-9;
        assert!(close(b.min, Vector3::new(96.0, -52.0, 18.0)), "{b:?}");
        assert!(close(b.max, Vector3::new(104.0, 64.0, 26.0)), "{b:?}");
        for t in [2.0, 7.5, 19.9] {
            let p = Vector3::new(100.0, -60.0 + 6.0 * t, 22.0);
            assert!(s.field.clearance(&p).expect("inside").distance < 0.0);
        }
        let clip = Bounds {
            min: Vector3::new(-20.0, -80.0, 0.0),
            max: Vector3::new(220.0, 40.0, 60.0),
        };
        let c = swept_field(&sc, 0.0, 20.0, Some(&clip)).expect("a field");
        assert!((c.field.obstacles()[1].bounds().max.y - 40.0).abs() < 1e-9);
        let before = swept_field(&sc, 0.0, 1.0, None).expect("a field");
        assert_eq!(before.index, vec![0]);
    }
}
