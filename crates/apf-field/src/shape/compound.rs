//! One non-convex obstacle made of convex parts.

use nalgebra::{Matrix3, Vector3};

use super::{Placed, Pose, ProximityQuery};
use crate::bounds::Bounds;
use crate::error::FieldError;
use crate::obstacle::{Obstacle, ShapeKind};
use crate::params::Proximity;
use crate::part::Part;

/// Convex parts placed in the world (the compound's local frame is the world's), never
/// empty, with the union of their boxes.
#[derive(Debug, Clone)]
struct Compound {
    parts: Vec<Part>,
    bounds: Bounds,
}

impl ProximityQuery for Compound {
    /// The part with the smallest signed distance (the first of equals).
    fn local_proximity(&self, q: &Vector3<f64>, jacobian: bool) -> Proximity {
        let mut best: Option<Proximity> = None;
        for part in &self.parts {
            let prox = part.proximity_opt(q, jacobian);
            let better = match &best {
                None => true,
                Some(b) => prox.signed_distance < b.signed_distance,
            };
            if better {
                best = Some(prox);
            }
        }
        // `parts` is never empty (checked by `Obstacle::compound`).
        best.unwrap_or(Proximity {
            point: *q,
            signed_distance: f64::INFINITY,
            inside: false,
            normal: Vector3::z(),
            normal_jacobian: Matrix3::zeros(),
        })
    }

    fn local_bounds(&self) -> Bounds {
        self.bounds
    }

    fn local_bounding_sphere(&self) -> (Vector3<f64>, f64) {
        let centre = (self.bounds.min + self.bounds.max) / 2.0;
        let r = self
            .parts
            .iter()
            .map(|q| {
                let (c, r) = q.bounding_sphere();
                (c - centre).norm() + r
            })
            .fold(0.0, f64::max);
        (centre, r)
    }
}

impl Obstacle {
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
    /// [`FieldError::EmptyCompound`] without parts; [`FieldError::NonFinite`] when the parts
    /// lie so far apart that the bounding sphere overflows.
    pub fn compound(parts: Vec<Part>) -> Result<Self, FieldError> {
        let Some(first) = parts.first() else {
            return Err(FieldError::EmptyCompound);
        };
        let bounds = parts
            .iter()
            .fold(first.bounds(), |b, p| b.union(&p.bounds()));
        Ok(Self::from_placed(
            ShapeKind::Compound,
            Placed::new(Pose::Identity, Compound { parts, bounds })?,
        ))
    }
}
