//! Invalid shapes and parameters give typed errors, never panics.

use apf_field::{
    Field, FieldError, FieldParams, Ground, HeightGrid, Obstacle, Part, Repulsion,
    rotation_from_rpy_degrees,
};
use nalgebra::{UnitQuaternion, Vector2};

use crate::common::{box_mesh_data, v};

#[test]
fn bad_primitive_sizes_and_non_finite_values() {
    let id = UnitQuaternion::identity();
    assert!(matches!(
        Obstacle::ball(v(0.0, 0.0, 0.0), -1.0),
        Err(FieldError::NotPositive { .. })
    ));
    assert!(matches!(
        Obstacle::ball(v(0.0, 0.0, 0.0), 0.0),
        Err(FieldError::NotPositive { .. })
    ));
    assert!(matches!(
        Obstacle::ball(v(f64::NAN, 0.0, 0.0), 1.0),
        Err(FieldError::NonFinite { .. })
    ));
    assert!(matches!(
        Obstacle::ball(v(0.0, 0.0, 0.0), f64::INFINITY),
        Err(FieldError::NonFinite { .. })
    ));
    assert!(matches!(
        Obstacle::cuboid(v(0.0, 0.0, 0.0), v(1.0, -2.0, 1.0), id),
        Err(FieldError::NotPositive { .. })
    ));
    assert!(matches!(
        Obstacle::cuboid(v(0.0, 0.0, 0.0), v(1.0, f64::NAN, 1.0), id),
        Err(FieldError::NonFinite { .. })
    ));
    assert!(matches!(
        Obstacle::cylinder(v(0.0, 0.0, 0.0), -1.0, 2.0),
        Err(FieldError::NotPositive { .. })
    ));
    assert!(matches!(
        Obstacle::cylinder(v(0.0, 0.0, 0.0), 1.0, 0.0),
        Err(FieldError::NotPositive { .. })
    ));
    assert!(matches!(
        rotation_from_rpy_degrees(0.0, f64::NAN, 0.0),
        Err(FieldError::NonFinite { .. })
    ));
    assert!(matches!(
        Obstacle::compound(vec![]),
        Err(FieldError::EmptyCompound)
    ));
    assert!(Part::ball(v(0.0, 0.0, 0.0), -3.0).is_err());
}

#[test]
fn degenerate_hulls() {
    let flat = [
        v(0.0, 0.0, 0.0),
        v(1.0, 0.0, 0.0),
        v(0.0, 1.0, 0.0),
        v(1.0, 1.0, 0.0),
        v(0.5, 0.2, 0.0),
    ];
    assert!(matches!(
        Obstacle::convex_hull(&flat),
        Err(FieldError::DegenerateHull { .. })
    ));
    let line = [
        v(0.0, 0.0, 0.0),
        v(1.0, 1.0, 1.0),
        v(2.0, 2.0, 2.0),
        v(3.0, 3.0, 3.0),
    ];
    assert!(matches!(
        Obstacle::convex_hull(&line),
        Err(FieldError::DegenerateHull { .. })
    ));
    let point = [v(1.0, 1.0, 1.0); 6];
    assert!(matches!(
        Obstacle::convex_hull(&point),
        Err(FieldError::DegenerateHull { .. })
    ));
    assert!(matches!(
        Obstacle::convex_hull(&flat[..3]),
        Err(FieldError::DegenerateHull { .. })
    ));
    assert!(matches!(
        Obstacle::convex_hull(&[]),
        Err(FieldError::DegenerateHull { .. })
    ));
    let nan = [
        v(0.0, 0.0, 0.0),
        v(1.0, 0.0, 0.0),
        v(0.0, 1.0, 0.0),
        v(0.0, 0.0, f64::NAN),
    ];
    assert!(matches!(
        Obstacle::convex_hull(&nan),
        Err(FieldError::NonFinite { .. })
    ));
}

#[test]
fn open_or_inconsistently_wound_meshes() {
    let (verts, tris) = box_mesh_data(v(0.0, 0.0, 0.0), v(1.0, 2.0, 3.0));
    assert!(Obstacle::mesh(&verts, tris.clone()).is_ok());
    // Open: one triangle removed.
    let open: Vec<[u32; 3]> = tris[1..].to_vec();
    assert!(matches!(
        Obstacle::mesh(&verts, open),
        Err(FieldError::InvalidMesh { .. })
    ));
    // One triangle flipped: inconsistent winding.
    let mut flipped = tris.clone();
    flipped[3] = [flipped[3][0], flipped[3][2], flipped[3][1]];
    assert!(matches!(
        Obstacle::mesh(&verts, flipped),
        Err(FieldError::InvalidMesh { .. })
    ));
    // All flipped: consistent but inward.
    let inward: Vec<[u32; 3]> = tris.iter().map(|t| [t[0], t[2], t[1]]).collect();
    assert!(matches!(
        Obstacle::mesh(&verts, inward),
        Err(FieldError::InvalidMesh { .. })
    ));
    // Index out of range, degenerate triangle, non-finite vertex, empty.
    let mut oob = tris.clone();
    oob[0][1] = 99;
    assert!(matches!(
        Obstacle::mesh(&verts, oob),
        Err(FieldError::InvalidMesh { .. })
    ));
    let mut degenerate = tris.clone();
    degenerate[0] = [0, 0, 1];
    assert!(matches!(
        Obstacle::mesh(&verts, degenerate),
        Err(FieldError::InvalidMesh { .. })
    ));
    let mut bad = verts.clone();
    bad[2].y = f64::INFINITY;
    assert!(matches!(
        Obstacle::mesh(&bad, tris),
        Err(FieldError::NonFinite { .. })
    ));
    assert!(matches!(
        Obstacle::mesh(&[], vec![]),
        Err(FieldError::InvalidMesh { .. })
    ));
}

