//! The 6-DOF rigid-body model and its fixed-step RK4 integrator.

use nalgebra::{
    Matrix3, Matrix4, Quaternion, Rotation3, SVector, UnitQuaternion, Vector3, Vector4,
};

use crate::error::QuadError;
use crate::params::VehicleParams;
use crate::reference::ReferencePoint;

/// The largest physics step the integrator accepts, s (2 ms, a 500 Hz physics rate).
pub const MAX_PHYSICS_STEP: f64 = 0.002;

/// The state of the vehicle. World frame: z up; body frame: x forward, y left, z up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Position of the centre of mass in the world frame, m.
    pub position: Vector3<f64>,
    /// Velocity in the world frame, m/s.
    pub velocity: Vector3<f64>,
    /// Attitude: rotates body vectors into the world frame (`x_W = q x_B`).
    pub attitude: UnitQuaternion<f64>,
    /// Body angular rates `omega` in the body frame, rad/s.
    pub body_rates: Vector3<f64>,
    /// Rotor speeds `w_i`, rad/s, in rotor order (see [`crate::RotorLayout`]).
    pub rotor_speeds: Vector4<f64>,
}

impl State {
    /// At rest at `position` with heading `yaw` (rad), level, every rotor at the hover speed
    /// `sqrt(m g / (4 k_f))`.
    pub fn hover(params: &VehicleParams, position: Vector3<f64>, yaw: f64) -> Self {
        Self {
            position,
            velocity: Vector3::zeros(),
            attitude: UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
            body_rates: Vector3::zeros(),
            rotor_speeds: Vector4::repeat(params.hover_rotor_speed()),
        }
    }

    /// In trim on a reference point: at its position and velocity, body z along the thrust
    /// vector it needs, `f = m (a + g e_z) + D(v)` (drag with a level body), heading `yaw`
    /// (rad), zero body rates, every rotor at `sqrt(|f| / (4 k_f))` clamped to the limits.
    /// With zero velocity and acceleration this is [`State::hover`]. When `f` does not point
    /// upward the attitude is level.
    pub fn trimmed(params: &VehicleParams, reference: &ReferencePoint, yaw: f64) -> Self {
        let v = reference.velocity;
        let drag = params.drag_linear.component_mul(&v)
            + params
                .drag_quadratic
                .component_mul(&v.abs())
                .component_mul(&v);
        let f =
            (reference.acceleration + Vector3::new(0.0, 0.0, params.gravity)) * params.mass + drag;
        if reference.acceleration == Vector3::zeros() && v == Vector3::zeros() {
            return Self::hover(params, reference.position, yaw);
        }
        let attitude = if f.z > 0.0 {
            let z_d = f.normalize();
            let x_c = Vector3::new(yaw.cos(), yaw.sin(), 0.0);
            let y_d = z_d.cross(&x_c).normalize();
            let x_d = y_d.cross(&z_d);
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
                Matrix3::from_columns(&[x_d, y_d, z_d]),
            ))
        } else {
            UnitQuaternion::from_euler_angles(0.0, 0.0, yaw)
        };
        let w = (f.norm() / (4.0 * params.k_f))
            .sqrt()
            .clamp(params.rotor_speed_min, params.rotor_speed_max);
        Self {
            position: reference.position,
            velocity: v,
            attitude,
            body_rates: Vector3::zeros(),
            rotor_speeds: Vector4::repeat(w),
        }
    }

    /// Tilt: the angle between the body z axis and the world z axis, rad, in `[0, pi]`.
    ///
    /// With `q = (w, x, y, z)`: `tilt = 2 atan2(sqrt(x^2 + y^2), sqrt(w^2 + z^2))`, accurate
    /// near zero where `acos(R_zz)` is not.
    pub fn tilt(&self) -> f64 {
        let q = self.attitude.quaternion();
        2.0 * (q.i * q.i + q.j * q.j)
            .sqrt()
            .atan2((q.w * q.w + q.k * q.k).sqrt())
    }

    /// `(x^2 + y^2) / (w^2 + z^2)` of the quaternion: `tan^2(tilt / 2)`, a cheap quantity
    /// that increases with the tilt (infinite when upside down).
    pub(crate) fn tilt_key(&self) -> f64 {
        let q = self.attitude.quaternion();
        (q.i * q.i + q.j * q.j) / (q.w * q.w + q.k * q.k)
    }

    /// Roll, pitch, yaw (Z-Y-X Euler angles), rad.
    pub fn euler_angles(&self) -> (f64, f64, f64) {
        self.attitude.euler_angles()
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.position.iter().all(|v| v.is_finite())
            && self.velocity.iter().all(|v| v.is_finite())
            && self.attitude.coords.iter().all(|v| v.is_finite())
            && self.body_rates.iter().all(|v| v.is_finite())
            && self.rotor_speeds.iter().all(|v| v.is_finite())
    }
}

