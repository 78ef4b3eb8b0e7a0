//! A world that moves: the field at time `t` is the static field over the obstacles moved by
//! their displacement then; force = minus gradient at fixed `t`; the moving segment queries'
//! lower bounds hold against dense sampling; windows, sensing and the velocity-aware term.

use apf_field::{
    Clearance, Field, FieldParams, Motion, Obstacle, Repeat, Repulsion, Source, VelocityRepulsion,
};

use crate::common::{Lcg, V, central_gradient, central_jacobian, mixed_field, v};

/// Motions for the obstacles of [`mixed_field`]: one still, one at constant velocity, a
/// looping and a bouncing keyframed path, an affine prediction and a windowed pop-up.
fn motions() -> Vec<Motion> {
    let frames = vec![
        (0.0, v(0.0, 0.0, 0.0)),
        (4.0, v(30.0, 10.0, 0.0)),
        (9.0, v(-10.0, 40.0, 5.0)),
        (12.0, v(0.0, 0.0, 0.0)),
    ];
    vec![
        Motion::still(),
        Motion::constant_velocity(v(3.0, -2.0, 0.0)).unwrap(),
        Motion::keyframes(&frames, Repeat::Loop).unwrap(),
        Motion::keyframes(&frames, Repeat::Bounce).unwrap(),
        Motion::linear(2.0, v(5.0, 5.0, 0.0), v(-1.0, 4.0, 0.5)).unwrap(),
        Motion::constant_velocity(v(-2.0, 0.0, 0.0))
            .unwrap()
            .with_window(Some(3.0), Some(15.0))
            .unwrap(),
    ]
}

fn moving_field() -> Field {
    mixed_field().with_motions(motions()).unwrap()
}

/// The static field of the obstacles of `field` present at `t`, each moved by `d(t)`, and
/// the index in `field` of each of its obstacles.
fn frozen(field: &Field, t: f64) -> (Field, Vec<usize>) {
    let mut obstacles = Vec::new();
    let mut index = Vec::new();
    for (i, o) in field.obstacles().iter().enumerate() {
        let m = field.motion(i);
        if m.present(t) {
            obstacles.push(o.translated(&m.displacement(t)).unwrap());
            index.push(i);
        }
    }
    let f = Field::new(
        *field.params(),
        field.target(),
        obstacles,
        field.ground().cloned(),
    )
    .unwrap();
    (f, index)
}

fn close(a: &V, b: &V, eps: f64) -> bool {
    (a - b).norm() <= eps * (1.0 + a.norm().max(b.norm()))
}

fn same_clearance(a: Option<Clearance>, b: Option<Clearance>, index: &[usize]) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) => {
            let source = match b.source {
                Source::Obstacle(i) => Source::Obstacle(index[i]),
                Source::Ground => Source::Ground,
            };
            (a.distance - b.distance).abs() <= 1e-12 * (1.0 + a.distance.abs())
                && (a.source == source || (a.distance - b.distance).abs() < 1e-9)
                && close(&a.point, &b.point, 1e-12)
        }
        _ => false,
    }
}

