//! The field in a world that moves (docs/method.md, "A world that moves"): each obstacle's
//! [`Motion`], the time-aware queries, the velocity-aware repulsion, and the broad phase of
//! the obstacles that move or appear and vanish.
//!
//! The obstacle at time `t` is its shape at rest moved by `d(t)` and absent outside its
//! window, so its nearest point to `p` is the shape's nearest point to `p - d(t)` moved by
//! `d(t)` (the same signed distance, normal and normal Jacobian): nothing is rebuilt per time.
//!
//! Broad phase: the obstacles that never move and always exist stay in the static grid/BVH
//! of [`Field::new`]; the others (the *movers*) are kept in their own list, each with its zone
//! at rest (box and bounding sphere grown by `d0`). A query at `t` moves the point instead of
//! the zone (`p - d(t)` against the zone at rest): a presence test, one displacement and a
//! sphere test per mover. [`Field::with_time_window`] adds a BVH over each mover's zone swept
//! over a time interval, so that a query at a time inside it descends to the few movers whose
//! swept box holds the point; the results are those of the scan. A [`MoverCache`] keeps the
//! movers near a rollout's last step end for its next, skipping the descent (the same terms
//! in the same order).

use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

use nalgebra::Vector3;
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};
use parry3d_f64::query::PointQuery;

use super::{Clearance, Field, Source, aabb, zone_of};
use crate::bounds::Bounds;
use crate::convert::to_parry;
use crate::error::{FieldError, finite};
use crate::grid::Zone;
use crate::motion::Motion;
use crate::obstacle::Obstacle;
use crate::params::{Proximity, Repulsion};
use crate::velocity::{VelocityRepulsion, VelocityTerm};

/// The motion of every obstacle of a field without motions.
static STILL: Motion = Motion::STILL;

/// Where the movers are for one evaluation.
pub(crate) trait Poses {
    /// The displacement and velocity of obstacle `index`, or `None` if it is absent.
    fn pose(&self, index: usize) -> Option<(Vector3<f64>, Vector3<f64>)>;
    /// The time of the evaluation (s).
    fn time(&self) -> f64;
}

/// The poses at time `t` ([`Motion::present`], [`Motion::state`]).
pub(crate) struct AtTime<'a> {
    motions: &'a [Motion],
    t: f64,
}

impl<'a> AtTime<'a> {
    /// The poses of `motions` at `t`.
    pub(crate) fn new(motions: &'a [Motion], t: f64) -> Self {
        Self { motions, t }
    }
}

impl Poses for AtTime<'_> {
    #[inline]
    fn pose(&self, index: usize) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let m = &self.motions[index];
        m.present(self.t).then(|| m.state(self.t))
    }

    fn time(&self) -> f64 {
        self.t
    }
}

/// The nearest-point relation of `p` to obstacle `o` moved by `d`.
#[inline]
pub(crate) fn proximity_moved(
    o: &Obstacle,
    p: &Vector3<f64>,
    d: &Vector3<f64>,
    jacobian: bool,
) -> Proximity {
    if *d == Vector3::zeros() {
        return o.proximity_opt(p, jacobian);
    }
    let mut prox = o.proximity_opt(&(p - d), jacobian);
    prox.point += d;
    prox
}

/// One mover: its obstacle index, its zone at rest and its bounding sphere at rest.
#[derive(Debug, Clone, Copy)]
struct Mover {
    index: usize,
    zone: Zone,
    center: Vector3<f64>,
    radius: f64,
}

/// BVHs over the movers' zones (grown and tight) swept over `[t0, t1]`.
#[derive(Debug, Clone)]
struct Window {
    t0: f64,
    t1: f64,
    grown: Bvh,
    tight: Bvh,
    /// The grown swept box of each mover (the leaves of `grown`).
    grown_boxes: Vec<Aabb>,
    /// This window's number, unique in the process (a clone keeps it, as it keeps the boxes).
    id: u64,
}

/// The numbers of the windows built so far.
static WINDOWS: AtomicU64 = AtomicU64::new(0);

