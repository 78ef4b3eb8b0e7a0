//! The convex hull of a point set.

use std::cmp::Ordering;

use nalgebra::{Matrix3, Vector3};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::ConvexPolyhedron;

use super::{Placed, Pose, ProximityQuery, REL_TINY, sphere_around};
use crate::bounds::Bounds;
use crate::convert::{to_na, to_parry};
use crate::error::{FieldError, finite_vec};
use crate::obstacle::Obstacle;
use crate::params::{Proximity, outer};
use crate::part::{Part, PartKind};

/// A convex hull with its face planes (outward unit normal `n_f`, offset `n_f . x = o_f`),
/// stored in world coordinates (its local frame is the world's).
#[derive(Debug, Clone)]
struct Hull {
    poly: ConvexPolyhedron,
    planes: Vec<(Vector3<f64>, f64)>,
    /// The hull's diameter (m), the scale of its tolerances.
    size: f64,
    bounds: Bounds,
}

impl ProximityQuery for Hull {
    /// Outside, parry's GJK projection; the faces whose planes hold the nearest point say the
    /// feature (one face: `dn/dq = 0`; two: an edge of tangent `t = n1 x n2`,
    /// `(I - m m' - t t')/d`; three or more: a vertex, `(I - m m')/d`). Inside, the nearest
    /// face plane (for a convex solid the nearest boundary point of an interior point is the
    /// foot on the nearest face plane), `dn/dq = 0`.
    fn local_proximity(&self, q: &Vector3<f64>, _jacobian: bool) -> Proximity {
        let tiny = REL_TINY * self.size;
        let (k, worst) = self
            .planes
            .iter()
            .enumerate()
            .map(|(i, (n, o))| (i, n.dot(q) - o))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, 0.0));
        let nk = self.planes[k].0;
        if worst < -tiny {
            return Proximity {
                point: q - nk * worst,
                signed_distance: worst,
                inside: true,
                normal: nk,
                normal_jacobian: Matrix3::zeros(),
            };
        }
        let proj = self.poly.project_local_point(to_parry(q), true);
        let point = to_na(proj.point);
        let diff = q - point;
        let d = diff.norm();
        if proj.is_inside || d <= tiny {
            return Proximity {
                point: q - nk * worst,
                signed_distance: 0.0,
                inside: false,
                normal: nk,
                normal_jacobian: Matrix3::zeros(),
            };
        }
        let m = diff / d;
        let tol = 1e-7 * self.size;
        let mut active = [Vector3::zeros(); 3];
        let mut count = 0;
        for (n, o) in &self.planes {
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
        Proximity {
            point,
            signed_distance: d,
            inside: false,
            normal: m,
            normal_jacobian: jac,
        }
    }

    fn local_bounds(&self) -> Bounds {
        self.bounds
    }

    fn local_bounding_sphere(&self) -> (Vector3<f64>, f64) {
        sphere_around(&self.bounds, self.poly.points().iter().map(|v| to_na(*v)))
    }
}

impl Part {
    /// The convex hull of `points` (world frame, m).
    ///
    /// # Errors
    /// [`FieldError::NonFinite`] for a non-finite coordinate (or a diameter that overflows),
    /// [`FieldError::DegenerateHull`] for fewer than four points or points that do not span
    /// a solid (all on a plane, a line or a point).
    pub fn convex_hull(points: &[Vector3<f64>]) -> Result<Self, FieldError> {
        for p in points {
            finite_vec("convex hull point", p)?;
        }
        let bounds = match Bounds::of_points(points) {
            Some(b) if points.len() >= 4 => b,
            _ => {
                return Err(FieldError::DegenerateHull {
                    reason: format!("{} points; a solid needs at least 4", points.len()),
                });
            }
        };
        let size = (bounds.max - bounds.min).norm();
        crate::error::finite("convex hull diameter", size)?;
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
        let hull = Hull {
            poly,
            planes,
            size,
            bounds,
        };
        Ok(Self::new(
            PartKind::ConvexHull,
            Placed::new(Pose::Identity, hull)?,
        ))
    }
}

impl Obstacle {
    /// The convex hull of `points` (see [`Part::convex_hull`]).
    ///
    /// # Errors
    /// As [`Part::convex_hull`].
    pub fn convex_hull(points: &[Vector3<f64>]) -> Result<Self, FieldError> {
        Ok(Self::from_part(Part::convex_hull(points)?))
    }
}
