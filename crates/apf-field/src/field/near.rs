//! The clearance known exactly only near the obstacles, from the field evaluation's own broad
//! phase: what a collision check of short steps needs, at the cost of the field force alone.
//!
//! The field force visits every obstacle within its `d0` of the point (or holding it) and
//! computes its signed distance there, the very number [`Field::clearance_at`] takes its
//! minimum of. Below half the smallest `d0` of any obstacle, the *near reach*, that minimum is
//! therefore the least distance the force visits: an obstacle nearer than the near reach lies
//! inside its zone (box and bounding sphere grown by `d0`) with a margin of half its `d0`, far
//! above any rounding of the broad phase's tests, so the grid, the BVHs and the movers' swept
//! boxes all hand it to the force.

use nalgebra::{Matrix3, Vector3};

use super::{Clearance, Field, MoverCache, Source, attraction, moving};
use crate::goal::repulsion_term;

/// The clearance at a point, known exactly up to a cap
/// ([`Field::field_force_and_clearance_below_at`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ClearanceBound {
    /// The signed distance to the nearest obstacle or the ground (m): the value of
    /// [`Field::clearance_at`]'s `distance`.
    Exact(f64),
    /// [`Field::clearance_at`]'s `distance` is at least this (m).
    AtLeast(f64),
    /// No ground and no obstacle present: [`Field::clearance_at`] is `None`.
    Empty,
}

impl ClearanceBound {
    /// The exact bound of a clearance ([`ClearanceBound::Empty`] for `None`).
    pub fn exact(clearance: Option<Clearance>) -> Self {
        clearance.map_or(Self::Empty, |c| Self::Exact(c.distance))
    }

    /// The distance if exact, else the lower bound (m); `None` for [`ClearanceBound::Empty`].
    pub fn value(self) -> Option<f64> {
        match self {
            Self::Exact(d) | Self::AtLeast(d) => Some(d),
            Self::Empty => None,
        }
    }
}

impl Field {
    /// Half the smallest `d0` of any obstacle (m; infinite without obstacles): below it the
    /// field force's broad phase finds the nearest obstacle (module doc of `near`).
    fn near_reach(&self) -> f64 {
        0.5 * self.least_safety_distance
    }

    /// [`Field::field_force_at`] bit for bit, and the clearance [`Field::clearance_at`] at the
    /// same point and time known up to `cap` (m): [`ClearanceBound::Exact`] with its distance
    /// whenever that is below `cap`, otherwise either that or [`ClearanceBound::AtLeast`] a
    /// bound `>= cap`; [`ClearanceBound::Empty`] exactly when [`Field::clearance_at`] is `None`.
    ///
    /// Up to half the smallest `d0` of any obstacle (and the ground's nearest point searched
    /// within `max(d0, cap)`), the clearance comes from the obstacles the force visits, at no
    /// search of its own (module doc of `near`): the least distance among them is the exact
    /// clearance when it is below that reach, and the reach is a lower bound otherwise. A
    /// larger (or non-finite) `cap` takes the exact search of [`Field::clearance_at`].
    pub fn field_force_and_clearance_below_at(
        &self,
        p: &Vector3<f64>,
        t: f64,
        cap: f64,
    ) -> (Vector3<f64>, ClearanceBound) {
        self.force_and_bound(p, t, cap, None)
    }

    /// [`Field::field_force_and_clearance_below_at`] bit for bit, the movers of the time
    /// window found through `cache` (kept between the queries of a rollout, see
    /// [`MoverCache`]) instead of a descent of their BVH.
    pub fn field_force_and_clearance_below_cached(
        &self,
        p: &Vector3<f64>,
        t: f64,
        cap: f64,
        cache: &mut MoverCache,
    ) -> (Vector3<f64>, ClearanceBound) {
        self.force_and_bound(p, t, cap, Some(cache))
    }

    /// [`Field::field_and_jacobian_at`] bit for bit, the movers of the time window found
    /// through `cache` (kept between the queries along a trajectory, see [`MoverCache`])
    /// instead of a descent of their BVH.
    pub fn field_and_jacobian_at_cached(
        &self,
        p: &Vector3<f64>,
        t: f64,
        cache: &mut MoverCache,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        self.field_and_jacobian_given(p, t, Some(cache))
    }

