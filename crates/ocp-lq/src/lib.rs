//! A discrete-time linear-quadratic (LQ) optimal-control solver: Riccati recursion, exact
//! terminal equality, and box or ball input constraints solved to optimality.
//!
//! # The problem
//!
//! A system moves in steps `k = 0, 1, ..., N-1`. Its *state* `x(k)` (a vector of `nx` numbers,
//! say a position and a velocity) changes under an *input* `u(k)` (`nu` numbers, say a
//! force) by a linear rule, and every step has a quadratic cost:
//!
//! ```text
//! minimise   sum_{k<N} [ 1/2 x'Q x + x'S u + 1/2 u'R u + q'x + r'u ](k)
//!            + 1/2 x(N)'Q_N x(N) + q_N'x(N)
//! subject to x(k+1) = A(k) x(k) + B(k) u(k) + c(k),   x(0) = x0,
//!            C x(N) = d                               (optional: reach a target exactly),
//!            lower <= u(k) <= upper  or  |u(k)| <= u_max   (optional input constraint).
//! ```
//!
//! Every matrix may change from step to step. The answer is the best input sequence, the
//! states it produces, the cost, and a *feedback policy* `u(k) = K(k) x(k) + k(k)` that says
//! how the best input reacts when the state is not where the plan expected it.
//!
//! # How to use it
//!
//! 1. Describe the problem with [`Problem`]: `horizon` (`N`), `x0`, a list of [`Stage`]s (one
//!    per step, or a single one used at every step), a [`Terminal`] cost with an optional
//!    [`TerminalEquality`], and an [`InputConstraint`].
//! 2. Build a [`Solver`] once for the sizes (it owns all memory) with [`Settings`] (the
//!    defaults are fine).
//! 3. Call [`Solver::solve`] as often as you like; it returns a borrowed [`Solution`]:
//!    [`Solution::status`], `x`, `u`, `cost`, `terminal_multiplier`, `gains`, `offsets`,
//!    `iterations` and KKT [`Residuals`].
//!
//! Sizes are nalgebra dimensions: static (`U6`, `U3`; `SMatrix` data, the fast path, no heap
//! allocation in a solve) or runtime ([`Dyn`](nalgebra::Dyn); `DMatrix` data).
//!
//! ```
//! use ocp_lq::nalgebra::{Matrix1, Matrix2, Matrix2x1, OMatrix, DVector, U1, U2, Vector2, Dyn};
//! use ocp_lq::{InputConstraint, Problem, Settings, Solver, Stage, Status, Terminal, TerminalEquality};
//!
//! // A cart on a line: state (position, velocity), input an acceleration, step 0.1 s.
//! let dt = 0.1;
//! let stage = Stage::new(
//!     Matrix2::new(1.0, dt, 0.0, 1.0),        // A
//!     Matrix2x1::new(0.5 * dt * dt, dt),      // B
//!     Matrix2::identity() * 0.0,              // Q: no state cost on the way
//!     Matrix1::new(1.0),                      // R: effort
//! );
//! let mut terminal = Terminal::new(Matrix2::zeros());
//! // Arrive at position 1 with zero velocity: C = I, d = (1, 0).
//! terminal.equality = Some(TerminalEquality {
//!     c: OMatrix::<f64, Dyn, U2>::identity(2),
//!     d: DVector::from_vec(vec![1.0, 0.0]),
//! });
//! let mut problem = Problem {
//!     horizon: 50,
//!     x0: Vector2::zeros(),
//!     stages: vec![stage],
//!     terminal,
//!     input_constraint: InputConstraint::None,
//! };
//! let mut solver = Solver::new(U2, U1, 50, Settings::default())?;
//! let sol = solver.solve(&problem)?;
//! assert_eq!(sol.status, Status::Solved);
//! assert!((sol.x[50][0] - 1.0).abs() < 1e-9 && sol.x[50][1].abs() < 1e-9);
//! let free_cost = sol.cost;
//!
//! // The same with |u| <= 0.2 (the free optimum needs 0.235): an interior-point method, still O(N) per iteration.
//! problem.input_constraint = InputConstraint::Ball { radius: 0.2 };
//! let sol = solver.solve(&problem)?;
//! assert_eq!(sol.status, Status::Solved);
//! assert!(sol.u.iter().all(|u| u.norm() <= 0.2 + 1e-9));
//! assert!(sol.cost > free_cost);
//! # Ok::<(), ocp_lq::LqError>(())
//! ```
//!
//! # What you get, and what it means
//!
//! * **Exact solve** (no input constraint): one backward Riccati pass and one forward pass,
//!   `O(N nx^3)`, exact up to rounding. A terminal equality is handled exactly through its
//!   multiplier, never by a large penalty (see [`Solver`] for the recursion).
//! * **Input constraints** ([`InputMode::Optimal`], the default): a primal-dual interior-point
//!   method whose every Newton step is one Riccati pass; it stops when the scaled KKT residual
//!   is below [`Settings::tolerance`]. If the input bound makes the terminal equality
//!   impossible, the status is [`Status::Infeasible`], backed by a proof.
//! * **The clipping heuristic** ([`InputMode::Clip`]): the unconstrained optimum's policy
//!   with every input clipped to the set. Cheap, feasible for the input bound, not optimal.
//! * **Bad input** (wrong shapes, NaN, a non-convex problem, an unreachable or rank-deficient
//!   terminal equality, bad settings) is an [`LqError`] naming what is wrong and where. The
//!   solver never panics on any [`Problem`].
//! * **Reuse**: [`Solver::resolve`] re-solves a problem whose `x0`, `d` or linear terms
//!   changed without refactorising.
//!
//! # Static sizes, long horizons, many solves
//!
//! With `Const` sizes every matrix is an `SMatrix` on the stack and the kernels unroll. A
//! solver allocated once for a horizon is reused for every later solve of that horizon or a
//! shorter one without allocating; update the stages in place between solves.
//!
//! ```
//! use ocp_lq::nalgebra::{Dyn, OMatrix, SMatrix, SVector, DVector, U3, U6};
//! use ocp_lq::{InputConstraint, Problem, Settings, Solver, Stage, Status, Terminal, TerminalEquality};
//!
//! // A point mass in 3-D: state (position, velocity), input an acceleration, 1 s steps.
//! let mut a = SMatrix::<f64, 6, 6>::identity();
//! a.fixed_view_mut::<3, 3>(0, 3).fill_with_identity();
//! let mut b = SMatrix::<f64, 6, 3>::zeros();
//! b.fixed_view_mut::<3, 3>(0, 0).copy_from(&(SMatrix::<f64, 3, 3>::identity() * 0.5));
//! b.fixed_view_mut::<3, 3>(3, 0).fill_with_identity();
//! let n = 200;
//! let stage = Stage::new(a, b, SMatrix::zeros(), SMatrix::<f64, 3, 3>::identity());
//! // Time-varying data: one stage per step (here all equal).
//! let mut terminal = Terminal::new(SMatrix::zeros());
//! // Position and velocity zero at the end: 6 rows (3 rows would fix the position only).
//! terminal.equality = Some(TerminalEquality {
//!     c: OMatrix::<f64, Dyn, U6>::identity(6),
//!     d: DVector::zeros(6),
//! });
//! let mut problem = Problem {
//!     horizon: n,
//!     x0: SVector::<f64, 6>::new(-50.0, 20.0, 5.0, 0.0, 0.0, 0.0),
//!     stages: vec![stage; n],
//!     terminal,
//!     input_constraint: InputConstraint::Ball { radius: 0.05 },
//! };
//! let mut solver = Solver::new(U6, U3, n, Settings::default())?;
//! let sol = solver.solve(&problem)?;
//! assert_eq!(sol.status, Status::Solved);
//! assert!(sol.residuals.terminal < 1e-8);
//! // The affine policy u = K x + k: apply it to a perturbed state (another system, say).
//! let x = sol.x[10] + SVector::<f64, 6>::repeat(0.1);
//! let u = sol.feedback(10, &x).expect("k < N");
//! assert!(u.iter().all(|v| v.is_finite()));
//! // Change the data in place and solve again: no allocation.
//! problem.x0[0] = -40.0;
//! assert_eq!(solver.solve(&problem)?.status, Status::Solved);
//! # Ok::<(), ocp_lq::LqError>(())
//! ```
//!
//! # Without writing Rust: `ocp-lq-solve`
//!
//! The binary `ocp-lq-solve` (feature `cli`) solves a problem given as a JSON file and prints
//! the solution as JSON; three problem files ship in the crate's `problems/` folder:
//!
//! ```sh
//! cargo run --release -p ocp-lq --features cli --bin ocp-lq-solve -- crates/ocp-lq/problems/double-integrator.json
//! ```
//!
//! The file format, the answer, its exit codes and the speed against Clarabel are in the
//! crate's README.
//!
//! # Conventions
//!
//! * Matrices are nalgebra's (column-major); JSON and docs write them as lists of rows.
//! * `S` is `nx x nu` and enters the cost as `x'S u` (not `2 x'S u`).
//! * The terminal multiplier `nu` is that of the Lagrangian `J + nu'(C x(N) - d)`; the costate
//!   of stage `k` is `lambda(k) = dJ*/dx(k)`.
//! * Every residual in [`Residuals`] is an absolute infinity norm; the interior-point method
//!   stops on residuals scaled by the size of the data ([`Settings::tolerance`]).

// The README's examples run as doc tests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

/// The longest horizon a [`Solver`] or a [`Problem`] may have: `10^7` stages. The solver keeps
/// a few matrices per stage, about 16 GB at this size for `nx = 6`, `nu = 3` (static sizes;
/// 21 GB with runtime sizes);
/// [`Solver::workspace_bytes`] estimates it for any sizes before anything is allocated.
pub const MAX_HORIZON: usize = 10_000_000;

mod error;
mod ipm;
mod kkt;
mod linalg;
mod memory;
mod problem;
mod riccati;
mod sets;
mod settings;
mod solution;
mod solver;

pub use error::{Location, LqError};
pub use problem::{InputConstraint, LqAllocator, Problem, Stage, Terminal, TerminalEquality};
pub use settings::{InputMode, Settings};
pub use solution::{Residuals, Solution, Status, WarmStart};
pub use solver::Solver;

pub use nalgebra;
