//! Vehicle parameter sets: mass, inertia, rotor geometry and rotor model.

use nalgebra::{Matrix3, Vector3};

use crate::error::{QuadError, finite, non_negative, positive};

/// Standard gravity, m/s^2.
pub const STANDARD_GRAVITY: f64 = 9.806_65;

/// Where the four rotors sit in the body frame (x forward, y left, z up).
///
/// Rotor `i` spins with direction `s_i = +1` (counter-clockwise seen from above, rotor angular
/// velocity along `+z_B`) or `s_i = -1` (clockwise). Adjacent rotors spin in opposite directions,
/// so the reaction torques `-s_i k_m w_i^2` cancel at equal speeds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RotorLayout {
    /// "+" frame: rotor 0 at `(+l, 0)`, 1 at `(0, +l)`, 2 at `(-l, 0)`, 3 at `(0, -l)`;
    /// spins `+1, -1, +1, -1`.
    Plus,
    /// "x" frame: rotor 0 at `(+a, +a)`, 1 at `(-a, +a)`, 2 at `(-a, -a)`, 3 at `(+a, -a)` with
    /// `a = l / sqrt(2)`; spins `+1, -1, +1, -1`.
    Cross,
}

/// Physical parameters of a quadrotor. Plain data; call [`VehicleParams::validate`] (the
/// simulator does) before use.
///
/// Rotor `i` at speed `w_i` (rad/s) gives thrust `k_f w_i^2` along `+z_B` and a reaction torque
/// `-s_i k_m w_i^2` about `z_B`. Its speed follows the command with a first-order lag
/// `dw_i/dt = (w_cmd,i - w_i) / tau_m`, the command clamped to `[w_min, w_max]`.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleParams {
    /// Mass `m`, kg. Must be positive.
    pub mass: f64,
    /// Inertia `J` about the centre of mass in body axes, kg m^2. Symmetric positive definite.
    pub inertia: Matrix3<f64>,
    /// Rotor arrangement.
    pub layout: RotorLayout,
    /// Distance `l` from the centre of mass to each rotor axis, m.
    pub arm_length: f64,
    /// Thrust coefficient `k_f`, N/(rad/s)^2. Must be positive.
    pub k_f: f64,
    /// Yaw-torque coefficient `k_m`, N m/(rad/s)^2. Must be positive.
    pub k_m: f64,
    /// Motor time constant `tau_m`, s. Must be positive.
    pub motor_time_constant: f64,
    /// Lowest rotor speed `w_min`, rad/s (0 lets a rotor stop).
    pub rotor_speed_min: f64,
    /// Highest rotor speed `w_max`, rad/s.
    pub rotor_speed_max: f64,
    /// Linear body drag coefficients `D1` (body axes), N/(m/s): `F_B = -D1 v_B`.
    pub drag_linear: Vector3<f64>,
    /// Quadratic body drag coefficients `D2` (body axes), N/(m/s)^2: `F_B = -D2 |v_B| v_B`
    /// component-wise.
    pub drag_quadratic: Vector3<f64>,
    /// Angular damping coefficients (body axes), N m/(rad/s): `tau_B = -K_w omega`.
    pub angular_drag: Vector3<f64>,
    /// Gravitational acceleration `g`, m/s^2 (along `-z`).
    pub gravity: f64,
}

impl Default for VehicleParams {
    /// The 1 kg-class default, [`VehicleParams::px4_sih`].
    fn default() -> Self {
        Self::px4_sih()
    }
}

/// Names accepted by [`VehicleParams::preset`], in the order of the constructors.
pub const PRESET_NAMES: [&str; 3] = ["px4_sih", "hummingbird", "crazyflie2"];

impl VehicleParams {
    /// The parameter set called `name` (one of [`PRESET_NAMES`]: `"px4_sih"`,
    /// `"hummingbird"`, `"crazyflie2"`), for loading a vehicle by name from a scenario file;
    /// `None` for any other name.
    pub fn preset(name: &str) -> Option<Self> {
        match name {
            "px4_sih" => Some(Self::px4_sih()),
            "hummingbird" => Some(Self::hummingbird()),
            "crazyflie2" => Some(Self::crazyflie2()),
            _ => None,
        }
    }

