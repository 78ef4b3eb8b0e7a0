//! Rotations from roll, pitch and yaw (the scenario files' angles).

use nalgebra::UnitQuaternion;

use crate::error::{FieldError, finite};

/// A rotation from roll, pitch and yaw in radians: `R = Rz(yaw) Ry(pitch) Rx(roll)`, i.e. roll
/// about the world x axis first, then pitch about y, then yaw about z (nalgebra's
/// `UnitQuaternion::from_euler_angles`).
///
/// # Errors
/// [`FieldError::NonFinite`] for a non-finite angle.
pub fn rotation_from_rpy(
    roll: f64,
    pitch: f64,
    yaw: f64,
) -> Result<UnitQuaternion<f64>, FieldError> {
    finite("roll", roll)?;
    finite("pitch", pitch)?;
    finite("yaw", yaw)?;
    Ok(UnitQuaternion::from_euler_angles(roll, pitch, yaw))
}

/// As [`rotation_from_rpy`] with the angles in degrees (the scenario files' unit).
///
/// # Errors
/// [`FieldError::NonFinite`] for a non-finite angle.
pub fn rotation_from_rpy_degrees(
    roll: f64,
    pitch: f64,
    yaw: f64,
) -> Result<UnitQuaternion<f64>, FieldError> {
    rotation_from_rpy(roll.to_radians(), pitch.to_radians(), yaw.to_radians())
}
