//! Obstacles: a convex part, a compound of parts or a closed mesh, each with its own
//! repulsion parameters and an optional name. The shapes and their constructors live in
//! `shape/`, one file each.

use nalgebra::Vector3;

use crate::bounds::Bounds;
use crate::params::{Proximity, Repulsion};
use crate::part::{Part, PartKind};
use crate::shape::Placed;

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

/// One obstacle: a shape, its repulsion parameters and an optional name.
#[derive(Debug, Clone)]
pub struct Obstacle {
    kind: ShapeKind,
    shape: Placed,
    repulsion: Repulsion,
    name: Option<String>,
}

/// The obstacle kind of a convex part on its own.
fn kind_of(kind: PartKind) -> ShapeKind {
    match kind {
        PartKind::Ball => ShapeKind::Ball,
        PartKind::Cuboid => ShapeKind::Cuboid,
        PartKind::Cylinder => ShapeKind::Cylinder,
        PartKind::ConvexHull => ShapeKind::ConvexHull,
    }
}

impl Obstacle {
    /// An obstacle of `kind` with the default repulsion (the constructors of the shapes).
    pub(crate) fn from_placed(kind: ShapeKind, shape: Placed) -> Self {
        Self {
            kind,
            shape,
            repulsion: Repulsion::default(),
            name: None,
        }
    }

    /// One convex part as an obstacle, with the default repulsion.
    pub(crate) fn from_part(part: Part) -> Self {
        Self::from_placed(kind_of(part.kind()), part.into_placed())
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

    /// The same obstacle (shape, repulsion, name) moved rigidly by `d` (m): its pose at a
    /// time `t` is `translated(&motion.displacement(t))` ([`crate::Motion`]). The shape's
    /// geometry is shared, not copied.
    ///
    /// # Errors
    /// A non-finite `d`, or one that moves the obstacle's box beyond finite coordinates.
    pub fn translated(&self, d: &Vector3<f64>) -> Result<Self, crate::FieldError> {
        Ok(Self {
            kind: self.kind,
            shape: self.shape.translated(d)?,
            repulsion: self.repulsion,
            name: self.name.clone(),
        })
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
        self.kind
    }

    /// The world-frame axis-aligned bounding box.
    pub fn bounds(&self) -> Bounds {
        self.shape.bounds()
    }

    /// The nearest-point relation of `p` to this obstacle (see [`Proximity`]).
    pub fn proximity(&self, p: &Vector3<f64>) -> Proximity {
        self.proximity_opt(p, true)
    }

    /// A sphere (centre, radius) holding the obstacle.
    pub(crate) fn bounding_sphere(&self) -> (Vector3<f64>, f64) {
        self.shape.bounding_sphere()
    }

    /// As [`Obstacle::proximity`]; without `jacobian` the `normal_jacobian` is left zero
    /// (the hot path of the field evaluation).
    #[inline]
    pub(crate) fn proximity_opt(&self, p: &Vector3<f64>, jacobian: bool) -> Proximity {
        self.shape.proximity(p, jacobian)
    }
}