    /// The 1 kg-class default vehicle (the paper plans for `m = 1 kg`).
    ///
    /// Source: the default parameters of the PX4 "Simulation-In-Hardware" (SIH) quadrotor:
    /// `SIH_MASS = 1.0 kg`, `SIH_IXX = SIH_IYY = 0.025`, `SIH_IZZ = 0.030 kg m^2`,
    /// `SIH_T_MAX = 5 N` per rotor, `SIH_Q_MAX = 0.1 N m` per rotor, `SIH_L_ROLL = SIH_L_PITCH =
    /// 0.2 m` (moment arms of an "x" frame, so the arm length is `0.2 sqrt(2)` m),
    /// `SIH_T_TAU = 0.05 s`, `SIH_KDV = 1.0 N/(m/s)` (linear drag, isotropic) and
    /// `SIH_KDW = 0.025 N m/(rad/s)` (angular damping).
    ///
    /// SIH works with a normalised throttle; this model maps it to rotor speed by choosing
    /// `w_max = 1000 rad/s`, hence `k_f = 5 / 1000^2 = 5e-6 N/(rad/s)^2` and
    /// `k_m = 0.1 / 1000^2 = 1e-7 N m/(rad/s)^2`. Hover is at about 700 rad/s
    /// (thrust-to-weight ratio about 2.04).
    pub fn px4_sih() -> Self {
        let w_max: f64 = 1000.0;
        Self {
            mass: 1.0,
            inertia: Matrix3::from_diagonal(&Vector3::new(0.025, 0.025, 0.030)),
            layout: RotorLayout::Cross,
            arm_length: 0.2 * std::f64::consts::SQRT_2,
            k_f: 5.0 / (w_max * w_max),
            k_m: 0.1 / (w_max * w_max),
            motor_time_constant: 0.05,
            rotor_speed_min: 0.0,
            rotor_speed_max: w_max,
            drag_linear: Vector3::repeat(1.0),
            drag_quadratic: Vector3::zeros(),
            angular_drag: Vector3::repeat(0.025),
            gravity: STANDARD_GRAVITY,
        }
    }

    /// The AscTec Hummingbird ("+" frame).
    ///
    /// Source: the Hummingbird values of this project's specification: `m = 0.5 kg`,
    /// `J = diag(3.65e-3, 3.68e-3, 7.03e-3) kg m^2`, arm `0.17 m`, `k_f = 5.57e-6 N/(rad/s)^2`,
    /// `k_m = 1.36e-7 N m/(rad/s)^2`, motor lag `0.005 s`, rotor speed at most `1500 rad/s`.
    /// No drag (none given). Thrust-to-weight ratio about 10.2.
    pub fn hummingbird() -> Self {
        Self {
            mass: 0.5,
            inertia: Matrix3::from_diagonal(&Vector3::new(3.65e-3, 3.68e-3, 7.03e-3)),
            layout: RotorLayout::Plus,
            arm_length: 0.17,
            k_f: 5.57e-6,
            k_m: 1.36e-7,
            motor_time_constant: 0.005,
            rotor_speed_min: 0.0,
            rotor_speed_max: 1500.0,
            drag_linear: Vector3::zeros(),
            drag_quadratic: Vector3::zeros(),
            angular_drag: Vector3::zeros(),
            gravity: STANDARD_GRAVITY,
        }
    }

