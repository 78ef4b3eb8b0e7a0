//! Typed errors for bad input.

use std::fmt;

/// Where in a [`Problem`](crate::Problem) a piece of bad data sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// The initial state `x0`.
    InitialState,
    /// Stage `k` of the problem's `stages` list.
    Stage(usize),
    /// The terminal cost `1/2 x'Q_N x + q_N'x`.
    Terminal,
    /// The terminal equality `C x(N) = d`.
    TerminalEquality,
    /// The input constraint (box or ball).
    InputConstraint,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::InitialState => write!(f, "initial state"),
            Location::Stage(k) => write!(f, "stage {k}"),
            Location::Terminal => write!(f, "terminal cost"),
            Location::TerminalEquality => write!(f, "terminal equality"),
            Location::InputConstraint => write!(f, "input constraint"),
        }
    }
}

/// Bad input to the solver.
///
/// The outcome of a solve on valid input (solved, infeasible, out of iterations) is a
/// [`Status`](crate::Status) in the [`Solution`](crate::Solution), not an error.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LqError {
    /// The horizon `N` is zero.
    #[error("the horizon must be at least one stage")]
    ZeroHorizon,
    /// The horizon `N` exceeds [`MAX_HORIZON`](crate::MAX_HORIZON): the solver's buffers grow
    /// with it.
    #[error("the horizon {horizon} exceeds the largest supported, {max}")]
    HorizonTooLong {
        /// The horizon asked for.
        horizon: usize,
        /// [`MAX_HORIZON`](crate::MAX_HORIZON).
        max: usize,
    },
    /// The `stages` list has neither one entry nor `N` entries.
    #[error("the problem has {found} stages; it needs 1 (used at every step) or {horizon}")]
    StageCount {
        /// The horizon `N`.
        horizon: usize,
        /// The length of the `stages` list.
        found: usize,
    },
    /// A matrix or vector has the wrong shape.
    #[error("{location}: {matrix} is {}x{}, expected {}x{}", found.0, found.1, expected.0, expected.1)]
    Dimension {
        /// Where the matrix sits.
        location: Location,
        /// The matrix name (`"A"`, `"B"`, `"c"`, `"Q"`, `"S"`, `"R"`, `"q"`, `"r"`, `"C"`, `"d"`, ...).
        matrix: &'static str,
        /// The shape it must have (rows, columns).
        expected: (usize, usize),
        /// The shape it has.
        found: (usize, usize),
    },
    /// A matrix or vector holds a NaN or an infinity.
    #[error("{location}: {matrix} has a non-finite entry at ({row}, {col})")]
    NonFinite {
        /// Where the matrix sits.
        location: Location,
        /// The matrix name.
        matrix: &'static str,
        /// Row of the first non-finite entry.
        row: usize,
        /// Column of the first non-finite entry.
        col: usize,
    },
    /// A cost matrix that must be symmetric (`Q`, `R`, `Q_N`) is not.
    #[error("{location}: {matrix} is not symmetric")]
    NotSymmetric {
        /// Where the matrix sits.
        location: Location,
        /// The matrix name.
        matrix: &'static str,
    },
    /// The Riccati recursion met an input Hessian `R(k) + B(k)'P(k+1)B(k)` that is not positive
    /// definite: the problem is not strictly convex in `u(k)`.
    #[error(
        "stage {stage}: R + B'PB is not positive definite (the problem is not strictly convex in u)"
    )]
    NotPositiveDefinite {
        /// The stage `k`.
        stage: usize,
    },
    /// The terminal equality has no rows or more rows than the state has entries.
    #[error("the terminal equality has {rows} rows; it needs between 1 and nx = {nx}")]
    ConstraintRows {
        /// Rows of `C`.
        rows: usize,
        /// The state dimension.
        nx: usize,
    },
    /// The rows of `C` in `C x(N) = d` are linearly dependent.
    #[error("the rows of the terminal equality matrix C are linearly dependent")]
    RankDeficientConstraint,
    /// No input sequence can steer `C x(N)` to an arbitrary `d`: the matrix
    /// `C W C'` of the terminal constraint (a controllability Gramian) is singular.
    #[error("the terminal equality C x(N) = d is not reachable by any input sequence")]
    UnreachableConstraint,
    /// The box or ball is malformed.
    #[error("input constraint: {reason}")]
    InvalidInputConstraint {
        /// What is wrong.
        reason: &'static str,
    },
    /// A [`Settings`](crate::Settings) field is out of range.
    #[error("setting `{field}`: {reason}")]
    InvalidSettings {
        /// The field name.
        field: &'static str,
        /// Its admissible range.
        reason: &'static str,
    },
    /// The problem's sizes differ from the sizes the solver was built for.
    #[error(
        "the solver was built for nx = {solver_nx}, nu = {solver_nu}; the problem has nx = {nx}, nu = {nu}"
    )]
    SolverSize {
        /// The solver's state dimension.
        solver_nx: usize,
        /// The solver's input dimension.
        solver_nu: usize,
        /// The problem's state dimension.
        nx: usize,
        /// The problem's input dimension.
        nu: usize,
    },
    /// [`Solver::resolve`](crate::Solver::resolve) was called without a reusable factorisation
    /// (no previous exact solve, or the previous solve used the interior-point method).
    #[error("no factorisation to reuse: call solve() on an input-unconstrained problem first")]
    NoFactorisation,
    /// A [`WarmStart`](crate::WarmStart) does not fit the problem: a list of the wrong length
    /// or a value that is not finite.
    #[error("warm start: {field} {reason}")]
    InvalidWarmStart {
        /// The field of the warm start (`u`, `input_multipliers`, `terminal_multiplier`).
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
}
