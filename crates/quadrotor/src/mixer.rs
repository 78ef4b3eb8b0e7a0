//! The mixer: collective thrust and body torques to rotor speeds, with saturation.

use nalgebra::{Matrix4, Vector3, Vector4};

use crate::error::QuadError;
use crate::model::Model;

/// Rotor speeds chosen by the mixer and whether it had to give anything up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MixerOutput {
    /// Rotor-speed command, rad/s, each within `[w_min, w_max]`.
    pub rotor_speeds: Vector4<f64>,
    /// `true` when the requested thrust or torque could not be met exactly because a rotor
    /// reached a speed limit.
    pub saturated: bool,
}

/// Inverts the allocation `(T, tau) = A (w_1^2, ..., w_4^2)` with priorities under saturation.
///
/// With `u_i = w_i^2` bounded by `[w_min^2, w_max^2]`, the request is split into its
/// roll/pitch part `u_rp = A^-1 (0, tau_x, tau_y, 0)`, its collective part `T / (4 k_f)` per
/// rotor and its yaw part `u_y = A^-1 (0, 0, 0, tau_z)`. Priority, highest first:
///
/// 1. roll and pitch: if the spread of `u_rp` exceeds `w_max^2 - w_min^2`, `u_rp` is scaled
///    down to fit (the attitude stays controllable);
/// 2. collective thrust: shifted by the least amount that keeps `u_c + u_rp` within bounds;
/// 3. yaw: `lambda u_y` with the largest `lambda` in `[0, 1]` that stays within bounds.
#[derive(Debug, Clone)]
pub struct Mixer {
    allocation_inv: Matrix4<f64>,
    k_f: f64,
    u_min: f64,
    u_max: f64,
}

impl Mixer {
    /// The mixer of `model`'s rotor layout.
    ///
    /// # Errors
    /// [`QuadError::InvalidParameter`] when the allocation matrix is singular (it is not for
    /// any valid [`crate::VehicleParams`]).
    pub fn new(model: &Model) -> Result<Self, QuadError> {
        let p = model.params();
        let allocation_inv =
            model
                .allocation()
                .try_inverse()
                .ok_or(QuadError::InvalidParameter {
                    name: "arm_length",
                    value: p.arm_length,
                    reason: "the rotor allocation matrix is singular",
                })?;
        Ok(Self {
            allocation_inv,
            k_f: p.k_f,
            u_min: p.rotor_speed_min * p.rotor_speed_min,
            u_max: p.rotor_speed_max * p.rotor_speed_max,
        })
    }

    /// Rotor speeds for collective thrust `thrust` (N) and body torque `torque` (N m).
    pub fn mix(&self, thrust: f64, torque: &Vector3<f64>) -> MixerOutput {
        let mut saturated = false;
        let mut rp = self.allocation_inv * Vector4::new(0.0, torque.x, torque.y, 0.0);
        let yaw = self.allocation_inv * Vector4::new(0.0, 0.0, 0.0, torque.z);
        let span = self.u_max - self.u_min;
        let spread = rp.max() - rp.min();
        if spread > span {
            rp *= span / spread;
            saturated = true;
        }
        let c_wanted = thrust / (4.0 * self.k_f);
        let c_lo = self.u_min - rp.min();
        let c_hi = self.u_max - rp.max();
        let c = if c_wanted < c_lo {
            saturated = true;
            c_lo
        } else if c_wanted > c_hi {
            saturated = true;
            c_hi.max(c_lo)
        } else {
            c_wanted
        };
        let base = rp.add_scalar(c);
        let mut lambda: f64 = 1.0;
        for i in 0..4 {
            let limit = if yaw[i] > 0.0 {
                (self.u_max - base[i]) / yaw[i]
            } else if yaw[i] < 0.0 {
                (self.u_min - base[i]) / yaw[i]
            } else {
                f64::INFINITY
            };
            lambda = lambda.min(limit.max(0.0));
        }
        if lambda < 1.0 {
            saturated = true;
        }
        let u = base + yaw * lambda;
        let rotor_speeds = u.map(|ui| ui.clamp(self.u_min, self.u_max).sqrt());
        MixerOutput {
            rotor_speeds,
            saturated,
        }
    }
}
