//! Nearest points and signed distances against closed forms.

use apf_field::{Obstacle, Part, ShapeKind, rotation_from_rpy_degrees};
use nalgebra::UnitQuaternion;

use crate::common::{Lcg, V, box_mesh, box_mesh_data, cuboid_closed_form, cylinder_closed_form, v};

const TOL: f64 = 1e-9;

fn assert_close(a: &V, b: &V, tol: f64, what: &str) {
    assert!((a - b).norm() <= tol, "{what}: {a:?} vs {b:?}");
}

/// Points around a box of half extents `h` in its own frame: faces, edges, corners, inside,
/// on the surface.
fn probe_points_local(h: &V) -> Vec<V> {
    let mut pts = Vec::new();
    for sx in [-1.7, -1.0, -0.4, 0.0, 0.3, 1.0, 1.6] {
        for sy in [-1.5, -1.0, -0.2, 0.5, 1.0, 1.8] {
            for sz in [-1.9, -1.0, -0.6, 0.1, 1.0, 1.3] {
                pts.push(v(sx * h.x, sy * h.y, sz * h.z));
            }
        }
    }
    pts
}

#[test]
fn ball_equals_closed_form_outside_on_and_inside() {
    let c = v(10.0, -5.0, 30.0);
    let r = 7.5;
    let ball = Obstacle::ball(c, r).unwrap();
    assert_eq!(ball.kind(), ShapeKind::Ball);
    let mut rng = Lcg(7);
    for k in 0..400 {
        let dir = (rng.vec(-1.0, 1.0) + v(1e-3, 0.0, 0.0)).normalize();
        // Far outside, just outside, on the surface, inside, near the centre.
        let rho = [30.0, 8.0, r, 4.0, 0.01][k % 5];
        let p = c + dir * rho;
        let prox = ball.proximity(&p);
        assert!((prox.signed_distance - (rho - r)).abs() <= TOL, "rho {rho}");
        assert_close(&prox.point, &(c + dir * r), 1e-9, "ball nearest point");
        if (rho - r).abs() > 1e-9 {
            assert_eq!(prox.inside, rho < r);
        } else {
            assert!(prox.signed_distance.abs() < 1e-9);
        }
        // The force direction is radial, outward.
        assert_close(&prox.normal, &dir, 1e-9, "ball normal");
    }
    // At the centre: a finite, unit direction and the full depth.
    let prox = ball.proximity(&c);
    assert!(prox.inside && (prox.signed_distance + r).abs() <= TOL);
    assert!((prox.normal.norm() - 1.0).abs() <= 1e-12);
}

#[test]
fn rotated_cuboid_equals_closed_form_at_faces_edges_corners_inside() {
    let c = v(100.0, 50.0, 20.0);
    let h = v(20.0, 8.0, 15.0);
    let rot = rotation_from_rpy_degrees(10.0, -25.0, 30.0).unwrap();
    let cuboid = Obstacle::cuboid(c, h, rot).unwrap();
    for q in probe_points_local(&h) {
        let p = c + rot * q;
        let (point, sd) = cuboid_closed_form(&c, &h, &rot, &p);
        let prox = cuboid.proximity(&p);
        assert!(
            (prox.signed_distance - sd).abs() <= TOL,
            "local {q:?}: {} vs {sd}",
            prox.signed_distance
        );
        assert_close(&prox.point, &point, 1e-9, "cuboid nearest point");
        if sd.abs() > 1e-9 {
            assert_eq!(prox.inside, sd < 0.0, "inside flag at {q:?}");
        }
        // The force direction is from the nearest point to p outside, the way out inside.
        if sd.abs() > 1e-9 {
            let expect = (p - point) / sd;
            assert_close(&prox.normal, &expect, 1e-9, "cuboid normal");
        } else {
            assert!((prox.normal.norm() - 1.0).abs() < 1e-12);
        }
    }
    // The world AABB of the rotated box holds all eight corners.
    let b = cuboid.bounds();
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                let corner = c + rot * v(sx * h.x, sy * h.y, sz * h.z);
                assert!(b.inflated(1e-9).contains(&corner));
            }
        }
    }
}

