//! Convex parts: ball, cuboid, vertical cylinder and convex hull, each a parry3d shape with a
//! pose. A convex part is an obstacle on its own or a part of a compound obstacle.
//!
//! Nearest points and inside flags come from parry's point projection in the part's local
//! frame; the force direction `n` and its derivative `dn/dp` come from the feature of the part
//! the projection lands on (face, edge, vertex, curved side), written out below per shape.

use std::cmp::Ordering;

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{Ball, ConvexPolyhedron, Cuboid, Cylinder};

use crate::convert::{to_na, to_parry};
use crate::error::{FieldError, finite, finite_vec, positive};
use crate::params::{Proximity, outer};

/// Relative size below which a distance counts as zero (the point is on the surface).
const REL_TINY: f64 = 1e-12;

/// An axis-aligned bounding box in the world frame (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// The corner with the smallest coordinates.
    pub min: Vector3<f64>,
    /// The corner with the largest coordinates.
    pub max: Vector3<f64>,
}

impl Bounds {
    /// The smallest box holding both.
    #[must_use]
    pub fn union(&self, other: &Bounds) -> Bounds {
        Bounds {
            min: self.min.inf(&other.min),
            max: self.max.sup(&other.max),
        }
    }

    /// The box grown by `margin` on every side.
    #[must_use]
    pub fn inflated(&self, margin: f64) -> Bounds {
        let m = Vector3::repeat(margin);
        Bounds {
            min: self.min - m,
            max: self.max + m,
        }
    }

    /// Whether `p` lies in the closed box.
    pub fn contains(&self, p: &Vector3<f64>) -> bool {
        (0..3).all(|k| p[k] >= self.min[k] && p[k] <= self.max[k])
    }
}

/// A rotation from roll, pitch and yaw in radians: `R = Rz(yaw) Ry(pitch) Rx(roll)`, i.e. roll
/// about the world x axis first, then pitch about y, then yaw about z (nalgebra's
/// `UnitQuaternion::from_euler_angles`).
///
/// # Errors
/// [`FieldError::NonFinite`] for a non-finite angle.
pub fn rotation_from_rpy(
    roll: f64,
    pitch: f64,
    yaw: f64,
) -> Result<UnitQuaternion<f64>, FieldError> {
    finite("roll", roll)?;
    finite("pitch", pitch)?;
    finite("yaw", yaw)?;
    Ok(UnitQuaternion::from_euler_angles(roll, pitch, yaw))
}

/// As [`rotation_from_rpy`] with the angles in degrees (the scenario files' unit).
///
/// # Errors
/// [`FieldError::NonFinite`] for a non-finite angle.
pub fn rotation_from_rpy_degrees(
    roll: f64,
    pitch: f64,
    yaw: f64,
) -> Result<UnitQuaternion<f64>, FieldError> {
    rotation_from_rpy(roll.to_radians(), pitch.to_radians(), yaw.to_radians())
}

/// A convex hull with its face planes (outward unit normal `n_f`, offset `n_f . x = o_f`).
#[derive(Debug, Clone)]
struct Hull {
    poly: ConvexPolyhedron,
    planes: Vec<(Vector3<f64>, f64)>,
    /// The hull's diameter (m), the scale of its tolerances.
    size: f64,
    bounds: Bounds,
}

#[derive(Debug, Clone)]
enum Geometry {
    Ball(Ball),
    Cuboid(Cuboid),
    /// parry's cylinder, axis along the local +Y, placed with local +Y along world +Z.
    Cylinder(Cylinder),
    /// Stored in world coordinates (identity pose).
    Hull(Box<Hull>),
}

/// The kind of a convex part.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PartKind {
    /// A ball.
    Ball,
    /// A cuboid with any rotation.
    Cuboid,
    /// A cylinder with a vertical axis.
    Cylinder,
    /// The convex hull of a point set.
    ConvexHull,
}

