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
use crate::motion::Motion;
use crate::obstacle::Obstacle;
use crate::params::{FieldParams, Proximity, Repulsion};
use crate::velocity::VelocityRepulsion;

mod moving;
mod near;
mod segment;
mod segment_moving;
mod sensing;

pub use moving::MoverCache;
use moving::Movers;
pub use near::ClearanceBound;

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
    /// The velocity-aware repulsion's part (N): zero unless the field has one
    /// ([`Field::with_velocity_repulsion`]) and the UAV approaches the obstacle within its
    /// `d0`.
    pub velocity_force: Vector3<f64>,
}

/// Every term of the field at one state (what `apfplan probe` prints).
#[derive(Debug, Clone, PartialEq)]
pub struct Breakdown {
    /// The position it was evaluated at.
    pub position: Vector3<f64>,
    /// The time it was evaluated at (s; 0 for the time-free queries).
    pub time: f64,
    /// The attraction `F_y` (N).
    pub attraction: Vector3<f64>,
    /// One term per obstacle, in the order given to [`Field::new`], then the ground's.
    pub terms: Vec<Term>,
    /// The damping `F_z = -mu v` (N).
    pub damping: Vector3<f64>,
    /// `F_y + sum (F_c + F_v) + F_z` (N).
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
    /// The box and bounding sphere grown by its `d0` of each obstacle in the static broad
    /// phase (every obstacle without motions; the static ones with motions).
    zones: Vec<Zone>,
    /// The obstacle index of each entry of the static broad phase (`None`: the identity,
    /// every obstacle is static).
    slots: Option<Vec<usize>>,
    grown_bvh: Bvh,
    grid: Grid,
    tight_bvh: Bvh,
    broad_phase: BroadPhase,
    law: RepulsionLaw,
    /// One motion per obstacle, or none (every obstacle still).
    motions: Vec<Motion>,
    /// The obstacles that move or appear and vanish, outside the static broad phase.
    movers: Movers,
    /// The velocity-aware repulsion, if any.
    velocity: Option<VelocityRepulsion>,
    /// The smallest `d0` of any obstacle (m; infinite without obstacles).
    least_safety_distance: f64,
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
            .map(zone_of)
            .collect::<Result<_, FieldError>>()?;
        let grown_aabbs: Vec<Aabb> = zones.iter().map(|z| aabb(&z.bounds)).collect();
        let tight_aabbs: Vec<Aabb> = obstacles.iter().map(|o| aabb(&o.bounds())).collect();
        let least_safety_distance = obstacles
            .iter()
            .map(|o| o.repulsion().safety_distance)
            .fold(f64::INFINITY, f64::min);
        Ok(Self {
            params,
            target,
            grown_bvh: Bvh::from_leaves(BvhBuildStrategy::Binned, &grown_aabbs),
            grid: Grid::new(&zones),
            tight_bvh: Bvh::from_leaves(BvhBuildStrategy::Binned, &tight_aabbs),
            zones,
            slots: None,
            obstacles,
            ground,
            broad_phase: BroadPhase::Grid,
            law: RepulsionLaw::Paper,
            motions: Vec::new(),
            movers: Movers::default(),
            velocity: None,
            least_safety_distance,
        })
    }

    /// Rebuilds the static broad phase over the obstacles at `slots` (every obstacle when
    /// `None`).
    fn rebuild_static(&mut self, slots: Option<Vec<usize>>) -> Result<(), FieldError> {
        let chosen: Vec<&Obstacle> = match &slots {
            Some(s) => s.iter().map(|&i| &self.obstacles[i]).collect(),
            None => self.obstacles.iter().collect(),
        };
        let zones: Vec<Zone> = chosen
            .iter()
            .map(|o| zone_of(o))
            .collect::<Result<_, FieldError>>()?;
        let grown_aabbs: Vec<Aabb> = zones.iter().map(|z| aabb(&z.bounds)).collect();
        let tight_aabbs: Vec<Aabb> = chosen.iter().map(|o| aabb(&o.bounds())).collect();
        self.grown_bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &grown_aabbs);
        self.grid = Grid::new(&zones);
        self.tight_bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &tight_aabbs);
        self.zones = zones;
        self.slots = slots;
        Ok(())
    }

    /// The obstacle index of entry `slot` of the static broad phase.
    #[inline]
    fn slot(&self, slot: usize) -> usize {
        self.slots.as_ref().map_or(slot, |s| s[slot])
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

    /// Calls `f` for every obstacle (and the ground) within its `d0` of `p`, or containing it,
    /// the movers at their poses `poses` gives (see [`moving::Poses`]), with each one's
    /// velocity (zero for the static ones and the ground).
    fn for_each_active_with(
        &self,
        p: &Vector3<f64>,
        poses: &impl moving::Poses,
        jacobian: bool,
        f: impl FnMut(Source, &Repulsion, &Proximity, &Vector3<f64>),
    ) {
        let ground = self
            .ground
            .as_ref()
            .and_then(|g| g.proximity_within(p, g.repulsion().safety_distance));
        self.for_each_active_given(p, poses, jacobian, ground, None, f);
    }

    /// [`Field::for_each_active_with`] with the ground's nearest point within its `d0` (or
    /// holding `p`) given: `ground` is what `proximity_within(p, d0)` returns; the movers
    /// through `cache` if given (the same terms in the same order, see [`MoverCache`]).
    fn for_each_active_given(
        &self,
        p: &Vector3<f64>,
        poses: &impl moving::Poses,
        jacobian: bool,
        ground: Option<Proximity>,
        cache: Option<&mut MoverCache>,
        mut f: impl FnMut(Source, &Repulsion, &Proximity, &Vector3<f64>),
    ) {
        let still = Vector3::zeros();
        let mut visit = |slot: usize| {
            let i = self.slot(slot);
            let o = &self.obstacles[i];
            let prox = o.proximity_opt(p, jacobian);
            if prox.inside || prox.signed_distance <= o.repulsion().safety_distance {
                f(Source::Obstacle(i), o.repulsion(), &prox, &still);
            }
        };
        match self.broad_phase {
            BroadPhase::Grid => self.grid.for_each_containing(p, &mut visit),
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
        self.movers
            .for_each_active(&self.obstacles, p, poses, jacobian, &mut f, cache);
        if let (Some(g), Some(prox)) = (&self.ground, ground) {
            f(Source::Ground, g.repulsion(), &prox, &still);
        }
    }

    /// [`Field::for_each_active_with`] at the obstacles' poses at time `t`.
    fn for_each_active(
        &self,
        p: &Vector3<f64>,
        t: f64,
        jacobian: bool,
        mut f: impl FnMut(Source, &Repulsion, &Proximity),
    ) {
        let poses = moving::AtTime::new(&self.motions, t);
        self.for_each_active_with(p, &poses, jacobian, |s, r, prox, _| f(s, r, prox));
    }

    /// `F_y + sum_i F_c,i` (N): the field force without damping (at `t = 0` for a field with
    /// motions).
    pub fn field_force(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.field_force_at(p, 0.0)
    }

    /// `F_y + sum_i F_c,i` (N) at time `t`, each obstacle at its pose then.
    pub fn field_force_at(&self, p: &Vector3<f64>, t: f64) -> Vector3<f64> {
        let (mut f, _) = attraction(self.params.attraction_gain, &self.target, p);
        self.for_each_active(p, t, false, |_, rep, prox| {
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
        self.field_and_jacobian_at(p, 0.0)
    }

    /// [`Field::field_and_jacobian`] at time `t`, each obstacle at its pose then (the
    /// Jacobian in `p` at fixed `t`; the velocity-aware repulsion is not part of it: see
    /// [`Field::velocity_term_at`]).
    pub fn field_and_jacobian_at(&self, p: &Vector3<f64>, t: f64) -> (Vector3<f64>, Matrix3<f64>) {
        self.field_and_jacobian_given(p, t, None)
    }

    /// [`Field::field_and_jacobian_at`], the movers through `cache` if given (the same terms
    /// in the same order, see [`MoverCache`]).
    pub(crate) fn field_and_jacobian_given(
        &self,
        p: &Vector3<f64>,
        t: f64,
        cache: Option<&mut MoverCache>,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        let (mut f, mut jac) = attraction(self.params.attraction_gain, &self.target, p);
        let poses = moving::AtTime::new(&self.motions, t);
        let ground = self
            .ground
            .as_ref()
            .and_then(|g| g.proximity_within(p, g.repulsion().safety_distance));
        self.for_each_active_given(p, &poses, true, ground, cache, |_, rep, prox, _| {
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

    /// `r(p, v) = (F_y + sum_i F_c,i - mu v) / m` (m/s^2), docs/method.md section 1 (at
    /// `t = 0` for a field with motions; with the velocity-aware repulsion if the field has
    /// one).
    pub fn acceleration(&self, p: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
        self.acceleration_at(p, v, 0.0)
    }

    /// The potential `k_a |p_t - p| + sum_i U_i(p)` (J), with `U_i` of [`Repulsion::potential`]:
    /// `field_force = -grad potential` wherever the field is smooth.
    pub fn potential(&self, p: &Vector3<f64>) -> f64 {
        self.potential_at(p, 0.0)
    }

    /// [`Field::potential`] at time `t`: `field_force_at = -grad potential_at` in `p`.
    pub fn potential_at(&self, p: &Vector3<f64>, t: f64) -> f64 {
        let mut u = self.params.attraction_gain * (self.target - p).norm();
        self.for_each_active(p, t, false, |_, rep, prox| {
            u += repulsion_potential(self.law, &self.target, p, rep, prox);
        });
        u
    }

    /// Every term of the field at `(p, v)`: attraction, each obstacle's nearest point,
    /// signed distance, inside flag and force (all obstacles, also those beyond `d0`), the
    /// ground's, damping, total (at `t = 0` for a field with motions).
    ///
    /// # Errors
    /// [`FieldError::NonFinite`] for a non-finite `p` or `v`.
    pub fn breakdown(&self, p: &Vector3<f64>, v: &Vector3<f64>) -> Result<Breakdown, FieldError> {
        self.breakdown_at(p, v, 0.0)
    }

    /// [`Field::breakdown`] at time `t`: one term per obstacle present at `t` (at its pose
    /// then), in the order given to [`Field::new`], then the ground's; each term's
    /// `velocity_force` is the velocity-aware repulsion's part.
    ///
    /// # Errors
    /// [`FieldError::NonFinite`] for a non-finite `p`, `v` or `t`.
    pub fn breakdown_at(
        &self,
        p: &Vector3<f64>,
        v: &Vector3<f64>,
        t: f64,
    ) -> Result<Breakdown, FieldError> {
        finite_vec("position", p)?;
        finite_vec("velocity", v)?;
        finite("time", t)?;
        let (attraction, _) = attraction(self.params.attraction_gain, &self.target, p);
        let mut terms = Vec::with_capacity(self.obstacles.len() + 1);
        let mut total = attraction;
        let mut term = |source: Source, name: Option<&str>, rep: &Repulsion, prox: Proximity, w| {
            let force = repulsion_term(self.law, &self.target, p, rep, &prox, false).0;
            let velocity_force = self
                .velocity
                .map_or_else(Vector3::zeros, |vr| vr.force(rep, &prox, v, &w));
            total += force + velocity_force;
            terms.push(Term {
                source,
                name: name.map(str::to_owned),
                proximity: prox,
                force,
                velocity_force,
            });
        };
        for (i, o) in self.obstacles.iter().enumerate() {
            let motion = self.motion(i);
            if !motion.present(t) {
                continue;
            }
            let (d, w) = motion.state(t);
            let prox = moving::proximity_moved(o, p, &d, true);
            term(Source::Obstacle(i), o.name(), o.repulsion(), prox, w);
        }
        if let Some(g) = &self.ground {
            term(
                Source::Ground,
                None,
                g.repulsion(),
                g.proximity(p),
                Vector3::zeros(),
            );
        }
        let damping = -v * self.params.damping;
        total += damping;
        Ok(Breakdown {
            position: *p,
            time: t,
            attraction,
            terms,
            damping,
            total_force: total,
            acceleration: total / self.params.mass,
        })
    }

    /// The signed distance from `p` to the nearest obstacle or the ground (negative inside;
    /// inside several, the deepest), or `None` when the field has neither obstacles nor ground
    /// (at `t = 0` for a field with motions).
    pub fn clearance(&self, p: &Vector3<f64>) -> Option<Clearance> {
        self.clearance_at(p, 0.0)
    }

    /// [`Field::clearance`] at time `t`, each obstacle at its pose then (an absent one does
    /// not count). `None` when there is no ground and no obstacle present at `t`.
    pub fn clearance_at(&self, p: &Vector3<f64>, t: f64) -> Option<Clearance> {
        self.clearance_with(p, &moving::AtTime::new(&self.motions, t))
    }

    /// [`Field::field_force_at`] and [`Field::clearance_at`] at one point and time, bit for
    /// bit the values of the two calls, the ground's nearest point searched once (on a
    /// terrain the larger part of each: a rollout asks both at every step's end).
    ///
    /// The field takes the ground's term when the nearest point lies within its `d0` (or
    /// holds `p`); the search within `d0` finds the same point as the unbounded one then (a
    /// tighter bound only prunes blocks farther than the nearest), so one search serves both.
    pub fn field_force_and_clearance_at(
        &self,
        p: &Vector3<f64>,
        t: f64,
    ) -> (Vector3<f64>, Option<Clearance>) {
        let poses = moving::AtTime::new(&self.motions, t);
        let nearest = self.ground.as_ref().map(|g| g.proximity(p));
        let active = self.ground.as_ref().zip(nearest).and_then(|(g, prox)| {
            (prox.signed_distance <= g.repulsion().safety_distance).then_some(prox)
        });
        let (mut f, _) = attraction(self.params.attraction_gain, &self.target, p);
        self.for_each_active_given(p, &poses, false, active, None, |_, rep, prox, _| {
            f += repulsion_term(self.law, &self.target, p, rep, prox, false).0;
        });
        (f, self.clearance_given(p, &poses, nearest))
    }

    /// [`Field::clearance_at`] with the movers at the poses `poses` gives.
    fn clearance_with(&self, p: &Vector3<f64>, poses: &impl moving::Poses) -> Option<Clearance> {
        let ground = self.ground.as_ref().map(|g| g.proximity(p));
        self.clearance_given(p, poses, ground)
    }

    /// [`Field::clearance_with`] with the ground's nearest point `ground` given (what
    /// `Ground::proximity(p)` returns; `None` without a ground).
    fn clearance_given(
        &self,
        p: &Vector3<f64>,
        poses: &impl moving::Poses,
        ground: Option<Proximity>,
    ) -> Option<Clearance> {
        let mut best: Option<Clearance> = ground.map(|prox| Clearance {
            distance: prox.signed_distance,
            source: Source::Ground,
            point: prox.point,
        });
        let pp = to_parry(p);
        // Best-first over the tight boxes for the nearest obstacle nearer than the ground.
        let limit = best.map_or(f64::INFINITY, |b| b.distance.max(0.0));
        let nearest = self.tight_bvh.find_best(
            limit,
            |node, _| node.aabb().distance_to_local_point(pp, true),
            |i, _| {
                let prox = self.obstacles[self.slot(i as usize)].proximity(p);
                Some((prox.signed_distance, prox))
            },
        );
        if let Some((i, (d, prox))) = nearest
            && best.is_none_or(|b| d < b.distance)
        {
            best = Some(Clearance {
                distance: d,
                source: Source::Obstacle(self.slot(i as usize)),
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
                let index = self.slot(i as usize);
                let prox = self.obstacles[index].proximity(p);
                if best.is_none_or(|b| prox.signed_distance < b.distance) {
                    best = Some(Clearance {
                        distance: prox.signed_distance,
                        source: Source::Obstacle(index),
                        point: prox.point,
                    });
                }
            }
        }
        self.movers.nearest(&self.obstacles, p, poses, best)
    }
}

/// An obstacle's box and bounding sphere grown by its `d0`, checked finite.
fn zone_of(o: &Obstacle) -> Result<Zone, FieldError> {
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
}