#[test]
fn vertical_cylinder_equals_closed_form_side_caps_rims_inside() {
    let c = v(-40.0, 15.0, 25.0);
    let (r, hh) = (6.0, 25.0);
    let cyl = Obstacle::cylinder(c, r, hh).unwrap();
    let mut pts = Vec::new();
    for rad in [0.0, 2.0, 5.0, 6.0, 6.5, 12.0] {
        for ang in [0.0, 0.9, 2.5, 4.0] {
            for z in [-40.0, -25.0, -24.0, -3.0, 0.0, 10.0, 24.5, 25.0, 31.0] {
                pts.push(c + v(rad * f64::cos(ang), rad * f64::sin(ang), z));
            }
        }
    }
    for p in pts {
        let (point, sd) = cylinder_closed_form(&c, r, hh, &p);
        let prox = cyl.proximity(&p);
        assert!(
            (prox.signed_distance - sd).abs() <= TOL,
            "{p:?}: {} vs {sd}",
            prox.signed_distance
        );
        let rho = (p.x - c.x).hypot(p.y - c.y);
        let tie = sd < 0.0 && ((r - rho) - (hh - (p.z - c.z).abs())).abs() < 1e-9;
        let on_axis = rho == 0.0 && sd < 0.0 && (prox.point.z - p.z).abs() < 1e-12;
        if tie || on_axis {
            // Equidistant from a cap and the side, or on the axis nearer the side: several
            // boundary points are nearest; the answer must be one of them.
            assert!(((prox.point - p).norm() + sd).abs() < 1e-9);
        } else {
            assert_close(&prox.point, &point, 1e-9, "cylinder nearest point");
        }
        if sd.abs() > 1e-9 {
            assert_eq!(prox.inside, sd < 0.0);
            assert_close(
                &prox.normal,
                &((p - prox.point) / sd),
                1e-9,
                "cylinder normal",
            );
        }
    }
    // Vertical: the box spans z in c.z +- hh and the radius in x and y.
    let b = cyl.bounds();
    assert_close(&b.min, &(c - v(r, r, hh)), 1e-12, "cylinder min");
    assert_close(&b.max, &(c + v(r, r, hh)), 1e-12, "cylinder max");
}

#[test]
fn convex_hull_of_box_corners_equals_the_cuboid() {
    let c = v(5.0, 6.0, 7.0);
    let h = v(3.0, 4.0, 5.0);
    let mut corners = Vec::new();
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                corners.push(c + v(sx * h.x, sy * h.y, sz * h.z));
            }
        }
    }
    // An interior point does not change the hull.
    corners.push(c);
    let hull = Obstacle::convex_hull(&corners).unwrap();
    assert_eq!(hull.kind(), ShapeKind::ConvexHull);
    let id = UnitQuaternion::identity();
    for q in probe_points_local(&h) {
        let p = c + q;
        let (point, sd) = cuboid_closed_form(&c, &h, &id, &p);
        let prox = hull.proximity(&p);
        assert!(
            (prox.signed_distance - sd).abs() <= 1e-7,
            "{q:?}: {} vs {sd}",
            prox.signed_distance
        );
        assert_close(&prox.point, &point, 1e-7, "hull nearest point");
        assert_eq!(prox.inside, sd < -1e-9 || (sd < 0.0 && prox.inside));
    }
}

