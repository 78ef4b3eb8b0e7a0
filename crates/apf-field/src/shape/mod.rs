//! The obstacle shapes, one file each, behind one point-query trait.
//!
//! A shape answers [`ProximityQuery::local_proximity`], the nearest-point relation of a point
//! given in the shape's own frame; a [`Pose`] places it in the world, and the trait's default
//! methods answer the world-frame queries through it (as parry's `PointQuery` does with
//! `project_local_point` and `project_point`). A new shape is one file here: its geometry,
//! its [`ProximityQuery`] and its constructors on [`crate::Part`] / [`crate::Obstacle`], plus
//! its `mod` line below (and its variant of [`crate::PartKind`] / [`crate::ShapeKind`]).

use std::fmt::Debug;
use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};

use crate::bounds::Bounds;
use crate::error::{FieldError, finite_vec};
use crate::params::Proximity;

mod ball;
mod compound;
mod cuboid;
mod cylinder;
mod hull;
mod mesh;

/// Relative size below which a distance counts as zero (the point is on the surface).
const REL_TINY: f64 = 1e-12;

/// `sign(x)` with `sign(0) = +1`.
fn sign(x: f64) -> f64 {
    if x < 0.0 { -1.0 } else { 1.0 }
}

/// A sphere holding `points`, centred on their `bounds`.
fn sphere_around(
    bounds: &Bounds,
    points: impl Iterator<Item = Vector3<f64>>,
) -> (Vector3<f64>, f64) {
    let centre = (bounds.min + bounds.max) / 2.0;
    let r = points.map(|v| (v - centre).norm()).fold(0.0, f64::max);
    (centre, r)
}

/// Where a shape's local frame lies in the world: `world = R local + t`.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Pose {
    /// The local frame is the world frame.
    Identity,
    /// `world = local + t`.
    Translation(Vector3<f64>),
    /// `world = R local + t` with `R` a rotation matrix.
    Rigid {
        /// `R`, local to world.
        rotation: Matrix3<f64>,
        /// `t` (m).
        translation: Vector3<f64>,
    },
}

/// The nearest-point relation of a shape, in its own frame (required) and in the world
/// (provided through a [`Pose`]).
pub(crate) trait ProximityQuery: Debug + Send + Sync {
    /// The nearest boundary point of local `q`, its signed distance, the inside flag, the
    /// force direction `n` and `dn/dq` (see [`Proximity`]), all in the local frame. Without
    /// `jacobian` the caller ignores `normal_jacobian` (a shape may leave it zero).
    fn local_proximity(&self, q: &Vector3<f64>, jacobian: bool) -> Proximity;

    /// The local-frame bounding box.
    fn local_bounds(&self) -> Bounds;

    /// A local-frame sphere (centre, radius) holding the shape.
    fn local_bounding_sphere(&self) -> (Vector3<f64>, f64);

    /// [`ProximityQuery::local_proximity`] of world `p` for the shape placed at `pose`, in
    /// the world frame: `q = R'(p - t)`, point `R q~ + t`, `n = R n_l`,
    /// `dn/dp = R (dn/dq) R'`. Without `jacobian`, `normal_jacobian` is zero.
    fn proximity(&self, pose: &Pose, p: &Vector3<f64>, jacobian: bool) -> Proximity {
        let mut prox = match pose {
            Pose::Identity => self.local_proximity(p, jacobian),
            Pose::Translation(t) => {
                let mut prox = self.local_proximity(&(p - t), jacobian);
                prox.point += t;
                prox
            }
            Pose::Rigid {
                rotation: r,
                translation: t,
            } => {
                let local = self.local_proximity(&r.tr_mul(&(p - t)), jacobian);
                Proximity {
                    point: r * local.point + t,
                    signed_distance: local.signed_distance,
                    inside: local.inside,
                    normal: r * local.normal,
                    normal_jacobian: if jacobian {
                        r * local.normal_jacobian * r.transpose()
                    } else {
                        Matrix3::zeros()
                    },
                }
            }
        };
        if !jacobian {
            prox.normal_jacobian = Matrix3::zeros();
        }
        prox
    }

    /// The world-frame bounding box of the shape placed at `pose` (for a rotation, the box
    /// of the rotated local box: centre `R c + t`, half extents `|R| h`).
    fn bounds(&self, pose: &Pose) -> Bounds {
        let b = self.local_bounds();
        match pose {
            Pose::Identity => b,
            Pose::Translation(t) => Bounds {
                min: b.min + t,
                max: b.max + t,
            },
            Pose::Rigid {
                rotation: r,
                translation: t,
            } => {
                let centre = r * (b.min / 2.0 + b.max / 2.0) + t;
                let half = r.abs() * (b.max / 2.0 - b.min / 2.0);
                Bounds {
                    min: centre - half,
                    max: centre + half,
                }
            }
        }
    }

    /// A world-frame sphere (centre, radius) holding the shape placed at `pose`.
    fn bounding_sphere(&self, pose: &Pose) -> (Vector3<f64>, f64) {
        let (c, r) = self.local_bounding_sphere();
        match pose {
            Pose::Identity => (c, r),
            Pose::Translation(t) => (c + t, r),
            Pose::Rigid {
                rotation,
                translation,
            } => (rotation * c + translation, r),
        }
    }
}

/// A shape and its pose.
#[derive(Debug, Clone)]
pub(crate) struct Placed {
    pose: Pose,
    shape: Arc<dyn ProximityQuery>,
}

impl Placed {
    /// `shape` at `pose`, refused when its world box or bounding sphere is not finite (a
    /// finite input whose derived coordinates overflow).
    pub(crate) fn new(
        pose: Pose,
        shape: impl ProximityQuery + 'static,
    ) -> Result<Self, FieldError> {
        let placed = Self {
            pose,
            shape: Arc::new(shape),
        };
        let b = placed.bounds();
        finite_vec("shape bounds", &b.min)?;
        finite_vec("shape bounds", &b.max)?;
        let (c, r) = placed.bounding_sphere();
        finite_vec("shape bounding sphere", &c)?;
        crate::error::finite("shape bounding sphere", r)?;
        Ok(placed)
    }

    /// The same shape moved by `d` (m), checked like [`Placed::new`].
    pub(crate) fn translated(&self, d: &Vector3<f64>) -> Result<Self, FieldError> {
        finite_vec("translation", d)?;
        let pose = match self.pose {
            Pose::Identity => Pose::Translation(*d),
            Pose::Translation(t) => Pose::Translation(t + d),
            Pose::Rigid {
                rotation,
                translation,
            } => Pose::Rigid {
                rotation,
                translation: translation + d,
            },
        };
        let placed = Self {
            pose,
            shape: Arc::clone(&self.shape),
        };
        let b = placed.bounds();
        finite_vec("shape bounds", &b.min)?;
        finite_vec("shape bounds", &b.max)?;
        Ok(placed)
    }

    /// The world-frame nearest-point relation (see [`ProximityQuery::proximity`]).
    #[inline]
    pub(crate) fn proximity(&self, p: &Vector3<f64>, jacobian: bool) -> Proximity {
        self.shape.proximity(&self.pose, p, jacobian)
    }

    /// The world-frame bounding box.
    pub(crate) fn bounds(&self) -> Bounds {
        self.shape.bounds(&self.pose)
    }

    /// A world-frame sphere (centre, radius) holding the shape.
    pub(crate) fn bounding_sphere(&self) -> (Vector3<f64>, f64) {
        self.shape.bounding_sphere(&self.pose)
    }
}