/// The time derivative of a [`State`] (the quaternion part unnormalised).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateDerivative {
    /// `dp/dt = v`, m/s.
    pub position: Vector3<f64>,
    /// `dv/dt`, m/s^2.
    pub velocity: Vector3<f64>,
    /// `dq/dt = 1/2 q ⊗ (0, omega)`.
    pub attitude: Quaternion<f64>,
    /// `d omega/dt`, rad/s^2.
    pub body_rates: Vector3<f64>,
    /// `dw/dt`, rad/s^2.
    pub rotor_speeds: Vector4<f64>,
}

/// Flat state vector for the integrator: p(3), v(3), q(4, nalgebra order i j k w), omega(3), w(4).
type Flat = SVector<f64, 17>;

/// The rigid-body quadrotor: Newton–Euler equations with rotor thrust, yaw torque, motor lag,
/// drag and gravity.
///
/// ```text
/// dp/dt     = v
/// dv/dt     = (R (0, 0, T) + R F_d(R' v)) / m - g e_z
/// dq/dt     = 1/2 q ⊗ (0, omega)
/// J domega/dt = tau - omega x J omega - K_w omega
/// dw_i/dt   = (w_cmd,i - w_i) / tau_m
/// ```
///
/// with `T = k_f sum w_i^2`, `tau = sum_i r_i x (0, 0, k_f w_i^2) + (0, 0, -sum_i s_i k_m w_i^2)`
/// and `F_d(v_B) = -D1 v_B - D2 |v_B| v_B` (component-wise). The reaction torque of the motors'
/// angular acceleration and the rotors' own gyroscopic moment are neglected.
#[derive(Debug, Clone)]
pub struct Model {
    params: VehicleParams,
    inertia_inv: Matrix3<f64>,
    allocation: Matrix4<f64>,
}

impl Model {
    /// Builds the model after validating `params`.
    ///
    /// # Errors
    /// Any error of [`VehicleParams::validate`].
    pub fn new(params: VehicleParams) -> Result<Self, QuadError> {
        params.validate()?;
        let inertia_inv = params
            .inertia
            .try_inverse()
            .ok_or(QuadError::InertiaNotPositiveDefinite)?;
        let pos = params.rotor_positions();
        let spin = params.rotor_spins();
        let mut allocation = Matrix4::zeros();
        for i in 0..4 {
            allocation[(0, i)] = params.k_f;
            allocation[(1, i)] = params.k_f * pos[i].y;
            allocation[(2, i)] = -params.k_f * pos[i].x;
            allocation[(3, i)] = -spin[i] * params.k_m;
        }
        Ok(Self {
            params,
            inertia_inv,
            allocation,
        })
    }

    /// The vehicle parameters.
    pub fn params(&self) -> &VehicleParams {
        &self.params
    }

    /// The allocation matrix `A` with `(T, tau_x, tau_y, tau_z) = A (w_1^2, ..., w_4^2)`:
    /// rows `k_f`, `k_f y_i`, `-k_f x_i`, `-s_i k_m`.
    pub fn allocation(&self) -> &Matrix4<f64> {
        &self.allocation
    }

    /// Collective thrust (N) and body torque (N m) produced by the rotor speeds.
    pub fn wrench(&self, rotor_speeds: &Vector4<f64>) -> (f64, Vector3<f64>) {
        let w2 = rotor_speeds.component_mul(rotor_speeds);
        let u = self.allocation * w2;
        (u[0], Vector3::new(u[1], u[2], u[3]))
    }

    /// Clamps a rotor-speed command to `[w_min, w_max]`.
    pub fn clamp_command(&self, w_cmd: &Vector4<f64>) -> Vector4<f64> {
        w_cmd.map(|w| w.clamp(self.params.rotor_speed_min, self.params.rotor_speed_max))
    }

    /// Angular momentum about the centre of mass in the world frame, `L = R J omega`, N m s.
    pub fn angular_momentum(&self, state: &State) -> Vector3<f64> {
        state.attitude * (self.params.inertia * state.body_rates)
    }

