//! The particle model over the field: the one place where the planner calls `apf-field`.

use apf_field::{Field, Source};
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
/// `c(b)`. Otherwise [`Model::collision_on_segment`] decides, so the answer is that of
/// [`Model::collision_on_segment`] wherever the clearance is 1-Lipschitz (everywhere but
/// beside the border wall of a terrain grid, where `Field::segment_is_clear`, which that
/// check uses, relies on the same bound).
#[derive(Default)]
pub(crate) struct StepCheck {
    /// The end of the last step checked and its clearance (`None`: no obstacle, no ground).
    last: Option<(Vector3<f64>, Option<f64>)>,
}

impl StepCheck {
    /// [`Model::collision_on_segment`]`(a, b)`.
    pub fn check(&mut self, model: &Model<'_>, a: Vector3<f64>, b: Vector3<f64>) -> Option<String> {
        let clearance = |p: &Vector3<f64>| model.field.clearance(p).map(|c| c.distance);
        let ca = match self.last {
            Some((p, c)) if p == a => c,
            _ => clearance(&a),
        };
        let cb = clearance(&b);
        self.last = Some((b, cb));
        let finite = a.iter().chain(b.iter()).all(|v| v.is_finite());
        let covered = match (ca, cb) {
            (Some(x), Some(y)) => x >= 0.0 && y >= 0.0 && x + y >= (b - a).norm(),
            (None, None) => true,
            _ => false,
        };
        if finite && covered {
            None
        } else {
            model.collision_on_segment(a, b)
        }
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
}

impl<'a> Model<'a> {
    /// Validates the settings and wraps the field.
    pub fn new(field: &'a Field, settings: &Settings) -> Result<Self, PlanError> {
        settings.validate()?;
        let params = field.params();
        Ok(Model {
            field,
            mass: params.mass,
            damping: params.damping,
            attraction_gain: params.attraction_gain,
            target: field.target(),
            tolerance: settings.arrive_tolerance,
        })
    }

    /// A start must be finite and not inside an obstacle (touching, as on the ground, is fine).
    pub fn check_start(&self, start: Vector3<f64>) -> Result<(), PlanError> {
        if start.iter().any(|c| !c.is_finite()) {
            return Err(PlanError::InvalidStart("the start is not finite".into()));
        }
        if let Some(c) = self.field.clearance(&start)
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

    /// The attraction `F_y = k_a (p_t - p)/|p_t - p|` and the total repulsion at `p`, N.
    pub fn force_parts(&self, p: Vector3<f64>) -> ForceParts {
        let e = self.target - p;
        let r = e.norm();
        let attraction = if r > 0.0 {
            e * (self.attraction_gain / r)
        } else {
            Vector3::zeros()
        };
        let total = self.field.field_force(&p);
        ForceParts {
            attraction,
            repulsion: total - attraction,
        }
    }

    /// `f(p) = (F_y + sum F_c)/m`, the field's acceleration without damping.
    pub fn field_accel(&self, p: Vector3<f64>) -> Vector3<f64> {
        self.field.field_acceleration(&p)
    }

    /// `f(p)` and its Jacobian `df/dp`.
    pub fn field_accel_and_jacobian(&self, p: Vector3<f64>) -> (Vector3<f64>, Matrix3<f64>) {
        self.field.field_and_jacobian(&p)
    }

    /// `r(p, v) = f(p) - (mu/m) v`.
    pub fn acceleration(&self, p: Vector3<f64>, v: Vector3<f64>) -> Vector3<f64> {
        self.field_accel(p) - (self.damping / self.mass) * v
    }

    /// The signed clearance at `p`, m (infinite with neither obstacles nor ground).
    pub fn clearance(&self, p: Vector3<f64>) -> f64 {
        self.field
            .clearance(&p)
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

    /// Whether the straight segment `a -> b` keeps a clearance of at least `margin`.
    pub fn segment_clear(&self, a: Vector3<f64>, b: Vector3<f64>, margin: f64) -> bool {
        self.field
            .segment_is_clear(&a, &b, margin, 0.5)
            .unwrap_or(false)
    }

    /// If the straight segment `a -> b` enters an obstacle or the ground (clearance below
    /// `-COLLISION_TOLERANCE` somewhere), a sentence naming it.
    pub fn collision_on_segment(&self, a: Vector3<f64>, b: Vector3<f64>) -> Option<String> {
        let clear = self
            .field
            .segment_is_clear(&a, &b, -COLLISION_TOLERANCE, COLLISION_TOLERANCE)
            .unwrap_or(false);
        if clear {
            return None;
        }
        let found = self
            .field
            .segment_clearance(&a, &b, COLLISION_TOLERANCE, 64)
            .ok()
            .flatten();
        Some(match found {
            Some(c) => format!(
                "entered {} ({:.2} m deep) at ({:.1}, {:.1}, {:.1})",
                self.describe(c.clearance.source),
                -c.clearance.distance,
                c.position.x,
                c.position.y,
                c.position.z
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
