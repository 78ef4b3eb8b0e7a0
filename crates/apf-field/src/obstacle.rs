//! Obstacles (convex parts, compounds, closed meshes) and the ground (plane or terrain), each
//! with its own repulsion parameters.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use crate::convex::{Bounds, Part, PartKind};
use crate::error::{FieldError, finite};
use crate::mesh::ClosedMesh;
use crate::params::{Proximity, Repulsion};
use crate::terrain::{HeightGrid, Terrain};

/// The kind of an obstacle's shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ShapeKind {
    /// A ball.
    Ball,
    /// A cuboid with any rotation (a building).
    Cuboid,
    /// A cylinder with a vertical axis.
    Cylinder,
    /// The convex hull of a point set.
    ConvexHull,
    /// One non-convex obstacle made of convex parts.
    Compound,
    /// A closed triangle mesh.
    Mesh,
}

#[derive(Debug, Clone)]
enum Shape {
    Convex(Part),
    Compound(Vec<Part>, Bounds),
    Mesh(Box<ClosedMesh>),
}

/// One obstacle: a shape, its repulsion parameters and an optional name.
#[derive(Debug, Clone)]
pub struct Obstacle {
    shape: Shape,
    repulsion: Repulsion,
    name: Option<String>,
}

impl Obstacle {
    fn from_shape(shape: Shape) -> Self {
        Self {
            shape,
            repulsion: Repulsion::default(),
            name: None,
        }
    }

    /// A ball (see [`Part::ball`]), with the default repulsion.
    ///
    /// # Errors
    /// As [`Part::ball`].
    pub fn ball(center: Vector3<f64>, radius: f64) -> Result<Self, FieldError> {
        Ok(Self::from_shape(Shape::Convex(Part::ball(center, radius)?)))
    }

    /// A cuboid (see [`Part::cuboid`]; the rotation is body to world, build it from the
    /// scenario's degrees with [`crate::rotation_from_rpy_degrees`]).
    ///
    /// # Errors
    /// As [`Part::cuboid`].
    pub fn cuboid(
        center: Vector3<f64>,
        half_extents: Vector3<f64>,
        rotation: UnitQuaternion<f64>,
    ) -> Result<Self, FieldError> {
        Ok(Self::from_shape(Shape::Convex(Part::cuboid(
            center,
            half_extents,
            rotation,
        )?)))
    }

    /// A vertical cylinder (see [`Part::cylinder`]).
    ///
    /// # Errors
    /// As [`Part::cylinder`].
    pub fn cylinder(
        center: Vector3<f64>,
        radius: f64,
        half_height: f64,
    ) -> Result<Self, FieldError> {
        Ok(Self::from_shape(Shape::Convex(Part::cylinder(
            center,
            radius,
            half_height,
        )?)))
    }

    /// The convex hull of `points` (see [`Part::convex_hull`]).
    ///
    /// # Errors
    /// As [`Part::convex_hull`].
    pub fn convex_hull(points: &[Vector3<f64>]) -> Result<Self, FieldError> {
        Ok(Self::from_shape(Shape::Convex(Part::convex_hull(points)?)))
    }

    /// One obstacle made of convex parts: its signed distance is the minimum over the parts,
    /// and it exerts ONE repulsive force, from its nearest point (the non-convex buildings of
    /// the paper).
    ///
    /// Outside every part the nearest point is exact (the nearest of the parts' nearest
    /// points). Inside, the obstacle answers the containing part it is deepest in: exact when
    /// parts do not overlap; where they overlap the depth is a lower bound of the depth in
    /// the union.
    ///
    /// # Errors
    /// [`FieldError::EmptyCompound`] without parts.
    pub fn compound(parts: Vec<Part>) -> Result<Self, FieldError> {
        let Some(first) = parts.first() else {
            return Err(FieldError::EmptyCompound);
        };
        let bounds = parts
            .iter()
            .fold(first.bounds(), |b, p| b.union(&p.bounds()));
        Ok(Self::from_shape(Shape::Compound(parts, bounds)))
    }

