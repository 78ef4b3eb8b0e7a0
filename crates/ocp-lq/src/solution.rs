//! The outcome of a solve.

use nalgebra::{DVector, DefaultAllocator, Dim, OMatrix, OVector};

use crate::LqAllocator;

/// How a solve ended. Bad input is an [`LqError`](crate::LqError) instead.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// The optimum was found: exactly (Riccati, no input constraint) or to the KKT tolerance of
    /// [`Settings::tolerance`](crate::Settings::tolerance) (interior-point method).
    Solved,
    /// [`InputMode::Clip`](crate::InputMode::Clip): the clipped closed-loop rollout of the
    /// input-unconstrained optimum. Feasible for the input constraint, **not optimal**, and the
    /// terminal equality holds only up to [`Residuals::terminal`].
    Clipped,
    /// The input constraint and the terminal equality cannot hold together. Proven by a Farkas
    /// certificate: a multiplier `nu` with `nu'(C x(N) - d) > 0` for every admissible input
    /// sequence (kept in [`Solution::terminal_multiplier`]). `x`, `u` hold the last iterate.
    Infeasible,
    /// The interior-point method reached
    /// [`Settings::max_iterations`](crate::Settings::max_iterations) without meeting the
    /// tolerance; `x`, `u` hold the last iterate.
    MaxIterations,
    /// The interior-point method broke down (step lengths near zero, or a Newton system that
    /// could not be factorised after the first iteration) without a proof of infeasibility;
    /// `x`, `u` hold the last iterate and the policy is not meaningful.
    NumericalError,
}

/// KKT residuals of the returned solution, all absolute (infinity norms).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Residuals {
    /// `max_k |R u + S'x + r + B'lambda(k+1) + G'z|`, the stationarity of the Lagrangian in
    /// `u(k)`, with the costates `lambda` from the adjoint recursion
    /// `lambda(N) = Q_N x(N) + q_N + C'nu`, `lambda(k) = Q x + S u + q + A'lambda(k+1)` and `z` the
    /// multipliers of the input constraint (zero without one).
    pub stationarity: f64,
    /// `|C x(N) - d|`, zero without a terminal equality.
    pub terminal: f64,
    /// Largest violation of the input constraint: `max(lower - u, u - upper, 0)` for a box,
    /// `max(|u| - radius, 0)` for a ball.
    pub input_violation: f64,
    /// Largest complementarity product `s_i z_i` of the input constraint (zero without one).
    pub complementarity: f64,
}

/// The solution of a [`Problem`](crate::Problem), owned by the [`Solver`](crate::Solver) and
/// overwritten by its next solve (clone it to keep it).
///
/// The **affine feedback policy** `u(k) = K(k) x(k) + k(k)` ([`Solution::gains`],
/// [`Solution::offsets`], [`Solution::feedback`]) reproduces `u` along `x` and gives the
/// optimal first-order reaction to a perturbed state:
///
/// * without an input constraint it is the exact optimal policy of the problem with the
///   terminal multiplier `nu` held fixed (the Lagrangian with terminal cost
///   `q_N + C'nu`), i.e. `k(k)` has the terminal multiplier folded in;
/// * for the interior-point solution it is the policy of the final Riccati factorisation, whose
///   input Hessian is `R + H_b`, `H_b` the barrier Hessian of the input constraint at the
///   solution: along directions where the constraint is active `H_b` is very large, so the
///   feedback there is nearly zero (the input stays on the bound), and along inactive
///   directions it is the unconstrained feedback. `k(k) = u(k) - K(k) x(k)` exactly.
///   Applied to another system the policy can leave the input set; project if needed.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution<NX: Dim, NU: Dim>
where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    /// How the solve ended.
    pub status: Status,
    /// States `x(0..=N)` (`N + 1` entries).
    pub x: Vec<OVector<f64, NX>>,
    /// Inputs `u(0..N)` (`N` entries).
    pub u: Vec<OVector<f64, NU>>,
    /// The cost `J` of `(x, u)`: the optimal cost for [`Status::Solved`], the cost of the
    /// clipped rollout for [`Status::Clipped`]. For every other status it is the cost of the
    /// last iterate, which is no solution (it may violate the input bound or the terminal
    /// equality), and means nothing; report none then.
    pub cost: f64,
    /// The multiplier `nu` of `C x(N) = d` (empty without a terminal equality). The
    /// Lagrangian is `J + nu'(C x(N) - d)`.
    pub terminal_multiplier: DVector<f64>,
    /// Feedback gains `K(k)`, `nu x nx` (`N` entries).
    pub gains: Vec<OMatrix<f64, NU, NX>>,
    /// Feedforward terms `k(k)` (`N` entries), with the terminal multiplier folded in.
    pub offsets: Vec<OVector<f64, NU>>,
    /// Multipliers `z >= 0` of the input constraint written as `g(u) <= 0`, `m` per stage in
    /// stage order: for a box `m = 2 nu`, first the rows `lower - u <= 0`, then `u - upper <= 0`;
    /// for a ball `m = 1`, the row `1/2 (|u|^2 - radius^2) <= 0`. Empty without an input
    /// constraint (and in [`InputMode::Clip`](crate::InputMode::Clip)).
    pub input_multipliers: Vec<f64>,
    /// 1 for an exact solve (one Riccati factorisation); for the interior-point method, its
    /// iterations (one factorisation each, plus one for the warm start).
    pub iterations: usize,
    /// KKT residuals of `(x, u, nu)`.
    pub residuals: Residuals,
}

