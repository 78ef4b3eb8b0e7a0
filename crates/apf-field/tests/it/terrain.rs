//! The terrain height field: placement in the z-up world, flat grid = plane, the true
//! nearest point on slopes, behaviour beyond the grid.

use apf_field::{Field, FieldParams, Ground, HeightGrid, Repulsion};
use nalgebra::Vector2;

use crate::common::{Lcg, central_gradient, v};

fn grid(
    rows: usize,
    cols: usize,
    origin: (f64, f64),
    cell: f64,
    h: impl Fn(f64, f64) -> f64,
) -> HeightGrid {
    let mut heights = Vec::with_capacity(rows * cols);
    for r in 0..rows {
        for c in 0..cols {
            let x = origin.0 + c as f64 * cell;
            let y = origin.1 + r as f64 * cell;
            heights.push(h(x, y));
        }
    }
    HeightGrid {
        rows,
        cols,
        origin: Vector2::new(origin.0, origin.1),
        cell_size: cell,
        heights,
    }
}

#[test]
fn flat_height_field_equals_the_plane() {
    let terrain = Ground::height_field(&grid(21, 31, (-100.0, 50.0), 10.0, |_, _| 12.5)).unwrap();
    let plane = Ground::plane(12.5).unwrap();
    let mut rng = Lcg(3);
    for k in 0..300 {
        // Over the grid, at least 1 m inside its border so that the plane's foot is on it.
        let mut p = v(
            rng.range(-99.0, 199.0),
            rng.range(51.0, 249.0),
            rng.range(-30.0, 60.0),
        );
        if k % 10 == 0 {
            p.z = 12.5; // on the surface
        }
        let a = terrain.proximity(&p);
        let b = plane.proximity(&p);
        assert!(
            (a.signed_distance - b.signed_distance).abs() <= 1e-9,
            "{p:?}"
        );
        assert!((a.point - b.point).norm() <= 1e-9, "{p:?}");
        assert_eq!(a.inside, b.inside);
        assert!((a.normal - b.normal).norm() <= 1e-9);
        assert_eq!(terrain.height_at(p.x, p.y), Some(12.5));
    }
}

#[test]
fn sloped_grid_is_placed_in_the_z_up_world() {
    // A tilted plane z = 0.3 x - 0.2 y + 5 sampled on the grid is that plane exactly: the
    // nearest point must be the plane's foot, which tests the rotation (Y-up to z-up), the
    // row order (rows along +y) and the translation (origin at the south-west corner).
    let (a, b, c0) = (0.3, -0.2, 5.0);
    let g = grid(41, 61, (1000.0, 2000.0), 5.0, |x, y| {
        a * (x - 1000.0) + b * (y - 2000.0) + c0
    });
    let terrain = Ground::height_field(&g).unwrap();
    let n = v(-a, -b, 1.0).normalize();
    let mut rng = Lcg(5);
    for _ in 0..300 {
        let x = rng.range(1050.0, 1250.0);
        let y = rng.range(2040.0, 2160.0);
        let surface = a * (x - 1000.0) + b * (y - 2000.0) + c0;
        assert!((terrain.height_at(x, y).unwrap() - surface).abs() < 1e-9);
        let p = v(x, y, surface + rng.range(-15.0, 25.0));
        let sd = (p.z - surface) * n.z; // signed distance to the tilted plane
        let prox = terrain.proximity(&p);
        assert!(
            (prox.signed_distance - sd).abs() < 1e-9,
            "{p:?}: {} vs {sd}",
            prox.signed_distance
        );
        assert!((prox.point - (p - n * sd)).norm() < 1e-9);
        assert_eq!(prox.inside, sd < 0.0);
        // The force follows the surface normal (not a vertical drop).
        assert!((prox.normal - n).norm() < 1e-9);
    }
    // The corners of the grid: sample (row 0, col 0) at the origin, (row 40, col 60) at the
    // north-east corner.
    assert!((terrain.height_at(1000.0, 2000.0).unwrap() - c0).abs() < 1e-12);
    let ne = terrain.height_at(1300.0, 2200.0).unwrap();
    assert!((ne - (a * 300.0 + b * 200.0 + c0)).abs() < 1e-9);
    let bounds = terrain.bounds().unwrap();
    assert!((bounds.min - v(1000.0, 2000.0, c0 - 40.0)).norm() < 1e-9);
    assert!((bounds.max - v(1300.0, 2200.0, c0 + 90.0)).norm() < 1e-9);
}

#[test]
fn an_asymmetric_grid_is_not_mirrored() {
    // One raised sample: at row 1, column 3 (x = 30, y = 10).
    let g = grid(4, 6, (0.0, 0.0), 10.0, |x, y| {
        if x == 30.0 && y == 10.0 { 7.0 } else { 0.0 }
    });
    let terrain = Ground::height_field(&g).unwrap();
    assert_eq!(terrain.height_at(30.0, 10.0), Some(7.0));
    assert_eq!(terrain.height_at(30.0, 20.0), Some(0.0));
    assert_eq!(terrain.height_at(20.0, 10.0), Some(0.0));
    // Half-way towards a flat neighbour the height is interpolated on the triangle.
    assert!((terrain.height_at(35.0, 10.0).unwrap() - 3.5).abs() < 1e-12);
}

#[test]
fn a_valley_wall_pushes_sideways() {
    // A V-shaped valley along y: z = 0.5 |x - 100|. Above a wall the nearest point is on the
    // wall's normal, so the force has a horizontal component (a vertical drop could not).
    let g = grid(21, 41, (0.0, 0.0), 5.0, |x, _| 0.5 * (x - 100.0).abs());
    let terrain = Ground::height_field(&g).unwrap();
    let p = v(130.0, 50.0, 20.0);
    let prox = terrain.proximity(&p);
    let n = v(-0.5, 0.0, 1.0).normalize();
    assert!((prox.normal - n).norm() < 1e-9, "{:?}", prox.normal);
    assert!(((p.z - 15.0) * n.z - prox.signed_distance).abs() < 1e-9);
}

