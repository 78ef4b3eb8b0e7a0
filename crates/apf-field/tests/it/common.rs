//! Helpers shared by the test modules: closed forms written independently of the crate.

use apf_field::{Field, FieldParams, Ground, Obstacle, Repulsion};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

pub type V = Vector3<f64>;

pub fn v(x: f64, y: f64, z: f64) -> V {
    Vector3::new(x, y, z)
}

/// Closed-form nearest boundary point and signed distance of a rotated cuboid.
pub fn cuboid_closed_form(c: &V, h: &V, rot: &UnitQuaternion<f64>, p: &V) -> (V, f64) {
    let q = rot.inverse() * (p - c);
    let inside = (0..3).all(|k| q[k].abs() < h[k]);
    let local = if inside {
        // The face with the smallest gap.
        let k = (0..3)
            .min_by(|&a, &b| (h[a] - q[a].abs()).total_cmp(&(h[b] - q[b].abs())))
            .unwrap();
        let mut f = q;
        f[k] = if q[k] < 0.0 { -h[k] } else { h[k] };
        f
    } else {
        V::new(
            q.x.clamp(-h.x, h.x),
            q.y.clamp(-h.y, h.y),
            q.z.clamp(-h.z, h.z),
        )
    };
    let d = (q - local).norm();
    (c + rot * local, if inside { -d } else { d })
}

/// Closed-form nearest boundary point and signed distance of a vertical cylinder.
pub fn cylinder_closed_form(c: &V, r: f64, hh: f64, p: &V) -> (V, f64) {
    let q = p - c;
    let rho = (q.x * q.x + q.y * q.y).sqrt();
    let u = if rho > 0.0 {
        V::new(q.x / rho, q.y / rho, 0.0)
    } else {
        V::x()
    };
    let inside = rho < r && q.z.abs() < hh;
    let local = if inside {
        let side_gap = r - rho;
        let cap_gap = hh - q.z.abs();
        if cap_gap < side_gap {
            V::new(q.x, q.y, hh.copysign(q.z))
        } else {
            V::new(u.x * r, u.y * r, q.z)
        }
    } else {
        let rr = rho.min(r);
        V::new(u.x * rr, u.y * rr, q.z.clamp(-hh, hh))
    };
    let d = (q - local).norm();
    (c + local, if inside { -d } else { d })
}

/// A deterministic pseudo-random sequence in [0, 1).
pub struct Lcg(pub u64);

impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }

    pub fn vec(&mut self, lo: f64, hi: f64) -> V {
        v(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }
}

/// Central differences of a vector function: column k is (f(p + h e_k) - f(p - h e_k)) / 2h.
pub fn central_jacobian(f: impl Fn(&V) -> V, p: &V, h: f64) -> Matrix3<f64> {
    let mut j = Matrix3::zeros();
    for k in 0..3 {
        let mut e = V::zeros();
        e[k] = h;
        j.set_column(k, &((f(&(p + e)) - f(&(p - e))) / (2.0 * h)));
    }
    j
}

/// Central differences of a scalar function.
pub fn central_gradient(f: impl Fn(&V) -> f64, p: &V, h: f64) -> V {
    let mut g = V::zeros();
    for k in 0..3 {
        let mut e = V::zeros();
        e[k] = h;
        g[k] = (f(&(p + e)) - f(&(p - e))) / (2.0 * h);
    }
    g
}

/// A field with one obstacle of each kind plus a plane ground, the repulsion of obstacle i
/// varied so that the parameters matter.
pub fn mixed_field() -> Field {
    let rot = UnitQuaternion::from_euler_angles(0.2, -0.3, 0.7);
    let rep = |i: f64| Repulsion::new(20.0 + 5.0 * i, 0.08 + 0.01 * i, 25.0 + 2.0 * i).unwrap();
    let hull_pts = [
        v(200.0, 20.0, 10.0),
        v(240.0, 25.0, 10.0),
        v(215.0, 60.0, 12.0),
        v(220.0, 35.0, 55.0),
        v(235.0, 50.0, 30.0),
    ];
    let obstacles = vec![
        Obstacle::ball(v(60.0, 60.0, 40.0), 15.0)
            .unwrap()
            .with_repulsion(rep(0.0))
            .with_name("ball"),
        Obstacle::cuboid(v(130.0, 40.0, 30.0), v(20.0, 10.0, 30.0), rot)
            .unwrap()
            .with_repulsion(rep(1.0))
            .with_name("building"),
        Obstacle::cylinder(v(60.0, 150.0, 25.0), 12.0, 25.0)
            .unwrap()
            .with_repulsion(rep(2.0)),
        Obstacle::convex_hull(&hull_pts)
            .unwrap()
            .with_repulsion(rep(3.0)),
        Obstacle::compound(vec![
            apf_field::Part::cuboid(
                v(150.0, 150.0, 20.0),
                v(30.0, 5.0, 20.0),
                UnitQuaternion::identity(),
            )
            .unwrap(),
            apf_field::Part::cuboid(
                v(175.0, 175.0, 20.0),
                v(5.0, 30.0, 20.0),
                UnitQuaternion::identity(),
            )
            .unwrap(),
        ])
        .unwrap()
        .with_repulsion(rep(4.0)),
        box_mesh(v(250.0, 150.0, 30.0), v(15.0, 20.0, 30.0)).with_repulsion(rep(5.0)),
    ];
    Field::new(
        FieldParams {
            attraction_gain: 1.0,
            damping: 0.3,
            mass: 1.5,
        },
        v(300.0, 300.0, 40.0),
        obstacles,
        Some(
            Ground::plane(0.0)
                .unwrap()
                .with_repulsion(Repulsion::new(10.0, 0.2, 15.0).unwrap()),
        ),
    )
    .unwrap()
}

/// The 8 vertices and 12 outward (counter-clockwise seen from outside) triangles of a box.
pub fn box_mesh_data(c: V, h: V) -> (Vec<V>, Vec<[u32; 3]>) {
    let mut verts = Vec::new();
    for i in 0..8u32 {
        let s = |bit: u32| if i & bit == 0 { -1.0 } else { 1.0 };
        verts.push(c + V::new(s(1) * h.x, s(2) * h.y, s(4) * h.z));
    }
    // Vertex index = x_bit + 2 y_bit + 4 z_bit.
    let tris = vec![
        [0, 2, 1],
        [1, 2, 3], // z = -h
        [4, 5, 6],
        [5, 7, 6], // z = +h
        [0, 1, 4],
        [1, 5, 4], // y = -h
        [2, 6, 3],
        [3, 6, 7], // y = +h
        [0, 4, 2],
        [2, 4, 6], // x = -h
        [1, 3, 5],
        [3, 7, 5], // x = +h
    ];
    (verts, tris)
}

pub fn box_mesh(c: V, h: V) -> Obstacle {
    let (verts, tris) = box_mesh_data(c, h);
    Obstacle::mesh(&verts, tris).unwrap()
}
