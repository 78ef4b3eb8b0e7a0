//! Typed errors for invalid shapes and parameters.

use thiserror::Error;

/// Why an obstacle, a ground, a parameter set or a query input was rejected.
///
/// Every constructor of this crate validates its input and answers one of these instead of
/// panicking or silently patching a value.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FieldError {
    /// A number that must be finite is NaN or infinite.
    #[error("{what} must be finite, got {value}")]
    NonFinite {
        /// Which quantity.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A number that must be strictly positive is zero or negative.
    #[error("{what} must be > 0, got {value}")]
    NotPositive {
        /// Which quantity.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A coordinate beyond the magnitude this crate accepts for it.
    #[error("{what} must be within +-{limit} m, got {value}")]
    OutOfRange {
        /// Which quantity.
        what: &'static str,
        /// The offending value.
        value: f64,
        /// The largest magnitude accepted (m).
        limit: f64,
    },
    /// A number that must be zero or positive is negative.
    #[error("{what} must be >= 0, got {value}")]
    Negative {
        /// Which quantity.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A number below the smallest value it may take.
    #[error("{what} must be >= {minimum}, got {value}")]
    BelowMinimum {
        /// Which quantity.
        what: &'static str,
        /// The offending value.
        value: f64,
        /// The smallest value accepted.
        minimum: f64,
    },
    /// The points of a convex hull do not span a solid (fewer than four points, or all on one
    /// plane, line or point).
    #[error("degenerate convex hull: {reason}")]
    DegenerateHull {
        /// What is wrong with the point set.
        reason: String,
    },
    /// A compound obstacle has no parts.
    #[error("a compound obstacle needs at least one part")]
    EmptyCompound,
    /// A triangle mesh is not a valid closed, consistently wound surface.
    #[error("invalid triangle mesh: {reason}")]
    InvalidMesh {
        /// What is wrong with the mesh.
        reason: String,
    },
    /// A motion's keyframes or appear/vanish window are not a motion.
    #[error("invalid {what}: {reason}")]
    InvalidMotion {
        /// Which part of the motion.
        what: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A height grid has no cells or a size that does not match its height list.
    #[error("invalid height grid: {reason}")]
    InvalidGrid {
        /// What is wrong with the grid.
        reason: String,
    },
}

/// `Ok(())` when `value` is finite.
pub(crate) fn finite(what: &'static str, value: f64) -> Result<(), FieldError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(FieldError::NonFinite { what, value })
    }
}

/// `Ok(())` when `value` is finite and `> 0`.
pub(crate) fn positive(what: &'static str, value: f64) -> Result<(), FieldError> {
    finite(what, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(FieldError::NotPositive { what, value })
    }
}

/// `Ok(())` when `value` is finite and `>= 0`.
pub(crate) fn non_negative(what: &'static str, value: f64) -> Result<(), FieldError> {
    finite(what, value)?;
    if value >= 0.0 {
        Ok(())
    } else {
        Err(FieldError::Negative { what, value })
    }
}

/// `Ok(())` when every component of `v` is finite.
pub(crate) fn finite_vec(what: &'static str, v: &nalgebra::Vector3<f64>) -> Result<(), FieldError> {
    for &c in v.iter() {
        finite(what, c)?;
    }
    Ok(())
}
