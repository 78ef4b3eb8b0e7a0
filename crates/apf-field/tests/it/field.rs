//! Field identities: attraction, repulsion law, damping, Jacobian, breakdown, clearance,
//! segments, broad phase = linear scan.

use apf_field::{Breakdown, BroadPhase, Field, FieldParams, Ground, Obstacle, Repulsion, Source};
use nalgebra::{Matrix3, UnitQuaternion};

use crate::common::{Lcg, V, central_gradient, central_jacobian, mixed_field, v};

#[test]
fn attraction_has_magnitude_k_a_and_vanishes_at_the_target() {
    let target = v(10.0, 20.0, 30.0);
    let field = Field::new(
        FieldParams {
            attraction_gain: 2.5,
            damping: 0.4,
            mass: 2.0,
        },
        target,
        vec![],
        None,
    )
    .unwrap();
    let mut rng = Lcg(1);
    for _ in 0..100 {
        let p = rng.vec(-500.0, 500.0);
        let f = field.field_force(&p);
        assert!((f.norm() - 2.5).abs() < 1e-12);
        assert!((f.normalize() - (target - p).normalize()).norm() < 1e-12);
        // r = (F_y - mu v)/m.
        let vel = rng.vec(-5.0, 5.0);
        let r = field.acceleration(&p, &vel);
        assert!((r - (f - vel * 0.4) / 2.0).norm() < 1e-12);
    }
    assert_eq!(field.field_force(&target), V::zeros());
    assert_eq!(field.field_jacobian(&target), Matrix3::zeros());
    assert_eq!(field.attraction_bound(), 2.5);
    assert_eq!(field.repulsion_sum(), 0.0);
    assert!(field.clearance(&target).is_none());
}

#[test]
fn repulsion_follows_eq_4_and_vanishes_beyond_d0() {
    let rep = Repulsion::new(30.0, 0.1, 30.0).unwrap();
    let c = v(0.0, 0.0, 0.0);
    let ball = Obstacle::ball(c, 10.0).unwrap().with_repulsion(rep);
    let field = Field::new(
        FieldParams {
            attraction_gain: 0.0,
            damping: 0.0,
            mass: 1.0,
        },
        v(1000.0, 0.0, 0.0),
        vec![ball],
        None,
    )
    .unwrap();
    for d in [0.5, 5.0, 15.0, 29.999] {
        let p = v(0.0, 10.0 + d, 0.0);
        let f = field.field_force(&p);
        let expect = 30.0 * 0.1 * (-0.1 * d).exp();
        assert!((f - v(0.0, expect, 0.0)).norm() < 1e-12, "d = {d}");
    }
    assert_eq!(field.field_force(&v(0.0, 40.001, 0.0)), V::zeros());
    // Inside: the maximal magnitude eps l, out along the nearest boundary point.
    let f = field.field_force(&v(0.0, 0.0, -4.0));
    assert!((f - v(0.0, 0.0, -3.0)).norm() < 1e-12);
    assert_eq!(field.repulsion_sum(), 3.0);
}

#[test]
fn breakdown_terms_add_up_and_name_the_obstacles() {
    let field = mixed_field();
    let p = v(120.0, 60.0, 20.0);
    let vel = v(1.0, -2.0, 0.5);
    let b = field.breakdown(&p, &vel).unwrap();
    assert_eq!(b.terms.len(), field.obstacles().len() + 1);
    assert_eq!(b.terms[0].name.as_deref(), Some("ball"));
    assert_eq!(b.terms[1].name.as_deref(), Some("building"));
    assert_eq!(b.terms.last().unwrap().source, Source::Ground);
    let sum: V = b.terms.iter().map(|t| t.force).sum::<V>() + b.attraction + b.damping;
    assert!((sum - b.total_force).norm() < 1e-12);
    assert!((b.acceleration - field.acceleration(&p, &vel)).norm() < 1e-12);
    assert!((b.damping + vel * 0.3).norm() < 1e-15);
    for t in &b.terms {
        let d0 = match t.source {
            Source::Obstacle(i) => field.obstacles()[i].repulsion().safety_distance,
            Source::Ground => field.ground().unwrap().repulsion().safety_distance,
        };
        if t.proximity.signed_distance > d0 {
            assert_eq!(t.force, V::zeros());
        }
    }
    assert!(field.breakdown(&v(f64::NAN, 0.0, 0.0), &vel).is_err());
}

