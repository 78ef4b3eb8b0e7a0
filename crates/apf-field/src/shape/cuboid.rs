//! A cuboid with any rotation (a building).

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use parry3d_f64::query::PointQuery;

use super::{Placed, Pose, ProximityQuery, REL_TINY, sign};
use crate::bounds::Bounds;
use crate::convert::{to_na, to_parry};
use crate::error::{FieldError, finite, finite_vec, positive};
use crate::obstacle::Obstacle;
use crate::params::{Proximity, outer};
use crate::part::{Part, PartKind};

/// A cuboid of half extents `h` centred on its local origin, faces along the local axes
/// (parry's `Cuboid`).
#[derive(Debug, Clone)]
struct Cuboid(parry3d_f64::shape::Cuboid);

impl ProximityQuery for Cuboid {
    /// Outside, with `m = (q - q~)/d` and `P` the projector on the axes where `|q_k| > h_k`,
    /// `dn/dq = (P - m m')/d` (0 beside a face, the edge and vertex curvatures otherwise).
    /// Inside, the nearest face's normal, `dn/dq = 0`.
    fn local_proximity(&self, q: &Vector3<f64>, _jacobian: bool) -> Proximity {
        let c = &self.0;
        let h = to_na(c.half_extents);
        let proj = c.project_local_point(to_parry(q), false);
        let point = to_na(proj.point);
        let diff = q - point;
        let d = diff.norm();
        let tiny = REL_TINY * h.max();
        if d > tiny && proj.is_inside {
            Proximity {
                point,
                signed_distance: -d,
                inside: true,
                normal: -diff / d,
                normal_jacobian: Matrix3::zeros(),
            }
        } else if d > tiny {
            let m = diff / d;
            let mut p = Matrix3::zeros();
            for k in 0..3 {
                if q[k].abs() > h[k] {
                    p[(k, k)] = 1.0;
                }
            }
            Proximity {
                point,
                signed_distance: d,
                inside: false,
                normal: m,
                normal_jacobian: (p - outer(&m)) / d,
            }
        } else {
            // On the surface: the outward normal of the face reached first.
            let k = (0..3)
                .max_by(|&a, &b| (q[a].abs() - h[a]).total_cmp(&(q[b].abs() - h[b])))
                .unwrap_or(2);
            let mut n = Vector3::zeros();
            n[k] = sign(q[k]);
            Proximity {
                point,
                signed_distance: 0.0,
                inside: false,
                normal: n,
                normal_jacobian: Matrix3::zeros(),
            }
        }
    }

    fn local_bounds(&self) -> Bounds {
        let h = to_na(self.0.half_extents);
        Bounds { min: -h, max: h }
    }

    fn local_bounding_sphere(&self) -> (Vector3<f64>, f64) {
        (Vector3::zeros(), to_na(self.0.half_extents).norm())
    }
}

impl Part {
    /// A cuboid of centre `center`, half extents `half_extents` (m, along its own axes) and
    /// orientation `rotation` (body to world; see [`crate::rotation_from_rpy_degrees`]).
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
        let pose = Pose::Rigid {
            rotation: *rotation.to_rotation_matrix().matrix(),
            translation: center,
        };
        let cuboid = parry3d_f64::shape::Cuboid::new(to_parry(&half_extents));
        Ok(Self::new(
            PartKind::Cuboid,
            Placed::new(pose, Cuboid(cuboid))?,
        ))
    }
}

impl Obstacle {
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
        Ok(Self::from_part(Part::cuboid(
            center,
            half_extents,
            rotation,
        )?))
    }
}
