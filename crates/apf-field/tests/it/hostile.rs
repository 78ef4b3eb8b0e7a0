//! Hostile but finite input: far-away and huge obstacles build a bounded broad phase quickly,
//! and terrain grids beyond the accepted magnitude are refused.

use std::time::Instant;

use apf_field::{BroadPhase, Field, FieldError, FieldParams, Ground, HeightGrid, Obstacle};
use nalgebra::{UnitQuaternion, Vector2};

use crate::common::{Lcg, V, v};

/// Every broad phase gives the same field (the same terms in the same order) at `points`.
fn broad_phases_agree(field: &Field, points: &[V]) {
    let linear = field.clone().with_broad_phase(BroadPhase::LinearScan);
    let bvh = field.clone().with_broad_phase(BroadPhase::Bvh);
    for p in points {
        let reference = linear.field_and_jacobian(p);
        assert_eq!(field.field_and_jacobian(p), reference, "grid at {p:?}");
        let (f, j) = bvh.field_and_jacobian(p);
        assert!((f - reference.0).norm() <= 1e-12, "bvh at {p:?}");
        assert!(
            (j - reference.1).norm() <= 1e-12 * (1.0 + j.norm()),
            "bvh at {p:?}"
        );
    }
}

/// Probe points around `centre`: inside, on the d0 shell and beyond.
fn probes(centre: V) -> Vec<V> {
    let mut rng = Lcg(5);
    (0..200).map(|_| centre + rng.vec(-45.0, 45.0)).collect()
}

#[test]
fn two_balls_far_apart_build_fast_and_agree() {
    for far in [1e14, 1e18, 1e30] {
        let start = Instant::now();
        let field = Field::new(
            FieldParams::default(),
            v(100.0, 100.0, 100.0),
            vec![
                Obstacle::ball(v(50.0, 50.0, 50.0), 5.0).unwrap(),
                Obstacle::ball(v(far, 50.0, 50.0), 5.0).unwrap(),
            ],
            None,
        )
        .unwrap();
        // The near ball repels within d0 = 30 m of its surface, the far one at its place.
        let near = field.field_force(&v(50.0, 50.0, 60.0));
        assert!(near.z > 0.0, "{far}: {near:?}");
        let at_far = field.breakdown(&v(far, 50.0, 60.0), &V::zeros()).unwrap();
        assert!(at_far.terms[1].force.norm() > 0.0, "{far}");
        let mut points = probes(v(50.0, 50.0, 50.0));
        points.extend(probes(v(far, 50.0, 50.0)));
        broad_phases_agree(&field, &points);
        let elapsed = start.elapsed().as_secs_f64();
        assert!(elapsed < 0.5, "{far}: {elapsed} s");
    }
}

#[test]
fn a_huge_cuboid_builds_fast_and_agrees() {
    let start = Instant::now();
    let id = UnitQuaternion::identity();
    let huge = || Obstacle::cuboid(v(0.0, 0.0, 0.0), V::repeat(3e13), id).unwrap();
    // Alone, then among small obstacles.
    let alone = Field::new(FieldParams::default(), v(1.0, 2.0, 3.0), vec![huge()], None).unwrap();
    broad_phases_agree(&alone, &probes(v(3e13, 0.0, 0.0)));
    let mut obstacles = vec![huge()];
    let mut rng = Lcg(9);
    for _ in 0..50 {
        obstacles.push(Obstacle::ball(rng.vec(0.0, 100.0), rng.range(1.0, 5.0)).unwrap());
    }
    let field = Field::new(FieldParams::default(), v(1.0, 2.0, 3.0), obstacles, None).unwrap();
    let mut points = probes(v(50.0, 50.0, 50.0));
    points.push(v(3e13 + 10.0, 0.0, 0.0));
    points.push(v(-3e13 - 10.0, 5.0, 0.0));
    broad_phases_agree(&field, &points);
    // Below its top face: the maximal force, upwards.
    let b = field
        .breakdown(&v(0.0, 0.0, 3e13 - 1e6), &V::zeros())
        .unwrap();
    assert!(
        (b.terms[0].force - v(0.0, 0.0, 3.0)).norm() < 1e-12,
        "{:?}",
        b.terms[0]
    );
    let elapsed = start.elapsed().as_secs_f64();
    assert!(elapsed < 0.5, "{elapsed} s");
}