/// Whether the point of the breakdown lies within `margin` of some term's `d0` jump or of its
/// surface.
fn near_jump(field: &Field, b: &Breakdown, margin: f64) -> bool {
    b.terms.iter().any(|t| {
        let d0 = match t.source {
            Source::Obstacle(i) => field.obstacles()[i].repulsion().safety_distance,
            Source::Ground => field.ground().unwrap().repulsion().safety_distance,
        };
        (t.proximity.signed_distance - d0).abs() < margin
            || t.proximity.signed_distance.abs() < margin
    })
}

#[test]
fn jacobian_equals_central_differences_for_every_shape() {
    let field = mixed_field();
    let mut rng = Lcg(21);
    // Per obstacle 0..=5, then the ground.
    let mut checked = [0usize; 7];
    let (mut smooth, mut switches) = (0usize, 0usize);
    for _ in 0..4000 {
        let p = v(
            rng.range(0.0, 300.0),
            rng.range(0.0, 220.0),
            rng.range(1.0, 80.0),
        );
        let b = field.breakdown(&p, &V::zeros()).unwrap();
        // Away from d0 and from the surfaces.
        if near_jump(&field, &b, 0.05) {
            continue;
        }
        let h = 1e-4;
        let (f, jac) = field.field_and_jacobian(&p);
        assert!((f - field.field_acceleration(&p)).norm() < 1e-15);
        let jfd = central_jacobian(|x| field.field_acceleration(x), &p, h);
        let err = (jac - jfd).norm();
        if err > 1e-5 * (1.0 + jac.norm()) {
            // A nearest feature switching inside the stencil: both one-sided derivatives are
            // valid there; confirm with a smaller step that it is a switch.
            let jfd2 = central_jacobian(|x| field.field_acceleration(x), &p, 1e-7);
            assert!(
                (jac - jfd2).norm() < 1e-3 * (1.0 + jac.norm()) || (jfd - jfd2).norm() > 1e-6,
                "{p:?}\nanalytic {jac}\ncentral {jfd}"
            );
            switches += 1;
            continue;
        }
        smooth += 1;
        for t in &b.terms {
            if t.force != V::zeros() {
                let k = match t.source {
                    Source::Obstacle(i) => i,
                    Source::Ground => 6,
                };
                checked[k] += 1;
            }
        }
    }
    // Feature switches inside the stencil are rare.
    assert!(
        switches * 20 < smooth,
        "{switches} switches, {smooth} smooth points"
    );
    // Every obstacle kind was within d0 of some checked points.
    for (k, &n) in checked.iter().enumerate() {
        assert!(n >= 5, "term {k}: only {n} checked points: {checked:?}");
    }
}

#[test]
fn force_is_minus_the_gradient_of_the_potential() {
    let field = mixed_field();
    let mut rng = Lcg(23);
    let mut checked = 0;
    for _ in 0..2000 {
        let p = v(
            rng.range(0.0, 300.0),
            rng.range(0.0, 220.0),
            rng.range(1.0, 80.0),
        );
        if near_jump(&field, &field.breakdown(&p, &V::zeros()).unwrap(), 0.01) {
            continue;
        }
        let grad = central_gradient(|x| field.potential(x), &p, 1e-5);
        let f = field.field_force(&p);
        assert!(
            (f + grad).norm() < 1e-5 * (1.0 + f.norm()),
            "{p:?}: {f:?} vs {:?}",
            -grad
        );
        checked += 1;
    }
    assert!(checked > 1500);
}

#[test]
fn broad_phase_equals_linear_scan() {
    let mut rng = Lcg(31);
    let mut obstacles = Vec::new();
    for i in 0..300 {
        let c = rng.vec(0.0, 1000.0);
        let o = if i % 2 == 0 {
            Obstacle::ball(c, rng.range(2.0, 20.0)).unwrap()
        } else {
            let rot = UnitQuaternion::from_euler_angles(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-3.0, 3.0),
            );
            Obstacle::cuboid(c, rng.vec(2.0, 20.0), rot).unwrap()
        };
        obstacles.push(o);
    }
    // One huge obstacle, tested by every query outside the grid's buckets.
    obstacles.push(
        Obstacle::cuboid(
            v(500.0, 500.0, -400.0),
            v(600.0, 600.0, 380.0),
            UnitQuaternion::identity(),
        )
        .unwrap(),
    );
    let grid = Field::new(
        FieldParams::default(),
        v(500.0, 500.0, 500.0),
        obstacles,
        Some(Ground::plane(0.0).unwrap()),
    )
    .unwrap();
    let linear = grid.clone().with_broad_phase(BroadPhase::LinearScan);
    let bvh = grid.clone().with_broad_phase(BroadPhase::Bvh);
    let mut active = 0;
    let mut inside = 0;
    for _ in 0..2000 {
        let p = rng.vec(-20.0, 1020.0);
        let (fa, ja) = bvh.field_and_jacobian(&p);
        let (fb, jb) = linear.field_and_jacobian(&p);
        let (fg, jg) = grid.field_and_jacobian(&p);
        assert!((fg - fb).norm() <= 1e-12 && (jg - jb).norm() <= 1e-12 * (1.0 + jb.norm()));
        // The same terms, summed in another order.
        assert!((fa - fb).norm() <= 1e-12);
        assert!((ja - jb).norm() <= 1e-12 * (1.0 + ja.norm()));
        assert!((bvh.potential(&p) - linear.potential(&p)).abs() <= 1e-9);
        if (fa - bvh.params().attraction_gain * (bvh.target() - p).normalize()).norm() > 1e-9 {
            active += 1;
        }
        // Clearance by the tree equals the minimum over all obstacles and the ground.
        let c = bvh.clearance(&p).unwrap();
        let brute = bvh
            .obstacles()
            .iter()
            .map(|o| o.proximity(&p).signed_distance)
            .fold(p.z, f64::min);
        assert!((c.distance - brute).abs() < 1e-12);
        inside += usize::from(c.distance < 0.0);
    }
    assert!(inside > 10, "{inside} points inside something");
    assert!(active > 100, "{active} points felt a repulsion");
}

