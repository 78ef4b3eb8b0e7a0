//! The particle model over the field: the one place where the planner calls `apf-field`.
//!
//! Every query takes the world time `t` it is made at: step `k` of a plan is at
//! `start_time + k dt` ([`Model::time`]), and a field with motions is evaluated with its
//! obstacles at their poses then (docs/method.md, "A world that moves"). For a field without
//! motions the time changes nothing, bit for bit.

use apf_field::{ClearanceBound, Field, MoverCache, Source};
use nalgebra::{Matrix3, Vector3};

use crate::{PlanError, Settings};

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

/// The collision check of consecutive steps `p(k) -> p(k+1)` of one rollout, at one
/// clearance query a step where it can: the clearance is 1-Lipschitz, so when the clearances
/// `c(a)`, `c(b) >= 0` of the ends satisfy `c(a) + c(b) >= |b - a|`, every point of the segment
/// lies in a ball free of obstacles and the segment is clear; `c(a)` is the previous step's
/// `c(b)`. With moving obstacles (of speed at most `w_max`, none appearing, vanishing or
/// jumping during the step) the clearance along the flight over `[t0, t1]` is Lipschitz with
/// `|b - a| + (t1 - t0) w_max` in the step's fraction, and that replaces `|b - a|`. Otherwise [`Model::collision_on_segment`] decides, so the answer is that of
/// [`Model::collision_on_segment`] wherever the clearance is 1-Lipschitz (everywhere but
/// beside the border wall of a terrain grid, where `Field::segment_is_clear`, which that
/// check uses, relies on the same bound).
///
/// The end of a step is where the rollout evaluates the field next: without the
/// velocity-aware repulsion the check takes the field force there in the same query as the
/// clearance, known up to the step's reach (`Field::field_force_and_clearance_below_cached`:
/// near the obstacles from those the force visits, no search of its own; the movers near the
/// rollout kept between its steps), and [`StepCheck::force`]
/// and [`StepCheck::acceleration`] return it, bit for bit what `Field::field_force_at` and
/// [`Model::acceleration`] give.
#[derive(Default)]
pub(crate) struct StepCheck {
    /// The end of the last step checked.
    last: Option<StepEnd>,
    /// The movers near the last ends, for the next (the field's answers bit for bit).
    movers: MoverCache,
}

/// The end of a checked step: what [`StepCheck`] keeps of it.
#[derive(Clone, Copy)]
struct StepEnd {
    /// The position.
    p: Vector3<f64>,
    /// The world time, s.
    t: f64,
    /// The clearance, exact or bounded below.
    clearance: ClearanceBound,
    /// The field force there, if found with the clearance, N.
    force: Option<Vector3<f64>>,
}

/// Whether `(a, s)` and `(b, t)` are the same point and time, bit for bit.
fn same(a: &Vector3<f64>, s: f64, b: &Vector3<f64>, t: f64) -> bool {
    s.to_bits() == t.to_bits()
        && a.iter()
            .zip(b.iter())
            .all(|(x, y)| x.to_bits() == y.to_bits())
}

impl StepCheck {
    /// The field force found by the last check, if `(p, t)` is the end of its step.
    fn cached(&self, p: &Vector3<f64>, t: f64) -> Option<Vector3<f64>> {
        self.last
            .filter(|end| same(&end.p, end.t, p, t))
            .and_then(|end| end.force)
    }

    /// The field force `F_y + sum F_c` at `p` at time `t` (`Field::field_force_at`), from the
    /// last check when `(p, t)` is the end of its step.
    pub fn force(&self, model: &Model<'_>, p: Vector3<f64>, t: f64) -> Vector3<f64> {
        self.cached(&p, t)
            .unwrap_or_else(|| model.field.field_force_at(&p, t))
    }

    /// [`Model::acceleration`]`(p, v, t)`, from the field force found by the last check when
    /// `(p, t)` is the end of its step.
    pub fn acceleration(
        &self,
        model: &Model<'_>,
        p: Vector3<f64>,
        v: Vector3<f64>,
        t: f64,
    ) -> Vector3<f64> {
        match self.cached(&p, t) {
            Some(f) => f / model.mass - (model.damping / model.mass) * v,
            None => model.acceleration(p, v, t),
        }
    }

    /// [`Model::collision_on_segment`]`(a, b, t0, t1)`.
    pub fn check(
        &mut self,
        model: &Model<'_>,
        a: Vector3<f64>,
        b: Vector3<f64>,
        t0: f64,
        t1: f64,
    ) -> Option<String> {
        if self.covered(model, a, b, t0, t1) {
            None
        } else {
            model.collision_on_segment(a, b, t0, t1)
        }
    }

