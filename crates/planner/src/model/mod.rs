//! The particle model over the field: the one place where the planner calls `apf-field`.
//!
//! Every query takes the world time `t` it is made at: step `k` of a plan is at
//! `start_time + k dt` ([`Model::time`]), and a field with motions is evaluated with its
//! obstacles at their poses then (docs/method.md, "A world that moves"). For a field without
//! motions the time changes nothing, bit for bit.

use apf_field::{Field, MoverCache, Source};
use nalgebra::{Matrix3, Vector3};

use crate::{PlanError, Settings};

mod step_check;

pub(crate) use step_check::StepCheck;

/// One explicit step of eq. 5-6 with constant acceleration `a` over `h`:
/// `p + h v + h^2/2 a`, `v + h a`.
pub(crate) fn step(
    p: Vector3<f64>,
    v: Vector3<f64>,
    a: Vector3<f64>,
    h: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    (p + h * v + 0.5 * h * h * a, v + h * a)
}

/// The attraction and the total repulsion at a point, N.
pub(crate) struct ForceParts {
    pub attraction: Vector3<f64>,
    pub repulsion: Vector3<f64>,
}

/// The field seen as the particle's dynamics, with the planner's settings.
pub(crate) struct Model<'a> {
    field: &'a Field,
    mass: f64,
    damping: f64,
    attraction_gain: f64,
    target: Vector3<f64>,
    tolerance: f64,
    /// The world time of step 0, s.
    start_time: f64,
    /// The step, s.
    dt: f64,
    /// The largest speed of any obstacle, m/s (0 without motions).
    mover_speed: f64,
    /// The times at which an obstacle appears or vanishes, sorted; with `jumps`, whether some
    /// obstacle's path jumps (a loop that is not closed), so that no step is covered by the
    /// Lipschitz shortcut.
    edges: Vec<f64>,
    jumps: bool,
}

impl<'a> Model<'a> {
    /// Validates the settings and wraps the field.
    pub fn new(field: &'a Field, settings: &Settings) -> Result<Self, PlanError> {
        settings.validate()?;
        let params = field.params();
        let movers = field.moving_obstacles();
        let mut edges: Vec<f64> = movers
            .iter()
            .flat_map(|&i| [field.motion(i).appear(), field.motion(i).vanish()])
            .filter(|t| t.is_finite())
            .collect();
        edges.sort_by(f64::total_cmp);
        Ok(Model {
            field,
            mass: params.mass,
            damping: params.damping,
            attraction_gain: params.attraction_gain,
            target: field.target(),
            tolerance: settings.arrive_tolerance,
            start_time: settings.start_time,
            dt: settings.dt,
            mover_speed: movers
                .iter()
                .map(|&i| field.motion(i).max_speed())
                .fold(0.0, f64::max),
            edges,
            jumps: movers.iter().any(|&i| !field.motion(i).is_continuous()),
        })
    }

    /// The world time of step `k`, `start_time + k dt` (s).
    pub fn time(&self, k: usize) -> f64 {
        self.world_time(k as f64 * self.dt)
    }

    /// The world time of a sample's time `t` (relative to the start), `start_time + t` (s).
    pub fn world_time(&self, t: f64) -> f64 {
        self.start_time + t
    }

    /// The world time at the fractional step `s`, `start_time + s dt` (s).
    pub fn time_at(&self, s: f64) -> f64 {
        self.world_time(s * self.dt)
    }

    /// The largest distance any obstacle moves over `[t0, t1]`, m, if none appears, vanishes
    /// or jumps then (0 without motions); `None` otherwise.
    fn motion_lipschitz(&self, t0: f64, t1: f64) -> Option<f64> {
        if self.mover_speed == 0.0 && self.edges.is_empty() && !self.jumps {
            return Some(0.0);
        }
        let first_after = self.edges.partition_point(|&e| e < t0);
        let edge_inside = self.edges.get(first_after).is_some_and(|&e| e <= t1);
        (!self.jumps && !edge_inside).then(|| (t1 - t0).abs() * self.mover_speed)
    }

    /// A start must be finite and not inside an obstacle (touching, as on the ground, is fine)
    /// at the start time.
    pub fn check_start(&self, start: Vector3<f64>) -> Result<(), PlanError> {
        if start.iter().any(|c| !c.is_finite()) {
            return Err(PlanError::InvalidStart("the start is not finite".into()));
        }
        if let Some(c) = self.field.clearance_at(&start, self.start_time)
            && c.distance < 0.0
        {
            return Err(PlanError::InvalidStart(format!(
                "the start lies {:.3} m inside {}",
                -c.distance,
                self.describe(c.source)
            )));
        }
        Ok(())
    }