#[test]
fn bad_grids() {
    let g = |rows, cols, heights: Vec<f64>, cell| HeightGrid {
        rows,
        cols,
        origin: Vector2::new(0.0, 0.0),
        cell_size: cell,
        heights,
    };
    assert!(matches!(
        Ground::height_field(&g(0, 0, vec![], 1.0)),
        Err(FieldError::InvalidGrid { .. })
    ));
    assert!(matches!(
        Ground::height_field(&g(1, 5, vec![0.0; 5], 1.0)),
        Err(FieldError::InvalidGrid { .. })
    ));
    assert!(matches!(
        Ground::height_field(&g(3, 3, vec![0.0; 8], 1.0)),
        Err(FieldError::InvalidGrid { .. })
    ));
    assert!(matches!(
        Ground::height_field(&g(2, 2, vec![0.0; 4], 0.0)),
        Err(FieldError::NotPositive { .. })
    ));
    assert!(matches!(
        Ground::height_field(&g(2, 2, vec![0.0, 1.0, f64::NAN, 0.0], 1.0)),
        Err(FieldError::NonFinite { .. })
    ));
    assert!(matches!(
        Ground::height_field(&g(usize::MAX, 2, vec![], 1.0)),
        Err(FieldError::InvalidGrid { .. })
    ));
    assert!(matches!(
        Ground::plane(f64::NAN),
        Err(FieldError::NonFinite { .. })
    ));
}

#[test]
fn bad_field_parameters() {
    let ball = || Obstacle::ball(v(0.0, 0.0, 0.0), 1.0).unwrap();
    let ok = FieldParams::default();
    let t = v(1.0, 2.0, 3.0);
    assert!(Field::new(ok, t, vec![ball()], None).is_ok());
    for bad in [
        FieldParams { mass: 0.0, ..ok },
        FieldParams { mass: -1.0, ..ok },
        FieldParams {
            damping: -0.1,
            ..ok
        },
        FieldParams {
            attraction_gain: -1.0,
            ..ok
        },
        FieldParams {
            attraction_gain: f64::NAN,
            ..ok
        },
    ] {
        assert!(Field::new(bad, t, vec![ball()], None).is_err(), "{bad:?}");
    }
    assert!(Field::new(ok, v(f64::INFINITY, 0.0, 0.0), vec![], None).is_err());
    for (eps, l, d0) in [
        (30.0, 0.1, 0.0),
        (30.0, 0.1, -5.0),
        (-1.0, 0.1, 30.0),
        (30.0, -0.1, 30.0),
        (f64::NAN, 0.1, 30.0),
    ] {
        assert!(Repulsion::new(eps, l, d0).is_err());
        let rep = Repulsion {
            epsilon: eps,
            decay: l,
            safety_distance: d0,
        };
        assert!(Field::new(ok, t, vec![ball().with_repulsion(rep)], None).is_err());
        let ground = Ground::plane(0.0).unwrap().with_repulsion(rep);
        assert!(Field::new(ok, t, vec![], Some(ground)).is_err());
    }
    // The errors say what is wrong.
    let err = Repulsion::new(30.0, 0.1, 0.0).unwrap_err();
    assert!(err.to_string().contains("safety_distance"), "{err}");
}

/// Hot-path queries take finite positions as a precondition; a non-finite one must still not
/// panic (its answer is meaningless), and the checked queries reject it.
#[test]
fn non_finite_positions_never_panic() {
    let field = crate::common::mixed_field();
    let terrain = Ground::height_field(&HeightGrid {
        rows: 3,
        cols: 4,
        origin: Vector2::new(0.0, 0.0),
        cell_size: 10.0,
        heights: vec![0.0, 1.0, 2.0, 3.0, 1.0, 2.0, 3.0, 4.0, 2.0, 3.0, 4.0, 5.0],
    })
    .unwrap();
    let with_terrain = Field::new(
        FieldParams::default(),
        v(5.0, 5.0, 5.0),
        vec![],
        Some(terrain),
    )
    .unwrap();
    for bad in [
        v(f64::NAN, 1.0, 2.0),
        v(f64::INFINITY, 0.0, 0.0),
        v(0.0, f64::NEG_INFINITY, f64::NAN),
    ] {
        for f in [&field, &with_terrain] {
            let _ = f.acceleration(&bad, &v(0.0, 0.0, 0.0));
            let _ = f.field_and_jacobian(&bad);
            let _ = f.potential(&bad);
            let _ = f.clearance(&bad);
            let _ = f.ground_height(bad.x, bad.y);
            assert!(f.breakdown(&bad, &v(0.0, 0.0, 0.0)).is_err());
            assert!(
                f.segment_is_clear(&bad, &v(0.0, 0.0, 0.0), 1.0, 1e-3)
                    .is_err()
            );
        }
        for o in field.obstacles() {
            let _ = o.proximity(&bad);
        }
    }
    // Finite ends whose distance overflows: an error, not an endless march.
    let far = v(1e308, 1e308, 1e308);
    for f in [&field, &with_terrain] {
        assert!(matches!(
            f.segment_is_clear(&-far, &far, 1.0, 1e-3),
            Err(FieldError::NonFinite {
                what: "segment length",
                ..
            })
        ));
    }
}
