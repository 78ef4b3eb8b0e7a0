//! The cascaded controller: outer position loop, inner attitude loop.

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::error::{QuadError, finite, non_negative, positive};
use crate::model::State;
use crate::params::VehicleParams;
use crate::reference::ReferencePoint;

/// How the desired heading is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum YawMode {
    /// Hold the heading the flight starts with.
    Hold,
    /// Point the body x axis along the reference's horizontal velocity when its speed is at
    /// least `min_speed` (m/s); below that, keep the last heading.
    AlongVelocity {
        /// Horizontal speed below which the heading is kept, m/s.
        min_speed: f64,
    },
}

/// Gains and settings of the cascaded controller. Plain data; [`ControllerSettings::validate`]
/// checks it (the tracker does).
///
/// Outer loop (every `position_period`), with `e_p = p_ref - p`, `e_v = v_ref - v`:
/// `a_cmd = a_ref + K_p e_p + K_d e_v + K_i int e_p + a_drag`, where `a_drag` is the drag of
/// the model at the reference velocity divided by `m` (when `drag_feedforward`), and the
/// thrust vector is `f = m (a_cmd + g e_z)`, its vertical part at least `0.1 m g` and its tilt
/// at most `tilt_max` (the horizontal part is scaled down; vertical has priority). The
/// integral is clamped so that `|K_i int e_p| <= integral_limit` per axis, accumulates only
/// on axes with `|e_p| < integral_zone`, and is frozen while the tilt limit or the thrust
/// limit is active (anti-windup).
///
/// Desired attitude: body z along `f`, heading from [`YawMode`]
/// (`y_d = z_d x x_c / |z_d x x_c|`, `x_d = y_d x z_d`, `x_c = (cos psi, sin psi, 0)`).
///
/// Inner loop (every `attitude_period`), on SO(3):
/// `e_R = 1/2 vee(R_d' R - R' R_d)`, `e_w = omega - R' (0, 0, psi_dot_d)`,
/// `tau = J (-K_R e_R - K_w e_w) + omega x J omega` (PD plus gyroscopic compensation), and
/// the collective thrust `T = f . (R e_z)`.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSettings {
    /// Position-loop period, s (default 0.01 s, 100 Hz). A whole multiple of the physics step.
    pub position_period: f64,
    /// Attitude-loop period, s (default 0.002 s, 500 Hz). A whole multiple of the physics step.
    pub attitude_period: f64,
    /// Horizontal position gain `K_p`, 1/s^2.
    pub kp_xy: f64,
    /// Horizontal velocity gain `K_d`, 1/s.
    pub kd_xy: f64,
    /// Horizontal integral gain `K_i`, 1/s^3.
    pub ki_xy: f64,
    /// Vertical position gain, 1/s^2.
    pub kp_z: f64,
    /// Vertical velocity gain, 1/s.
    pub kd_z: f64,
    /// Vertical integral gain, 1/s^3.
    pub ki_z: f64,
    /// Bound on each component of the integral term `K_i int e_p`, m/s^2 (default 2).
    pub integral_limit: f64,
    /// The integral accumulates only on the axes whose position error is below this, m
    /// (default 0.25 m): a large error (a step) is the proportional term's job, and the
    /// integral then stays free of wind-up.
    pub integral_zone: f64,
    /// Largest commanded tilt, rad (default 45 degrees: the default vehicle needs about 27
    /// degrees against its drag at 5 m/s, plus the plan's acceleration). In `(0, 80 degrees]`.
    pub tilt_max: f64,
    /// Roll/pitch attitude gain `K_R`, 1/s^2 (scaled by the inertia).
    pub kr_rp: f64,
    /// Roll/pitch rate gain `K_w`, 1/s.
    pub kw_rp: f64,
    /// Yaw attitude gain, 1/s^2.
    pub kr_yaw: f64,
    /// Yaw rate gain, 1/s.
    pub kw_yaw: f64,
    /// Heading choice (default [`YawMode::Hold`]).
    pub yaw: YawMode,
    /// Add the model's drag at the reference velocity as feed-forward (default `true`).
    pub drag_feedforward: bool,
}

impl Default for ControllerSettings {
    /// [`ControllerSettings::for_vehicle`] of the default vehicle.
    fn default() -> Self {
        Self::for_vehicle(&VehicleParams::default())
    }
}