/// The radius of a [`MoverCache`]'s neighbourhood (m): it lists the movers whose grown
/// swept box comes within this of its centre and serves the points within half of it.
const CACHE_RADIUS: f64 = 8.0;

/// The movers a run of nearby queries may meet, kept between them
/// ([`Field::field_force_and_clearance_below_cached`]): a rollout's step ends lie a step
/// apart, and its force queries then skip the descent of the movers' BVH.
///
/// It lists, for one time window ([`Field::with_time_window`]; each window built has a
/// number of its own, which a clone of the field keeps with the same boxes), the movers whose
/// grown swept box comes within 8 m of a centre, in the order the BVH's depth-first traversal
/// reaches them (a node's box holds its children's, so its distance is at most theirs and
/// the traversal pruned by distance reaches every such leaf, in that order). A point within
/// 4 m of the centre lies in no other mover's box (the margin of 4 m is far above any
/// rounding of the distance), so the listed movers whose box holds it are the BVH's answer,
/// in its order, and the field sums the same terms in the same order, bit for bit. A point
/// farther away, or another window, rebuilds the list there; a query without a window (or
/// at a time outside it, or at a non-finite point) does not use it.
#[derive(Debug, Clone, Default)]
pub struct MoverCache {
    /// The window the list is for (`None`: empty).
    window: Option<u64>,
    center: Vector3<f64>,
    leaves: Vec<u32>,
}

impl MoverCache {
    /// The listed movers for a query at `p` (finite) in `win`, rebuilt if needed.
    fn leaves_for(&mut self, win: &Window, p: &Vector3<f64>) -> &[u32] {
        if self.window != Some(win.id) || (p - self.center).norm() > 0.5 * CACHE_RADIUS {
            let pc = to_parry(p);
            self.leaves.clear();
            self.leaves.extend(
                win.grown
                    .leaves(|node| node.aabb().distance_to_local_point(pc, true) <= CACHE_RADIUS),
            );
            self.window = Some(win.id);
            self.center = *p;
        }
        &self.leaves
    }
}

/// The obstacles that move or appear and vanish.
#[derive(Debug, Clone, Default)]
pub(crate) struct Movers {
    list: Vec<Mover>,
    window: Option<Window>,
}

/// Whether an obstacle with this motion exists at some time.
fn ever_present(m: &Motion) -> bool {
    m.appear() < m.vanish() && m.appear() < f64::INFINITY
}

impl Movers {
    /// The movers among the obstacles `candidates` (those outside the static broad phase)
    /// under `motions`: every one that exists at some time.
    pub(crate) fn new(
        obstacles: &[Obstacle],
        motions: &[Motion],
        candidates: impl Iterator<Item = usize>,
    ) -> Result<Self, FieldError> {
        let mut list = Vec::new();
        for index in candidates {
            let o = &obstacles[index];
            if !ever_present(&motions[index]) {
                continue;
            }
            let (center, radius) = o.bounding_sphere();
            list.push(Mover {
                index,
                zone: zone_of(o)?,
                center,
                radius,
            });
        }
        Ok(Self { list, window: None })
    }

    /// The window BVH, if `t` is within its interval.
    fn window_at(&self, t: f64) -> Option<&Window> {
        self.window.as_ref().filter(|w| w.t0 <= t && t <= w.t1)
    }

    /// Calls `f` for every mover present at its pose whose zone holds `p` and that is within
    /// its `d0` of `p` (or holds it).
    pub(crate) fn for_each_active(
        &self,
        obstacles: &[Obstacle],
        p: &Vector3<f64>,
        poses: &impl Poses,
        jacobian: bool,
        f: &mut impl FnMut(Source, &Repulsion, &Proximity, &Vector3<f64>),
        cache: Option<&mut MoverCache>,
    ) {
        let mut visit = |m: &Mover| {
            let Some((d, w)) = poses.pose(m.index) else {
                return;
            };
            let q = p - d;
            if !m.zone.holds(&q) {
                return;
            }
            let o = &obstacles[m.index];
            let mut prox = o.proximity_opt(&q, jacobian);
            if prox.inside || prox.signed_distance <= o.repulsion().safety_distance {
                prox.point += d;
                f(Source::Obstacle(m.index), o.repulsion(), &prox, &w);
            }
        };
        if let Some(win) = self.window_at(poses.time()) {
            let pp = to_parry(p);
            match cache {
                Some(cache) if p.iter().all(|x| x.is_finite()) => {
                    for &leaf in cache.leaves_for(win, p) {
                        if win.grown_boxes[leaf as usize].contains_local_point(pp) {
                            visit(&self.list[leaf as usize]);
                        }
                    }
                }
                _ => {
                    for leaf in win
                        .grown
                        .leaves(|node| node.aabb().contains_local_point(pp))
                    {
                        visit(&self.list[leaf as usize]);
                    }
                }
            }
        } else {
            self.list.iter().for_each(visit);
        }
    }

