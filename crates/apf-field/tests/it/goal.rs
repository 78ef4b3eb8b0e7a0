//! The goal-aware repulsion (docs/method.md 1.1): force = -grad potential with the goal factor,
//! the analytic Jacobian against central differences, the target an equilibrium.

use apf_field::{Field, FieldError, FieldParams, Ground, Obstacle, RepulsionLaw};
use nalgebra::UnitQuaternion;

use crate::common::{Lcg, V, central_gradient, central_jacobian, v};

/// A wall `x in [-5, 5]`, 80 m long, 40 m high, and a target 8 m behind it, where the wall's
/// repulsion of the paper (`3 exp(-0.8) = 1.35 N`) exceeds the attraction (1 N).
fn wall_field(law: RepulsionLaw) -> Field {
    let wall = Obstacle::cuboid(
        v(0.0, 0.0, 20.0),
        v(5.0, 40.0, 20.0),
        UnitQuaternion::identity(),
    )
    .unwrap();
    Field::new(
        FieldParams::default(),
        v(13.0, 0.0, 15.0),
        vec![wall],
        Some(Ground::plane(0.0).unwrap()),
    )
    .unwrap()
    .with_repulsion_law(law)
    .unwrap()
}

const D0: f64 = 30.0;

/// Whether `p` is at least `gap` away from every place the field is not smooth: the wall's
/// surface and the end of its zone, the ground's, the target and the sphere `rho = d0` where
/// the goal factor reaches 1.
fn away_from_kinks(field: &Field, p: &V, gap: f64) -> bool {
    let wall = field.obstacles()[0].proximity(p).signed_distance;
    let rho = (p - field.target()).norm();
    [wall, wall - D0, p.z, p.z - D0, rho, rho - D0]
        .iter()
        .all(|x| x.abs() > gap)
}

#[test]
fn force_is_minus_gradient_and_jacobian_is_central_differences_with_the_goal_factor() {
    let field = wall_field(RepulsionLaw::goal_aware(2.0).unwrap());
    let cubic = wall_field(RepulsionLaw::goal_aware(3.0).unwrap());
    let mut rng = Lcg(7);
    let mut checked = 0;
    let total = 400;
    for i in 0..total {
        let field = if i % 2 == 0 { &field } else { &cubic };
        // Around the target and into the wall (x from -8: inside it too).
        let p = field.target()
            + v(
                rng.range(-21.0, 30.0),
                rng.range(-35.0, 35.0),
                rng.range(-14.0, 30.0),
            );
        if !away_from_kinks(field, &p, 0.05) {
            continue;
        }
        let h = 1e-5;
        let grad = central_gradient(|x| field.potential(x), &p, h);
        let grad_small = central_gradient(|x| field.potential(x), &p, h / 100.0);
        // A nearest feature of the box switching inside the stencil is a non-smooth point.
        if (grad - grad_small).norm() > 1e-4 {
            continue;
        }
        checked += 1;
        let f = field.field_force(&p);
        assert!(
            (f + grad).norm() < 1e-5 * (1.0 + f.norm()),
            "at {p:?}: F {f:?} vs -grad {:?}",
            -grad
        );
        let (acc, jac) = field.field_and_jacobian(&p);
        assert!((acc - f / field.mass()).norm() < 1e-12);
        let num = central_jacobian(|x| field.field_acceleration(x), &p, 1e-5);
        assert!(
            (jac - num).norm() < 1e-4 * (1.0 + jac.norm()),
            "at {p:?}: analytic {jac} vs central {num}"
        );
    }
    assert!(
        checked * 2 >= total,
        "only {checked} of {total} points checked"
    );
}

/// The goal factor changes the force near the target only: farther than d0 from it the
/// goal-aware field is the paper's, exactly.
#[test]
fn goal_aware_is_the_paper_field_beyond_d0_of_the_target() {
    let paper = wall_field(RepulsionLaw::Paper);
    let goal = wall_field(RepulsionLaw::goal_aware(2.0).unwrap());
    let mut rng = Lcg(11);
    let mut far = 0;
    for _ in 0..300 {
        let p = v(
            rng.range(-60.0, 60.0),
            rng.range(-60.0, 60.0),
            rng.range(1.0, 50.0),
        );
        let rho = (p - paper.target()).norm();
        let (fp, jp) = paper.field_and_jacobian(&p);
        let (fg, jg) = goal.field_and_jacobian(&p);
        if rho >= D0 {
            far += 1;
            assert_eq!(fp, fg, "at {p:?}");
            assert_eq!(jp, jg, "at {p:?}");
            assert_eq!(paper.potential(&p), goal.potential(&p));
        } else {
            // Nearer, the goal-aware potential is the paper's scaled by (rho/d0)^2 < 1.
            let u_rep = |f: &Field| f.potential(&p) - (f.target() - p).norm();
            let s = (rho / D0).powi(2);
            assert!((u_rep(&goal) - s * u_rep(&paper)).abs() < 1e-9 * (1.0 + u_rep(&paper)));
        }
    }
    assert!(far > 100, "{far}");
}

/// The paper's field pushes away from the target 8 m behind the wall (GNRON: the wall's
/// repulsion exceeds the attraction there); the goal-aware field has zero force at the
/// target, zero repulsion in the breakdown, and points at the target around it.
#[test]
fn the_target_is_an_equilibrium_with_zero_repulsion() {
    let paper = wall_field(RepulsionLaw::Paper);
    let t = paper.target();
    let f_paper = paper.field_force(&t);
    assert!(f_paper.x > 1.3, "{f_paper:?}");
    // Just short of the target on the paper field, the net force points away from it.
    let short = t - v(1.0, 0.0, 0.0);
    assert!(paper.field_force(&short).x > 0.0);
    for n in [1.0, 2.0, 3.0] {
        let goal = wall_field(RepulsionLaw::goal_aware(n).unwrap());
        assert_eq!(goal.field_force(&t), V::zeros(), "n = {n}");
        let b = goal.breakdown(&t, &V::zeros()).unwrap();
        assert!(b.terms.iter().all(|term| term.force == V::zeros()));
        // Within a few metres, the net force points towards the target.
        for dir in [
            v(-1.0, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(0.0, 1.0, 0.0),
            v(0.0, 0.0, 1.0),
        ] {
            for r in [0.5, 2.0, 5.0] {
                let p = t + dir * r;
                let f = goal.field_force(&p);
                assert!(f.dot(&(t - p)) > 0.0, "n = {n}, at {p:?}: {f:?}");
            }
        }
    }
}

#[test]
fn goal_power_is_validated() {
    assert_eq!(
        RepulsionLaw::goal_aware(0.5),
        Err(FieldError::BelowMinimum {
            what: "goal_power",
            value: 0.5,
            minimum: 1.0
        })
    );
    assert!(matches!(
        RepulsionLaw::goal_aware(f64::NAN),
        Err(FieldError::NonFinite { .. })
    ));
    let field = wall_field(RepulsionLaw::Paper);
    assert!(
        field
            .with_repulsion_law(RepulsionLaw::GoalAware { power: -1.0 })
            .is_err()
    );
    assert_eq!(
        RepulsionLaw::Paper.to_goal_aware(),
        RepulsionLaw::GoalAware { power: 2.0 }
    );
    assert_eq!(
        RepulsionLaw::GoalAware { power: 3.0 }.to_goal_aware(),
        RepulsionLaw::GoalAware { power: 3.0 }
    );
}
