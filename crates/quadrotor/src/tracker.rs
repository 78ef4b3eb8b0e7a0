//! Flying a reference: the simulation loop, feasibility check and tracking metrics.

use nalgebra::{Vector3, Vector4};

use crate::controller::{Controller, ControllerSettings};
use crate::error::{QuadError, positive};
use crate::mixer::Mixer;
use crate::model::{MAX_PHYSICS_STEP, Model, State};
use crate::params::VehicleParams;
use crate::reference::Reference;

/// Simulation settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SimSettings {
    /// Physics (RK4) step `h`, s (default 0.002 s, 500 Hz). `0 < h <= MAX_PHYSICS_STEP` and
    /// `h <= tau_m` (the motor time constant).
    pub physics_step: f64,
    /// Interval between recorded [`TrackSample`]s, s (default 0.1 s). A whole multiple of the
    /// physics step.
    pub output_interval: f64,
    /// Extra time flown after the reference's last sample, s (default 0). The reference
    /// then holds its last position at rest, so a plan that ends with speed shows the stop in
    /// the error metrics.
    pub settle_time: f64,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            physics_step: MAX_PHYSICS_STEP,
            output_interval: 0.1,
            settle_time: 0.0,
        }
    }
}

/// One recorded instant of a flight: the columns of `track.csv`
/// (`t,x_ref,y_ref,z_ref,x,y,z,roll,pitch,yaw,error`) and a little more.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackSample {
    /// Time, s.
    pub t: f64,
    /// Reference position, m.
    pub reference: Vector3<f64>,
    /// Flown position, m.
    pub position: Vector3<f64>,
    /// Flown velocity, m/s.
    pub velocity: Vector3<f64>,
    /// Roll (Z-Y-X Euler), rad.
    pub roll: f64,
    /// Pitch, rad.
    pub pitch: f64,
    /// Yaw, rad.
    pub yaw: f64,
    /// Position error `|p - p_ref|`, m.
    pub error: f64,
    /// Rotor speeds, rad/s.
    pub rotor_speeds: Vector4<f64>,
}

/// Tracking metrics, taken at every physics step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingMetrics {
    /// Largest position error `max |p - p_ref|`, m.
    pub max_error_m: f64,
    /// Root-mean-square position error, m.
    pub rms_error_m: f64,
    /// Largest tilt (body z against world z), rad.
    pub max_tilt_rad: f64,
    /// Time during which the mixer had at least one rotor at a speed limit, s.
    pub saturated_time_s: f64,
    /// Simulated time, s.
    pub duration_s: f64,
}

/// Why a reference cannot be flown by this vehicle with these settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InfeasibilityKind {
    /// The required thrust `|m (a_ref + g e_z) + drag(v_ref)|` exceeds the rotors' maximum.
    ThrustAboveMax {
        /// Required collective thrust, N.
        required_n: f64,
        /// Largest collective thrust `4 k_f w_max^2`, N.
        available_n: f64,
    },
    /// The reference accelerates downward faster than gravity allows (rotors cannot pull).
    DownwardBeyondGravity {
        /// Vertical component of the required thrust vector, N (not positive).
        required_vertical_n: f64,
    },
    /// The required thrust vector tilts more than the controller's `tilt_max`.
    TiltAboveLimit {
        /// Required tilt, rad.
        required_rad: f64,
        /// The limit, rad.
        limit_rad: f64,
    },
}

/// The first instant at which a reference asks too much.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Infeasibility {
    /// Time, s.
    pub t: f64,
    /// What is exceeded.
    pub kind: InfeasibilityKind,
}

/// How a flight ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FlightStatus {
    /// The reference was feasible and flown to its end.
    Completed,
    /// The reference needs more than the vehicle gives (checked before the flight); the
    /// flight was still simulated to its end with the controller saturating, and its samples
    /// and metrics show the result.
    Infeasible(Infeasibility),
    /// The state became non-finite at time `t` (s); the flight stopped there.
    Diverged {
        /// Time, s.
        t: f64,
    },
}

/// A flown reference.
#[derive(Debug, Clone)]
pub struct Flight {
    /// How it ended.
    pub status: FlightStatus,
    /// The trajectory every `output_interval` (first at the reference's start time).
    pub samples: Vec<TrackSample>,
    /// Metrics over every physics step.
    pub metrics: TrackingMetrics,
    /// The state at the end.
    pub final_state: State,
}

/// A vehicle, its controller settings and the simulation settings, validated once; flies any
/// number of references.
#[derive(Debug, Clone)]
pub struct Tracker {
    model: Model,
    mixer: Mixer,
    controller: ControllerSettings,
    sim: SimSettings,
    position_every: usize,
    attitude_every: usize,
    output_every: usize,
}

