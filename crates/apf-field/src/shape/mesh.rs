//! A closed triangle mesh: validated closed and consistently (outward) wound, projected with
//! parry's `TriMesh` whose pseudo-normals give a correct inside test.

use std::collections::BTreeMap;

use nalgebra::{Matrix3, Vector3};
use parry3d_f64::query::PointQueryWithLocation;
use parry3d_f64::shape::{TriMesh, TriMeshFlags};

use super::{Placed, Pose, ProximityQuery, sphere_around};
use crate::bounds::Bounds;
use crate::convert::{to_na, to_parry};
use crate::error::{FieldError, finite, finite_vec};
use crate::obstacle::{Obstacle, ShapeKind};
use crate::params::{Proximity, triangle_normal_jacobian};

/// A closed, outward-wound triangle mesh in world coordinates (its local frame is the
/// world's).
#[derive(Debug, Clone)]
struct ClosedMesh {
    mesh: TriMesh,
    bounds: Bounds,
    size: f64,
}

fn invalid(reason: String) -> FieldError {
    FieldError::InvalidMesh { reason }
}

impl ClosedMesh {
    /// Validates and builds the mesh: finite vertices, indices in range, no degenerate
    /// triangle, every directed edge used exactly once and its reverse exactly once (closed,
    /// two triangles per edge, consistent winding), and a positive enclosed volume (the
    /// triangles are counter-clockwise seen from outside).
    fn new(vertices: &[Vector3<f64>], triangles: Vec<[u32; 3]>) -> Result<Self, FieldError> {
        for v in vertices {
            finite_vec("mesh vertex", v)?;
        }
        if triangles.len() < 4 {
            return Err(invalid(format!(
                "{} triangles; a closed surface needs at least 4",
                triangles.len()
            )));
        }
        let nv = vertices.len();
        let mut edges: BTreeMap<(u32, u32), usize> = BTreeMap::new();
        let mut volume = 0.0;
        let mut bounds = Bounds {
            min: Vector3::repeat(f64::INFINITY),
            max: Vector3::repeat(f64::NEG_INFINITY),
        };
        for v in vertices {
            bounds = bounds.union(&Bounds { min: *v, max: *v });
        }
        let size = (bounds.max - bounds.min).norm();
        if !vertices.is_empty() {
            finite("mesh diameter", size)?;
        }
        for (t, tri) in triangles.iter().enumerate() {
            if tri.iter().any(|&i| i as usize >= nv) {
                return Err(invalid(format!(
                    "triangle {t} refers to a vertex beyond the {nv} given"
                )));
            }
            let [a, b, c] = tri.map(|i| vertices[i as usize]);
            let area2 = (b - a).cross(&(c - a)).norm();
            if tri[0] == tri[1]
                || tri[1] == tri[2]
                || tri[0] == tri[2]
                || area2.partial_cmp(&(1e-12 * size * size)) != Some(std::cmp::Ordering::Greater)
            {
                return Err(invalid(format!("triangle {t} is degenerate (zero area)")));
            }
            volume += a.dot(&b.cross(&c)) / 6.0;
            for (i, j) in [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])] {
                let count = edges.entry((i, j)).or_insert(0);
                *count += 1;
                if *count > 1 {
                    return Err(invalid(format!(
                        "edge {i}-{j} is traversed twice in the same direction (triangle {t}): \
                         inconsistent winding or more than two triangles on an edge"
                    )));
                }
            }
        }
        for &(i, j) in edges.keys() {
            if !edges.contains_key(&(j, i)) {
                return Err(invalid(format!(
                    "edge {i}-{j} has no opposite triangle: the mesh is open"
                )));
            }
        }
        if volume.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Err(invalid(format!(
                "enclosed volume {volume} is not positive: the triangles must be \
                 counter-clockwise seen from outside"
            )));
        }
        let parry_vertices = vertices.iter().map(to_parry).collect();
        let mut mesh =
            TriMesh::new(parry_vertices, triangles).map_err(|e| invalid(format!("{e:?}")))?;
        mesh.set_flags(TriMeshFlags::HALF_EDGE_TOPOLOGY | TriMeshFlags::ORIENTED)
            .map_err(|e| invalid(format!("{e:?}")))?;
        if mesh.pseudo_normals_if_oriented().is_none() {
            return Err(invalid("no pseudo-normals could be computed".to_owned()));
        }
        Ok(Self { mesh, bounds, size })
    }
}

impl ProximityQuery for ClosedMesh {
    /// The nearest boundary point: with `m = (p - p~)/d`, `dm/dp = 0` on a face,
    /// `(I - m m' - t t')/d` on an edge of tangent `t`, `(I - m m')/d` on a vertex; the force
    /// direction is `n = m` outside and `-m` inside, so `dn/dp = +-dm/dp`.
    fn local_proximity(&self, p: &Vector3<f64>, _jacobian: bool) -> Proximity {
        let (proj, (tri_id, location)) = self
            .mesh
            .project_local_point_and_get_location(to_parry(p), false);
        let point = to_na(proj.point);
        let diff = p - point;
        let d = diff.norm();
        let tri = self.mesh.triangle(tri_id);
        let (a, b, c) = (to_na(tri.a), to_na(tri.b), to_na(tri.c));
        if d <= 1e-12 * self.size {
            let n = (b - a).cross(&(c - a)).normalize();
            return Proximity {
                point,
                signed_distance: 0.0,
                inside: false,
                normal: n,
                normal_jacobian: Matrix3::zeros(),
            };
        }
        let m = diff / d;
        let jm = triangle_normal_jacobian(&location, [a, b, c], &m, d);
        let s = if proj.is_inside { -1.0 } else { 1.0 };
        Proximity {
            point,
            signed_distance: s * d,
            inside: proj.is_inside,
            normal: m * s,
            normal_jacobian: jm * s,
        }
    }

    fn local_bounds(&self) -> Bounds {
        self.bounds
    }

    fn local_bounding_sphere(&self) -> (Vector3<f64>, f64) {
        sphere_around(&self.bounds, self.mesh.vertices().iter().map(|v| to_na(*v)))
    }
}

impl Obstacle {
    /// A closed triangle mesh: `vertices` (world frame, m) and `triangles` (indices into
    /// `vertices`, counter-clockwise seen from outside). Its inside test uses the mesh's
    /// pseudo-normals (parry's `TriMesh` with `TriMeshFlags::ORIENTED`).
    ///
    /// # Errors
    /// [`FieldError::NonFinite`] for a non-finite vertex (or a diameter that overflows);
    /// [`FieldError::InvalidMesh`] for an index out of range, a degenerate triangle, an open
    /// surface (an edge with no opposite triangle), an edge traversed twice in the same
    /// direction (inconsistent winding or a non-manifold edge), or a non-positive enclosed
    /// volume (inward winding).
    pub fn mesh(vertices: &[Vector3<f64>], triangles: Vec<[u32; 3]>) -> Result<Self, FieldError> {
        Ok(Self::from_placed(
            ShapeKind::Mesh,
            Placed::new(Pose::Identity, ClosedMesh::new(vertices, triangles)?)?,
        ))
    }
}