/// A convex shape with a pose (world frame, z up): an obstacle on its own or a part of a
/// compound obstacle.
#[derive(Debug, Clone)]
pub struct Part {
    iso: Isometry3<f64>,
    rot: Matrix3<f64>,
    geom: Geometry,
}

/// A nearest-point relation in a part's local frame.
struct Local {
    point: Vector3<f64>,
    signed_distance: f64,
    inside: bool,
    normal: Vector3<f64>,
    jac: Matrix3<f64>,
}

/// `sign(x)` with `sign(0) = +1`.
fn sign(x: f64) -> f64 {
    if x < 0.0 { -1.0 } else { 1.0 }
}

impl Part {
    /// A ball of centre `center` and radius `radius` (m).
    ///
    /// # Errors
    /// [`FieldError`] for a non-finite centre or a radius that is not finite and `> 0`.
    pub fn ball(center: Vector3<f64>, radius: f64) -> Result<Self, FieldError> {
        finite_vec("ball center", &center)?;
        positive("ball radius", radius)?;
        Ok(Self::placed(
            center,
            UnitQuaternion::identity(),
            Geometry::Ball(Ball::new(radius)),
        ))
    }

    /// A cuboid of centre `center`, half extents `half_extents` (m, along its own axes) and
    /// orientation `rotation` (body to world; see [`rotation_from_rpy_degrees`]).
    ///
    /// # Errors
    /// [`FieldError`] for a non-finite value or a half extent that is not `> 0`.
    pub fn cuboid(
        center: Vector3<f64>,
        half_extents: Vector3<f64>,
        rotation: UnitQuaternion<f64>,
    ) -> Result<Self, FieldError> {
        finite_vec("cuboid center", &center)?;
        for &h in half_extents.iter() {
            positive("cuboid half extent", h)?;
        }
        for &c in rotation.coords.iter() {
            finite("cuboid rotation", c)?;
        }
        let cuboid = Cuboid::new(to_parry(&half_extents));
        Ok(Self::placed(center, rotation, Geometry::Cuboid(cuboid)))
    }

    /// A cylinder with a vertical axis: centre `center`, radius `radius`, half height
    /// `half_height` (m); it spans `z` in `center.z +- half_height`.
    ///
    /// # Errors
    /// [`FieldError`] for a non-finite value or a radius or half height that is not `> 0`.
    pub fn cylinder(
        center: Vector3<f64>,
        radius: f64,
        half_height: f64,
    ) -> Result<Self, FieldError> {
        finite_vec("cylinder center", &center)?;
        positive("cylinder radius", radius)?;
        positive("cylinder half_height", half_height)?;
        // parry's cylinder axis is its local +Y; a +90 degree turn about x carries it to +Z.
        let up = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
        Ok(Self::placed(
            center,
            up,
            Geometry::Cylinder(Cylinder::new(half_height, radius)),
        ))
    }

