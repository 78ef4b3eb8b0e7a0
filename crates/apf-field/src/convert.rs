//! The one place where nalgebra meets parry's math types (glam 0.33 through `glamx`).
//!
//! nalgebra 0.35 with its `convert-glam033` feature and parry3d-f64 0.31 share glam 0.33, so
//! every conversion here is a plain copy of three or four `f64`s. No other module of this crate
//! names a glam type: they pass the values these functions return straight into parry's API.

use nalgebra::{UnitQuaternion, Vector3};
use parry3d_f64::math::{Rotation, Vector};

/// A nalgebra vector as parry's vector type.
#[inline]
pub(crate) fn to_parry(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// A parry vector as a nalgebra vector.
#[inline]
pub(crate) fn to_na(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// A nalgebra unit quaternion as parry's rotation type (glam's `DQuat`).
#[allow(dead_code)]
#[inline]
pub(crate) fn rotation_to_parry(q: &UnitQuaternion<f64>) -> Rotation {
    (*q).into()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_exact() {
        let v = Vector3::new(1.5, -2.25, 1e-300);
        assert_eq!(to_na(to_parry(&v)), v);
        let q = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1);
        let g = rotation_to_parry(&q);
        let back: UnitQuaternion<f64> = g.into();
        assert!((back.into_inner() - q.into_inner()).norm() < 1e-15);
        // The rotation acts on vectors the same way in both libraries.
        let rotated = to_na(g * to_parry(&v));
        assert!((rotated - q * v).norm() < 1e-12);
    }
}