    /// Whether the clearances of the ends prove the step `a -> b` over `[t0, t1]` clear
    /// (`c(a) + c(b) >= |b - a| + w`, the type doc), with the step's end kept for the next.
    ///
    /// The clearances need be known only up to the step's reach `L = |b - a| + w`: a
    /// [`ClearanceBound::AtLeast`] bound `c >= L` in place of the exact `x >= c` gives the
    /// verdict of the exact clearances. Both verdicts hold exactly when the other end's
    /// clearance `y` is `>= 0`: the exact sum rounds to at least the bound's (`x + y >= c + y`
    /// and rounding is monotone), which rounds to at least `c >= L` as `y >= 0`; and `y < 0`
    /// fails both. So the end `b` is asked with the cap `L`
    /// ([`Field::field_force_and_clearance_below_cached`]), and the start's bound, kept from the
    /// previous step, is used only if it reaches this step's `L` (else `a` is asked exactly).
    fn covered(
        &mut self,
        model: &Model<'_>,
        a: Vector3<f64>,
        b: Vector3<f64>,
        t0: f64,
        t1: f64,
    ) -> bool {
        let lipschitz = model.motion_lipschitz(t0, t1);
        let reach = (b - a).norm() + lipschitz.unwrap_or(0.0);
        let exact =
            |p: &Vector3<f64>, t: f64| ClearanceBound::exact(model.field.clearance_at(p, t));
        let ca = match self.last {
            Some(end)
                if end.p == a
                    && end.t.to_bits() == t0.to_bits()
                    && !matches!(end.clearance, ClearanceBound::AtLeast(c) if c < reach) =>
            {
                end.clearance
            }
            _ => exact(&a, t0),
        };
        let (cb, fb) = if model.field.velocity_repulsion().is_none() {
            let (f, c) =
                model
                    .field
                    .field_force_and_clearance_below_cached(&b, t1, reach, &mut self.movers);
            (c, Some(f))
        } else {
            (exact(&b, t1), None)
        };
        self.last = Some(StepEnd {
            p: b,
            t: t1,
            clearance: cb,
            force: fb,
        });
        let finite = a.iter().chain(b.iter()).all(|v| v.is_finite());
        let covered = match (ca.value(), cb.value()) {
            (Some(x), Some(y)) => {
                x >= 0.0
                    && y >= 0.0
                    && match lipschitz {
                        Some(w) => x + y >= (b - a).norm() + w,
                        None => false,
                    }
            }
            (None, None) => !model.field.has_motion(),
            _ => false,
        };
        finite && covered
    }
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

    /// `f(p, t)` and its Jacobian `df/dp`.
    pub fn field_accel_and_jacobian(
        &self,
        p: Vector3<f64>,
        t: f64,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        self.field.field_and_jacobian_at(&p, t)
    }