    /// A closed triangle mesh: `vertices` (world frame, m) and `triangles` (indices into
    /// `vertices`, counter-clockwise seen from outside). Its inside test uses the mesh's
    /// pseudo-normals (parry's `TriMesh` with `TriMeshFlags::ORIENTED`).
    ///
    /// # Errors
    /// [`FieldError::NonFinite`] for a non-finite vertex; [`FieldError::InvalidMesh`] for an
    /// index out of range, a degenerate triangle, an open surface (an edge with no opposite
    /// triangle), an edge traversed twice in the same direction (inconsistent winding or a
    /// non-manifold edge), or a non-positive enclosed volume (inward winding).
    pub fn mesh(vertices: &[Vector3<f64>], triangles: Vec<[u32; 3]>) -> Result<Self, FieldError> {
        Ok(Self::from_shape(Shape::Mesh(Box::new(ClosedMesh::new(
            vertices, triangles,
        )?))))
    }

    /// The same obstacle with other repulsion parameters (validated by [`crate::Field::new`]).
    #[must_use]
    pub fn with_repulsion(mut self, repulsion: Repulsion) -> Self {
        self.repulsion = repulsion;
        self
    }

    /// The same obstacle with a name (shown by the breakdown).
    #[must_use]
    pub fn with_name(mut self, name: impl Into<String>) -> Self {
        self.name = Some(name.into());
        self
    }

    /// The repulsion parameters.
    pub fn repulsion(&self) -> &Repulsion {
        &self.repulsion
    }

    /// The name, if one was given.
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// The kind of shape.
    pub fn kind(&self) -> ShapeKind {
        match &self.shape {
            Shape::Convex(p) => match p.kind() {
                PartKind::Ball => ShapeKind::Ball,
                PartKind::Cuboid => ShapeKind::Cuboid,
                PartKind::Cylinder => ShapeKind::Cylinder,
                PartKind::ConvexHull => ShapeKind::ConvexHull,
            },
            Shape::Compound(..) => ShapeKind::Compound,
            Shape::Mesh(_) => ShapeKind::Mesh,
        }
    }

    /// The world-frame axis-aligned bounding box.
    pub fn bounds(&self) -> Bounds {
        match &self.shape {
            Shape::Convex(p) => p.bounds(),
            Shape::Compound(_, b) => *b,
            Shape::Mesh(m) => m.bounds(),
        }
    }

    /// The nearest-point relation of `p` to this obstacle (see [`Proximity`]).
    pub fn proximity(&self, p: &Vector3<f64>) -> Proximity {
        self.proximity_opt(p, true)
    }

    /// A sphere (centre, radius) holding the obstacle.
    pub(crate) fn bounding_sphere(&self) -> (Vector3<f64>, f64) {
        match &self.shape {
            Shape::Convex(part) => part.bounding_sphere(),
            Shape::Compound(parts, b) => {
                let centre = (b.min + b.max) / 2.0;
                let r = parts
                    .iter()
                    .map(|q| {
                        let (c, r) = q.bounding_sphere();
                        (c - centre).norm() + r
                    })
                    .fold(0.0, f64::max);
                (centre, r)
            }
            Shape::Mesh(m) => m.bounding_sphere(),
        }
    }

    /// As [`Obstacle::proximity`]; without `jacobian` the `normal_jacobian` of convex
    /// shapes is left zero (the hot path of the field evaluation).
    pub(crate) fn proximity_opt(&self, p: &Vector3<f64>, jacobian: bool) -> Proximity {
        match &self.shape {
            Shape::Convex(part) => part.proximity_opt(p, jacobian),
            Shape::Compound(parts, _) => {
                let mut best: Option<Proximity> = None;
                for part in parts {
                    let prox = part.proximity_opt(p, jacobian);
                    let better = match &best {
                        None => true,
                        Some(b) => prox.signed_distance < b.signed_distance,
                    };
                    if better {
                        best = Some(prox);
                    }
                }
                // `parts` is never empty (checked by `compound`).
                best.unwrap_or(Proximity {
                    point: *p,
                    signed_distance: f64::INFINITY,
                    inside: false,
                    normal: Vector3::z(),
                    normal_jacobian: Matrix3::zeros(),
                })
            }
            Shape::Mesh(m) => m.proximity(p),
        }
    }
}

#[derive(Debug, Clone)]
enum Surface {
    Plane(f64),
    Terrain(Box<Terrain>),
}