    /// [`Field::field_force_and_clearance_below_at`], the movers through `cache` if given.
    fn force_and_bound(
        &self,
        p: &Vector3<f64>,
        t: f64,
        cap: f64,
        cache: Option<&mut MoverCache>,
    ) -> (Vector3<f64>, ClearanceBound) {
        let reach = self.near_reach();
        // A NaN or infinite cap, or a point that is not finite, takes the exact search.
        if !cap.is_finite() || cap > reach || !p.iter().all(|c| c.is_finite()) {
            let (f, c) = self.field_force_and_clearance_at(p, t);
            return (f, ClearanceBound::exact(c));
        }
        let poses = moving::AtTime::new(&self.motions, t);
        let ground = self.ground.as_ref().and_then(|g| {
            g.proximity_within(p, g.repulsion().safety_distance.max(reach))
                .map(|prox| (g, prox))
        });
        let active = ground.and_then(|(g, prox)| {
            (prox.signed_distance <= g.repulsion().safety_distance).then_some(prox)
        });
        let mut least = ground.map_or(f64::INFINITY, |(_, prox)| prox.signed_distance);
        let (mut f, _) = attraction(self.params.attraction_gain, &self.target, p);
        self.for_each_active_given(p, &poses, false, active, cache, |source, rep, prox, _| {
            f += repulsion_term(self.law, &self.target, p, rep, prox, false).0;
            if matches!(source, Source::Obstacle(_)) && prox.signed_distance < least {
                least = prox.signed_distance;
            }
        });
        let bound = if least < reach {
            ClearanceBound::Exact(least)
        } else if self.ground.is_some() || !self.zones.is_empty() || self.movers.any_present(&poses)
        {
            ClearanceBound::AtLeast(reach)
        } else {
            ClearanceBound::Empty
        };
        (f, bound)
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{UnitQuaternion, Vector2};

    use super::*;
    use crate::field::BroadPhase;
    use crate::ground::Ground;
    use crate::motion::{Motion, Repeat};
    use crate::obstacle::Obstacle;
    use crate::params::{FieldParams, Repulsion};
    use crate::terrain::HeightGrid;

    /// A deterministic pseudo-random sequence in [0, 1).
    struct Lcg(u64);

    impl Lcg {
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
        }
    }

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    fn terrain() -> Ground {
        let (rows, cols) = (24, 24);
        let heights = (0..rows * cols)
            .map(|k| {
                let (x, y) = ((k % cols) as f64 * 8.0, (k / cols) as f64 * 8.0);
                12.0 * (x / 30.0).sin() * (y / 45.0).cos() + 0.05 * x
            })
            .collect();
        let grid = HeightGrid {
            rows,
            cols,
            origin: Vector2::new(0.0, 0.0),
            cell_size: 8.0,
            heights,
        };
        Ground::height_field(&grid)
            .unwrap()
            .with_repulsion(Repulsion::new(20.0, 0.1, 6.0).unwrap())
    }

