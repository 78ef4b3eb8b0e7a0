//! The field of docs/method.md section 1 over a set of obstacles and a ground, with a broad phase.

use nalgebra::{Matrix3, Vector3};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};
use parry3d_f64::query::PointQuery;

use crate::bounds::Bounds;
use crate::convert::to_parry;
use crate::error::{FieldError, finite, finite_vec};
use crate::goal::{RepulsionLaw, repulsion_potential, repulsion_term};
use crate::grid::{Grid, Zone};
use crate::ground::Ground;
use crate::obstacle::Obstacle;
use crate::params::{FieldParams, Proximity, Repulsion};

mod segment;

/// How a field evaluation finds the obstacles within their `d0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BroadPhase {
    /// A uniform grid of buckets over each obstacle's bounding box grown by its `d0`: an
    /// evaluation looks up one cell and tests the few boxes listed there. The default.
    ///
    /// At most `8 M + 64` cells and `32 M + 4096` bucket entries for `M` obstacles, for any
    /// finite input: the grid spans the core of the obstacles (far-away ones fall into its
    /// border cells), and boxes too large for it are kept in an overflow list that every
    /// evaluation scans.
    #[default]
    Grid,
    /// parry's `Bvh` over the grown boxes: an evaluation descends to the boxes holding the
    /// point.
    Bvh,
    /// Every obstacle's grown box is tested in turn (the baseline of the benches).
    LinearScan,
}

/// What a distance or a force comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Source {
    /// The obstacle at this index of the list given to [`Field::new`].
    Obstacle(usize),
    /// The ground.
    Ground,
}

/// The signed distance to the nearest obstacle or the ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clearance {
    /// Signed distance (m), negative inside.
    pub distance: f64,
    /// The obstacle or ground it is measured to.
    pub source: Source,
    /// The nearest point of that obstacle or ground.
    pub point: Vector3<f64>,
}

/// The minimum clearance along a segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentClearance {
    /// The clearance at `position`, the smallest found.
    pub clearance: Clearance,
    /// Where along the segment (`a + t (b - a)`).
    pub t: f64,
    /// The point of the segment where it was found.
    pub position: Vector3<f64>,
    /// A proven lower bound of the clearance along the whole segment (from the clearance
    /// being 1-Lipschitz); within the requested tolerance of `clearance.distance` unless the
    /// evaluation budget ran out.
    pub lower_bound: f64,
}

/// One obstacle's (or the ground's) part of a [`Breakdown`].
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    /// Which obstacle, or the ground.
    pub source: Source,
    /// The obstacle's name, if it has one.
    pub name: Option<String>,
    /// The nearest point, signed distance, inside flag and force direction.
    pub proximity: Proximity,
    /// The repulsive force `F_c` (N); zero beyond `d0`.
    pub force: Vector3<f64>,
}

/// Every term of the field at one state (what `apfplan probe` prints).
#[derive(Debug, Clone, PartialEq)]
pub struct Breakdown {
    /// The position it was evaluated at.
    pub position: Vector3<f64>,
    /// The attraction `F_y` (N).
    pub attraction: Vector3<f64>,
    /// One term per obstacle, in the order given to [`Field::new`], then the ground's.
    pub terms: Vec<Term>,
    /// The damping `F_z = -mu v` (N).
    pub damping: Vector3<f64>,
    /// `F_y + sum F_c + F_z` (N).
    pub total_force: Vector3<f64>,
    /// `r(p, v) = total_force / m` (m/s^2).
    pub acceleration: Vector3<f64>,
}

/// The artificial potential field: attraction to the target, one repulsion per obstacle and
/// for the ground, damping (docs/method.md section 1).
#[derive(Debug, Clone)]
pub struct Field {
    params: FieldParams,
    target: Vector3<f64>,
    obstacles: Vec<Obstacle>,
    ground: Option<Ground>,
    /// Each obstacle's box and bounding sphere grown by its `d0`.
    zones: Vec<Zone>,
    grown_bvh: Bvh,
    grid: Grid,
    tight_bvh: Bvh,
    broad_phase: BroadPhase,
    law: RepulsionLaw,
}

fn aabb(b: &Bounds) -> Aabb {
    Aabb::new(to_parry(&b.min), to_parry(&b.max))
}