    /// The convex hull of `points` (world frame, m).
    ///
    /// # Errors
    /// [`FieldError::NonFinite`] for a non-finite coordinate, [`FieldError::DegenerateHull`]
    /// for fewer than four points or points that do not span a solid (all on a plane, a line
    /// or a point).
    pub fn convex_hull(points: &[Vector3<f64>]) -> Result<Self, FieldError> {
        for p in points {
            finite_vec("convex hull point", p)?;
        }
        if points.len() < 4 {
            return Err(FieldError::DegenerateHull {
                reason: format!("{} points; a solid needs at least 4", points.len()),
            });
        }
        let mut bounds = Bounds {
            min: points[0],
            max: points[0],
        };
        for p in points {
            bounds = bounds.union(&Bounds { min: *p, max: *p });
        }
        let size = (bounds.max - bounds.min).norm();
        let parry_points: Vec<_> = points.iter().map(to_parry).collect();
        let poly = ConvexPolyhedron::from_convex_hull(&parry_points).ok_or_else(|| {
            FieldError::DegenerateHull {
                reason: "the points do not span a solid".to_owned(),
            }
        })?;
        let verts: Vec<Vector3<f64>> = poly.points().iter().map(|v| to_na(*v)).collect();
        let adj = poly.vertices_adj_to_face();
        let mut planes = Vec::with_capacity(poly.faces().len());
        let mut volume = 0.0;
        for face in poly.faces() {
            let n = to_na(face.normal);
            let first = face.first_vertex_or_edge as usize;
            let count = face.num_vertices_or_edges as usize;
            let ids = &adj[first..first + count];
            let a = verts[ids[0] as usize];
            planes.push((n, n.dot(&a)));
            for w in ids[1..].windows(2) {
                let (b, c) = (verts[w[0] as usize], verts[w[1] as usize]);
                volume += a.dot(&b.cross(&c)) / 6.0;
            }
        }
        if planes.len() < 4
            || volume.abs().partial_cmp(&(1e-9 * size * size * size)) != Some(Ordering::Greater)
        {
            return Err(FieldError::DegenerateHull {
                reason: format!("the hull has no volume (diameter {size} m)"),
            });
        }
        Ok(Self {
            iso: Isometry3::identity(),
            rot: Matrix3::identity(),
            geom: Geometry::Hull(Box::new(Hull {
                poly,
                planes,
                size,
                bounds,
            })),
        })
    }

    fn placed(center: Vector3<f64>, rotation: UnitQuaternion<f64>, geom: Geometry) -> Self {
        let iso = Isometry3::from_parts(Translation3::from(center), rotation);
        Self {
            rot: *rotation.to_rotation_matrix().matrix(),
            iso,
            geom,
        }
    }

    /// The kind of this part.
    pub fn kind(&self) -> PartKind {
        match self.geom {
            Geometry::Ball(_) => PartKind::Ball,
            Geometry::Cuboid(_) => PartKind::Cuboid,
            Geometry::Cylinder(_) => PartKind::Cylinder,
            Geometry::Hull(_) => PartKind::ConvexHull,
        }
    }

    /// The world-frame bounding box.
    pub fn bounds(&self) -> Bounds {
        let c = self.iso.translation.vector;
        let half = match &self.geom {
            Geometry::Ball(b) => Vector3::repeat(b.radius),
            Geometry::Cuboid(q) => self.rot.abs() * to_na(q.half_extents),
            Geometry::Cylinder(y) => Vector3::new(y.radius, y.radius, y.half_height),
            Geometry::Hull(h) => return h.bounds,
        };
        Bounds {
            min: c - half,
            max: c + half,
        }
    }

    /// The nearest point of the part's boundary to `p`, the signed distance, the inside flag,
    /// the force direction and its derivative (see [`Proximity`]).
    pub fn proximity(&self, p: &Vector3<f64>) -> Proximity {
        self.proximity_opt(p, true)
    }

    /// As [`Part::proximity`]; without `jacobian` the `normal_jacobian` is left zero.
    pub(crate) fn proximity_opt(&self, p: &Vector3<f64>, jacobian: bool) -> Proximity {
        let t = self.iso.translation.vector;
        let q = self.rot.tr_mul(&(p - t));
        let local = match &self.geom {
            Geometry::Ball(b) => ball_local(*b, &q),
            Geometry::Cuboid(c) => cuboid_local(c, &q),
            Geometry::Cylinder(c) => cylinder_local(c, &q),
            Geometry::Hull(h) => hull_local(h, &q),
        };
        Proximity {
            point: self.rot * local.point + t,
            signed_distance: local.signed_distance,
            inside: local.inside,
            normal: self.rot * local.normal,
            normal_jacobian: if jacobian {
                self.rot * local.jac * self.rot.transpose()
            } else {
                Matrix3::zeros()
            },
        }
    }