    /// The nearest of `best` and the movers at their poses (inside several, the deepest).
    pub(crate) fn nearest(
        &self,
        obstacles: &[Obstacle],
        p: &Vector3<f64>,
        poses: &impl Poses,
        best: Option<Clearance>,
    ) -> Option<Clearance> {
        let best = Cell::new(best);
        let visit = |m: &Mover| {
            let Some((d, _)) = poses.pose(m.index) else {
                return;
            };
            let q = p - d;
            // The bounding sphere's signed distance is a lower bound of the obstacle's
            // (outside and inside: the sphere holds the solid).
            let lower = (q - m.center).norm() - m.radius;
            if best.get().is_some_and(|b| lower >= b.distance) {
                return;
            }
            let prox = obstacles[m.index].proximity_opt(&q, false);
            if best.get().is_none_or(|b| prox.signed_distance < b.distance) {
                best.set(Some(Clearance {
                    distance: prox.signed_distance,
                    source: Source::Obstacle(m.index),
                    point: prox.point + d,
                }));
            }
        };
        if let Some(win) = self.window_at(poses.time()) {
            let pp = to_parry(p);
            // Best-first over the swept boxes (the distance to a swept box is a lower bound
            // at every time of the window) for a mover nearer than `best`.
            let limit = best.get().map_or(f64::INFINITY, |b| b.distance.max(0.0));
            let found = win.tight.find_best(
                limit,
                |node, _| node.aabb().distance_to_local_point(pp, true),
                |leaf, bound| self.moved_distance(obstacles, leaf as usize, p, poses, bound),
            );
            if let Some((leaf, (distance, point))) = found
                && best.get().is_none_or(|b| distance < b.distance)
            {
                best.set(Some(Clearance {
                    distance,
                    source: Source::Obstacle(self.list[leaf as usize].index),
                    point,
                }));
            }
            // Inside (or touching) something: the best-first search stops at the first solid
            // holding the point; look at every mover whose swept box holds it for the deepest.
            if best.get().is_some_and(|b| b.distance <= 0.0) {
                for leaf in win
                    .tight
                    .leaves(|node| node.aabb().contains_local_point(pp))
                {
                    visit(&self.list[leaf as usize]);
                }
            }
        } else {
            self.list.iter().for_each(visit);
        }
        best.get()
    }

    /// The signed distance from `p` to mover `slot` at its pose and its nearest point (a
    /// leaf's cost in a best-first search), if
    /// it is present and its bounding sphere does not rule out a distance below `bound`.
    fn moved_distance(
        &self,
        obstacles: &[Obstacle],
        slot: usize,
        p: &Vector3<f64>,
        poses: &impl Poses,
        bound: f64,
    ) -> Option<(f64, Vector3<f64>)> {
        let m = &self.list[slot];
        let (d, _) = poses.pose(m.index)?;
        let q = p - d;
        if (q - m.center).norm() - m.radius >= bound {
            return None;
        }
        let prox = obstacles[m.index].proximity_opt(&q, false);
        Some((prox.signed_distance, prox.point + d))
    }