fn attraction(k_a: f64, target: &Vector3<f64>, p: &Vector3<f64>) -> (Vector3<f64>, Matrix3<f64>) {
    let e = target - p;
    let r = e.norm();
    if r > 0.0 && k_a > 0.0 {
        let u = e / r;
        (
            u * k_a,
            (Matrix3::identity() - u * u.transpose()) * (-k_a / r),
        )
    } else {
        (Vector3::zeros(), Matrix3::zeros())
    }
}

impl Field {
    /// A field over `obstacles` and an optional `ground`, attracting to `target`.
    ///
    /// # Errors
    /// [`FieldError`] for invalid `params`, a non-finite target, an invalid repulsion of any
    /// obstacle or of the ground, or an obstacle whose box grown by its `d0` overflows.
    ///
    /// Building the broad phase takes `O(M log M)` time and `O(M)` memory for `M` obstacles
    /// whatever their sizes and positions (see [`BroadPhase::Grid`]).
    pub fn new(
        params: FieldParams,
        target: Vector3<f64>,
        obstacles: Vec<Obstacle>,
        ground: Option<Ground>,
    ) -> Result<Self, FieldError> {
        params.validate()?;
        finite_vec("target", &target)?;
        for o in &obstacles {
            o.repulsion().validate()?;
        }
        if let Some(g) = &ground {
            g.repulsion().validate()?;
        }
        let zones: Vec<Zone> = obstacles
            .iter()
            .map(|o| {
                let d0 = o.repulsion().safety_distance;
                let (center, radius) = o.bounding_sphere();
                let zone = Zone {
                    bounds: o.bounds().inflated(d0),
                    center,
                    radius: radius + d0,
                };
                finite_vec("obstacle bounds grown by d0", &zone.bounds.min)?;
                finite_vec("obstacle bounds grown by d0", &zone.bounds.max)?;
                finite("obstacle bounding radius grown by d0", zone.radius)?;
                Ok(zone)
            })
            .collect::<Result<_, FieldError>>()?;
        let grown_aabbs: Vec<Aabb> = zones.iter().map(|z| aabb(&z.bounds)).collect();
        let tight_aabbs: Vec<Aabb> = obstacles.iter().map(|o| aabb(&o.bounds())).collect();
        Ok(Self {
            params,
            target,
            grown_bvh: Bvh::from_leaves(BvhBuildStrategy::Binned, &grown_aabbs),
            grid: Grid::new(&zones),
            tight_bvh: Bvh::from_leaves(BvhBuildStrategy::Binned, &tight_aabbs),
            zones,
            obstacles,
            ground,
            broad_phase: BroadPhase::Grid,
            law: RepulsionLaw::Paper,
        })
    }

    /// The same field with another broad phase (the results are identical; only speed
    /// differs).
    #[must_use]
    pub fn with_broad_phase(mut self, broad_phase: BroadPhase) -> Self {
        self.broad_phase = broad_phase;
        self
    }

    /// The same field under another repulsion law (the paper's by default).
    ///
    /// # Errors
    /// [`FieldError`] for an invalid goal-aware power (see [`RepulsionLaw::goal_aware`]).
    pub fn with_repulsion_law(mut self, law: RepulsionLaw) -> Result<Self, FieldError> {
        law.validate()?;
        self.law = law;
        Ok(self)
    }

    /// The repulsion law.
    pub fn repulsion_law(&self) -> RepulsionLaw {
        self.law
    }

    /// The field parameters.
    pub fn params(&self) -> &FieldParams {
        &self.params
    }

    /// The target `p_t`.
    pub fn target(&self) -> Vector3<f64> {
        self.target
    }

    /// The obstacles, in the order given.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The ground, if any.
    pub fn ground(&self) -> Option<&Ground> {
        self.ground.as_ref()
    }

    /// The mass `m` (kg).
    pub fn mass(&self) -> f64 {
        self.params.mass
    }

    /// The damping `mu` (N s/m).
    pub fn damping(&self) -> f64 {
        self.params.damping
    }

