//! Convex parts: a ball, a cuboid, a vertical cylinder or a convex hull with its pose, an
//! obstacle on its own or a part of a compound obstacle. Each shape and its constructor live
//! in its own file under `shape/`.

use nalgebra::Vector3;

use crate::bounds::Bounds;
use crate::params::Proximity;
use crate::shape::Placed;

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
///
/// Nearest points and inside flags come from parry's point projection in the part's local
/// frame; the force direction `n` and its derivative `dn/dp` come from the feature of the part
/// the projection lands on (face, edge, vertex, curved side), written out per shape.
#[derive(Debug, Clone)]
pub struct Part {
    kind: PartKind,
    placed: Placed,
}

impl Part {
    /// A part of `kind` (the constructors of the shapes).
    pub(crate) fn new(kind: PartKind, placed: Placed) -> Self {
        Self { kind, placed }
    }

    /// The kind of this part.
    pub fn kind(&self) -> PartKind {
        self.kind
    }

    /// The world-frame bounding box.
    pub fn bounds(&self) -> Bounds {
        self.placed.bounds()
    }

    /// The nearest point of the part's boundary to `p`, the signed distance, the inside flag,
    /// the force direction and its derivative (see [`Proximity`]).
    pub fn proximity(&self, p: &Vector3<f64>) -> Proximity {
        self.proximity_opt(p, true)
    }

    /// As [`Part::proximity`]; without `jacobian` the `normal_jacobian` is left zero.
    #[inline]
    pub(crate) fn proximity_opt(&self, p: &Vector3<f64>, jacobian: bool) -> Proximity {
        self.placed.proximity(p, jacobian)
    }

    /// A sphere (centre, radius) holding the part.
    pub(crate) fn bounding_sphere(&self) -> (Vector3<f64>, f64) {
        self.placed.bounding_sphere()
    }

    /// The shape and its pose.
    pub(crate) fn into_placed(self) -> Placed {
        self.placed
    }
}