#[test]
fn compound_is_the_minimum_over_its_parts_with_one_force() {
    let id = UnitQuaternion::identity();
    let a = Part::cuboid(v(0.0, 0.0, 10.0), v(30.0, 5.0, 10.0), id).unwrap();
    let b = Part::cuboid(v(25.0, 25.0, 10.0), v(5.0, 30.0, 10.0), id).unwrap();
    let ball = Part::ball(v(-40.0, 0.0, 10.0), 8.0).unwrap();
    let parts = vec![a.clone(), b.clone(), ball.clone()];
    let compound = Obstacle::compound(parts.clone()).unwrap();
    assert_eq!(compound.kind(), ShapeKind::Compound);
    let mut rng = Lcg(11);
    for _ in 0..500 {
        let p = v(
            rng.range(-70.0, 70.0),
            rng.range(-30.0, 80.0),
            rng.range(-10.0, 40.0),
        );
        let part_min = parts
            .iter()
            .map(|q| q.proximity(&p).signed_distance)
            .fold(f64::INFINITY, f64::min);
        let prox = compound.proximity(&p);
        assert!((prox.signed_distance - part_min).abs() <= 1e-12);
        // The nearest point belongs to the part that is nearest.
        let nearest = parts
            .iter()
            .map(|q| q.proximity(&p))
            .min_by(|x, y| x.signed_distance.total_cmp(&y.signed_distance))
            .unwrap();
        assert_close(&prox.point, &nearest.point, 1e-12, "compound nearest point");
    }
    // One force: in the concave corner of the L the compound pushes once, along its nearest
    // point, while the parts summed would push twice.
    let field = apf_field::Field::new(
        apf_field::FieldParams {
            attraction_gain: 0.0,
            damping: 0.0,
            mass: 1.0,
        },
        v(0.0, 0.0, 0.0),
        vec![compound.clone()],
        None,
    )
    .unwrap();
    let p = v(10.0, 12.0, 10.0);
    let f = field.field_force(&p);
    let rep = compound.repulsion();
    let prox = compound.proximity(&p);
    assert_close(
        &f,
        &(prox.normal * rep.magnitude(&prox)),
        1e-12,
        "one compound force",
    );
    let summed: V = [a, b].iter().map(|q| rep.force(&q.proximity(&p))).sum();
    assert!(
        (summed - f).norm() > 0.1,
        "the parts' sum differs from the single force"
    );
}

#[test]
fn mesh_of_a_box_equals_the_cuboid() {
    let c = v(-20.0, 40.0, 12.0);
    let h = v(10.0, 6.0, 12.0);
    let mesh = box_mesh(c, h);
    assert_eq!(mesh.kind(), ShapeKind::Mesh);
    let cuboid = Obstacle::cuboid(c, h, UnitQuaternion::identity()).unwrap();
    for q in probe_points_local(&h) {
        let p = c + q;
        let a = mesh.proximity(&p);
        let b = cuboid.proximity(&p);
        assert!(
            (a.signed_distance - b.signed_distance).abs() <= TOL,
            "{q:?}: mesh {} vs cuboid {}",
            a.signed_distance,
            b.signed_distance
        );
        assert_eq!(a.inside, b.inside, "inside flag at {q:?}");
        if b.signed_distance > 0.0 {
            // Outside a convex solid the nearest point is unique.
            assert_close(&a.point, &b.point, 1e-9, "mesh nearest point");
            assert_close(&a.normal, &b.normal, 1e-9, "mesh normal");
        } else if b.signed_distance < 0.0 {
            // Inside, equidistant faces may tie: the mesh's answer is a face at that depth.
            assert!(((a.point - p).norm() + b.signed_distance).abs() < 1e-9);
            assert!((a.normal.norm() - 1.0).abs() < 1e-12);
            assert!((a.normal.dot(&(a.point - p)) + b.signed_distance).abs() < 1e-9);
        }
    }
    // A rotated box mesh equals the rotated cuboid as well.
    let rot = rotation_from_rpy_degrees(20.0, 5.0, -40.0).unwrap();
    let (verts, tris) = box_mesh_data(v(0.0, 0.0, 0.0), h);
    let verts: Vec<V> = verts.iter().map(|x| c + rot * x).collect();
    let mesh = Obstacle::mesh(&verts, tris).unwrap();
    for q in probe_points_local(&h) {
        let p = c + rot * q;
        let (point, sd) = cuboid_closed_form(&c, &h, &rot, &p);
        let a = mesh.proximity(&p);
        assert!((a.signed_distance - sd).abs() <= TOL, "rotated {q:?}");
        if sd > 0.0 {
            assert_close(&a.point, &point, 1e-9, "rotated mesh point");
        }
        if sd.abs() > 1e-9 {
            assert_eq!(a.inside, sd < 0.0);
        }
    }
}