    /// The plain sum `sum_i eps_i l_i` over the obstacles and the ground: a loose bound of
    /// `|sum F_c|` (every term at its maximal magnitude at once). The appendix theorem's `C1`
    /// (docs/method.md section 7) is the tight bound `planner::theorem::repulsion_bound`, at most
    /// this sum.
    pub fn repulsion_sum(&self) -> f64 {
        self.obstacles
            .iter()
            .map(|o| o.repulsion().max_force())
            .sum::<f64>()
            + self
                .ground
                .as_ref()
                .map_or(0.0, |g| g.repulsion().max_force())
    }

    /// `C2 = k_a`: the bound (and the value away from the target) of `|F_y|`.
    pub fn attraction_bound(&self) -> f64 {
        self.params.attraction_gain
    }

    /// The ground's height at `(x, y)` (`None` without a ground or beyond a terrain grid).
    pub fn ground_height(&self, x: f64, y: f64) -> Option<f64> {
        self.ground.as_ref().and_then(|g| g.height_at(x, y))
    }

    /// Calls `f` for every obstacle (and the ground) within its `d0` of `p`, or containing it.
    fn for_each_active(
        &self,
        p: &Vector3<f64>,
        jacobian: bool,
        mut f: impl FnMut(Source, &Repulsion, &Proximity),
    ) {
        let mut visit = |i: usize| {
            let o = &self.obstacles[i];
            let prox = o.proximity_opt(p, jacobian);
            if prox.inside || prox.signed_distance <= o.repulsion().safety_distance {
                f(Source::Obstacle(i), o.repulsion(), &prox);
            }
        };
        match self.broad_phase {
            BroadPhase::Grid => self.grid.for_each_containing(p, visit),
            BroadPhase::Bvh => {
                let pp = to_parry(p);
                for leaf in self
                    .grown_bvh
                    .leaves(|node| node.aabb().contains_local_point(pp))
                {
                    if self.zones[leaf as usize].holds(p) {
                        visit(leaf as usize);
                    }
                }
            }
            BroadPhase::LinearScan => {
                for (i, z) in self.zones.iter().enumerate() {
                    if z.holds(p) {
                        visit(i);
                    }
                }
            }
        }
        if let Some(g) = &self.ground
            && let Some(prox) = g.proximity_within(p, g.repulsion().safety_distance)
        {
            f(Source::Ground, g.repulsion(), &prox);
        }
    }

    /// `F_y + sum_i F_c,i` (N): the field force without damping.
    pub fn field_force(&self, p: &Vector3<f64>) -> Vector3<f64> {
        let (mut f, _) = attraction(self.params.attraction_gain, &self.target, p);
        self.for_each_active(p, false, |_, rep, prox| {
            f += repulsion_term(self.law, &self.target, p, rep, prox, false).0;
        });
        f
    }

    /// `f(p) = (F_y + sum_i F_c,i) / m` (m/s^2): the field acceleration without damping.
    pub fn field_acceleration(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.field_force(p) / self.params.mass
    }

    /// `f(p)` and its Jacobian `df/dp` (1/s^2).
    ///
    /// Attraction: `-k_a (I - e e'/|e|^2)/|e| / m` with `e = p_t - p` (0 at the target).
    /// Repulsion: `g(d) (dn/dp - l n n') / m` with `g = eps l exp(-l d)` (see
    /// [`Repulsion::force_jacobian`]), analytic for every shape from the feature the nearest
    /// point lies on. Where the field is not differentiable (the jump at `d0`, a nearest
    /// point switching between features or parts, the target) this is the one-sided
    /// derivative of the feature found.
    pub fn field_and_jacobian(&self, p: &Vector3<f64>) -> (Vector3<f64>, Matrix3<f64>) {
        let (mut f, mut jac) = attraction(self.params.attraction_gain, &self.target, p);
        self.for_each_active(p, true, |_, rep, prox| {
            let (fi, ji) = repulsion_term(self.law, &self.target, p, rep, prox, true);
            f += fi;
            jac += ji;
        });
        (f / self.params.mass, jac / self.params.mass)
    }

    /// The Jacobian `df/dp` alone (see [`Field::field_and_jacobian`]).
    pub fn field_jacobian(&self, p: &Vector3<f64>) -> Matrix3<f64> {
        self.field_and_jacobian(p).1
    }

