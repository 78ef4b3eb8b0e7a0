//! The collision check of a rollout's consecutive steps ([`StepCheck`]), at one field query a
//! step where it can.

use apf_field::{ClearanceBound, MoverCache};
use nalgebra::Vector3;

use super::Model;

/// The collision check of consecutive steps `p(k) -> p(k+1)` of one rollout, at one
/// clearance query a step where it can: the clearance is 1-Lipschitz, so when the clearances
/// `c(a)`, `c(b) >= 0` of the ends satisfy `c(a) + c(b) >= |b - a|`, every point of the segment
/// lies in a ball free of obstacles and the segment is clear; `c(a)` is the previous step's
/// `c(b)`. With moving obstacles (of speed at most `w_max`, none appearing, vanishing or
/// jumping during the step) the clearance along the flight over `[t0, t1]` is Lipschitz with
/// `|b - a| + (t1 - t0) w_max` in the step's fraction, and that replaces `|b - a|`.
/// Otherwise [`Model::collision_on_segment`] decides, so the answer is that of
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
    /// ([`apf_field::Field::field_force_and_clearance_below_cached`]), and the start's bound, kept from the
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

#[cfg(test)]
mod tests {
    use apf_field::{
        FieldParams, Ground, HeightGrid, Motion, Obstacle, Repeat, Repulsion, VelocityRepulsion,
    };
    use nalgebra::{UnitQuaternion, Vector2};

    use apf_field::Field;

    use super::*;
    use crate::Settings;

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