#[test]
fn non_convex_mesh_inside_test_is_right_in_the_notch() {
    // An L-shaped prism: the notch (outside) and the arms (inside) are told apart.
    let outline = [
        (0.0, 0.0),
        (20.0, 0.0),
        (20.0, 8.0),
        (8.0, 8.0),
        (8.0, 20.0),
        (0.0, 20.0),
    ];
    let n = u32::try_from(outline.len()).unwrap();
    let mut verts = Vec::new();
    for z in [0.0, 10.0] {
        for &(x, y) in &outline {
            verts.push(v(x, y, z));
        }
    }
    let mut tris = Vec::new();
    // Bottom (facing -z) and top (facing +z) as fans from vertex 0: the outline is
    // counter-clockwise seen from +z and the fan from vertex 0 stays inside the L.
    for i in 1..n - 1 {
        tris.push([0, i + 1, i]);
        tris.push([n, n + i, n + i + 1]);
    }
    for i in 0..n {
        let j = (i + 1) % n;
        tris.push([i, j, n + j]);
        tris.push([i, n + j, n + i]);
    }
    let mesh = Obstacle::mesh(&verts, tris).unwrap();
    // In the notch, 6 m from both inner faces (a convex hull would call it inside).
    let notch = mesh.proximity(&v(14.0, 14.0, 5.0));
    assert!(!notch.inside);
    assert!((notch.signed_distance - 6.0).abs() < 1e-9);
    // Beyond the reflex edge's corner region: nearest is the edge at (8, 8).
    let corner = mesh.proximity(&v(12.0, 12.0, 5.0));
    assert!(!corner.inside && (corner.signed_distance - 4.0).abs() < 1e-9);
    let arm = mesh.proximity(&v(15.0, 4.0, 5.0));
    assert!(arm.inside);
    assert!((arm.signed_distance + 4.0).abs() < 1e-9);
}

#[test]
fn roll_pitch_yaw_convention() {
    // R = Rz(yaw) Ry(pitch) Rx(roll): roll 90 degrees turns +y into +z, yaw 90 turns +x into +y.
    let roll = rotation_from_rpy_degrees(90.0, 0.0, 0.0).unwrap();
    assert_close(&(roll * v(0.0, 1.0, 0.0)), &v(0.0, 0.0, 1.0), 1e-12, "roll");
    let yaw = rotation_from_rpy_degrees(0.0, 0.0, 90.0).unwrap();
    assert_close(&(yaw * v(1.0, 0.0, 0.0)), &v(0.0, 1.0, 0.0), 1e-12, "yaw");
    let pitch = rotation_from_rpy_degrees(0.0, 90.0, 0.0).unwrap();
    assert_close(
        &(pitch * v(0.0, 0.0, 1.0)),
        &v(1.0, 0.0, 0.0),
        1e-12,
        "pitch",
    );
    // Roll is applied first, then yaw: +y -> +z (roll) -> +z (yaw keeps z).
    let both = rotation_from_rpy_degrees(90.0, 0.0, 90.0).unwrap();
    assert_close(
        &(both * v(0.0, 1.0, 0.0)),
        &v(0.0, 0.0, 1.0),
        1e-12,
        "roll then yaw",
    );
    // A building 20 m long along its x, yawed 90 degrees, is long along the world's y.
    let b = Obstacle::cuboid(v(0.0, 0.0, 5.0), v(10.0, 2.0, 5.0), yaw)
        .unwrap()
        .bounds();
    assert_close(&b.min, &v(-2.0, -10.0, 0.0), 1e-9, "yawed min");
    assert_close(&b.max, &v(2.0, 10.0, 10.0), 1e-9, "yawed max");
}