    /// A person's name for an obstacle or the ground.
    pub fn describe(&self, source: Source) -> String {
        match source {
            Source::Ground => "the ground".into(),
            Source::Obstacle(i) => match self.field.obstacles().get(i).and_then(|o| o.name()) {
                Some(name) => format!("obstacle {i} ({name})"),
                None => format!("obstacle {i}"),
            },
        }
    }

    /// The field.
    pub fn field(&self) -> &'a Field {
        self.field
    }

    /// `m`, kg.
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// `mu`, N s/m.
    pub fn damping(&self) -> f64 {
        self.damping
    }

    /// `k_a`, N.
    pub fn attraction_gain(&self) -> f64 {
        self.attraction_gain
    }

    /// The sum of every obstacle's and the ground's largest repulsion `eps l`, N: at least the
    /// magnitude of the total repulsion anywhere.
    pub fn largest_repulsion(&self) -> f64 {
        let obstacles: f64 = self
            .field
            .obstacles()
            .iter()
            .map(|o| o.repulsion().max_force())
            .sum();
        obstacles
            + self
                .field
                .ground()
                .map_or(0.0, |g| g.repulsion().max_force())
    }

    /// The target `p_t`.
    pub fn target(&self) -> Vector3<f64> {
        self.target
    }

    /// The free-flight cruise speed `k_a / mu` (m/s), or 5 m/s without damping.
    pub fn cruise_speed(&self) -> f64 {
        if self.damping > 0.0 && self.attraction_gain > 0.0 {
            self.attraction_gain / self.damping
        } else {
            5.0
        }
    }

    /// The field force `total` at `p` (`F_y + sum F_c`, N) split into the attraction and
    /// the total repulsion.
    pub fn split_force(&self, p: Vector3<f64>, total: Vector3<f64>) -> ForceParts {
        let e = self.target - p;
        let r = e.norm();
        let attraction = if r > 0.0 {
            e * (self.attraction_gain / r)
        } else {
            Vector3::zeros()
        };
        ForceParts {
            attraction,
            repulsion: total - attraction,
        }
    }

    /// `f(p, t) = (F_y + sum F_c)/m`, the field's acceleration without damping (and without
    /// the velocity-aware repulsion).
    pub fn field_accel(&self, p: Vector3<f64>, t: f64) -> Vector3<f64> {
        self.field.field_acceleration_at(&p, t)
    }

    /// `f(p, t)` and its Jacobian `df/dp`, the movers found through `cache` if given (kept
    /// between the points of one trajectory; the same numbers, bit for bit).
    pub fn field_accel_and_jacobian(
        &self,
        p: Vector3<f64>,
        t: f64,
        cache: Option<&mut MoverCache>,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        match cache {
            Some(cache) => self.field.field_and_jacobian_at_cached(&p, t, cache),
            None => self.field.field_and_jacobian_at(&p, t),
        }
    }

    /// The velocity-aware repulsion's acceleration and derivatives at `(p, v, t)`, if the
    /// field has the term.
    pub fn velocity_term(
        &self,
        p: Vector3<f64>,
        v: Vector3<f64>,
        t: f64,
    ) -> Option<apf_field::VelocityTerm> {
        self.field
            .velocity_repulsion()
            .map(|_| self.field.velocity_term_at(&p, &v, t))
    }

    /// `r(p, v, t) = f(p, t) + F_v/m - (mu/m) v` (`F_v` the velocity-aware repulsion, if
    /// any).
    pub fn acceleration(&self, p: Vector3<f64>, v: Vector3<f64>, t: f64) -> Vector3<f64> {
        match self.field.velocity_repulsion() {
            None => self.field_accel(p, t) - (self.damping / self.mass) * v,
            Some(_) => self.field.acceleration_at(&p, &v, t),
        }
    }

    /// The signed clearance at `p` at time `t`, m (infinite with neither obstacles nor
    /// ground).
    pub fn clearance(&self, p: Vector3<f64>, t: f64) -> f64 {
        self.field
            .clearance_at(&p, t)
            .map_or(f64::INFINITY, |c| c.distance)
    }

    /// If the step from `(p, v)` under constant `a` for `dt` passes within the arrival
    /// tolerance of the target, the fraction `tau` in `(0, 1]` of the step at the closest
    /// approach on the arc `p + t v + t^2/2 a`.
    pub fn arrival_on_step(
        &self,
        p: Vector3<f64>,
        v: Vector3<f64>,
        a: Vector3<f64>,
        dt: f64,
    ) -> Option<f64> {
        // Coarse scan, then golden-section refinement around the best sample.
        const SCAN: usize = 32;
        let reach = v.norm() * dt + 0.5 * a.norm() * dt * dt + self.tolerance;
        if (p - self.target).norm() > reach {
            return None;
        }
        let dist = |tau: f64| (step(p, v, a, tau * dt).0 - self.target).norm();
        let mut best = (1.0, dist(1.0));
        for i in 1..SCAN {
            let tau = i as f64 / SCAN as f64;
            let d = dist(tau);
            if d < best.1 {
                best = (tau, d);
            }
        }
        let (mut lo, mut hi) = (
            (best.0 - 1.0 / SCAN as f64).max(0.0),
            (best.0 + 1.0 / SCAN as f64).min(1.0),
        );
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..40 {
            let m1 = hi - g * (hi - lo);
            let m2 = lo + g * (hi - lo);
            if dist(m1) < dist(m2) {
                hi = m2;
            } else {
                lo = m1;
            }
        }
        let tau = 0.5 * (lo + hi);
        let tau = if dist(tau) <= best.1 { tau } else { best.0 };
        (tau > 0.0 && dist(tau) <= self.tolerance).then_some(tau)
    }

    /// Whether the straight segment `a -> b`, flown linearly over the times `[t0, t1]`, keeps
    /// a clearance of at least `margin`.
    pub fn segment_clear(
        &self,
        a: Vector3<f64>,
        b: Vector3<f64>,
        margin: f64,
        t0: f64,
        t1: f64,
    ) -> bool {
        self.field
            .segment_is_clear_moving(&a, &b, t0, t1, margin, 0.5)
            .unwrap_or(false)
    }

    /// [`Model::collision_on_segment`] for a whole step from `a` at the plan's time `t` (s
    /// from the start) to `b` a step later.
    pub fn collision_on_step(&self, a: Vector3<f64>, b: Vector3<f64>, t: f64) -> Option<String> {
        self.collision_on_segment(a, b, self.world_time(t), self.world_time(t + self.dt))
    }

    /// If `p` at time `t` is nearer than `margin` (m) to an obstacle or the ground, a
    /// sentence naming it.
    pub fn within_margin(&self, p: Vector3<f64>, t: f64, margin: f64) -> Option<String> {
        let c = self.field.clearance_at(&p, t)?;
        (c.distance < margin).then(|| {
            format!(
                "came within {:.2} m of {} (margin {margin} m) at ({:.1}, {:.1}, {:.1}) at t = \
                 {t:.2} s",
                c.distance,
                self.describe(c.source),
                p.x,
                p.y,
                p.z
            )
        })
    }

    /// If the straight segment `a -> b`, flown linearly over the times `[t0, t1]`, enters an
    /// obstacle (at its pose then) or the ground (clearance below `-COLLISION_TOLERANCE`
    /// somewhere), a sentence naming it.
    pub fn collision_on_segment(
        &self,
        a: Vector3<f64>,
        b: Vector3<f64>,
        t0: f64,
        t1: f64,
    ) -> Option<String> {
        let clear = self
            .field
            .segment_is_clear_moving(&a, &b, t0, t1, -COLLISION_TOLERANCE, COLLISION_TOLERANCE)
            .unwrap_or(false);
        if clear {
            return None;
        }
        let found = self
            .field
            .segment_clearance_moving(&a, &b, t0, t1, COLLISION_TOLERANCE, 64)
            .ok()
            .flatten();
        let at = |s: f64| {
            if self.field.has_motion() {
                format!(" at t = {:.2} s", t0 + (t1 - t0) * s)
            } else {
                String::new()
            }
        };
        Some(match found {
            Some(c) => format!(
                "entered {} ({:.2} m deep) at ({:.1}, {:.1}, {:.1}){}",
                self.describe(c.clearance.source),
                -c.clearance.distance,
                c.position.x,
                c.position.y,
                c.position.z,
                at(c.t)
            ),
            None => format!(
                "left the valid region between ({:.1}, {:.1}, {:.1}) and ({:.1}, {:.1}, {:.1})",
                a.x, a.y, a.z, b.x, b.y, b.z
            ),
        })
    }
}

/// Depth below which a segment counts as entering an obstacle, m: touching (a start on the
/// ground) is not a collision.
pub(crate) const COLLISION_TOLERANCE: f64 = 1e-6;