#[test]
fn segment_queries_find_the_obstacle() {
    let ball = Obstacle::ball(v(50.0, 0.0, 50.0), 10.0).unwrap();
    let field = Field::new(FieldParams::default(), v(0.0, 0.0, 0.0), vec![ball], None).unwrap();
    let a = v(0.0, 15.0, 50.0);
    let b = v(100.0, 15.0, 50.0);
    // The segment passes 15 m from the centre: clearance 5 m at x = 50.
    let s = field
        .segment_clearance(&a, &b, 1e-6, 10_000)
        .unwrap()
        .unwrap();
    assert!((s.clearance.distance - 5.0).abs() < 1e-5, "{s:?}");
    assert!((s.t - 0.5).abs() < 1e-3);
    assert!(s.lower_bound <= s.clearance.distance && s.lower_bound > 5.0 - 1e-5);
    assert!(field.segment_is_clear(&a, &b, 4.9, 1e-3).unwrap());
    assert!(!field.segment_is_clear(&a, &b, 5.1, 1e-3).unwrap());
    // Through the ball: not clear at any margin >= 0.
    assert!(
        !field
            .segment_is_clear(&v(0.0, 0.0, 50.0), &b, 0.0, 1e-3)
            .unwrap()
    );
    assert!(field.segment_is_clear(&a, &b, f64::NAN, 1e-3).is_err());
    assert!(field.segment_clearance(&a, &b, 0.0, 10).is_err());
    // A degenerate segment is its point.
    let s = field.segment_clearance(&a, &a, 1e-6, 100).unwrap().unwrap();
    assert!((s.clearance.distance - field.clearance(&a).unwrap().distance).abs() < 1e-12);
}

#[test]
fn ground_height_and_accessors() {
    let field = mixed_field();
    assert_eq!(field.ground_height(12.0, -4.0), Some(0.0));
    assert_eq!(field.mass(), 1.5);
    assert_eq!(field.damping(), 0.3);
    let c1: f64 = field
        .obstacles()
        .iter()
        .map(|o| o.repulsion().epsilon * o.repulsion().decay)
        .sum::<f64>()
        + 10.0 * 0.2;
    assert!((field.repulsion_sum() - c1).abs() < 1e-12);
    for o in field.obstacles() {
        let b = o.bounds();
        assert!((0..3).all(|k| b.min[k] < b.max[k]));
    }
    // Below the ground: the clearance is negative and names the ground.
    let c = field.clearance(&v(280.0, 20.0, -2.0)).unwrap();
    assert_eq!(c.source, Source::Ground);
    assert!((c.distance + 2.0).abs() < 1e-12);
}

