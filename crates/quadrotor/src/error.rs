//! Typed errors for bad input. Outcomes of a flight (an infeasible reference, a diverged
//! simulation) are not errors: they are reported in [`crate::FlightStatus`].

use thiserror::Error;

/// Bad input to the quadrotor model, the controller, the reference or the simulation settings.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum QuadError {
    /// A parameter or sample value is NaN or infinite.
    #[error("{name} is not finite ({value})")]
    NonFinite {
        /// Which quantity.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The vehicle mass is zero or negative.
    #[error("mass must be positive, got {0} kg")]
    NonPositiveMass(f64),
    /// The inertia matrix is not symmetric positive definite.
    #[error("inertia matrix is not symmetric positive definite")]
    InertiaNotPositiveDefinite,
    /// The rotor thrust coefficient `k_f` is zero or negative.
    #[error("thrust coefficient k_f must be positive, got {0} N/(rad/s)^2")]
    NonPositiveThrustCoefficient(f64),
    /// Any other parameter out of its admissible range.
    #[error("{name} = {value} is invalid: {reason}")]
    InvalidParameter {
        /// Which parameter.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// What the parameter must satisfy.
        reason: &'static str,
    },
    /// The physics step exceeds the allowed maximum [`crate::MAX_PHYSICS_STEP`].
    #[error("physics step {step} s exceeds the maximum {max} s")]
    StepTooLarge {
        /// The requested step, s.
        step: f64,
        /// The allowed maximum, s.
        max: f64,
    },
    /// A loop or output period is not a whole multiple of the physics step.
    #[error("{name} = {period} s is not a positive whole multiple of the physics step {step} s")]
    PeriodNotMultiple {
        /// Which period.
        name: &'static str,
        /// The requested period, s.
        period: f64,
        /// The physics step, s.
        step: f64,
    },
    /// The reference has fewer than two samples.
    #[error("a reference needs at least two samples, got {0}")]
    TooFewSamples(usize),
    /// Sample times do not increase strictly.
    #[error("reference sample {index} has time {t} s, not after the previous sample's")]
    TimesNotIncreasing {
        /// Index of the offending sample.
        index: usize,
        /// Its time, s.
        t: f64,
    },
    /// A reference sample carries a non-finite value.
    #[error("reference sample {index}: {name} is not finite")]
    NonFiniteSample {
        /// Index of the offending sample.
        index: usize,
        /// Which field.
        name: &'static str,
    },
    /// The initial state handed to a flight is not finite or its quaternion is degenerate.
    #[error("initial state: {0}")]
    InvalidInitialState(&'static str),
}

/// Returns `Err(QuadError::NonFinite)` when `value` is NaN or infinite.
pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64, QuadError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(QuadError::NonFinite { name, value })
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, QuadError> {
    finite(name, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(QuadError::InvalidParameter {
            name,
            value,
            reason: "must be positive",
        })
    }
}

/// Checks that `value` is finite and not negative.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64, QuadError> {
    finite(name, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(QuadError::InvalidParameter {
            name,
            value,
            reason: "must not be negative",
        })
    }
}