    /// Static obstacles (a ball, a rotated cuboid, a cylinder) and movers (constant velocity,
    /// a looping path, a pop-up), each `d0` different, over `ground`; the movers' broad phase
    /// swept over `[0, 10]` s when `window`.
    fn field(ground: Option<Ground>, statics: bool, movers: bool, window: bool) -> Field {
        let rep = |d0: f64| Repulsion::new(15.0, 0.1, d0).unwrap();
        let rot = UnitQuaternion::from_euler_angles(0.1, 0.2, 0.6);
        let mut obstacles = Vec::new();
        let mut motions = Vec::new();
        if statics {
            obstacles.push(
                Obstacle::ball(v(60.0, 60.0, 30.0), 10.0)
                    .unwrap()
                    .with_repulsion(rep(8.0)),
            );
            obstacles.push(
                Obstacle::cuboid(v(120.0, 50.0, 25.0), v(15.0, 8.0, 25.0), rot)
                    .unwrap()
                    .with_repulsion(rep(5.0)),
            );
            obstacles.push(
                Obstacle::cylinder(v(80.0, 140.0, 20.0), 9.0, 20.0)
                    .unwrap()
                    .with_repulsion(rep(12.0)),
            );
            motions.extend([Motion::still(), Motion::still(), Motion::still()]);
        }
        if movers {
            let frames = [
                (0.0, v(0.0, 0.0, 0.0)),
                (4.0, v(40.0, 10.0, 0.0)),
                (8.0, v(0.0, 0.0, 0.0)),
            ];
            for (k, motion) in [
                Motion::constant_velocity(v(3.0, -2.0, 0.0)).unwrap(),
                Motion::keyframes(&frames, Repeat::Loop).unwrap(),
                Motion::constant_velocity(v(-2.0, 1.0, 0.5))
                    .unwrap()
                    .with_window(Some(3.0), Some(7.0))
                    .unwrap(),
            ]
            .into_iter()
            .enumerate()
            {
                let c = v(70.0 + 30.0 * k as f64, 90.0 - 20.0 * k as f64, 35.0);
                obstacles.push(
                    Obstacle::ball(c, 6.0 + k as f64)
                        .unwrap()
                        .with_repulsion(rep(7.0 + k as f64)),
                );
                motions.push(motion);
            }
        }
        let field = Field::new(
            FieldParams::default(),
            v(180.0, 180.0, 30.0),
            obstacles,
            ground,
        )
        .unwrap()
        .with_motions(motions)
        .unwrap();
        if window {
            field.with_time_window(0.0, 10.0).unwrap()
        } else {
            field
        }
    }

    /// A point near the obstacles: a random one, moved towards its nearest point at time `t`
    /// (to within a few metres of it, or inside).
    fn point(field: &Field, rng: &mut Lcg, t: f64) -> Vector3<f64> {
        let p = v(
            rng.range(-10.0, 200.0),
            rng.range(-10.0, 200.0),
            rng.range(-5.0, 70.0),
        );
        match field.clearance_at(&p, t) {
            Some(c) if rng.range(0.0, 1.0) < 0.7 && c.distance.is_finite() => {
                let s = rng.range(-0.3, 1.0) * rng.range(0.0, 1.0);
                let toward = c.distance.abs().max(1e-9);
                c.point + (p - c.point) * (s * 8.0 / toward).min(1.0)
            }
            _ => p,
        }
    }

    /// The bound answers as the exact clearance does: the exact distance below the cap (and
    /// wherever it says exact), a bound at least the cap that the clearance reaches
    /// otherwise, empty exactly when there is nothing; the force is the field force, bit for
    /// bit. Near and far from static obstacles, movers (with and without their window, a
    /// pop-up among them) and the ground (terrain, plane, none), for caps below and above the
    /// near reach, infinite and NaN.
    #[test]
    fn bounded_clearance_is_the_exact_one_below_the_cap() {
        let plane = Ground::plane(2.0)
            .unwrap()
            .with_repulsion(Repulsion::new(10.0, 0.2, 4.0).unwrap());
        let mut rng = Lcg(7);
        let (mut exact_below, mut bounded) = (0, 0);
        for ground in [Some(terrain()), Some(plane), None] {
            for (statics, movers, window) in [
                (true, true, true),
                (true, true, false),
                (false, true, true),
                (true, false, false),
                (false, false, false),
            ] {
                for phase in [BroadPhase::Grid, BroadPhase::Bvh, BroadPhase::LinearScan] {
                    let field =
                        field(ground.clone(), statics, movers, window).with_broad_phase(phase);
                    for _ in 0..300 {
                        let t = rng.range(-1.0, 11.0);
                        let p = point(&field, &mut rng, t);
                        let exact = field.clearance_at(&p, t).map(|c| c.distance);
                        for cap in [0.0, 0.3, 1.0, 2.5, 3.6, 6.0, 50.0, f64::INFINITY, f64::NAN] {
                            let (f, bound) = field.field_force_and_clearance_below_at(&p, t, cap);
                            let force = field.field_force_at(&p, t);
                            assert!(
                                f.iter()
                                    .zip(force.iter())
                                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                                "{p:?} {t} {cap}"
                            );
                            match (bound, exact) {
                                (ClearanceBound::Exact(d), Some(e)) => {
                                    assert_eq!(d.to_bits(), e.to_bits(), "{p:?} {t} {cap}");
                                    exact_below += usize::from(e < cap);
                                }
                                (ClearanceBound::AtLeast(c), Some(e)) => {
                                    assert!(
                                        c >= cap && e >= c && e >= cap,
                                        "{p:?} {t} {cap} {c} {e}"
                                    );
                                    bounded += 1;
                                }
                                (ClearanceBound::Empty, None) => {}
                                other => panic!("{other:?} at {p:?} {t} {cap}"),
                            }
                        }
                    }
                    // A point that is not finite takes the exact search, whatever the cap.
                    for p in [
                        Vector3::new(f64::NAN, 0.0, 10.0),
                        Vector3::new(f64::INFINITY, 5.0, 10.0),
                    ] {
                        let exact = ClearanceBound::exact(field.clearance_at(&p, 1.0));
                        let (_, bound) = field.field_force_and_clearance_below_at(&p, 1.0, 1.0);
                        assert_eq!(format!("{bound:?}"), format!("{exact:?}"), "{p:?}");
                    }
                }
            }
        }
        // Both answers were taken often.
        assert!(
            exact_below > 1000 && bounded > 1000,
            "{exact_below} {bounded}"
        );
    }