/// `period / step` as a whole number of steps, or an error.
fn steps_per(name: &'static str, period: f64, step: f64) -> Result<usize, QuadError> {
    let bad = QuadError::PeriodNotMultiple { name, period, step };
    if !period.is_finite() || period <= 0.0 {
        return Err(bad);
    }
    let n = (period / step).round();
    if n < 1.0 || (n * step - period).abs() > 1e-9 * period || n > 1e12 {
        return Err(bad);
    }
    // n is a positive whole number below 1e12 here.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    Ok(n as usize)
}

impl Tracker {
    /// Validates everything and builds the model and mixer.
    ///
    /// # Errors
    /// Any error of [`VehicleParams::validate`] and [`ControllerSettings::validate`];
    /// [`QuadError::StepTooLarge`] when the physics step exceeds [`MAX_PHYSICS_STEP`] or the
    /// motor time constant; [`QuadError::PeriodNotMultiple`] when a loop period or the output
    /// interval is not a whole multiple of the physics step.
    pub fn new(
        vehicle: VehicleParams,
        controller: ControllerSettings,
        sim: SimSettings,
    ) -> Result<Self, QuadError> {
        let model = Model::new(vehicle)?;
        controller.validate()?;
        let h = positive("physics_step", sim.physics_step)?;
        if h > MAX_PHYSICS_STEP {
            return Err(QuadError::StepTooLarge {
                step: h,
                max: MAX_PHYSICS_STEP,
            });
        }
        let tau = model.params().motor_time_constant;
        if h > tau {
            return Err(QuadError::StepTooLarge { step: h, max: tau });
        }
        crate::error::non_negative("settle_time", sim.settle_time)?;
        let position_every = steps_per("position_period", controller.position_period, h)?;
        let attitude_every = steps_per("attitude_period", controller.attitude_period, h)?;
        let output_every = steps_per("output_interval", sim.output_interval, h)?;
        let mixer = Mixer::new(&model)?;
        Ok(Self {
            model,
            mixer,
            controller,
            sim,
            position_every,
            attitude_every,
            output_every,
        })
    }

    /// The vehicle model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The mixer.
    pub fn mixer(&self) -> &Mixer {
        &self.mixer
    }

    /// The controller settings.
    pub fn controller_settings(&self) -> &ControllerSettings {
        &self.controller
    }

    /// The simulation settings.
    pub fn sim_settings(&self) -> &SimSettings {
        &self.sim
    }

    /// Checks, at every position-loop instant of the reference, that the thrust vector it
    /// needs, `f = m (a_ref + g e_z) + D(v_ref)` (the drag evaluated with a level body, as
    /// the feed-forward does), is within the rotors' reach and the tilt limit. Returns the
    /// first violation, if any.
    pub fn check_feasibility(&self, reference: &Reference) -> Option<Infeasibility> {
        let p = self.model.params();
        let dt = self.controller.position_period;
        let t0 = reference.start_time();
        let span = reference.end_time() - t0;
        // span / dt is finite and positive: both are validated.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let n = (span / dt).ceil() as usize;
        let mut cursor = 0;
        for k in 0..=n {
            let t = (t0 + k as f64 * dt).min(reference.end_time());
            let r = reference.eval_from(&mut cursor, t);
            let v = r.velocity;
            let drag = p.drag_linear.component_mul(&v)
                + p.drag_quadratic.component_mul(&v.abs()).component_mul(&v);
            let f = (r.acceleration + Vector3::new(0.0, 0.0, p.gravity)) * p.mass + drag;
            let kind = if f.z <= 0.0 {
                Some(InfeasibilityKind::DownwardBeyondGravity {
                    required_vertical_n: f.z,
                })
            } else if f.norm() > p.max_total_thrust() {
                Some(InfeasibilityKind::ThrustAboveMax {
                    required_n: f.norm(),
                    available_n: p.max_total_thrust(),
                })
            } else {
                let tilt = f.xy().norm().atan2(f.z);
                (tilt > self.controller.tilt_max).then_some(InfeasibilityKind::TiltAboveLimit {
                    required_rad: tilt,
                    limit_rad: self.controller.tilt_max,
                })
            };
            if let Some(kind) = kind {
                return Some(Infeasibility { t, kind });
            }
        }
        None
    }

