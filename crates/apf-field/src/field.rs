//! The field of docs/method.md section 1 over a set of obstacles and a ground, with a broad phase.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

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

    /// Whether every point of the segment `a -> b` is proven to have a clearance of at least
    /// `margin - tolerance` (m): conservative advancement (sphere tracing) along the segment,
    /// `false` when a point below `margin` is found or when the proof does not fit the budget.
    ///
    /// From a point of clearance `c >= margin` the march advances by `c - margin + tolerance`,
    /// safe because the clearance is 1-Lipschitz: every point passed is within that step of
    /// the query point, so its clearance is at least `margin - tolerance`. The march makes at
    /// most [`Field::SEGMENT_QUERIES`] `= 4096` clearance queries: a segment that would need
    /// more (one sliding along a surface, at steps of `c - margin + tolerance`, for 4096 such
    /// steps or more) is answered `false`, "not proven clear", never `true`. So `true` is
    /// always a proof; `false` is either a point found below `margin` or a proof that did not
    /// fit (use [`Field::segment_clearance`] to tell them apart, or split the segment).
    /// Leaving a surface at an angle `theta` costs about `ln(|b - a| / tolerance) / sin(theta)`
    /// queries. Without obstacles and ground every segment is clear.
    ///
    /// The one place the clearance is not 1-Lipschitz is the vertical wall above the border
    /// of a terrain grid, below the border's height: just inside the grid a point is below
    /// the ground, just outside it is not (there is no ground beyond the grid). Keep
    /// segments over the grid.
    ///
    /// # Errors
    /// [`FieldError`] for non-finite input, ends so far apart that the length overflows, or a
    /// `tolerance` that is not `> 0`.
    pub fn segment_is_clear(
        &self,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
        margin: f64,
        tolerance: f64,
    ) -> Result<bool, FieldError> {
        march(a, b, margin, tolerance, |x| self.clearance(x))
    }

    /// The most clearance queries [`Field::segment_is_clear`] makes for one segment.
    pub const SEGMENT_QUERIES: usize = 4096;

    /// The minimum clearance along the segment `a -> b`, to within `tolerance` (m): a
    /// branch-and-bound over sub-intervals with the Lipschitz bound
    /// `min over [t0, t1] >= (c(t0) + c(t1) - |b - a| (t1 - t0)) / 2`, at most
    /// `max_evaluations` clearance evaluations (at least the two ends): the cost is bounded by
    /// the caller's budget, and `lower_bound` stays a proof when the budget runs out. `None`
    /// without obstacles and ground. The bound
    /// needs the clearance to be 1-Lipschitz: see [`Field::segment_is_clear`] for the one
    /// exception (beside a terrain grid's border).
    ///
    /// # Errors
    /// [`FieldError`] for non-finite input, ends so far apart that the length overflows, or a
    /// `tolerance` that is not `> 0`.
    pub fn segment_clearance(
        &self,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
        tolerance: f64,
        max_evaluations: usize,
    ) -> Result<Option<SegmentClearance>, FieldError> {
        finite_vec("segment start", a)?;
        finite_vec("segment end", b)?;
        crate::error::positive("tolerance", tolerance)?;
        let len = (b - a).norm();
        finite("segment length", len)?;
        let at = |t: f64| a + (b - a) * t;
        let (Some(c0), Some(c1)) = (self.clearance(a), self.clearance(b)) else {
            return Ok(None);
        };
        let mut best = if c1.distance < c0.distance {
            (c1, 1.0)
        } else {
            (c0, 0.0)
        };
        let mut heap = BinaryHeap::new();
        let bound = |d0: f64, d1: f64, dt: f64| 0.5 * (d0 + d1 - len * dt);
        heap.push(Interval {
            lb: bound(c0.distance, c1.distance, 1.0),
            t0: 0.0,
            t1: 1.0,
            d0: c0.distance,
            d1: c1.distance,
        });
        let mut evaluations = 2;
        let mut lower = best.0.distance;
        while let Some(iv) = heap.pop() {
            if iv.lb >= best.0.distance - tolerance {
                lower = lower.min(iv.lb);
                break;
            }
            if evaluations >= max_evaluations {
                lower = lower.min(iv.lb);
                break;
            }
            let tm = 0.5 * (iv.t0 + iv.t1);
            let Some(cm) = self.clearance(&at(tm)) else {
                return Ok(None);
            };
            evaluations += 1;
            if cm.distance < best.0.distance {
                best = (cm, tm);
            }
            let half = 0.5 * (iv.t1 - iv.t0);
            heap.push(Interval {
                lb: bound(iv.d0, cm.distance, half),
                t0: iv.t0,
                t1: tm,
                d0: iv.d0,
                d1: cm.distance,
            });
            heap.push(Interval {
                lb: bound(cm.distance, iv.d1, half),
                t0: tm,
                t1: iv.t1,
                d0: cm.distance,
                d1: iv.d1,
            });
        }
        if heap.is_empty() {
            lower = lower.min(best.0.distance);
        }
        Ok(Some(SegmentClearance {
            clearance: best.0,
            t: best.1,
            position: at(best.1),
            lower_bound: lower.min(best.0.distance),
        }))
    }
}