    /// Through a [`MoverCache`] the answers are the uncached ones bit for bit, on walks of
    /// steps of up to 3 m (the cache's own list) and jumps (a new list) among 300 overlapping
    /// movers of all sizes and speeds, at times within and beyond their window, and for a
    /// cache moved to another field.
    #[test]
    fn cached_movers_give_the_uncached_answers_bit_for_bit() {
        let mut rng = Lcg(5);
        let mut traffic = |climb: f64| {
            let (mut obstacles, mut motions) = (Vec::new(), Vec::new());
            for k in 0..300 {
                let c = v(
                    rng.range(0.0, 300.0),
                    rng.range(-100.0, 100.0),
                    rng.range(0.0, 60.0),
                );
                let r = if k % 60 == 0 {
                    40.0
                } else {
                    rng.range(1.0, 8.0)
                };
                let rep = Repulsion::new(10.0, 0.2, rng.range(4.0, 25.0)).unwrap();
                obstacles.push(Obstacle::ball(c, r).unwrap().with_repulsion(rep));
                let w = v(rng.range(-5.0, 5.0), rng.range(-5.0, 5.0), climb);
                motions.push(Motion::constant_velocity(w).unwrap());
            }
            Field::new(FieldParams::default(), v(400.0, 0.0, 30.0), obstacles, None)
                .unwrap()
                .with_motions(motions)
                .unwrap()
                .with_time_window(0.0, 10.0)
                .unwrap()
        };
        let fields = [traffic(0.0), traffic(0.5)];
        let bits = |f: &Vector3<f64>| f.map(f64::to_bits);
        let mut cache = MoverCache::default();
        let mut p = v(0.0, 0.0, 30.0);
        let mut near = 0;
        for k in 0..6000 {
            let field = &fields[(k / 1500) % 2];
            if k % 50 == 0 {
                p = v(
                    rng.range(-20.0, 320.0),
                    rng.range(-120.0, 120.0),
                    rng.range(-10.0, 70.0),
                );
            } else {
                let step = v(
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                );
                p += step * rng.range(0.0, 3.0) / step.norm().max(1e-9);
            }
            let t = rng.range(-0.5, 10.5);
            let cap = rng.range(0.0, 3.0);
            let plain = field.field_force_and_clearance_below_at(&p, t, cap);
            let cached = field.field_force_and_clearance_below_cached(&p, t, cap, &mut cache);
            assert_eq!(bits(&plain.0), bits(&cached.0), "{k} {p:?} {t}");
            assert_eq!(plain.1, cached.1, "{k} {p:?} {t}");
            near += usize::from(matches!(plain.1, ClearanceBound::Exact(_)));
            // The field and its Jacobian through the same cache, as a linearisation along a
            // trajectory asks them (the points near a mover, counted above, take its terms).
            let (f, j) = field.field_and_jacobian_at(&p, t);
            let (fc, jc) = field.field_and_jacobian_at_cached(&p, t, &mut cache);
            assert_eq!(bits(&f), bits(&fc), "{k} {p:?} {t}");
            assert_eq!(j.map(f64::to_bits), jc.map(f64::to_bits), "{k} {p:?} {t}");
        }
        assert!(near > 300, "{near}");
    }
}