    /// A sphere (centre, radius) holding the part.
    pub(crate) fn bounding_sphere(&self) -> (Vector3<f64>, f64) {
        let c = self.iso.translation.vector;
        match &self.geom {
            Geometry::Ball(b) => (c, b.radius),
            Geometry::Cuboid(q) => (c, to_na(q.half_extents).norm()),
            Geometry::Cylinder(y) => (c, y.radius.hypot(y.half_height)),
            Geometry::Hull(h) => {
                let centre = (h.bounds.min + h.bounds.max) / 2.0;
                let r = h
                    .poly
                    .points()
                    .iter()
                    .map(|v| (to_na(*v) - centre).norm())
                    .fold(0.0, f64::max);
                (centre, r)
            }
        }
    }
}

/// Ball of radius `r` at the origin: `n = q/|q|`, `dn/dq = (I - n n')/|q|` inside and out.
/// At the centre the way out is taken as +z (world +z for a ball) and `dn/dq` as 0.
fn ball_local(ball: Ball, q: &Vector3<f64>) -> Local {
    let r = ball.radius;
    let rho = q.norm();
    if rho <= REL_TINY * r {
        let n = Vector3::z();
        return Local {
            point: n * r,
            signed_distance: -r,
            inside: true,
            normal: n,
            jac: Matrix3::zeros(),
        };
    }
    let proj = ball.project_local_point(to_parry(q), false);
    let point = to_na(proj.point);
    let n = q / rho;
    let sd = rho - r;
    Local {
        point,
        signed_distance: sd,
        inside: sd < 0.0,
        normal: n,
        jac: (Matrix3::identity() - outer(&n)) / rho,
    }
}

/// Cuboid of half extents `h`: outside, with `m = (q - q~)/d` and `P` the projector on the
/// axes where `|q_k| > h_k`, `dn/dq = (P - m m')/d` (0 beside a face, the edge and vertex
/// curvatures otherwise). Inside, the nearest face's normal, `dn/dq = 0`.
fn cuboid_local(c: &Cuboid, q: &Vector3<f64>) -> Local {
    let h = to_na(c.half_extents);
    let proj = c.project_local_point(to_parry(q), false);
    let point = to_na(proj.point);
    let diff = q - point;
    let d = diff.norm();
    let tiny = REL_TINY * h.max();
    if d > tiny && proj.is_inside {
        Local {
            point,
            signed_distance: -d,
            inside: true,
            normal: -diff / d,
            jac: Matrix3::zeros(),
        }
    } else if d > tiny {
        let m = diff / d;
        let mut p = Matrix3::zeros();
        for k in 0..3 {
            if q[k].abs() > h[k] {
                p[(k, k)] = 1.0;
            }
        }
        Local {
            point,
            signed_distance: d,
            inside: false,
            normal: m,
            jac: (p - outer(&m)) / d,
        }
    } else {
        // On the surface: the outward normal of the face reached first.
        let k = (0..3)
            .max_by(|&a, &b| (q[a].abs() - h[a]).total_cmp(&(q[b].abs() - h[b])))
            .unwrap_or(2);
        let mut n = Vector3::zeros();
        n[k] = sign(q[k]);
        Local {
            point,
            signed_distance: 0.0,
            inside: false,
            normal: n,
            jac: Matrix3::zeros(),
        }
    }
}