impl ControllerSettings {
    /// Gains derived from the vehicle's motor time constant `tau_m` (the slowest actuator).
    ///
    /// Attitude: natural frequency `w_a = min(25, 0.6 / tau_m)` rad/s, damping 0.8, so
    /// `K_R = w_a^2`, `K_w = 1.6 w_a` (the loop with a first-order motor lag is stable for
    /// `w_a < 1.6 / tau_m`; this keeps a factor 2.7). Yaw at half that frequency.
    /// Position: `w_p = w_a / 5`, damping 0.9, so `K_p = w_p^2`, `K_d = 1.8 w_p`,
    /// `K_i = 0.2 w_p^3` (the third-order loop needs `K_i < K_p K_d = 1.8 w_p^3`); the
    /// integral works inside `integral_zone` only, which keeps step overshoot low.
    /// The default vehicle gets `w_a = 12`, `w_p = 2.4` rad/s.
    pub fn for_vehicle(params: &VehicleParams) -> Self {
        let wa = (0.6 / params.motor_time_constant).min(25.0);
        let wy = 0.5 * wa;
        let wp = wa / 5.0;
        Self {
            position_period: 0.01,
            attitude_period: 0.002,
            kp_xy: wp * wp,
            kd_xy: 1.8 * wp,
            ki_xy: 0.2 * wp * wp * wp,
            kp_z: wp * wp,
            kd_z: 1.8 * wp,
            ki_z: 0.2 * wp * wp * wp,
            integral_limit: 2.0,
            integral_zone: 0.25,
            tilt_max: 45f64.to_radians(),
            kr_rp: wa * wa,
            kw_rp: 1.6 * wa,
            kr_yaw: wy * wy,
            kw_yaw: 1.6 * wy,
            yaw: YawMode::Hold,
            drag_feedforward: true,
        }
    }

    /// Checks every field (the loop periods against the physics step are checked by the
    /// tracker).
    ///
    /// # Errors
    /// [`QuadError::NonFinite`] or [`QuadError::InvalidParameter`] for a gain that is negative
    /// (integral gains) or not positive (the others), a period that is not positive or a tilt
    /// limit outside `(0, 80 degrees]`.
    pub fn validate(&self) -> Result<(), QuadError> {
        positive("position_period", self.position_period)?;
        positive("attitude_period", self.attitude_period)?;
        positive("kp_xy", self.kp_xy)?;
        positive("kd_xy", self.kd_xy)?;
        non_negative("ki_xy", self.ki_xy)?;
        positive("kp_z", self.kp_z)?;
        positive("kd_z", self.kd_z)?;
        non_negative("ki_z", self.ki_z)?;
        non_negative("integral_limit", self.integral_limit)?;
        non_negative("integral_zone", self.integral_zone)?;
        positive("tilt_max", self.tilt_max)?;
        if self.tilt_max > 80f64.to_radians() {
            return Err(QuadError::InvalidParameter {
                name: "tilt_max",
                value: self.tilt_max,
                reason: "must not exceed 80 degrees",
            });
        }
        positive("kr_rp", self.kr_rp)?;
        positive("kw_rp", self.kw_rp)?;
        positive("kr_yaw", self.kr_yaw)?;
        positive("kw_yaw", self.kw_yaw)?;
        if let YawMode::AlongVelocity { min_speed } = self.yaw {
            finite("yaw.min_speed", min_speed)?;
            positive("yaw.min_speed", min_speed)?;
        }
        Ok(())
    }
}

/// The outer loop's output, held by the inner loop until the next outer update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionCommand {
    /// Desired thrust vector `f` in the world frame, N.
    pub thrust_vector: Vector3<f64>,
    /// Desired attitude `R_d`.
    pub attitude: Rotation3<f64>,
    /// Desired yaw rate about the world z axis, rad/s (the feed-forward of
    /// [`YawMode::AlongVelocity`]: `(v_x a_y - v_y a_x) / (v_x^2 + v_y^2)`; 0 when holding).
    pub yaw_rate: f64,
    /// Whether the tilt or thrust limit clipped the command.
    pub limited: bool,
}

/// The cascaded controller with its internal state (integral, heading).
#[derive(Debug, Clone)]
pub struct Controller {
    settings: ControllerSettings,
    mass: f64,
    gravity: f64,
    inertia: Matrix3<f64>,
    drag_linear: Vector3<f64>,
    drag_quadratic: Vector3<f64>,
    max_thrust: f64,
    integral: Vector3<f64>,
    heading: f64,
    command: PositionCommand,
}

impl Controller {
    /// A controller for `params`, at rest with heading `heading` (rad).
    ///
    /// # Errors
    /// Any error of [`ControllerSettings::validate`] or [`VehicleParams::validate`].
    pub fn new(
        settings: ControllerSettings,
        params: &VehicleParams,
        heading: f64,
    ) -> Result<Self, QuadError> {
        settings.validate()?;
        params.validate()?;
        finite("heading", heading)?;
        let hover = Vector3::new(0.0, 0.0, params.mass * params.gravity);
        Ok(Self {
            settings,
            mass: params.mass,
            gravity: params.gravity,
            inertia: params.inertia,
            drag_linear: params.drag_linear,
            drag_quadratic: params.drag_quadratic,
            max_thrust: params.max_total_thrust(),
            integral: Vector3::zeros(),
            heading,
            command: PositionCommand {
                thrust_vector: hover,
                attitude: Rotation3::from_euler_angles(0.0, 0.0, heading),
                yaw_rate: 0.0,
                limited: false,
            },
        })
    }