    /// The obstacle indices of the movers, increasing.
    pub(crate) fn list_indices(&self) -> impl Iterator<Item = usize> + '_ {
        self.list.iter().map(|m| m.index)
    }

    /// Whether some mover is present at its pose.
    pub(crate) fn any_present(&self, poses: &impl Poses) -> bool {
        self.list.iter().any(|m| poses.pose(m.index).is_some())
    }

    /// Whether there is no mover.
    pub(crate) fn is_empty(&self) -> bool {
        self.list.is_empty()
    }
}

impl Field {
    /// The same field with a motion per obstacle (in the order given to [`Field::new`]):
    /// each obstacle at time `t` is its shape moved by `motion.displacement(t)`, absent
    /// outside its window. The obstacles that never move and always exist stay in the static
    /// broad phase; the others are kept in a list of their own (module doc of `moving`).
    /// The queries without a time mean `t = 0`.
    ///
    /// # Errors
    /// [`FieldError::InvalidMotion`] when the number of motions is not the number of
    /// obstacles; [`FieldError`] when the broad phase cannot be built.
    pub fn with_motions(mut self, motions: Vec<Motion>) -> Result<Self, FieldError> {
        if motions.len() != self.obstacles.len() {
            return Err(FieldError::InvalidMotion {
                what: "motions",
                reason: format!(
                    "one motion per obstacle is needed: {} motions for {} obstacles",
                    motions.len(),
                    self.obstacles.len()
                ),
            });
        }
        let statics: Vec<usize> = (0..motions.len())
            .filter(|&i| motions[i].is_static())
            .collect();
        if statics.len() == self.obstacles.len() {
            if self.slots.is_some() {
                self.rebuild_static(None)?;
            }
        } else if self.slots.as_deref() != Some(&statics[..]) {
            // The static broad phase is rebuilt only when its obstacles change: a field that
            // gets new motions for its movers keeps it (the known world of every replan).
            self.rebuild_static(Some(statics))?;
        }
        self.movers = Movers::new(
            &self.obstacles,
            &motions,
            (0..motions.len()).filter(|&i| !motions[i].is_static()),
        )?;
        self.motions = motions;
        Ok(self)
    }

    /// The same field attracting to `target` (obstacles, motions, ground, broad phase,
    /// repulsion law and velocity-aware term unchanged; nothing is rebuilt).
    ///
    /// # Errors
    /// A non-finite target.
    pub fn with_target(mut self, target: Vector3<f64>) -> Result<Self, FieldError> {
        crate::error::finite_vec("target", &target)?;
        self.target = target;
        Ok(self)
    }

    /// The motion of obstacle `i` ([`Motion::still`] for a field without motions).
    ///
    /// # Panics
    /// When `i` is not an obstacle index.
    pub fn motion(&self, i: usize) -> &Motion {
        assert!(i < self.obstacles.len(), "no obstacle {i}");
        self.motions.get(i).unwrap_or(&STILL)
    }

    /// Whether some obstacle moves, appears or vanishes.
    pub fn has_motion(&self) -> bool {
        !self.movers.is_empty()
    }

    /// The indices of the obstacles that move, appear or vanish (increasing).
    pub fn moving_obstacles(&self) -> Vec<usize> {
        self.movers.list_indices().collect()
    }

    /// The same field with a broad phase for the moving obstacles over the times
    /// `[t0, t1]`: a BVH over each one's zone swept over the interval, so a query at a time
    /// within it tests only the movers whose swept box holds the point (the results are
    /// those of the scan; a query outside the interval scans). Building it takes
    /// `O(K log K)` for `K` movers (and each keyframe passed in the interval).
    ///
    /// # Errors
    /// A non-finite time, `t1 < t0`, or a swept box beyond finite coordinates.
    pub fn with_time_window(mut self, t0: f64, t1: f64) -> Result<Self, FieldError> {
        finite("window start", t0)?;
        finite("window end", t1)?;
        if t1 < t0 {
            return Err(FieldError::InvalidMotion {
                what: "time window",
                reason: format!("the end ({t1} s) is before the start ({t0} s)"),
            });
        }
        let mut grown = Vec::with_capacity(self.movers.list.len());
        let mut tight = Vec::with_capacity(self.movers.list.len());
        for m in &self.movers.list {
            let (lo, hi) = self.motions[m.index].displacement_bounds(t0, t1);
            let sweep = |b: Bounds| -> Result<Aabb, FieldError> {
                let swept = Bounds {
                    min: b.min + lo,
                    max: b.max + hi,
                };
                crate::error::finite_vec("swept box", &swept.min)?;
                crate::error::finite_vec("swept box", &swept.max)?;
                Ok(aabb(&swept))
            };
            grown.push(sweep(m.zone.bounds)?);
            tight.push(sweep(self.obstacles[m.index].bounds())?);
        }
        self.movers.window = Some(Window {
            t0,
            t1,
            grown: Bvh::from_leaves(BvhBuildStrategy::Binned, &grown),
            tight: Bvh::from_leaves(BvhBuildStrategy::Binned, &tight),
            grown_boxes: grown,
            id: WINDOWS.fetch_add(1, Ordering::Relaxed),
        });
        Ok(self)
    }