    /// [`Model::field_accel_and_jacobian`] bit for bit, the movers found through `cache`
    /// (kept between the points of one trajectory).
    pub fn field_accel_and_jacobian_cached(
        &self,
        p: Vector3<f64>,
        t: f64,
        cache: &mut MoverCache,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        self.field.field_and_jacobian_at_cached(&p, t, cache)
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

#[cfg(test)]
mod tests {
    use apf_field::{
        FieldParams, Ground, HeightGrid, Motion, Obstacle, Repeat, Repulsion, VelocityRepulsion,
    };
    use nalgebra::{UnitQuaternion, Vector2};

    use super::*;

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

    /// The verdict of [`StepCheck`]'s covering test from the exact clearances of both ends.
    fn exact_covered(
        model: &Model<'_>,
        a: Vector3<f64>,
        b: Vector3<f64>,
        t0: f64,
        t1: f64,
    ) -> bool {
        let c = |p: &Vector3<f64>, t: f64| model.field.clearance_at(p, t).map(|c| c.distance);
        let finite = a.iter().chain(b.iter()).all(|v| v.is_finite());
        let covered = match (c(&a, t0), c(&b, t1)) {
            (Some(x), Some(y)) => {
                x >= 0.0
                    && y >= 0.0
                    && model
                        .motion_lipschitz(t0, t1)
                        .is_some_and(|w| x + y >= (b - a).norm() + w)
            }
            (None, None) => !model.field.has_motion(),
            _ => false,
        };
        finite && covered
    }

    fn terrain() -> Ground {
        let (rows, cols) = (20, 20);
        let heights = (0..rows * cols)
            .map(|k| {
                let (x, y) = ((k % cols) as f64 * 10.0, (k / cols) as f64 * 10.0);
                10.0 * (x / 35.0).sin() * (y / 50.0).cos() + 0.05 * x
            })
            .collect();
        let grid = HeightGrid {
            rows,
            cols,
            origin: Vector2::new(0.0, 0.0),
            cell_size: 10.0,
            heights,
        };
        Ground::height_field(&grid)
            .unwrap()
            .with_repulsion(Repulsion::new(20.0, 0.1, 5.0).unwrap())
    }

    /// Static obstacles and movers (constant velocity, a bouncing path, a pop-up) over
    /// `ground`, the movers' broad phase swept over `[0, 12]` s when `window`.
    fn world(ground: Option<Ground>, movers: bool, window: bool) -> Field {
        let rep = |d0: f64| Repulsion::new(15.0, 0.1, d0).unwrap();
        let rot = UnitQuaternion::from_euler_angles(0.0, 0.1, 0.5);
        let mut obstacles = vec![
            Obstacle::ball(v(50.0, 50.0, 25.0), 8.0)
                .unwrap()
                .with_repulsion(rep(6.0)),
            Obstacle::cuboid(v(110.0, 60.0, 20.0), v(12.0, 6.0, 20.0), rot)
                .unwrap()
                .with_repulsion(rep(9.0)),
        ];
        let mut motions = vec![Motion::still(), Motion::still()];
        if movers {
            let frames = [(0.0, v(0.0, 0.0, 0.0)), (5.0, v(30.0, 20.0, 0.0))];
            for (k, motion) in [
                Motion::constant_velocity(v(2.0, 1.5, 0.0)).unwrap(),
                Motion::keyframes(&frames, Repeat::Bounce).unwrap(),
                Motion::constant_velocity(v(-1.0, 0.0, 0.0))
                    .unwrap()
                    .with_window(Some(4.0), Some(9.0))
                    .unwrap(),
            ]
            .into_iter()
            .enumerate()
            {
                let c = v(60.0 + 25.0 * k as f64, 100.0 - 15.0 * k as f64, 30.0);
                obstacles.push(
                    Obstacle::ball(c, 5.0 + k as f64)
                        .unwrap()
                        .with_repulsion(rep(4.0 + 3.0 * k as f64)),
                );
                motions.push(motion);
            }
        }
        let field = Field::new(
            FieldParams::default(),
            v(190.0, 190.0, 30.0),
            obstacles,
            ground,
        )
        .unwrap()
        .with_motions(motions)
        .unwrap();
        if window {
            field.with_time_window(0.0, 12.0).unwrap()
        } else {
            field
        }
    }

    /// The step check's covering verdict is the one of the exact clearances, and its force
    /// the field force bit for bit, on rollouts of random steps (short and long, a new
    /// rollout now and then) near and far from static obstacles, movers and the ground
    /// (terrain, plane, none), with and without the movers' window and the velocity-aware
    /// repulsion.
    #[test]
    fn step_check_verdicts_are_those_of_the_exact_clearances() {
        let plane = Ground::plane(1.0)
            .unwrap()
            .with_repulsion(Repulsion::new(10.0, 0.2, 3.0).unwrap());
        let mut rng = Lcg(11);
        let (mut covered, mut open, mut bounded) = (0, 0, 0);
        for ground in [Some(terrain()), Some(plane), None] {
            for (movers, window, velocity) in [
                (true, true, false),
                (true, false, false),
                (false, false, false),
                (true, true, true),
            ] {
                let field = world(ground.clone(), movers, window)
                    .with_velocity_repulsion(velocity.then(|| VelocityRepulsion::new(0.5).unwrap()))
                    .unwrap();
                let model = Model::new(&field, &Settings::default()).unwrap();
                let mut steps = StepCheck::default();
                let (mut a, mut t0) = (v(0.0, 0.0, 0.0), 0.0);
                for k in 0..3000 {
                    if k % 40 == 0 {
                        a = v(
                            rng.range(0.0, 200.0),
                            rng.range(0.0, 200.0),
                            rng.range(-2.0, 60.0),
                        );
                        t0 = rng.range(-1.0, 12.0);
                    }
                    let length = if rng.range(0.0, 1.0) < 0.1 {
                        rng.range(5.0, 30.0)
                    } else {
                        rng.range(0.0, 2.0)
                    };
                    let dir = v(
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                        rng.range(-0.5, 0.5),
                    );
                    let b = a + dir.normalize() * length;
                    let t1 = t0 + rng.range(0.0, 0.3);
                    let verdict = steps.covered(&model, a, b, t0, t1);
                    assert_eq!(
                        verdict,
                        exact_covered(&model, a, b, t0, t1),
                        "{a:?} {b:?} {t0} {t1}"
                    );
                    let f = steps.force(&model, b, t1);
                    let exact = field.field_force_at(&b, t1);
                    assert!(
                        f.iter()
                            .zip(exact.iter())
                            .all(|(x, y)| x.to_bits() == y.to_bits()),
                        "{b:?} {t1}"
                    );
                    if steps
                        .last
                        .is_some_and(|end| matches!(end.clearance, ClearanceBound::AtLeast(_)))
                    {
                        bounded += 1;
                    }
                    if verdict {
                        covered += 1;
                    } else {
                        open += 1;
                    }
                    (a, t0) = (b, t1);
                }
            }
        }
        // Both verdicts, and ends known only up to their bound, were met often.
        assert!(
            covered > 10_000 && open > 2000 && bounded > 10_000,
            "{covered} {open} {bounded}"
        );
    }
}