    /// The settings in use.
    pub fn settings(&self) -> &ControllerSettings {
        &self.settings
    }

    /// The latest outer-loop command.
    pub fn command(&self) -> &PositionCommand {
        &self.command
    }

    /// Outer loop: updates the thrust vector and desired attitude from the reference; `dt` is
    /// the time since the previous update (s) for the integral.
    pub fn update_position(
        &mut self,
        state: &State,
        reference: &ReferencePoint,
        dt: f64,
    ) -> PositionCommand {
        let s = &self.settings;
        let e_p = reference.position - state.position;
        let e_v = reference.velocity - state.velocity;
        let kp = Vector3::new(s.kp_xy, s.kp_xy, s.kp_z);
        let kd = Vector3::new(s.kd_xy, s.kd_xy, s.kd_z);
        let ki = Vector3::new(s.ki_xy, s.ki_xy, s.ki_z);

        let mut a_cmd = reference.acceleration
            + kp.component_mul(&e_p)
            + kd.component_mul(&e_v)
            + ki.component_mul(&self.integral);
        if s.drag_feedforward {
            let v_b = state.attitude.inverse_transform_vector(&reference.velocity);
            let drag_b = self.drag_linear.component_mul(&v_b)
                + self
                    .drag_quadratic
                    .component_mul(&v_b.abs())
                    .component_mul(&v_b);
            a_cmd += state.attitude.transform_vector(&drag_b) / self.mass;
        }
        let mut f = (a_cmd + Vector3::new(0.0, 0.0, self.gravity)) * self.mass;
        let mut limited = false;
        let f_z_min = 0.1 * self.mass * self.gravity;
        if f.z < f_z_min {
            f.z = f_z_min;
            limited = true;
        }
        let horizontal = f.xy().norm();
        let horizontal_max = f.z * s.tilt_max.tan();
        if horizontal > horizontal_max {
            let k = horizontal_max / horizontal;
            f.x *= k;
            f.y *= k;
            limited = true;
        }
        if f.norm() > self.max_thrust {
            limited = true;
        }
        if !limited {
            for i in 0..3 {
                if e_p[i].abs() < s.integral_zone {
                    self.integral[i] += e_p[i] * dt;
                }
                if ki[i] > 0.0 {
                    let bound = s.integral_limit / ki[i];
                    self.integral[i] = self.integral[i].clamp(-bound, bound);
                }
            }
        }

        let mut yaw_rate = 0.0;
        if let YawMode::AlongVelocity { min_speed } = s.yaw {
            let vh = reference.velocity.xy();
            if vh.norm() >= min_speed {
                self.heading = vh.y.atan2(vh.x);
                let ah = reference.acceleration.xy();
                yaw_rate = (vh.x * ah.y - vh.y * ah.x) / vh.norm_squared();
            }
        }
        let z_d = f.normalize();
        let x_c = Vector3::new(self.heading.cos(), self.heading.sin(), 0.0);
        let y_d = z_d.cross(&x_c).normalize();
        let x_d = y_d.cross(&z_d);
        let attitude = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x_d, y_d, z_d]));
        self.command = PositionCommand {
            thrust_vector: f,
            attitude,
            yaw_rate,
            limited,
        };
        self.command
    }

    /// Inner loop: collective thrust (N) and body torque (N m) toward the latest command.
    pub fn update_attitude(&self, state: &State) -> (f64, Vector3<f64>) {
        let s = &self.settings;
        let r = state.attitude.to_rotation_matrix();
        let rd = self.command.attitude;
        let m = rd.matrix().transpose() * r.matrix() - r.matrix().transpose() * rd.matrix();
        let e_r = 0.5 * Vector3::new(m[(2, 1)], m[(0, 2)], m[(1, 0)]);
        let kr = Vector3::new(s.kr_rp, s.kr_rp, s.kr_yaw);
        let kw = Vector3::new(s.kw_rp, s.kw_rp, s.kw_yaw);
        let omega = state.body_rates;
        let omega_d = r.transpose() * Vector3::new(0.0, 0.0, self.command.yaw_rate);
        let alpha = -kr.component_mul(&e_r) - kw.component_mul(&(omega - omega_d));
        let torque = self.inertia * alpha + omega.cross(&(self.inertia * omega));
        let body_z = r * Vector3::z();
        let thrust = self.command.thrust_vector.dot(&body_z).max(0.0);
        (thrust, torque)
    }
}