/// Cylinder of radius `R`, half height `H`, axis local +Y. With `u` the radial unit vector,
/// `r` the radial distance and `t = y x u` the tangent of the circles around the axis:
/// side `dn/dq = t t'/r`; caps 0; beside a rim (outside, beyond both the side and a cap)
/// `dn/dq = (I - m m' - t t')/d + (a/(d r)) t t'` with `a = r - R` the radial excess
/// (the distance-to-a-circle Hessian).
fn cylinder_local(c: &Cylinder, q: &Vector3<f64>) -> Local {
    let (rr, hh) = (c.radius, c.half_height);
    let tiny = REL_TINY * rr.max(hh);
    let proj = c.project_local_point(to_parry(q), false);
    let point = to_na(proj.point);
    let diff = q - point;
    let d = diff.norm();
    let w = Vector3::new(q.x, 0.0, q.z);
    let r = w.norm();
    let (u, side_jac) = if r > tiny {
        let u = w / r;
        let t = Vector3::new(-u.z, 0.0, u.x);
        (u, outer(&t) / r)
    } else {
        (Vector3::x(), Matrix3::zeros())
    };
    let a = r - rr;
    let b = q.y.abs() - hh;
    let cap_n = Vector3::new(0.0, sign(q.y), 0.0);
    if d > tiny && proj.is_inside {
        // parry picks the cap only when it is strictly nearer than the side.
        let on_cap = (point.y.abs() - hh).abs() <= tiny && -b < -a;
        Local {
            point,
            signed_distance: -d,
            inside: true,
            normal: -diff / d,
            jac: if on_cap { Matrix3::zeros() } else { side_jac },
        }
    } else if d > tiny {
        let m = diff / d;
        let jac = if a > 0.0 && b > 0.0 {
            let t = Vector3::new(-u.z, 0.0, u.x);
            (Matrix3::identity() - outer(&m) - outer(&t)) / d + outer(&t) * (a / (d * r))
        } else if a > 0.0 {
            side_jac
        } else {
            Matrix3::zeros()
        };
        Local {
            point,
            signed_distance: d,
            inside: false,
            normal: m,
            jac,
        }
    } else {
        let (normal, jac) = if b >= a {
            (cap_n, Matrix3::zeros())
        } else {
            (u, side_jac)
        };
        Local {
            point,
            signed_distance: 0.0,
            inside: false,
            normal,
            jac,
        }
    }
}

/// Convex hull: outside, parry's GJK projection; the faces whose planes hold the nearest
/// point say the feature (one face: `dn/dq = 0`; two: an edge of tangent `t = n1 x n2`,
/// `(I - m m' - t t')/d`; three or more: a vertex, `(I - m m')/d`). Inside, the nearest face
/// plane (for a convex solid the nearest boundary point of an interior point is the foot on
/// the nearest face plane), `dn/dq = 0`.
fn hull_local(h: &Hull, q: &Vector3<f64>) -> Local {
    let tiny = REL_TINY * h.size;
    let (k, worst) = h
        .planes
        .iter()
        .enumerate()
        .map(|(i, (n, o))| (i, n.dot(q) - o))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((0, 0.0));
    let nk = h.planes[k].0;
    if worst < -tiny {
        return Local {
            point: q - nk * worst,
            signed_distance: worst,
            inside: true,
            normal: nk,
            jac: Matrix3::zeros(),
        };
    }
    let proj = h.poly.project_local_point(to_parry(q), true);
    let point = to_na(proj.point);
    let diff = q - point;
    let d = diff.norm();
    if proj.is_inside || d <= tiny {
        return Local {
            point: q - nk * worst,
            signed_distance: 0.0,
            inside: false,
            normal: nk,
            jac: Matrix3::zeros(),
        };
    }
    let m = diff / d;
    let tol = 1e-7 * h.size;
    let mut active = [Vector3::zeros(); 3];
    let mut count = 0;
    for (n, o) in &h.planes {
        if (n.dot(&point) - o).abs() <= tol {
            if count < 3 {
                active[count] = *n;
            }
            count += 1;
        }
    }
    let jac = match count {
        0 | 1 => Matrix3::zeros(),
        2 => {
            let t = active[0].cross(&active[1]);
            let tn = t.norm();
            if tn > 1e-12 {
                let t = t / tn;
                (Matrix3::identity() - outer(&m) - outer(&t)) / d
            } else {
                Matrix3::zeros()
            }
        }
        _ => (Matrix3::identity() - outer(&m)) / d,
    };
    Local {
        point,
        signed_distance: d,
        inside: false,
        normal: m,
        jac,
    }
}