    /// `r(p, v) = (F_y + sum_i F_c,i - mu v) / m` (m/s^2), docs/method.md section 1.
    pub fn acceleration(&self, p: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
        (self.field_force(p) - v * self.params.damping) / self.params.mass
    }

    /// The potential `k_a |p_t - p| + sum_i U_i(p)` (J), with `U_i` of [`Repulsion::potential`]:
    /// `field_force = -grad potential` wherever the field is smooth.
    pub fn potential(&self, p: &Vector3<f64>) -> f64 {
        let mut u = self.params.attraction_gain * (self.target - p).norm();
        self.for_each_active(p, false, |_, rep, prox| {
            u += repulsion_potential(self.law, &self.target, p, rep, prox);
        });
        u
    }

    /// Every term of the field at `(p, v)`: attraction, each obstacle's nearest point,
    /// signed distance, inside flag and force (all obstacles, also those beyond `d0`), the
    /// ground's, damping, total.
    ///
    /// # Errors
    /// [`FieldError::NonFinite`] for a non-finite `p` or `v`.
    pub fn breakdown(&self, p: &Vector3<f64>, v: &Vector3<f64>) -> Result<Breakdown, FieldError> {
        finite_vec("position", p)?;
        finite_vec("velocity", v)?;
        let (attraction, _) = attraction(self.params.attraction_gain, &self.target, p);
        let mut terms = Vec::with_capacity(self.obstacles.len() + 1);
        let mut total = attraction;
        for (i, o) in self.obstacles.iter().enumerate() {
            let prox = o.proximity(p);
            let force = repulsion_term(self.law, &self.target, p, o.repulsion(), &prox, false).0;
            total += force;
            terms.push(Term {
                source: Source::Obstacle(i),
                name: o.name().map(str::to_owned),
                proximity: prox,
                force,
            });
        }
        if let Some(g) = &self.ground {
            let prox = g.proximity(p);
            let force = repulsion_term(self.law, &self.target, p, g.repulsion(), &prox, false).0;
            total += force;
            terms.push(Term {
                source: Source::Ground,
                name: None,
                proximity: prox,
                force,
            });
        }
        let damping = -v * self.params.damping;
        total += damping;
        Ok(Breakdown {
            position: *p,
            attraction,
            terms,
            damping,
            total_force: total,
            acceleration: total / self.params.mass,
        })
    }

    /// The signed distance from `p` to the nearest obstacle or the ground (negative inside;
    /// inside several, the deepest), or `None` when the field has neither obstacles nor ground.
    pub fn clearance(&self, p: &Vector3<f64>) -> Option<Clearance> {
        let mut best: Option<Clearance> = self.ground.as_ref().map(|g| {
            let prox = g.proximity(p);
            Clearance {
                distance: prox.signed_distance,
                source: Source::Ground,
                point: prox.point,
            }
        });
        let pp = to_parry(p);
        // Best-first over the tight boxes for the nearest obstacle nearer than the ground.
        let limit = best.map_or(f64::INFINITY, |b| b.distance.max(0.0));
        let nearest = self.tight_bvh.find_best(
            limit,
            |node, _| node.aabb().distance_to_local_point(pp, true),
            |i, _| {
                let prox = self.obstacles[i as usize].proximity(p);
                Some((prox.signed_distance, prox))
            },
        );
        if let Some((i, (d, prox))) = nearest
            && best.is_none_or(|b| d < b.distance)
        {
            best = Some(Clearance {
                distance: d,
                source: Source::Obstacle(i as usize),
                point: prox.point,
            });
        }
        // Inside (or touching) something: the best-first search stops at the first solid
        // holding the point; look at every obstacle whose box holds it for the deepest.
        if best.is_some_and(|b| b.distance <= 0.0) {
            for i in self
                .tight_bvh
                .leaves(|node| node.aabb().contains_local_point(pp))
            {
                let prox = self.obstacles[i as usize].proximity(p);
                if best.is_none_or(|b| prox.signed_distance < b.distance) {
                    best = Some(Clearance {
                        distance: prox.signed_distance,
                        source: Source::Obstacle(i as usize),
                        point: prox.point,
                    });
                }
            }
        }
        best
    }
}
