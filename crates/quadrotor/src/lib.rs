//! A 6-DOF quadrotor model and a cascaded PID tracker that flies a time-stamped reference.
//!
//! The crate knows nothing of potential fields or planners: it flies any sequence of
//! `(t, position, velocity, acceleration)` samples (world frame, z up; body frame x forward,
//! y left, z up) and reports how well it followed them.
//!
//! * [`VehicleParams`]: mass, inertia, rotor geometry and rotor model, with three sourced sets
//!   ([`VehicleParams::px4_sih`] the 1 kg default, [`VehicleParams::hummingbird`],
//!   [`VehicleParams::crazyflie2`]).
//! * [`Model`]: Newton–Euler rigid body with rotor thrust `k_f w^2`, yaw torque `k_m w^2`,
//!   motor lag, drag and gravity, integrated by fixed-step RK4 ([`Model::step`]).
//! * [`Controller`]: outer position PID with acceleration feed-forward, anti-windup and a tilt
//!   limit; inner attitude PD on SO(3) with gyroscopic compensation; [`Mixer`] to rotor speeds
//!   with saturation priorities.
//! * [`Reference`]: Hermite interpolation of the samples.
//! * [`Tracker::fly`]: the whole loop, returning a [`Flight`] (status, samples for
//!   `track.csv`, [`TrackingMetrics`]).
//!
//! No I/O happens here; progress is reported through an optional callback.
//!
//! ```
//! use nalgebra::Vector3;
//! use quadrotor::{ControllerSettings, Reference, SimSettings, Tracker, VehicleParams};
//!
//! let tracker = Tracker::new(
//!     VehicleParams::default(),
//!     ControllerSettings::default(),
//!     SimSettings::default(),
//! )?;
//! let reference = Reference::constant(Vector3::new(0.0, 0.0, 10.0), 2.0)?;
//! let flight = tracker.fly(&reference, None, None)?;
//! assert!(flight.metrics.max_error_m < 1e-6);
//! # Ok::<(), quadrotor::QuadError>(())
//! ```

mod controller;
mod error;
mod mixer;
mod model;
mod params;
mod reference;
mod tracker;

pub use controller::{Controller, ControllerSettings, PositionCommand, YawMode};
pub use error::QuadError;
pub use mixer::{Mixer, MixerOutput};
pub use model::{MAX_PHYSICS_STEP, Model, State, StateDerivative};
pub use params::{PRESET_NAMES, RotorLayout, STANDARD_GRAVITY, VehicleParams};
pub use reference::{Interpolation, Reference, ReferencePoint, ReferenceSample};
pub use tracker::{
    Flight, FlightStatus, Infeasibility, InfeasibilityKind, SimSettings, TrackSample, Tracker,
    TrackingMetrics,
};