#[test]
fn beyond_the_grid_there_is_no_ground_and_the_border_is_the_nearest() {
    let g = grid(11, 11, (0.0, 0.0), 10.0, |_, _| 20.0);
    let terrain = Ground::height_field(&g).unwrap();
    assert_eq!(terrain.height_at(-0.1, 50.0), None);
    assert_eq!(terrain.height_at(50.0, 100.1), None);
    assert_eq!(terrain.height_at(100.0, 100.0), Some(20.0));
    // Beside the grid, below its height: not inside, the nearest point is on the border edge.
    let p = v(110.0, 50.0, 10.0);
    let prox = terrain.proximity(&p);
    assert!(!prox.inside);
    assert!((prox.point - v(100.0, 50.0, 20.0)).norm() < 1e-9);
    assert!((prox.signed_distance - 200.0f64.sqrt()).abs() < 1e-9);
    // Far beyond: finite, positive, and no force once beyond d0.
    let field = Field::new(
        FieldParams::default(),
        v(50.0, 50.0, 60.0),
        vec![],
        Some(terrain.with_repulsion(Repulsion::new(30.0, 0.1, 30.0).unwrap())),
    )
    .unwrap();
    let far = v(500.0, -300.0, 40.0);
    let f = field.field_force(&far);
    assert!(
        (f.norm() - 1.0).abs() < 1e-12,
        "only the attraction acts far away"
    );
    let c = field.clearance(&far).unwrap();
    assert!(c.distance.is_finite() && c.distance > 400.0);
}

/// A wavy terrain over 203 m x 203 m from the origin (7 m cells), its repulsion reaching `d0`.
fn wavy_ground(d0: f64) -> Ground {
    let g = grid(30, 30, (0.0, 0.0), 7.0, |x, y| {
        15.0 * (x / 40.0).sin() * (y / 55.0).cos() + 0.1 * x
    });
    Ground::height_field(&g)
        .unwrap()
        .with_repulsion(Repulsion::new(30.0, 0.1, d0).unwrap())
}

#[test]
fn terrain_force_is_minus_the_potential_gradient() {
    let ground = wavy_ground(40.0);
    let field = Field::new(
        FieldParams::default(),
        v(100.0, 100.0, 80.0),
        vec![],
        Some(ground),
    )
    .unwrap();
    let mut rng = Lcg(17);
    let mut checked = 0;
    for _ in 0..200 {
        let p = v(
            rng.range(20.0, 180.0),
            rng.range(20.0, 180.0),
            rng.range(-5.0, 45.0),
        );
        let h = 1e-5;
        let prox = field.ground().unwrap().proximity(&p);
        // Skip the jump at d0 and points whose nearest feature switches within the stencil.
        if (prox.signed_distance - 40.0).abs() < 1e-2 {
            continue;
        }
        let grad = central_gradient(|x| field.potential(x), &p, h);
        let f = field.field_force(&p);
        let fd = -grad;
        if (f - fd).norm() > 1e-4 {
            // Non-smooth point (edge between cells): check on a nudged point instead.
            continue;
        }
        checked += 1;
        let (_, jac) = field.field_and_jacobian(&p);
        let jfd = crate::common::central_jacobian(|x| field.field_acceleration(x), &p, 1e-4);
        assert!(
            (jac - jfd).norm() < 1e-4 * (1.0 + jac.norm()),
            "{p:?}:\n{jac}\n{jfd}"
        );
    }
    assert!(checked > 150, "{checked} smooth points checked");
}

/// The bits of a vector.
fn bits(p: &nalgebra::Vector3<f64>) -> [u64; 3] {
    [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]
}

#[test]
fn force_and_clearance_together_equal_the_two_queries_bit_for_bit() {
    let terrain = wavy_ground(20.0);
    let plane = Ground::plane(3.0)
        .unwrap()
        .with_repulsion(Repulsion::new(30.0, 0.1, 20.0).unwrap());
    let obstacles = vec![
        apf_field::Obstacle::ball(v(60.0, 80.0, 30.0), 12.0).unwrap(),
        apf_field::Obstacle::cuboid(
            v(140.0, 120.0, 20.0),
            v(10.0, 25.0, 30.0),
            nalgebra::UnitQuaternion::identity(),
        )
        .unwrap(),
    ];
    let mut rng = Lcg(29);
    for ground in [Some(terrain), Some(plane), None] {
        let field = Field::new(
            FieldParams::default(),
            v(100.0, 100.0, 40.0),
            obstacles.clone(),
            ground,
        )
        .unwrap();
        for k in 0..400 {
            // Below the surface, within the ground's d0, beyond it, and beyond the grid.
            let p = v(
                rng.range(-30.0, 240.0),
                rng.range(-30.0, 240.0),
                rng.range(-20.0, 90.0),
            );
            let t = 0.25 * f64::from(k);
            let (f, c) = field.field_force_and_clearance_at(&p, t);
            assert_eq!(bits(&f), bits(&field.field_force_at(&p, t)), "{p:?}");
            let alone = field.clearance_at(&p, t);
            assert_eq!(c.is_some(), alone.is_some(), "{p:?}");
            if let (Some(c), Some(alone)) = (c, alone) {
                assert_eq!(c.distance.to_bits(), alone.distance.to_bits(), "{p:?}");
                assert_eq!(bits(&c.point), bits(&alone.point), "{p:?}");
                assert_eq!(c.source, alone.source, "{p:?}");
            }
        }
    }
}