#[test]
fn shapes_whose_derived_coordinates_overflow_are_refused() {
    let id = UnitQuaternion::identity();
    let rot = UnitQuaternion::from_euler_angles(0.3, 0.2, 0.1);
    // Finite inputs whose box or diameter overflows.
    assert!(matches!(
        Obstacle::ball(v(1.7e308, 0.0, 0.0), 1e308),
        Err(FieldError::NonFinite { .. })
    ));
    assert!(matches!(
        Obstacle::cuboid(v(0.0, 0.0, 0.0), V::repeat(1e308), rot),
        Err(FieldError::NonFinite { .. })
    ));
    let hull = [
        v(-1e308, -1e308, -1e308),
        v(1e308, -1e308, -1e308),
        v(-1e308, 1e308, -1e308),
        v(-1e308, -1e308, 1e308),
    ];
    assert!(matches!(
        Obstacle::convex_hull(&hull),
        Err(FieldError::NonFinite { .. })
    ));
    let (verts, tris) = crate::common::box_mesh_data(v(0.0, 0.0, 0.0), V::repeat(1e308));
    assert!(matches!(
        Obstacle::mesh(&verts, tris),
        Err(FieldError::NonFinite { .. })
    ));
    // A box that is finite but overflows once grown by d0.
    let edge = Obstacle::cuboid(v(1.79e308, 0.0, 0.0), V::repeat(1.0), id).unwrap();
    let edge = edge.with_repulsion(apf_field::Repulsion::new(30.0, 0.1, 1e308).unwrap());
    assert!(matches!(
        Field::new(FieldParams::default(), v(0.0, 0.0, 0.0), vec![edge], None),
        Err(FieldError::NonFinite { .. })
    ));
}

#[test]
fn terrain_grids_beyond_the_magnitude_bound_are_refused() {
    let grid = |origin: (f64, f64), cell: f64, heights: Vec<f64>| HeightGrid {
        rows: 2,
        cols: 3,
        origin: Vector2::new(origin.0, origin.1),
        cell_size: cell,
        heights,
    };
    let flat = || vec![0.0; 6];
    assert!(Ground::height_field(&grid((-5e6, 9.9e6), 1e4, flat())).is_ok());
    for (g, what) in [
        (grid((2e7, 0.0), 1.0, flat()), "grid origin x"),
        (grid((0.0, -1e300), 1.0, flat()), "grid origin y"),
        // origin + cell_size x count beyond the bound, or overflowing.
        (grid((9e6, 0.0), 1e6, flat()), "grid east edge"),
        (grid((0.0, 0.0), 1e308, flat()), "grid east edge"),
        (grid((0.0, 9.5e6), 1e6, flat()), "grid north edge"),
        (
            grid((0.0, 0.0), 1.0, vec![0.0, 1.0, 2.0, 3.0, -1e8, 5.0]),
            "grid height",
        ),
    ] {
        let err = Ground::height_field(&g).unwrap_err();
        assert!(
            matches!(err, FieldError::OutOfRange { what: w, .. } if w.starts_with(what)),
            "{err:?}"
        );
    }
    let err = Ground::height_field(&grid((2e7, 0.0), 1.0, flat())).unwrap_err();
    assert!(
        err.to_string().contains("1e7") || err.to_string().contains("10000000"),
        "{err}"
    );
    assert!(matches!(
        Ground::height_field(&grid(
            (0.0, 0.0),
            1.0,
            vec![0.0, f64::INFINITY, 0.0, 0.0, 0.0, 0.0]
        )),
        Err(FieldError::NonFinite { .. })
    ));
}