    /// Flies `reference` from its start time to its end (plus `settle_time`).
    ///
    /// `initial`: the state at the start; `None` starts in trim on the reference
    /// ([`State::trimmed`] with heading 0). `progress`, if
    /// given, is called with the fraction done (in `(0, 1]`, about a hundred times, last with
    /// 1.0). Loops: position every `position_period`, attitude and mixer every
    /// `attitude_period`, physics (RK4) every `physics_step`; metrics at every physics step.
    ///
    /// An infeasible reference (see [`Tracker::check_feasibility`]) is still flown and
    /// reported as [`FlightStatus::Infeasible`].
    ///
    /// # Errors
    /// [`QuadError::InvalidInitialState`] when `initial` is not finite, its quaternion is not
    /// of unit norm or a rotor speed lies outside the limits.
    pub fn fly(
        &self,
        reference: &Reference,
        initial: Option<State>,
        mut progress: Option<&mut dyn FnMut(f64)>,
    ) -> Result<Flight, QuadError> {
        let params = self.model.params();
        let t0 = reference.start_time();
        let mut cursor = 0;
        let r0 = reference.eval_from(&mut cursor, t0);
        let mut state = if let Some(s) = initial {
            if !s.is_finite() {
                return Err(QuadError::InvalidInitialState("a component is not finite"));
            }
            if (s.attitude.norm() - 1.0).abs() > 1e-9 {
                return Err(QuadError::InvalidInitialState(
                    "the attitude quaternion is not of unit norm",
                ));
            }
            let tol = 1e-9 * params.rotor_speed_max;
            if s.rotor_speeds
                .iter()
                .any(|w| *w < params.rotor_speed_min - tol || *w > params.rotor_speed_max + tol)
            {
                return Err(QuadError::InvalidInitialState(
                    "a rotor speed is outside the rotor-speed limits",
                ));
            }
            s
        } else {
            State::trimmed(params, &r0, 0.0)
        };
        let (_, _, yaw0) = state.euler_angles();
        let mut controller = Controller::new(self.controller.clone(), params, yaw0)?;
        let mut status = match self.check_feasibility(reference) {
            Some(inf) => FlightStatus::Infeasible(inf),
            None => FlightStatus::Completed,
        };

        let h = self.sim.physics_step;
        let duration = reference.end_time() - t0 + self.sim.settle_time;
        // duration / h is finite and positive (validated inputs).
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let n_steps = ((duration / h) - 1e-9).ceil().max(1.0) as usize;
        let position_dt = self.controller.position_period;
        let progress_every = (n_steps / 100).max(1);

        let mut samples = Vec::with_capacity(n_steps / self.output_every + 2);
        let mut max_error = (state.position - r0.position).norm();
        let mut sum_sq = max_error * max_error;
        let mut max_tilt_key = state.tilt_key();
        let mut saturated_time = 0.0;
        samples.push(record(t0, &r0.position, &state));

        let mut w_cmd = state.rotor_speeds;
        let mut saturated = false;
        let mut steps_done = 0;
        for k in 0..n_steps {
            let t = t0 + k as f64 * h;
            if k % self.position_every == 0 {
                let r = reference.eval_from(&mut cursor, t);
                controller.update_position(&state, &r, position_dt);
            }
            if k % self.attitude_every == 0 {
                let (thrust, torque) = controller.update_attitude(&state);
                let out = self.mixer.mix(thrust, &torque);
                w_cmd = out.rotor_speeds;
                saturated = out.saturated;
            }
            if saturated {
                saturated_time += h;
            }
            self.model.step(&mut state, &w_cmd, h);
            steps_done = k + 1;
            let t_next = t0 + (k + 1) as f64 * h;
            if !state.is_finite() {
                status = FlightStatus::Diverged { t: t_next };
                break;
            }
            let r_pos = reference.eval_from(&mut cursor, t_next).position;
            let e = (state.position - r_pos).norm();
            max_error = max_error.max(e);
            sum_sq += e * e;
            max_tilt_key = max_tilt_key.max(state.tilt_key());
            if (k + 1) % self.output_every == 0 || k + 1 == n_steps {
                samples.push(record(t_next, &r_pos, &state));
            }
            if let Some(cb) = progress.as_mut()
                && ((k + 1) % progress_every == 0 || k + 1 == n_steps)
            {
                cb((k + 1) as f64 / n_steps as f64);
            }
        }
        let metrics = TrackingMetrics {
            max_error_m: max_error,
            rms_error_m: (sum_sq / (steps_done + 1) as f64).sqrt(),
            max_tilt_rad: 2.0 * max_tilt_key.sqrt().atan(),
            saturated_time_s: saturated_time,
            duration_s: steps_done as f64 * h,
        };
        Ok(Flight {
            status,
            samples,
            metrics,
            final_state: state,
        })
    }
}

fn record(t: f64, reference: &Vector3<f64>, state: &State) -> TrackSample {
    let (roll, pitch, yaw) = state.euler_angles();
    TrackSample {
        t,
        reference: *reference,
        position: state.position,
        velocity: state.velocity,
        roll,
        pitch,
        yaw,
        error: (state.position - reference).norm(),
        rotor_speeds: state.rotor_speeds,
    }
}