#[test]
fn the_field_at_t_is_the_static_field_over_the_moved_obstacles() {
    let field = moving_field();
    assert!(field.has_motion());
    assert_eq!(field.moving_obstacles(), vec![1, 2, 3, 4, 5]);
    let windowed = field.clone().with_time_window(0.0, 20.0).unwrap();
    let mut rng = Lcg(7);
    for t in [0.0, 1.3, 2.0, 3.0, 4.0, 7.7, 12.0, 14.999, 15.0, 19.5, 31.0] {
        let (fixed, index) = frozen(&field, t);
        for _ in 0..150 {
            let p = v(
                rng.range(-20.0, 320.0),
                rng.range(-20.0, 320.0),
                rng.range(1.0, 90.0),
            );
            let vel = rng.vec(-4.0, 4.0);
            for f in [&field, &windowed] {
                assert!(close(
                    &f.acceleration_at(&p, &vel, t),
                    &fixed.acceleration(&p, &vel),
                    1e-12
                ));
                let (a, ja) = f.field_and_jacobian_at(&p, t);
                let (b, jb) = fixed.field_and_jacobian(&p);
                assert!(close(&a, &b, 1e-12), "t = {t}, p = {p}: {a} != {b}");
                assert!((ja - jb).norm() <= 1e-12 * (1.0 + jb.norm()));
                assert!(close(
                    &f.field_acceleration_at(&p, t),
                    &fixed.field_acceleration(&p),
                    1e-12
                ));
                let (ua, ub) = (f.potential_at(&p, t), fixed.potential(&p));
                assert!((ua - ub).abs() <= 1e-12 * (1.0 + ub.abs()));
                assert!(
                    same_clearance(f.clearance_at(&p, t), fixed.clearance(&p), &index),
                    "t = {t}, p = {p}: {:?} != {:?}",
                    f.clearance_at(&p, t),
                    fixed.clearance(&p)
                );
            }
            let ba = field.breakdown_at(&p, &vel, t).unwrap();
            let bb = fixed.breakdown(&p, &vel).unwrap();
            assert_eq!(ba.terms.len(), bb.terms.len());
            for (x, y) in ba.terms.iter().zip(&bb.terms) {
                assert!(close(&x.force, &y.force, 1e-12));
                assert!(close(&x.proximity.point, &y.proximity.point, 1e-12));
            }
            assert!(close(&ba.total_force, &bb.total_force, 1e-12));
        }
    }
}

#[test]
fn a_field_without_motions_answers_bit_for_bit_as_before() {
    let plain = mixed_field();
    let still = mixed_field()
        .with_motions(vec![Motion::still(); plain.obstacles().len()])
        .unwrap();
    assert!(!plain.has_motion() && !still.has_motion());
    let mut rng = Lcg(11);
    for _ in 0..300 {
        let p = v(
            rng.range(-20.0, 320.0),
            rng.range(-20.0, 320.0),
            rng.range(1.0, 90.0),
        );
        let q = v(
            rng.range(-20.0, 320.0),
            rng.range(-20.0, 320.0),
            rng.range(1.0, 90.0),
        );
        let vel = rng.vec(-4.0, 4.0);
        let t = rng.range(-50.0, 50.0);
        for f in [&plain, &still] {
            assert_eq!(f.acceleration_at(&p, &vel, t), plain.acceleration(&p, &vel));
            assert_eq!(f.field_and_jacobian_at(&p, t), plain.field_and_jacobian(&p));
            assert_eq!(f.clearance_at(&p, t), plain.clearance(&p));
            assert_eq!(
                f.breakdown_at(&p, &vel, t).unwrap().terms,
                plain.breakdown(&p, &vel).unwrap().terms
            );
            assert_eq!(
                f.segment_clearance_moving(&p, &q, t, t + 1.0, 1e-3, 64)
                    .unwrap(),
                plain.segment_clearance(&p, &q, 1e-3, 64).unwrap()
            );
            assert_eq!(
                f.segment_is_clear_moving(&p, &q, t, t + 1.0, 2.0, 0.1)
                    .unwrap(),
                plain.segment_is_clear(&p, &q, 2.0, 0.1).unwrap()
            );
        }
    }
}

/// The `d0` of an obstacle or the ground.
fn safety_distance(field: &Field, source: Source) -> f64 {
    match source {
        Source::Obstacle(i) => field.obstacles()[i].repulsion().safety_distance,
        Source::Ground => field.ground().unwrap().repulsion().safety_distance,
    }
}

