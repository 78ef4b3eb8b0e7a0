//! Property tests over bounded, finite domains.

use apf_field::{Field, FieldParams, Ground, Obstacle, Part, Repulsion, Source};
use nalgebra::UnitQuaternion;
use proptest::prelude::*;

use crate::common::{V, box_mesh, central_gradient, v};

fn vec3(lo: f64, hi: f64) -> impl Strategy<Value = V> {
    (lo..hi, lo..hi, lo..hi).prop_map(|(x, y, z)| v(x, y, z))
}

fn repulsion() -> impl Strategy<Value = Repulsion> {
    (1.0..50.0f64, 0.01..0.5f64, 5.0..40.0f64)
        .prop_map(|(e, l, d)| Repulsion::new(e, l, d).unwrap())
}

/// One obstacle of any kind around the origin, size 2..20 m.
fn obstacle() -> impl Strategy<Value = Obstacle> {
    let rot = (-3.0..3.0f64, -1.5..1.5f64, -3.0..3.0f64)
        .prop_map(|(a, b, c)| UnitQuaternion::from_euler_angles(a, b, c));
    prop_oneof![
        (vec3(-5.0, 5.0), 2.0..20.0f64).prop_map(|(c, r)| Obstacle::ball(c, r).unwrap()),
        (vec3(-5.0, 5.0), vec3(2.0, 20.0), rot.clone())
            .prop_map(|(c, h, q)| Obstacle::cuboid(c, h, q).unwrap()),
        (vec3(-5.0, 5.0), 2.0..20.0f64, 2.0..20.0f64)
            .prop_map(|(c, r, h)| Obstacle::cylinder(c, r, h).unwrap()),
        (vec3(-5.0, 5.0), vec3(2.0, 20.0)).prop_map(|(c, h)| box_mesh(c, h)),
        (
            vec3(-5.0, 5.0),
            vec3(2.0, 20.0),
            vec3(-5.0, 5.0),
            2.0..10.0f64
        )
            .prop_map(|(c, h, c2, r)| {
                Obstacle::compound(vec![
                    Part::cuboid(c, h, UnitQuaternion::identity()).unwrap(),
                    Part::ball(c2 + v(h.x + 5.0, 0.0, 0.0), r).unwrap(),
                ])
                .unwrap()
            }),
        prop::collection::vec(vec3(-15.0, 15.0), 8..16)
            .prop_filter_map("degenerate hull", |pts| Obstacle::convex_hull(&pts).ok()),
    ]
}

fn field_with(o: Obstacle, rep: Repulsion, k_a: f64, target: V) -> Field {
    Field::new(
        FieldParams {
            attraction_gain: k_a,
            damping: 0.2,
            mass: 1.3,
        },
        target,
        vec![o.with_repulsion(rep)],
        Some(Ground::plane(-60.0).unwrap()),
    )
    .unwrap()
}

