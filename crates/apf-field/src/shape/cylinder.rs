//! A cylinder with a vertical axis.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use parry3d_f64::query::PointQuery;

use super::{Placed, Pose, ProximityQuery, REL_TINY, sign};
use crate::bounds::Bounds;
use crate::convert::{to_na, to_parry};
use crate::error::{FieldError, finite_vec, positive};
use crate::obstacle::Obstacle;
use crate::params::{Proximity, outer};
use crate::part::{Part, PartKind};

/// A cylinder of radius `R` and half height `H` centred on its local origin, axis along the
/// local (and world) +z. parry's cylinder has its axis along its own +Y: the query turns the
/// point into parry's frame with `up` (a +90 degree turn about x, carrying +Y to +Z) and the
/// answer back.
#[derive(Debug, Clone)]
struct Cylinder {
    shape: parry3d_f64::shape::Cylinder,
    /// parry's frame to the local z-up frame.
    up: Matrix3<f64>,
}

impl ProximityQuery for Cylinder {
    /// In parry's frame (axis +Y), with `u` the radial unit vector, `r` the radial distance
    /// and `t = y x u` the tangent of the circles around the axis: side `dn/dq = t t'/r`;
    /// caps 0; beside a rim (outside, beyond both the side and a cap)
    /// `dn/dq = (I - m m' - t t')/d + (a/(d r)) t t'` with `a = r - R` the radial excess
    /// (the distance-to-a-circle Hessian).
    fn local_proximity(&self, q: &Vector3<f64>, jacobian: bool) -> Proximity {
        let local = parry_frame_proximity(&self.shape, &self.up.tr_mul(q));
        Proximity {
            point: self.up * local.point,
            signed_distance: local.signed_distance,
            inside: local.inside,
            normal: self.up * local.normal,
            normal_jacobian: if jacobian {
                self.up * local.normal_jacobian * self.up.transpose()
            } else {
                Matrix3::zeros()
            },
        }
    }

    fn local_bounds(&self) -> Bounds {
        let (r, h) = (self.shape.radius, self.shape.half_height);
        let half = Vector3::new(r, r, h);
        Bounds {
            min: -half,
            max: half,
        }
    }

    fn local_bounding_sphere(&self) -> (Vector3<f64>, f64) {
        (
            Vector3::zeros(),
            self.shape.radius.hypot(self.shape.half_height),
        )
    }
}

/// The nearest-point relation of `q` in parry's frame of the cylinder (axis +Y).
fn parry_frame_proximity(c: &parry3d_f64::shape::Cylinder, q: &Vector3<f64>) -> Proximity {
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
        Proximity {
            point,
            signed_distance: -d,
            inside: true,
            normal: -diff / d,
            normal_jacobian: if on_cap { Matrix3::zeros() } else { side_jac },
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
        Proximity {
            point,
            signed_distance: d,
            inside: false,
            normal: m,
            normal_jacobian: jac,
        }
    } else {
        let (normal, jac) = if b >= a {
            (cap_n, Matrix3::zeros())
        } else {
            (u, side_jac)
        };
        Proximity {
            point,
            signed_distance: 0.0,
            inside: false,
            normal,
            normal_jacobian: jac,
        }
    }
}

impl Part {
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
        let up = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
        let cylinder = Cylinder {
            shape: parry3d_f64::shape::Cylinder::new(half_height, radius),
            up: *up.to_rotation_matrix().matrix(),
        };
        Ok(Self::new(
            PartKind::Cylinder,
            Placed::new(Pose::Translation(center), cylinder)?,
        ))
    }
}

impl Obstacle {
    /// A vertical cylinder (see [`Part::cylinder`]).
    ///
    /// # Errors
    /// As [`Part::cylinder`].
    pub fn cylinder(
        center: Vector3<f64>,
        radius: f64,
        half_height: f64,
    ) -> Result<Self, FieldError> {
        Ok(Self::from_part(Part::cylinder(
            center,
            radius,
            half_height,
        )?))
    }
}