impl<NX: Dim, NU: Dim> Solution<NX, NU>
where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    /// The policy's input at stage `k` for state `x`: `K(k) x + k(k)`. Returns `None` if `k` is
    /// not below the horizon.
    pub fn feedback(&self, k: usize, x: &OVector<f64, NX>) -> Option<OVector<f64, NU>> {
        let gain = self.gains.get(k)?;
        let offset = self.offsets.get(k)?;
        Some(gain * x + offset)
    }

    /// The horizon `N` of this solution.
    pub fn horizon(&self) -> usize {
        self.u.len()
    }
}

/// A starting point for the interior-point method: usually the [`Solution`] of an earlier,
/// similar problem (the previous re-linearisation of a sequential scheme, the previous step
/// of a receding horizon shifted by one stage). See [`Solver::solve_warm`](crate::Solver::solve_warm).
///
/// Every list may be empty, meaning "no guess": without `u` the inputs start from the
/// input-unconstrained optimum (as a cold [`Solver::solve`](crate::Solver::solve)) and the
/// terminal multiplier at that optimum's; with `u` but no terminal multiplier, it starts at
/// zero; without multipliers of the input constraint, they start at 1. A warm start that
/// does not end in a solution or a proof of infeasibility is dropped and the cold start
/// decides: a guess changes how fast a problem is solved, never what it is reported to be.
#[derive(Debug, Clone, Copy)]
pub struct WarmStart<'a, NU: Dim>
where
    DefaultAllocator: nalgebra::allocator::Allocator<NU>,
{
    /// Inputs `u(0..N)` (`N` entries). Pulled strictly inside the input set before use.
    pub u: &'a [OVector<f64, NU>],
    /// Multipliers of the input constraint in the layout of
    /// [`Solution::input_multipliers`] (`m` per stage). Each is raised to at least
    /// [`WarmStart::MULTIPLIER_FLOOR`] before use.
    pub input_multipliers: &'a [f64],
    /// The terminal multiplier `nu` (as many entries as the terminal equality has rows).
    pub terminal_multiplier: &'a [f64],
}

impl<'a, NU: Dim> WarmStart<'a, NU>
where
    DefaultAllocator: nalgebra::allocator::Allocator<NU>,
{
    /// Smallest constraint multiplier a warm start begins with: a multiplier at zero (an
    /// inactive constraint of the earlier problem) would pin its complementarity product at
    /// zero and the first steps would be cut short.
    pub const MULTIPLIER_FLOOR: f64 = 1e-3;

    /// The warm start of an earlier solution of a problem with the same horizon.
    pub fn from_solution<NX: Dim>(solution: &'a Solution<NX, NU>) -> Self
    where
        DefaultAllocator: LqAllocator<NX, NU>,
    {
        Self {
            u: &solution.u,
            input_multipliers: &solution.input_multipliers,
            terminal_multiplier: solution.terminal_multiplier.as_slice(),
        }
    }
}