/// The march of [`Field::segment_is_clear`] over any clearance function.
fn march(
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    margin: f64,
    tolerance: f64,
    mut clearance: impl FnMut(&Vector3<f64>) -> Option<Clearance>,
) -> Result<bool, FieldError> {
    finite_vec("segment start", a)?;
    finite_vec("segment end", b)?;
    finite("margin", margin)?;
    crate::error::positive("tolerance", tolerance)?;
    let len = (b - a).norm();
    // Finite ends can still be too far apart for a finite length.
    finite("segment length", len)?;
    let mut s = 0.0;
    for _ in 0..Field::SEGMENT_QUERIES {
        let x = if len > 0.0 {
            a + (b - a) * (s / len)
        } else {
            *a
        };
        let Some(c) = clearance(&x) else {
            return Ok(true);
        };
        if c.distance < margin {
            return Ok(false);
        }
        if s >= len {
            return Ok(true);
        }
        s = (s + (c.distance - margin + tolerance)).min(len);
    }
    // Not provable within the budget.
    Ok(false)
}

/// A sub-interval of a segment in the branch-and-bound, ordered by smallest lower bound first.
#[derive(Debug, Clone, Copy)]
struct Interval {
    lb: f64,
    t0: f64,
    t1: f64,
    d0: f64,
    d1: f64,
}

impl PartialEq for Interval {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Interval {}

impl PartialOrd for Interval {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Interval {
    fn cmp(&self, other: &Self) -> Ordering {
        // BinaryHeap is a max-heap: the smallest lower bound must compare greatest.
        other
            .lb
            .total_cmp(&self.lb)
            .then(other.t0.total_cmp(&self.t0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ball_field() -> Field {
        let ball = Obstacle::ball(Vector3::new(100.0, 0.0, 0.0), 10.0).unwrap();
        Field::new(FieldParams::default(), Vector3::zeros(), vec![ball], None).unwrap()
    }

    /// Counts the clearance queries of one march.
    fn count(
        field: &Field,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
        margin: f64,
        tol: f64,
    ) -> (bool, usize) {
        let mut n = 0;
        let clear = march(a, b, margin, tol, |x| {
            n += 1;
            field.clearance(x)
        })
        .unwrap();
        (clear, n)
    }

    /// A segment sliding along the ground at a constant height `h` over 1 km: the march
    /// counts its queries. At steps of `h + tolerance` above 1000 m / 4096 = 0.244 m the
    /// proof takes about 4000 queries, within the budget; below (the old march needed 1e9
    /// queries at `h = 1e-7`, tolerance 1e-6) the answer is "not proven", never "clear".
    /// Leaving the ground, the steps grow geometrically.
    #[test]
    fn queries_per_segment_are_bounded_on_a_sliding_segment() {
        let field = Field::new(
            FieldParams::default(),
            Vector3::zeros(),
            vec![],
            Some(Ground::plane(0.0).unwrap()),
        )
        .unwrap();
        let at = |h: f64| (Vector3::new(-500.0, 3.0, h), Vector3::new(500.0, 3.0, h));
        let budget = Field::SEGMENT_QUERIES;
        let (a, b) = at(0.25);
        let (clear, n) = count(&field, &a, &b, 0.0, 1e-6);
        assert!(
            clear && n <= budget && n >= Field::SEGMENT_QUERIES / 2,
            "{clear} {n}"
        );
        for (h, tol) in [(1e-7, 1e-6), (0.2, 1e-3), (0.24, 1e-3)] {
            let (a, b) = at(h);
            let (clear, n) = count(&field, &a, &b, 0.0, tol);
            assert!(!clear && n <= budget, "h = {h}: {clear} {n}");
        }
        // From the ground up at 2 degrees, with a tolerance of 1e-6: a few hundred queries.
        let up = Vector3::new(1000.0, 0.0, 1000.0 * 2f64.to_radians().tan());
        let (clear, n) = count(&field, &Vector3::zeros(), &up, 0.0, 1e-6);
        assert!(clear && n <= 1000, "{clear} {n}");
        // Steps of at least 0.5 m always fit.
        let (a, b) = at(1e-7);
        let (clear, n) = count(&field, &a, &b, 0.0, 0.5);
        assert!(clear && n <= budget, "{n}");
        // A point below the margin: not clear, found by the first query.
        let (clear, n) = count(&field, &a, &b, 1.0, 1e-6);
        assert!(!clear && n == 1, "{n}");
        // Clear of a ball in a few queries, and never clear through it.
        let field = ball_field();
        let (clear, n) = count(
            &field,
            &Vector3::new(0.0, 50.0, 0.0),
            &Vector3::new(200.0, 50.0, 0.0),
            1.0,
            1e-6,
        );
        assert!(clear && n <= 8, "{n}");
        let (clear, n) = count(
            &field,
            &Vector3::new(0.0, 5.0, 0.0),
            &Vector3::new(200.0, 5.0, 0.0),
            0.0,
            1e-6,
        );
        assert!(!clear && n <= budget, "{n}");
    }
}
