//! A ball.

use nalgebra::{Matrix3, Vector3};
use parry3d_f64::query::PointQuery;

use super::{Placed, Pose, ProximityQuery, REL_TINY};
use crate::bounds::Bounds;
use crate::convert::{to_na, to_parry};
use crate::error::{FieldError, finite_vec, positive};
use crate::obstacle::Obstacle;
use crate::params::{Proximity, outer};
use crate::part::{Part, PartKind};

/// A ball of radius `r` centred on its local origin (parry's `Ball`).
#[derive(Debug, Clone)]
struct Ball(parry3d_f64::shape::Ball);

impl ProximityQuery for Ball {
    /// `n = q/|q|`, `dn/dq = (I - n n')/|q|` inside and out. At the centre the way out is
    /// taken as +z (world +z: a ball is never rotated) and `dn/dq` as 0.
    fn local_proximity(&self, q: &Vector3<f64>, _jacobian: bool) -> Proximity {
        let r = self.0.radius;
        let rho = q.norm();
        if rho <= REL_TINY * r {
            let n = Vector3::z();
            return Proximity {
                point: n * r,
                signed_distance: -r,
                inside: true,
                normal: n,
                normal_jacobian: Matrix3::zeros(),
            };
        }
        let proj = self.0.project_local_point(to_parry(q), false);
        let point = to_na(proj.point);
        let n = q / rho;
        let sd = rho - r;
        Proximity {
            point,
            signed_distance: sd,
            inside: sd < 0.0,
            normal: n,
            normal_jacobian: (Matrix3::identity() - outer(&n)) / rho,
        }
    }

    fn local_bounds(&self) -> Bounds {
        let h = Vector3::repeat(self.0.radius);
        Bounds { min: -h, max: h }
    }

    fn local_bounding_sphere(&self) -> (Vector3<f64>, f64) {
        (Vector3::zeros(), self.0.radius)
    }
}

impl Part {
    /// A ball of centre `center` and radius `radius` (m).
    ///
    /// # Errors
    /// [`FieldError`] for a non-finite centre or a radius that is not finite and `> 0`.
    pub fn ball(center: Vector3<f64>, radius: f64) -> Result<Self, FieldError> {
        finite_vec("ball center", &center)?;
        positive("ball radius", radius)?;
        Ok(Self::new(
            PartKind::Ball,
            Placed::new(
                Pose::Translation(center),
                Ball(parry3d_f64::shape::Ball::new(radius)),
            )?,
        ))
    }
}

impl Obstacle {
    /// A ball (see [`Part::ball`]), with the default repulsion.
    ///
    /// # Errors
    /// As [`Part::ball`].
    pub fn ball(center: Vector3<f64>, radius: f64) -> Result<Self, FieldError> {
        Ok(Self::from_part(Part::ball(center, radius)?))
    }
}