    /// The Bitcraze Crazyflie 2 ("x" frame).
    ///
    /// Source: the Crazyflie 2 values of this project's specification: `m = 0.03 kg`,
    /// `J = diag(1.43e-5, 1.43e-5, 2.89e-5) kg m^2`, arm `0.043 m`, `k_f = 2.3e-8 N/(rad/s)^2`,
    /// `k_m = 7.8e-10 N m/(rad/s)^2`, motor lag `0.072 s`, rotor speed at most `2500 rad/s`.
    /// No drag (none given). Thrust-to-weight ratio about 1.95.
    pub fn crazyflie2() -> Self {
        Self {
            mass: 0.03,
            inertia: Matrix3::from_diagonal(&Vector3::new(1.43e-5, 1.43e-5, 2.89e-5)),
            layout: RotorLayout::Cross,
            arm_length: 0.043,
            k_f: 2.3e-8,
            k_m: 7.8e-10,
            motor_time_constant: 0.072,
            rotor_speed_min: 0.0,
            rotor_speed_max: 2500.0,
            drag_linear: Vector3::zeros(),
            drag_quadratic: Vector3::zeros(),
            angular_drag: Vector3::zeros(),
            gravity: STANDARD_GRAVITY,
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`QuadError::NonPositiveMass`], [`QuadError::InertiaNotPositiveDefinite`],
    /// [`QuadError::NonPositiveThrustCoefficient`], [`QuadError::NonFinite`] for NaN or infinite
    /// values, and [`QuadError::InvalidParameter`] for any other field out of range (including
    /// `w_max` too low to hover).
    pub fn validate(&self) -> Result<(), QuadError> {
        finite("mass", self.mass)?;
        if self.mass <= 0.0 {
            return Err(QuadError::NonPositiveMass(self.mass));
        }
        for (i, v) in self.inertia.iter().enumerate() {
            if !v.is_finite() {
                return Err(QuadError::NonFinite {
                    name: [
                        "J_xx", "J_yx", "J_zx", "J_xy", "J_yy", "J_zy", "J_xz", "J_yz", "J_zz",
                    ][i],
                    value: *v,
                });
            }
        }
        let scale = self.inertia.amax();
        let asym = (self.inertia - self.inertia.transpose()).amax();
        if scale <= 0.0 || asym > 1e-12 * scale || self.inertia.cholesky().is_none() {
            return Err(QuadError::InertiaNotPositiveDefinite);
        }
        positive("arm_length", self.arm_length)?;
        finite("k_f", self.k_f)?;
        if self.k_f <= 0.0 {
            return Err(QuadError::NonPositiveThrustCoefficient(self.k_f));
        }
        positive("k_m", self.k_m)?;
        positive("motor_time_constant", self.motor_time_constant)?;
        non_negative("rotor_speed_min", self.rotor_speed_min)?;
        positive("rotor_speed_max", self.rotor_speed_max)?;
        if self.rotor_speed_max <= self.rotor_speed_min {
            return Err(QuadError::InvalidParameter {
                name: "rotor_speed_max",
                value: self.rotor_speed_max,
                reason: "must exceed rotor_speed_min",
            });
        }
        for (name, d) in [
            ("drag_linear", &self.drag_linear),
            ("drag_quadratic", &self.drag_quadratic),
            ("angular_drag", &self.angular_drag),
        ] {
            for v in d.iter() {
                non_negative(name, *v)?;
            }
        }
        positive("gravity", self.gravity)?;
        let w_h = self.hover_rotor_speed();
        if w_h >= self.rotor_speed_max || w_h <= self.rotor_speed_min {
            return Err(QuadError::InvalidParameter {
                name: "rotor_speed_max",
                value: self.rotor_speed_max,
                reason: "the hover speed sqrt(m g / (4 k_f)) must lie strictly between the rotor speed limits",
            });
        }
        Ok(())
    }

    /// Hover rotor speed `w_h = sqrt(m g / (4 k_f))`, rad/s.
    pub fn hover_rotor_speed(&self) -> f64 {
        (self.mass * self.gravity / (4.0 * self.k_f)).sqrt()
    }

    /// Largest collective thrust `4 k_f w_max^2`, N.
    pub fn max_total_thrust(&self) -> f64 {
        4.0 * self.k_f * self.rotor_speed_max * self.rotor_speed_max
    }

    /// Smallest collective thrust `4 k_f w_min^2`, N.
    pub fn min_total_thrust(&self) -> f64 {
        4.0 * self.k_f * self.rotor_speed_min * self.rotor_speed_min
    }

    /// Rotor positions in the body frame (`z = 0`), m, in rotor order.
    pub fn rotor_positions(&self) -> [Vector3<f64>; 4] {
        let l = self.arm_length;
        match self.layout {
            RotorLayout::Plus => [
                Vector3::new(l, 0.0, 0.0),
                Vector3::new(0.0, l, 0.0),
                Vector3::new(-l, 0.0, 0.0),
                Vector3::new(0.0, -l, 0.0),
            ],
            RotorLayout::Cross => {
                let a = l * std::f64::consts::FRAC_1_SQRT_2;
                [
                    Vector3::new(a, a, 0.0),
                    Vector3::new(-a, a, 0.0),
                    Vector3::new(-a, -a, 0.0),
                    Vector3::new(a, -a, 0.0),
                ]
            }
        }
    }

    /// Spin directions `s_i` (`+1` counter-clockwise seen from above), in rotor order.
    pub fn rotor_spins(&self) -> [f64; 4] {
        [1.0, -1.0, 1.0, -1.0]
    }
}
