//! Solver settings.

use crate::LqError;

/// How the solver treats the input constraint of a [`Problem`](crate::Problem).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InputMode {
    /// Solve the input-constrained problem to optimality with a Riccati-based primal-dual
    /// interior-point method (the default).
    #[default]
    Optimal,
    /// The paper's cheap heuristic (Chen et al. 2016, eq. 49): solve the problem *without* the
    /// input constraint, then apply its feedback policy in closed loop and clip each input to
    /// the set, `u(k) = clip(K(k) x(k) + k(k))` (componentwise for a box, radial projection for
    /// a ball). The result is feasible for the input constraint but **suboptimal**, and the
    /// terminal equality generally no longer holds; the status is
    /// [`Status::Clipped`](crate::Status::Clipped) and the residual is reported.
    Clip,
}

/// Settings of a [`Solver`](crate::Solver). Every field has a documented default
/// ([`Settings::default`]); [`Settings::validate`] checks the ranges.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// How the input constraint is handled. Default [`InputMode::Optimal`].
    pub input_mode: InputMode,
    /// Largest number of interior-point iterations. Default 100. At least 1.
    pub max_iterations: usize,
    /// Convergence tolerance of the interior-point method on the scaled KKT residual
    /// (stationarity, primal feasibility, complementarity and the terminal equality, each
    /// divided by `1 +` the size of the data it involves). Default `1e-10`. In `(0, 1e-2]`.
    pub tolerance: f64,
    /// Fraction of the step to the boundary of the positive orthant that the interior-point
    /// method takes. Default `0.99`. In `(0, 1)`.
    pub step_fraction: f64,
    /// Relative pivot threshold of the Cholesky factorisations: a pivot (diagonal of the
    /// Schur complement) below `pivot_tolerance` times the matrix's own diagonal entry means "not positive definite" (for `R + B'PB`), "rank
    /// deficient" (for `C C'`) or "unreachable" (for the terminal Gramian `C W C'`).
    /// Default `1e-12`. In `(0, 1e-3]`. The interior-point Newton systems only require positive
    /// pivots: their barrier terms make `R + H_b + B'PB` positive definite but stiff.
    pub pivot_tolerance: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            input_mode: InputMode::Optimal,
            max_iterations: 100,
            tolerance: 1e-10,
            step_fraction: 0.99,
            pivot_tolerance: 1e-12,
        }
    }
}

impl Settings {
    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`LqError::InvalidSettings`] naming the first field out of range.
    pub fn validate(&self) -> Result<(), LqError> {
        if self.max_iterations == 0 {
            return Err(LqError::InvalidSettings {
                field: "max_iterations",
                reason: "must be at least 1",
            });
        }
        if !(self.tolerance > 0.0 && self.tolerance <= 1e-2) {
            return Err(LqError::InvalidSettings {
                field: "tolerance",
                reason: "must be in (0, 1e-2]",
            });
        }
        if !(self.step_fraction > 0.0 && self.step_fraction < 1.0) {
            return Err(LqError::InvalidSettings {
                field: "step_fraction",
                reason: "must be in (0, 1)",
            });
        }
        if !(self.pivot_tolerance > 0.0 && self.pivot_tolerance <= 1e-3) {
            return Err(LqError::InvalidSettings {
                field: "pivot_tolerance",
                reason: "must be in (0, 1e-3]",
            });
        }
        Ok(())
    }
}