#[test]
fn force_is_minus_the_gradient_and_the_jacobian_its_derivative_at_time_t() {
    let field = moving_field();
    let mut rng = Lcg(3);
    let mut checked = 0;
    for t in [0.5, 2.5, 6.0, 10.0, 13.0] {
        for _ in 0..400 {
            let p = v(
                rng.range(-20.0, 320.0),
                rng.range(-20.0, 320.0),
                rng.range(1.0, 90.0),
            );
            // Away from every d0 jump and surface (where the field is not smooth).
            let b = field.breakdown_at(&p, &V::zeros(), t).unwrap();
            let near = b.terms.iter().any(|term| {
                let d0 = safety_distance(&field, term.source);
                let d = term.proximity.signed_distance;
                (d - d0).abs() < 0.05 || d.abs() < 0.05
            });
            if near || b.terms.iter().all(|t| t.force == V::zeros()) {
                continue;
            }
            let h = 1e-5;
            let grad = central_gradient(|x| field.potential_at(x, t), &p, h);
            let f = field.field_force_at(&p, t);
            assert!(
                (f + grad).norm() <= 1e-5 * (1.0 + f.norm()),
                "t = {t}, p = {p}: {f} vs {grad}"
            );
            let (_, jac) = field.field_and_jacobian_at(&p, t);
            let fd = central_jacobian(|x| field.field_acceleration_at(x, t), &p, h);
            assert!(
                (jac - fd).norm() <= 1e-4 * (1.0 + jac.norm()),
                "t = {t}, p = {p}"
            );
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked}");
}

/// The true clearance at `s` of a flight `a -> b` over `[t0, t1]`, by dense sampling.
fn sampled_min(field: &Field, a: &V, b: &V, t0: f64, t1: f64, n: usize) -> f64 {
    (0..=n)
        .map(|k| {
            let s = k as f64 / n as f64;
            field
                .clearance_at(&(a + (b - a) * s), t0 + (t1 - t0) * s)
                .map_or(f64::INFINITY, |c| c.distance)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn moving_segment_bounds_hold_against_dense_sampling() {
    let field = moving_field();
    let mut rng = Lcg(5);
    let mut proven_clear = 0;
    let mut refused = 0;
    for _ in 0..150 {
        let a = v(
            rng.range(-20.0, 320.0),
            rng.range(-20.0, 320.0),
            rng.range(1.0, 90.0),
        );
        let b = a + rng.vec(-40.0, 40.0);
        let t0 = rng.range(0.0, 20.0);
        let t1 = t0 + rng.range(0.0, 8.0);
        let truth = sampled_min(&field, &a, &b, t0, t1, 4000);
        let c = field
            .segment_clearance_moving(&a, &b, t0, t1, 1e-3, 256)
            .unwrap()
            .unwrap();
        assert!(c.lower_bound <= truth + 1e-9, "{} > {truth}", c.lower_bound);
        assert!(c.clearance.distance >= c.lower_bound);
        // The clearance found is a true clearance of the flight.
        let at = field
            .clearance_at(&c.position, t0 + (t1 - t0) * c.t)
            .unwrap();
        assert!(at.distance >= c.clearance.distance - 1e-9 || c.lower_bound <= at.distance);
        let margin = 3.0;
        if field
            .segment_is_clear_moving(&a, &b, t0, t1, margin, 0.1)
            .unwrap()
        {
            assert!(truth >= margin - 0.1 - 1e-9, "{truth}");
            proven_clear += 1;
        } else {
            refused += 1;
        }
    }
    assert!(proven_clear > 20 && refused > 5, "{proven_clear} {refused}");
}

#[test]
fn a_crossing_mover_blocks_a_flight_that_its_frozen_pose_leaves_clear() {
    // A ball crossing the x axis at x = 50 at t = 10 s; the UAV flies along the x axis at
    // 5 m/s, at x = 50 at t = 10 s.
    let ball = Obstacle::ball(v(50.0, -50.0, 20.0), 5.0).unwrap();
    let field = Field::new(
        FieldParams::default(),
        v(100.0, 0.0, 20.0),
        vec![ball],
        None,
    )
    .unwrap()
    .with_motions(vec![Motion::constant_velocity(v(0.0, 5.0, 0.0)).unwrap()])
    .unwrap();
    let (a, b) = (v(0.0, 0.0, 20.0), v(100.0, 0.0, 20.0));
    assert!(
        !field
            .segment_is_clear_moving(&a, &b, 0.0, 20.0, 0.0, 0.01)
            .unwrap()
    );
    let c = field
        .segment_clearance_moving(&a, &b, 0.0, 20.0, 1e-4, 4096)
        .unwrap()
        .unwrap();
    assert!(
        c.clearance.distance < 0.0 && (c.t - 0.5).abs() < 0.05,
        "{c:?}"
    );
    // Frozen at t = 0 the ball is 45 m away from the line; flying later it has passed.
    assert!(field.segment_is_clear(&a, &b, 40.0, 0.01).unwrap());
    assert!(
        field
            .segment_is_clear_moving(&a, &b, 30.0, 50.0, 40.0, 0.01)
            .unwrap()
    );
}

#[test]
fn windows_are_respected() {
    let ball = Obstacle::ball(v(0.0, 0.0, 0.0), 5.0).unwrap();
    let field = Field::new(FieldParams::default(), v(100.0, 0.0, 0.0), vec![ball], None)
        .unwrap()
        .with_motions(vec![
            Motion::still().with_window(Some(2.0), Some(5.0)).unwrap(),
        ])
        .unwrap();
    let p = v(8.0, 0.0, 0.0);
    let attraction = field.field_acceleration_at(&p, 0.0);
    for t in [0.0, 1.999, 5.0, 9.0] {
        assert!(field.clearance_at(&p, t).is_none());
        assert_eq!(field.field_acceleration_at(&p, t), attraction);
    }
    for t in [2.0, 3.5, 4.999] {
        assert!((field.clearance_at(&p, t).unwrap().distance - 3.0).abs() < 1e-12);
        assert!(field.field_acceleration_at(&p, t).x > attraction.x);
    }
    // A flight through the ball before it appears or after it vanishes is clear; one that
    // overlaps the window is not.
    let (a, b) = (v(-20.0, 0.0, 0.0), v(20.0, 0.0, 0.0));
    assert!(
        field
            .segment_is_clear_moving(&a, &b, 0.0, 1.9, 0.0, 0.01)
            .unwrap()
    );
    assert!(
        field
            .segment_is_clear_moving(&a, &b, 5.0, 6.0, 0.0, 0.01)
            .unwrap()
    );
    assert!(
        !field
            .segment_is_clear_moving(&a, &b, 1.0, 3.0, 0.0, 0.01)
            .unwrap()
    );
    assert!(
        !field
            .segment_is_clear_moving(&a, &b, 4.0, 6.0, 0.0, 0.01)
            .unwrap()
    );
    let c = field
        .segment_clearance_moving(&a, &b, 1.9, 2.1, 1e-6, 64)
        .unwrap()
        .unwrap();
    assert!(c.lower_bound <= -4.0, "{c:?}");
}

#[test]
fn motions_must_match_the_obstacles() {
    let e = mixed_field()
        .with_motions(vec![Motion::still()])
        .unwrap_err();
    assert!(e.to_string().contains("one motion per obstacle"), "{e}");
    assert!(mixed_field().with_time_window(3.0, 1.0).is_err());
}

/// Two movers: one near the vehicle, one far; the far one is out of a 60 m range.
fn traffic(with_far: bool) -> Field {
    let mut obstacles = vec![
        Obstacle::cuboid(
            v(0.0, 60.0, 20.0),
            v(10.0, 10.0, 20.0),
            nalgebra::UnitQuaternion::identity(),
        )
        .unwrap(),
        Obstacle::ball(v(40.0, 0.0, 20.0), 5.0).unwrap(),
    ];
    let mut motions = vec![
        Motion::still(),
        Motion::keyframes(
            &[
                (0.0, v(0.0, 0.0, 0.0)),
                (5.0, v(10.0, 0.0, 0.0)),
                (9.0, v(10.0, 20.0, 0.0)),
            ],
            Repeat::Stop,
        )
        .unwrap(),
    ];
    if with_far {
        obstacles.push(
            Obstacle::ball(v(300.0, 0.0, 20.0), 5.0)
                .unwrap()
                .with_repulsion(Repulsion::new(30.0, 0.1, 400.0).unwrap()),
        );
        motions.push(Motion::constant_velocity(v(-10.0, 0.0, 0.0)).unwrap());
    }
    Field::new(FieldParams::default(), v(200.0, 0.0, 20.0), obstacles, None)
        .unwrap()
        .with_motions(motions)
        .unwrap()
}

#[test]
fn an_obstacle_out_of_sensor_range_has_no_effect() {
    let (t, p) = (2.0, v(0.0, 0.0, 20.0));
    let with = traffic(true).sensed(t, &p, Some(60.0)).unwrap();
    let without = traffic(false).sensed(t, &p, Some(60.0)).unwrap();
    assert_eq!(*with.motion(2), Motion::absent());
    // Seen with range and without: the far one counts (its d0 of 400 m reaches).
    let all = traffic(true).sensed(t, &p, None).unwrap();
    let mut rng = Lcg(9);
    let mut differs = false;
    for _ in 0..200 {
        let x = v(
            rng.range(-50.0, 150.0),
            rng.range(-50.0, 80.0),
            rng.range(1.0, 40.0),
        );
        let y = x + rng.vec(-10.0, 10.0);
        let vel = rng.vec(-3.0, 3.0);
        let s = rng.range(0.0, 10.0);
        assert_eq!(
            with.acceleration_at(&x, &vel, s),
            without.acceleration_at(&x, &vel, s)
        );
        assert_eq!(
            with.field_and_jacobian_at(&x, s),
            without.field_and_jacobian_at(&x, s)
        );
        assert_eq!(with.clearance_at(&x, s), without.clearance_at(&x, s));
        assert_eq!(
            with.segment_clearance_moving(&x, &y, s, s + 1.0, 1e-3, 64)
                .unwrap(),
            without
                .segment_clearance_moving(&x, &y, s, s + 1.0, 1e-3, 64)
                .unwrap()
        );
        differs |= all.acceleration_at(&x, &vel, s) != with.acceleration_at(&x, &vel, s);
    }
    assert!(differs);
}

#[test]
fn sensing_predicts_at_constant_velocity() {
    let field = traffic(true);
    let t = 2.0;
    let sensed = field.sensed(t, &v(0.0, 0.0, 20.0), None).unwrap();
    // The keyframed mover moves at 2 m/s along x until 5 s, then turns; the prediction
    // keeps going along x.
    let m = sensed.motion(1);
    assert!((m.displacement(9.0) - v(18.0, 0.0, 0.0)).norm() < 1e-12);
    assert!((field.motion(1).displacement(9.0) - v(10.0, 20.0, 0.0)).norm() < 1e-12);
    assert!((m.displacement(t) - field.motion(1).displacement(t)).norm() < 1e-12);
    // The map stays as it is.
    assert_eq!(*sensed.motion(0), Motion::still());
    assert!(field.sensed(t, &V::zeros(), Some(0.0)).is_err());
}

#[test]
fn velocity_term_equals_its_finite_differences() {
    let field = moving_field()
        .with_velocity_repulsion(Some(VelocityRepulsion::new(0.3).unwrap()))
        .unwrap();
    assert!(VelocityRepulsion::new(-1.0).is_err());
    let mut rng = Lcg(13);
    let mut checked = 0;
    for t in [0.5, 2.5, 6.0, 10.0] {
        for _ in 0..400 {
            let p = v(
                rng.range(-20.0, 320.0),
                rng.range(-20.0, 320.0),
                rng.range(1.0, 90.0),
            );
            let vel = rng.vec(-6.0, 6.0);
            let term = field.velocity_term_at(&p, &vel, t);
            // The term is the difference of the full and the position-only accelerations.
            let damping = field.damping() / field.mass();
            let rest = field.field_acceleration_at(&p, t) - vel * damping;
            let full = field.acceleration_at(&p, &vel, t);
            assert!(close(&(full - rest), &term.acceleration, 1e-12));
            if term.acceleration == V::zeros() {
                continue;
            }
            // Away from the kinks (d0, the surface, approach speed 0).
            let b = field.breakdown_at(&p, &vel, t).unwrap();
            let smooth = b.terms.iter().all(|term| {
                let d0 = safety_distance(&field, term.source);
                let d = term.proximity.signed_distance;
                let w = match term.source {
                    Source::Obstacle(i) => field.motion(i).velocity(t),
                    Source::Ground => V::zeros(),
                };
                (d - d0).abs() > 0.05
                    && d.abs() > 0.05
                    && (w - vel).dot(&term.proximity.normal).abs() > 0.05
            });
            if !smooth {
                continue;
            }
            let h = 1e-6;
            let fp = central_jacobian(|x| field.velocity_term_at(x, &vel, t).acceleration, &p, h);
            let fv = central_jacobian(|u| field.velocity_term_at(&p, u, t).acceleration, &vel, h);
            assert!(
                (fp - term.d_position).norm() <= 1e-5 * (1.0 + fp.norm()),
                "{fp} {}",
                term.d_position
            );
            assert!(
                (fv - term.d_velocity).norm() <= 1e-5 * (1.0 + fv.norm()),
                "{fv} {}",
                term.d_velocity
            );
            // The breakdown holds the same term.
            let sum: V = b.terms.iter().map(|x| x.velocity_force).sum();
            assert!(close(&(sum / field.mass()), &term.acceleration, 1e-12));
            checked += 1;
        }
    }
    assert!(checked > 50, "{checked}");
}

#[test]
fn the_map_another_target_and_continuity() {
    let field = moving_field();
    let map = field.map();
    assert!(!map.has_motion());
    assert_eq!(*map.motion(2), Motion::absent());
    assert_eq!(*map.motion(0), Motion::still());
    // Only the still obstacle and the ground remain.
    let p = v(60.0, 60.0, 60.0);
    for t in [0.0, 5.0] {
        let c = map.clearance_at(&p, t).unwrap();
        assert!(matches!(c.source, Source::Obstacle(0) | Source::Ground));
    }
    let moved = field.clone().with_target(v(10.0, 20.0, 30.0)).unwrap();
    assert_eq!(moved.target(), v(10.0, 20.0, 30.0));
    assert!(moved.has_motion());
    assert_eq!(moved.clearance_at(&p, 3.0), field.clearance_at(&p, 3.0));
    assert!(field.clone().with_target(v(f64::NAN, 0.0, 0.0)).is_err());
    // The looping path of `motions()` closes (back to zero), a path that does not, jumps.
    assert!(field.motion(2).is_continuous());
    let open = Motion::keyframes(&[(0.0, V::zeros()), (1.0, v(1.0, 0.0, 0.0))], Repeat::Loop);
    assert!(!open.unwrap().is_continuous());
}

#[test]
fn new_motions_for_the_movers_answer_as_a_field_built_with_them() {
    // The field of every replan: the movers' motions replaced (one absent, the others
    // predicted), the static obstacle the same, so its broad phase is kept, not rebuilt.
    let mut next = motions();
    next[1] = Motion::absent();
    next[2] = Motion::linear(1.0, v(4.0, -3.0, 0.0), v(0.5, 2.0, 0.0)).unwrap();
    next[3] = Motion::still().with_window(Some(2.0), None).unwrap();
    let replaced = moving_field().with_motions(next.clone()).unwrap();
    let fresh = mixed_field().with_motions(next).unwrap();
    // A static obstacle that starts to move changes the static set: rebuilt.
    let mut all = motions();
    all[0] = Motion::constant_velocity(v(0.0, 1.0, 0.0)).unwrap();
    let regrouped = moving_field().with_motions(all.clone()).unwrap();
    let regrouped_fresh = mixed_field().with_motions(all).unwrap();
    let mut rng = Lcg(11);
    for t in [0.0, 1.5, 2.5, 6.0, 13.0] {
        for _ in 0..100 {
            let p = scene_point(&mut rng);
            for (a, b) in [(&replaced, &fresh), (&regrouped, &regrouped_fresh)] {
                assert_eq!(
                    a.field_and_jacobian_at(&p, t),
                    b.field_and_jacobian_at(&p, t)
                );
                assert_eq!(
                    a.clearance_at(&p, t),
                    b.clearance_at(&p, t),
                    "t = {t}, p = {p}"
                );
            }
        }
    }
    assert_eq!(replaced.moving_obstacles(), vec![2, 3, 4, 5]);
    assert_eq!(regrouped.moving_obstacles(), vec![0, 1, 2, 3, 4, 5]);
}

/// A point of the scene of [`mixed_field`] and a little around it.
fn scene_point(rng: &mut Lcg) -> V {
    v(
        rng.range(-20.0, 320.0),
        rng.range(-20.0, 320.0),
        rng.range(1.0, 90.0),
    )
}