/// The ground: the half-space `z >= h` or a terrain height field, with its own repulsion.
/// No planned point may go below it.
#[derive(Debug, Clone)]
pub struct Ground {
    surface: Surface,
    repulsion: Repulsion,
}

impl Ground {
    /// The half-space `z >= height`: the nearest point of `p` is `(p.x, p.y, height)`, the
    /// force is vertical, and a point below `height` is inside.
    ///
    /// # Errors
    /// [`FieldError::NonFinite`] for a non-finite height.
    pub fn plane(height: f64) -> Result<Self, FieldError> {
        finite("ground height", height)?;
        Ok(Self {
            surface: Surface::Plane(height),
            repulsion: Repulsion::default(),
        })
    }

    /// Terrain from a regular grid of heights (see [`HeightGrid`] for the layout).
    ///
    /// The nearest point is the true nearest point of the triangulated surface (so the force
    /// follows the surface normal, not a vertical drop), found best-first over a min/max
    /// pyramid of the cells. A point is inside when it lies over the grid and below the
    /// surface.
    ///
    /// Beyond the grid's extent there is no ground: [`Ground::height_at`] answers `None`, a
    /// point there is never inside, and its nearest point is the nearest point of the finite
    /// surface (on or near its border), so the repulsion fades out within `d0` of the border.
    /// A scenario's planning space should lie over the grid.
    ///
    /// # Errors
    /// [`FieldError::InvalidGrid`] for fewer than 2 x 2 samples (an empty grid included) or a
    /// height list of the wrong length; [`FieldError::NonFinite`] / [`FieldError::NotPositive`]
    /// for a non-finite value or a cell size that is not `> 0`.
    pub fn height_field(grid: &HeightGrid) -> Result<Self, FieldError> {
        Ok(Self {
            surface: Surface::Terrain(Box::new(Terrain::new(grid)?)),
            repulsion: Repulsion::default(),
        })
    }

    /// The same ground with other repulsion parameters (validated by [`crate::Field::new`]).
    #[must_use]
    pub fn with_repulsion(mut self, repulsion: Repulsion) -> Self {
        self.repulsion = repulsion;
        self
    }

    /// The repulsion parameters.
    pub fn repulsion(&self) -> &Repulsion {
        &self.repulsion
    }

    /// Whether this is a height field (else a plane).
    pub fn is_terrain(&self) -> bool {
        matches!(self.surface, Surface::Terrain(_))
    }

    /// The bounding box of a terrain's surface (`None` for a plane, which is unbounded).
    pub fn bounds(&self) -> Option<Bounds> {
        match &self.surface {
            Surface::Plane(_) => None,
            Surface::Terrain(t) => Some(t.bounds()),
        }
    }

    /// The ground's height at `(x, y)`: the plane's height everywhere, the terrain's height
    /// over the grid and `None` beyond it.
    pub fn height_at(&self, x: f64, y: f64) -> Option<f64> {
        match &self.surface {
            Surface::Plane(h) => Some(*h),
            Surface::Terrain(t) => t.height_at(x, y),
        }
    }

    /// The nearest-point relation of `p` to the ground.
    pub fn proximity(&self, p: &Vector3<f64>) -> Proximity {
        match &self.surface {
            Surface::Plane(h) => plane_proximity(*h, p),
            Surface::Terrain(t) => t.proximity(p),
        }
    }

    /// The nearest-point relation if `p` is within `max_dist` of the ground or below it.
    pub(crate) fn proximity_within(&self, p: &Vector3<f64>, max_dist: f64) -> Option<Proximity> {
        match &self.surface {
            Surface::Plane(h) => {
                let prox = plane_proximity(*h, p);
                (prox.signed_distance <= max_dist).then_some(prox)
            }
            Surface::Terrain(t) => t.proximity_within(p, max_dist),
        }
    }
}

fn plane_proximity(h: f64, p: &Vector3<f64>) -> Proximity {
    let sd = p.z - h;
    Proximity {
        point: Vector3::new(p.x, p.y, h),
        signed_distance: sd,
        inside: sd < 0.0,
        normal: Vector3::z(),
        normal_jacobian: Matrix3::zeros(),
    }
}