    /// The same field with the velocity-aware repulsion (`None`: the paper's position-only
    /// repulsion, the default). It makes [`Field::acceleration_at`] depend on the UAV's
    /// velocity beyond the damping; [`Field::field_and_jacobian_at`] stays the
    /// position-only field and [`Field::velocity_term_at`] gives the term and its
    /// derivatives.
    ///
    /// # Errors
    /// An invalid gain (see [`VelocityRepulsion::new`]).
    pub fn with_velocity_repulsion(
        mut self,
        velocity: Option<VelocityRepulsion>,
    ) -> Result<Self, FieldError> {
        if let Some(v) = &velocity {
            v.validate()?;
        }
        self.velocity = velocity;
        Ok(self)
    }

    /// The velocity-aware repulsion, if the field has one.
    pub fn velocity_repulsion(&self) -> Option<VelocityRepulsion> {
        self.velocity
    }

    /// `f(p, t) = (F_y + sum_i F_c,i) / m` (m/s^2) at time `t`, without damping and without
    /// the velocity-aware repulsion.
    pub fn field_acceleration_at(&self, p: &Vector3<f64>, t: f64) -> Vector3<f64> {
        self.field_force_at(p, t) / self.params.mass
    }

    /// `r(p, v, t) = (F_y + sum_i (F_c,i + F_v,i) - mu v) / m` (m/s^2) at time `t`, each
    /// obstacle at its pose then; `F_v` is the velocity-aware repulsion (zero unless the
    /// field has one).
    pub fn acceleration_at(&self, p: &Vector3<f64>, v: &Vector3<f64>, t: f64) -> Vector3<f64> {
        match self.velocity {
            None => (self.field_force_at(p, t) - v * self.params.damping) / self.params.mass,
            Some(vr) => {
                let (mut f, _) = super::attraction(self.params.attraction_gain, &self.target, p);
                let poses = AtTime::new(&self.motions, t);
                self.for_each_active_with(p, &poses, false, |_, rep, prox, w| {
                    f += super::repulsion_term(self.law, &self.target, p, rep, prox, false).0;
                    f += vr.force(rep, prox, v, w);
                });
                (f - v * self.params.damping) / self.params.mass
            }
        }
    }

    /// The velocity-aware repulsion `sum_i F_v,i / m` at `(p, v, t)` and its derivatives in
    /// `p` and `v` (zero without one): `acceleration_at = field_acceleration_at + this -
    /// (mu/m) v`.
    pub fn velocity_term_at(&self, p: &Vector3<f64>, v: &Vector3<f64>, t: f64) -> VelocityTerm {
        let Some(vr) = self.velocity else {
            return VelocityTerm::zero();
        };
        let mut term = VelocityTerm::zero();
        let poses = AtTime::new(&self.motions, t);
        self.for_each_active_with(p, &poses, true, |_, rep, prox, w| {
            let (f, dp, dv) = vr.term(rep, prox, v, w);
            term.acceleration += f;
            term.d_position += dp;
            term.d_velocity += dv;
        });
        let m = self.params.mass;
        VelocityTerm {
            acceleration: term.acceleration / m,
            d_position: term.d_position / m,
            d_velocity: term.d_velocity / m,
        }
    }
}