proptest! {
    // The identity holds only away from d0 and from non-smooth points; the draws near them
    // are rejected, and the rejections are bounded: at most one per accepted case (proptest
    // fails the test beyond `max_global_rejects`), so the identity is checked on 64 cases
    // and most draws.
    #![proptest_config(ProptestConfig {
        max_global_rejects: 64,
        ..ProptestConfig::with_cases(64)
    })]

    /// Away from d0 and from non-smooth points, F = -grad U by central differences.
    #[test]
    fn force_is_minus_gradient(o in obstacle(), rep in repulsion(), p in vec3(-60.0, 60.0), target in vec3(-100.0, 100.0)) {
        let field = field_with(o, rep, 1.0, target);
        let b = field.breakdown(&p, &V::zeros()).unwrap();
        let t = &b.terms[0];
        let d = t.proximity.signed_distance;
        prop_assume!((d - rep.safety_distance).abs() > 0.01 && d.abs() > 0.01 && (p - target).norm() > 0.1);
        let h = 1e-5;
        let grad = central_gradient(|x| field.potential(x), &p, h);
        let f = field.field_force(&p);
        // A nearest feature (or compound part) switching inside the stencil is a non-smooth
        // point: there the two one-sided gradients differ, so a smaller stencil changes the
        // estimate. Elsewhere the identity must hold.
        let grad_small = central_gradient(|x| field.potential(x), &p, h / 100.0);
        let smooth = (grad - grad_small).norm() < 1e-4;
        prop_assume!(smooth);
        prop_assert!((f + grad).norm() < 1e-5 * (1.0 + f.norm()), "F {:?} vs -grad {:?}", f, -grad);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The repulsion points away from its obstacle, is bounded by eps l and is zero beyond d0.
    #[test]
    fn repulsion_direction_bound_and_cut_off(o in obstacle(), rep in repulsion(), p in vec3(-80.0, 80.0)) {
        let field = field_with(o, rep, 1.0, v(500.0, 0.0, 0.0));
        let b = field.breakdown(&p, &V::zeros()).unwrap();
        let t = &b.terms[0];
        let f = t.force;
        prop_assert!(f.norm() <= rep.epsilon * rep.decay * (1.0 + 1e-12));
        let d = t.proximity.signed_distance;
        if d > rep.safety_distance {
            prop_assert_eq!(f, V::zeros());
        } else {
            prop_assert!((f.norm() - rep.magnitude(&t.proximity)).abs() < 1e-12);
            if d > 1e-9 {
                // Away: along p - nearest point.
                prop_assert!(f.dot(&(p - t.proximity.point)) > 0.0);
                prop_assert!((f.normalize() - (p - t.proximity.point) / d).norm() < 1e-9);
            } else if d < -1e-9 {
                // Inside: out towards the nearest boundary point, with the maximal magnitude.
                prop_assert!(f.dot(&(t.proximity.point - p)) > 0.0);
                prop_assert!((f.norm() - rep.epsilon * rep.decay).abs() < 1e-12);
            }
        }
    }

    /// |F_y| = k_a away from the target, 0 at it.
    #[test]
    fn attraction_magnitude(k_a in 0.1..10.0f64, p in vec3(-1e4, 1e4), target in vec3(-1e4, 1e4)) {
        let field = Field::new(FieldParams { attraction_gain: k_a, damping: 0.0, mass: 1.0 }, target, vec![], None).unwrap();
        let b = field.breakdown(&p, &V::zeros()).unwrap();
        prop_assert!((b.attraction.norm() - k_a).abs() < 1e-12 * k_a.max(1.0));
        let at = field.breakdown(&target, &V::zeros()).unwrap();
        prop_assert_eq!(at.attraction, V::zeros());
    }

    /// Every output is finite for finite input: at the target, on a surface, deep inside, far.
    #[test]
    fn outputs_are_finite(o in obstacle(), rep in repulsion(), dir in vec3(-1.0, 1.0), vel in vec3(-50.0, 50.0), which in 0usize..5) {
        let centre = (o.bounds().min + o.bounds().max) / 2.0;
        let probe = o.clone();
        let target = centre + v(3.0, 0.0, 0.0);
        let field = field_with(o, rep, 1.0, target);
        let dir = if dir.norm() > 1e-6 { dir.normalize() } else { V::x() };
        let p = match which {
            0 => target,
            1 => probe.proximity(&(centre + dir * 100.0)).point, // on the surface
            2 => centre,                                          // deep inside
            3 => centre + dir * 1e6,                              // far away
            _ => v(centre.x, centre.y, -60.0),                    // on the ground
        };
        let r = field.acceleration(&p, &vel);
        let (f, j) = field.field_and_jacobian(&p);
        let u = field.potential(&p);
        let c = field.clearance(&p).unwrap();
        let b = field.breakdown(&p, &vel).unwrap();
        prop_assert!(r.iter().all(|x| x.is_finite()));
        prop_assert!(f.iter().all(|x| x.is_finite()));
        prop_assert!(j.iter().all(|x| x.is_finite()));
        prop_assert!(u.is_finite() && c.distance.is_finite());
        prop_assert!(b.terms.iter().all(|t| t.force.iter().all(|x| x.is_finite())
            && t.proximity.point.iter().all(|x| x.is_finite())
            && t.proximity.normal.iter().all(|x| x.is_finite())));
        prop_assert!(matches!(c.source, Source::Obstacle(_) | Source::Ground));
    }
}