/// The analytic Jacobian of each feature kind (face, edge, vertex; ball; cylinder side, cap,
/// rim; hull face, edge, vertex; inside) equals central differences of the force.
#[test]
fn jacobian_by_feature_equals_central_differences() {
    let rep = Repulsion::new(30.0, 0.1, 30.0).unwrap();
    let rot = UnitQuaternion::from_euler_angles(0.3, 0.2, -0.4);
    let c = v(0.0, 0.0, 0.0);
    let h = v(10.0, 6.0, 8.0);
    let hull_pts: Vec<V> = [
        v(-10.0, -6.0, -8.0),
        v(10.0, -6.0, -8.0),
        v(10.0, 6.0, -8.0),
        v(-10.0, 6.0, -8.0),
        v(-4.0, -3.0, 8.0),
        v(4.0, -3.0, 8.0),
        v(4.0, 3.0, 8.0),
        v(-4.0, 3.0, 8.0),
    ]
    .to_vec();
    let cases: Vec<(Obstacle, Vec<V>)> = vec![
        (
            Obstacle::cuboid(c, h, rot).unwrap(),
            // face, edge, vertex (local), inside near a face
            [
                v(15.0, 1.0, 2.0),
                v(14.0, 9.0, 1.0),
                v(13.0, 9.0, 12.0),
                v(8.0, 1.0, 0.5),
            ]
            .iter()
            .map(|q| rot * q)
            .collect(),
        ),
        (
            Obstacle::ball(c, 7.0).unwrap(),
            vec![v(9.0, 3.0, -2.0), v(2.0, 1.0, 1.5)],
        ),
        (
            Obstacle::cylinder(c, 6.0, 10.0).unwrap(),
            // side, cap, rim, inside near the side, inside near a cap
            vec![
                v(9.0, 2.0, 3.0),
                v(1.0, 2.0, 14.0),
                v(8.0, 3.0, -13.0),
                v(4.0, 1.5, 0.0),
                v(0.5, 1.0, 8.5),
            ],
        ),
        (
            Obstacle::convex_hull(&hull_pts).unwrap(),
            // below the bottom face, beside a slanted face, past an edge, past a vertex, inside
            vec![
                v(1.0, 0.5, -12.0),
                v(0.5, 9.0, 1.0),
                v(12.0, 9.0, -10.0),
                v(7.0, 6.0, 12.0),
                v(0.5, 0.7, -6.5),
            ],
        ),
        (
            crate::common::box_mesh(c, h),
            vec![
                v(15.0, 1.0, 2.0),
                v(14.0, 9.0, 1.0),
                v(13.0, 9.0, 12.0),
                v(8.0, 1.0, 0.5),
                v(-13.0, -8.0, 9.0),
            ],
        ),
    ];
    for (o, points) in cases {
        let kind = o.kind();
        let field = Field::new(
            FieldParams {
                attraction_gain: 0.0,
                damping: 0.0,
                mass: 1.0,
            },
            v(100.0, 0.0, 0.0),
            vec![o.with_repulsion(rep)],
            None,
        )
        .unwrap();
        for p in points {
            let (_, jac) = field.field_and_jacobian(&p);
            let jfd = central_jacobian(|x| field.field_acceleration(x), &p, 1e-5);
            assert!(
                (jac - jfd).norm() < 1e-6 * (1.0 + jac.norm()),
                "{kind:?} at {p:?}:\nanalytic {jac}\ncentral {jfd}"
            );
            // Every case is within d0: the test compares non-zero forces.
            assert!(field.field_force(&p).norm() > 0.1);
        }
    }
}

/// A translated obstacle is the same obstacle moved: its nearest point to `p + d` is the
/// original's nearest point to `p`, moved by `d`, with the same distance.
#[test]
fn translated_obstacle_is_the_moved_shape() {
    use apf_field::{Obstacle, rotation_from_rpy_degrees};
    use nalgebra::Vector3;
    let d = Vector3::new(12.5, -40.0, 3.25);
    let shapes = [
        Obstacle::ball(Vector3::new(10.0, 20.0, 30.0), 7.0).unwrap(),
        Obstacle::cuboid(
            Vector3::new(0.0, 0.0, 10.0),
            Vector3::new(5.0, 8.0, 10.0),
            rotation_from_rpy_degrees(0.0, 0.0, 35.0).unwrap(),
        )
        .unwrap(),
    ];
    for o in &shapes {
        let moved = o.translated(&d).unwrap();
        assert_eq!(moved.kind(), o.kind());
        for p in [
            Vector3::new(30.0, 5.0, 12.0),
            Vector3::new(-9.0, 2.0, 1.0),
            Vector3::new(11.0, 19.0, 31.0),
        ] {
            let a = o.proximity(&p);
            let b = moved.proximity(&(p + d));
            assert!(
                (a.signed_distance - b.signed_distance).abs() < 1e-9,
                "{a:?} {b:?}"
            );
            assert!((a.point + d - b.point).norm() < 1e-9, "{a:?} {b:?}");
        }
        let (ba, bb) = (o.bounds(), moved.bounds());
        assert!((ba.min + d - bb.min).norm() < 1e-9 && (ba.max + d - bb.max).norm() < 1e-9);
    }
    assert!(
        shapes[0]
            .translated(&Vector3::new(f64::NAN, 0.0, 0.0))
            .is_err()
    );
}