    /// The time derivative of `state` under the (already clamped) rotor command `w_cmd`.
    pub fn derivative(&self, state: &State, w_cmd: &Vector4<f64>) -> StateDerivative {
        let d = self.derivative_flat(&pack(state), w_cmd);
        StateDerivative {
            position: d.fixed_rows::<3>(0).into_owned(),
            velocity: d.fixed_rows::<3>(3).into_owned(),
            attitude: Quaternion::from(d.fixed_rows::<4>(6).into_owned()),
            body_rates: d.fixed_rows::<3>(10).into_owned(),
            rotor_speeds: d.fixed_rows::<4>(13).into_owned(),
        }
    }

    fn derivative_flat(&self, x: &Flat, w_cmd: &Vector4<f64>) -> Flat {
        let p = &self.params;
        let v = x.fixed_rows::<3>(3).into_owned();
        let q = Quaternion::from(x.fixed_rows::<4>(6).into_owned());
        let omega = x.fixed_rows::<3>(10).into_owned();
        let w = x.fixed_rows::<4>(13).into_owned();

        // The intermediate RK4 stages carry slightly non-unit quaternions: rotate with q/|q|.
        let rot = UnitQuaternion::new_normalize(q).to_rotation_matrix();
        let (thrust, torque) = self.wrench(&w);
        let v_b = rot.inverse_transform_vector(&v);
        let drag_b = -p.drag_linear.component_mul(&v_b)
            - p.drag_quadratic
                .component_mul(&v_b.abs())
                .component_mul(&v_b);
        let force_b = Vector3::new(0.0, 0.0, thrust) + drag_b;
        let mut accel = (rot * force_b) / p.mass;
        accel.z -= p.gravity;

        let q_dot = q * Quaternion::from_imag(omega) * 0.5;
        let j_omega = p.inertia * omega;
        let omega_dot = self.inertia_inv
            * (torque - omega.cross(&j_omega) - p.angular_drag.component_mul(&omega));
        let w_dot = (w_cmd - w) / p.motor_time_constant;

        let mut d = Flat::zeros();
        d.fixed_rows_mut::<3>(0).copy_from(&v);
        d.fixed_rows_mut::<3>(3).copy_from(&accel);
        d.fixed_rows_mut::<4>(6).copy_from(&q_dot.coords);
        d.fixed_rows_mut::<3>(10).copy_from(&omega_dot);
        d.fixed_rows_mut::<4>(13).copy_from(&w_dot);
        d
    }

    /// Advances `state` by one classical RK4 step of length `h` (s) with the rotor command
    /// `w_cmd` held constant (clamped to the rotor-speed limits first); the quaternion is
    /// renormalised after the step.
    ///
    /// The step length is the caller's responsibility here; [`crate::Tracker`] checks
    /// `0 < h <= MAX_PHYSICS_STEP` and `h <= tau_m`.
    pub fn step(&self, state: &mut State, w_cmd: &Vector4<f64>, h: f64) {
        let u = self.clamp_command(w_cmd);
        let x = pack(state);
        let k1 = self.derivative_flat(&x, &u);
        let k2 = self.derivative_flat(&(x + k1 * (0.5 * h)), &u);
        let k3 = self.derivative_flat(&(x + k2 * (0.5 * h)), &u);
        let k4 = self.derivative_flat(&(x + k3 * h), &u);
        let next = x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0);
        *state = unpack(&next);
    }
}

fn pack(s: &State) -> Flat {
    let mut x = Flat::zeros();
    x.fixed_rows_mut::<3>(0).copy_from(&s.position);
    x.fixed_rows_mut::<3>(3).copy_from(&s.velocity);
    x.fixed_rows_mut::<4>(6).copy_from(&s.attitude.coords);
    x.fixed_rows_mut::<3>(10).copy_from(&s.body_rates);
    x.fixed_rows_mut::<4>(13).copy_from(&s.rotor_speeds);
    x
}

fn unpack(x: &Flat) -> State {
    State {
        position: x.fixed_rows::<3>(0).into_owned(),
        velocity: x.fixed_rows::<3>(3).into_owned(),
        attitude: UnitQuaternion::new_normalize(Quaternion::from(
            x.fixed_rows::<4>(6).into_owned(),
        )),
        body_rates: x.fixed_rows::<3>(10).into_owned(),
        rotor_speeds: x.fixed_rows::<4>(13).into_owned(),
    }
}
