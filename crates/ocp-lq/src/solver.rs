//! The solver: its workspaces, the checks of a problem and a warm start, and the dispatch
//! to the exact solve, the clipping heuristic or the interior-point method.

use nalgebra::{DMatrix, DVector, DefaultAllocator, Dim, Dyn, OMatrix, OVector, U1};

use crate::ipm::IpmWorkspace;
use crate::kkt::{InputMultipliers, KktWorkspace, cost};
use crate::linalg::gemv_n;
use crate::memory::grow;
use crate::riccati::{Riccati, TerminalFactor};
use crate::sets::AnySet;
use crate::{
    InputConstraint, InputMode, LqAllocator, LqError, Problem, Residuals, Settings, Solution,
    Status, WarmStart, sets,
};

pub(crate) type Mat<R, C> = OMatrix<f64, R, C>;
pub(crate) type Vect<D> = OVector<f64, D>;
/// The gains `K_g(k)` on the terminal multiplier, the multiplier `nu` (both in their first
/// `nc` columns or entries) and `nc`.
pub(crate) type GradientGains<'a, NX, NU> = (&'a [Mat<NU, NX>], &'a Vect<NX>, usize);

/// A reusable LQ solver for one pair of sizes `(nx, nu)`.
///
/// Build it once ([`Solver::new`], [`Solver::for_problem`]) and call [`Solver::solve`] as often
/// as needed. `NX`, `NU` are nalgebra dimensions: `Const<N>` (e.g. `U6`, `U3`) for the static
/// fast path, [`Dyn`] for sizes chosen at run time.
///
/// # Allocation
/// The solver owns every buffer: per-stage Riccati factors, interior-point variables and the
/// [`Solution`]. They grow (allocate) only when a solve has a longer horizon than every solve
/// before, or when the number of terminal-equality rows changes. A solve of a horizon (and a
/// number of terminal rows) already seen allocates nothing, with static or runtime sizes: the
/// kernels work in place on the solver's buffers. [`Solution::feedback`] allocates its result
/// for runtime sizes.
///
/// # Method
/// *Exact solve* (no input constraint). The backward Riccati recursion, for `k = N-1 .. 0`,
/// with `P(N) = Q_N`, `p(N) = q_N`:
///
/// ```text
/// H_uu = R + B'P B            (Cholesky L L', never inverted)
/// H_ux = S' + B'P A
/// K    = -H_uu^{-1} H_ux
/// P(k) = Q + A'P A + H_ux' K
/// h_u  = r + B'(P c + p),   k0 = -H_uu^{-1} h_u
/// p(k) = q + A'(P c + p) + K' h_u
/// ```
///
/// (`P`, `p` of stage `k+1` on the right; `P(k)` is computed as `Q + A'PA - Y'Y` with
/// `Y = L^{-1} H_ux`, exactly symmetric). The terminal equality `C x(N) = d` is handled
/// exactly by its multiplier `nu`: with the terminal gradient `g = C'nu` added to `q_N`,
/// `p(k)` is affine in `g`, `p(k) = p0(k) + G(k)' g` with `G(N) = I`,
/// `G(k) = G(k+1) (A + B K)` (the closed-loop transition to `N`). Only `C G(k)` is ever
/// needed, so the recursion carries `Gamma(k) = G(k)' C'` (`nx x nc`, `Gamma(N) = C'`,
/// `Gamma(k) = (A + B K)' Gamma(k+1)`): with `nc < nx` terminal rows this is cheaper than
/// `G(k)` itself. The input gains on the multiplier are `K_g(k) = -H_uu^{-1} B' Gamma(k+1)`
/// (`u = K x + k0 + K_g nu`), and with `Y_g = L^{-1} B' Gamma(k+1)` the matrix
/// `M = sum_k Y_g' Y_g = -C W(0) C'` is `C` times minus the closed-loop controllability
/// Gramian times `C'`, so that `C x(N) = C x0(N) - M nu` where `x0(N)` is the final state of
/// the policy with `nu = 0`. The multiplier solves the `nc x nc` system
/// `M nu = C x0(N) - d` (Cholesky; singular means unreachable). Cost `O(N nx^3)`.
/// For a stable closed loop `Gamma(k)` decays geometrically; once below `1e-150` it is set to
/// zero (its contributions are far below rounding, and subnormal arithmetic is very slow).
///
/// *Input constraints* ([`InputMode::Optimal`]): a Mehrotra predictor-corrector primal-dual
/// interior-point method whose Newton systems are LQ problems in the increments, of the same
/// form with `R` replaced by `R + H_b` (`H_b` the barrier Hessian) and `r` by the residuals,
/// each solved by the recursion above: `O(N)` per iteration. It starts from the
/// input-unconstrained optimum pulled into the set (one more factorisation).
/// See the crate's `ipm` module documentation in the source for the derivation.
#[derive(Debug, Clone)]
pub struct Solver<NX: Dim, NU: Dim>
where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    pub(crate) settings: Settings,
    pub(crate) nx: NX,
    pub(crate) nu: NU,
    /// The per-stage Riccati factors.
    pub(crate) riccati: Riccati<NX, NU>,
    /// The terminal equality's factor and multiplier.
    pub(crate) terminal: TerminalFactor<NX>,
    /// The interior-point state.
    pub(crate) ipm: IpmWorkspace<NX, NU>,
    /// The costates of the residuals.
    pub(crate) kkt: KktWorkspace<NX, NU>,
    /// `C C'` for the rank check of validation.
    gram: DMatrix<f64>,
    /// `(horizon, nc)` of the last exact factorisation that [`Solver::resolve`] may reuse.
    reusable: Option<(usize, usize)>,
    pub(crate) sol: Solution<NX, NU>,
}

impl<NX: Dim, NU: Dim> Solver<NX, NU>
where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    /// A solver for state dimension `nx` and input dimension `nu` (`U6`, `U3` or `Dyn(n)`),
    /// with buffers for `horizon` stages (more are allocated when needed).
    ///
    /// # Errors
    /// [`LqError::InvalidSettings`] if `settings` do not [validate](Settings::validate);
    /// [`LqError::HorizonTooLong`] beyond [`MAX_HORIZON`](crate::MAX_HORIZON).
    pub fn new(nx: NX, nu: NU, horizon: usize, settings: Settings) -> Result<Self, LqError> {
        settings.validate()?;
        if horizon > crate::MAX_HORIZON {
            return Err(LqError::HorizonTooLong {
                horizon,
                max: crate::MAX_HORIZON,
            });
        }
        let mut s = Self {
            settings,
            nx,
            nu,
            riccati: Riccati::new(nx, nu),
            terminal: TerminalFactor::new(nx),
            ipm: IpmWorkspace::new(nu),
            kkt: KktWorkspace::new(nu),
            gram: DMatrix::zeros(0, 0),
            reusable: None,
            sol: Solution {
                status: Status::Solved,
                x: Vec::new(),
                u: Vec::new(),
                cost: 0.0,
                terminal_multiplier: DVector::zeros_generic(Dyn(0), U1),
                gains: Vec::new(),
                offsets: Vec::new(),
                input_multipliers: Vec::new(),
                iterations: 0,
                residuals: Residuals::default(),
            },
        };
        s.reserve(horizon);
        Ok(s)
    }

    /// A solver sized for `problem` (its `nx`, `nu` and horizon).
    ///
    /// # Errors
    /// [`LqError::InvalidSettings`] for bad settings; [`LqError::StageCount`] if the problem
    /// has no stage to read `nu` from.
    pub fn for_problem(problem: &Problem<NX, NU>, settings: Settings) -> Result<Self, LqError> {
        let Some(st) = problem.stages.first() else {
            return Err(LqError::StageCount {
                horizon: problem.horizon,
                found: 0,
            });
        };
        let (nx, nu) = st.b.shape_generic();
        Self::new(nx, nu, problem.horizon, settings)
    }

    /// The settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Replaces the settings.
    ///
    /// # Errors
    /// [`LqError::InvalidSettings`] if they do not validate (the old ones are kept).
    pub fn set_settings(&mut self, settings: Settings) -> Result<(), LqError> {
        settings.validate()?;
        self.settings = settings;
        Ok(())
    }

    /// The last solution (also returned by [`Solver::solve`]).
    pub fn solution(&self) -> &Solution<NX, NU> {
        &self.sol
    }

    /// `P(k)`, the Hessian of the cost-to-go `V_k(x) = 1/2 x'P(k)x + p(k)'x + const` of the last
    /// factorisation (for the interior-point method: of its last Newton system). `None` if
    /// `k` exceeds the last horizon.
    pub fn cost_to_go_hessian(&self, k: usize) -> Option<&OMatrix<f64, NX, NX>> {
        if k <= self.sol.u.len() {
            self.riccati.p_mat.get(k)
        } else {
            None
        }
    }

    /// Grows every per-stage buffer to `n` stages.
    fn reserve(&mut self, n: usize) {
        let (nx, nu) = (self.nx, self.nu);
        self.riccati.reserve(nx, nu, n);
        self.kkt.reserve(nx, n);
        self.ipm.reserve(nx, nu, n);
        grow(&mut self.sol.x, n + 1, || Vect::zeros_generic(nx, U1));
        for v in [&mut self.sol.u, &mut self.sol.offsets] {
            grow(v, n, || Vect::zeros_generic(nu, U1));
        }
        grow(&mut self.sol.gains, n, || Mat::zeros_generic(nu, nx));
    }

    /// The bytes the solver holds: its own size and the heap data of every buffer.
    #[cfg(test)]
    pub(crate) fn held_bytes(&self) -> usize {
        use crate::memory::{heap_bytes, list_bytes};
        let sol = &self.sol;
        std::mem::size_of::<Self>()
            + self.riccati.held_bytes()
            + self.terminal.held_bytes()
            + self.ipm.held_bytes()
            + self.kkt.held_bytes()
            + heap_bytes::<Dyn, Dyn>(&self.gram)
            + list_bytes(&sol.x, sol.x.capacity())
            + list_bytes(&sol.u, sol.u.capacity())
            + list_bytes(&sol.gains, sol.gains.capacity())
            + list_bytes(&sol.offsets, sol.offsets.capacity())
            + sol.input_multipliers.capacity() * std::mem::size_of::<f64>()
            + heap_bytes::<Dyn, U1>(&sol.terminal_multiplier)
    }

    /// Sizes the buffers for `problem`, after checking it.
    fn prepare(&mut self, problem: &Problem<NX, NU>) -> Result<(), LqError> {
        problem.validate_with(&mut self.gram)?;
        let (nx, nu) = (problem.nx(), problem.nu());
        if nx != self.nx.value() || nu != self.nu.value() {
            return Err(LqError::SolverSize {
                solver_nx: self.nx.value(),
                solver_nu: self.nu.value(),
                nx,
                nu,
            });
        }
        let n = problem.horizon;
        if self.riccati.capacity() < n {
            self.reserve(n);
        }
        // Exact lengths for the solution (within capacity: no allocation once grown).
        let (nxd, nud) = (self.nx, self.nu);
        self.sol
            .x
            .resize_with(n + 1, || Vect::zeros_generic(nxd, U1));
        self.sol.u.resize_with(n, || Vect::zeros_generic(nud, U1));
        self.sol
            .offsets
            .resize_with(n, || Vect::zeros_generic(nud, U1));
        self.sol
            .gains
            .resize_with(n, || Mat::zeros_generic(nud, nxd));
        let nc = problem.terminal_rows();
        if self.terminal.resize(nc) {
            self.sol.terminal_multiplier = DVector::zeros_generic(Dyn(nc), U1);
        }
        Ok(())
    }

    /// Solves `problem`: exactly by the Riccati recursion without an input constraint, by the
    /// interior-point method with one ([`InputMode::Optimal`]), or by the paper's clipping
    /// heuristic ([`InputMode::Clip`]).
    ///
    /// # Errors
    /// Every error of [`Problem::validate`]; [`LqError::SolverSize`] if the sizes differ from
    /// the solver's; [`LqError::NotPositiveDefinite`] if some `R + B'PB` is not positive
    /// definite; [`LqError::UnreachableConstraint`] if no input sequence can steer `C x(N)`.
    /// An infeasible combination of input constraint and terminal equality is not an error but
    /// [`Status::Infeasible`].
    pub fn solve(&mut self, problem: &Problem<NX, NU>) -> Result<&Solution<NX, NU>, LqError> {
        self.solve_from(problem, None, true)
    }

    /// Solves `problem` like [`Solver::solve`], the interior-point method starting from
    /// `warm` (an earlier solution of a similar problem, see [`WarmStart`]) instead of the
    /// input-unconstrained optimum. The answer is the same optimum to the tolerance; near a
    /// good guess it takes fewer iterations. Without an input constraint, or in
    /// [`InputMode::Clip`], the warm start is checked and then not needed: the solve is exact.
    ///
    /// # Errors
    /// As [`Solver::solve`], and [`LqError::InvalidWarmStart`] if a non-empty list of `warm`
    /// has the wrong length (`u`: `N` entries of `nu` rows, `input_multipliers`: the
    /// constraint's rows times `N`, `terminal_multiplier`: the rows of `C`) or a value that
    /// is not finite.
    pub fn solve_warm(
        &mut self,
        problem: &Problem<NX, NU>,
        warm: &WarmStart<'_, NU>,
    ) -> Result<&Solution<NX, NU>, LqError> {
        self.solve_from(problem, Some(warm), true)
    }

    /// Solves `problem` like [`Solver::solve_warm`], from `warm`, but reports how the
    /// interior point ends from there, without the cold start [`Solver::solve_warm`] falls
    /// back on when the warm run does not end in [`Status::Solved`] or [`Status::Infeasible`]:
    /// a [`Status::MaxIterations`] or [`Status::NumericalError`] here is the warm run's own
    /// (the caller decides whether a cold start is worth its iterations). Where the warm run
    /// ends solved or infeasible, the answer is that of [`Solver::solve_warm`], bit for bit.
    ///
    /// # Errors
    /// As [`Solver::solve_warm`], and [`LqError::NotPositiveDefinite`] also when the warm
    /// start's first factorisation fails (which [`Solver::solve_warm`] answers with the cold
    /// start).
    pub fn solve_warm_once(
        &mut self,
        problem: &Problem<NX, NU>,
        warm: &WarmStart<'_, NU>,
    ) -> Result<&Solution<NX, NU>, LqError> {
        self.solve_from(problem, Some(warm), false)
    }

    /// [`Solver::solve`] with an optional warm start of the interior point, falling back on
    /// the cold start if `fallback` (see [`Solver::solve_warm`]).
    fn solve_from(
        &mut self,
        problem: &Problem<NX, NU>,
        warm: Option<&WarmStart<'_, NU>>,
        fallback: bool,
    ) -> Result<&Solution<NX, NU>, LqError> {
        self.reusable = None;
        self.prepare(problem)?;
        if let Some(w) = warm {
            check_warm_start(problem, w, self.nu.value())?;
        }
        match (
            sets::of(&problem.input_constraint),
            self.settings.input_mode,
        ) {
            (None, _) => {
                self.solve_exact(problem)?;
                let nc = self.terminal.nu.len();
                self.reusable = Some((problem.horizon, nc));
            }
            (_, InputMode::Clip) => self.solve_clipped(problem)?,
            // One monomorphised interior point per set: no dynamic dispatch in its loops.
            (Some(AnySet::Box(set)), InputMode::Optimal) => {
                self.solve_ipm(problem, &set, warm, fallback)?;
            }
            (Some(AnySet::Ball(set)), InputMode::Optimal) => {
                self.solve_ipm(problem, &set, warm, fallback)?;
            }
        }
        Ok(&self.sol)
    }

    /// Runs only the Riccati factorisation of `problem` (the `O(N nx^3)` backward pass:
    /// `P(k)`, `K(k)`, the Cholesky factors and, with a terminal equality, `K_g(k)` and the
    /// factor of `-C W C'`), ignoring its input constraint, so that [`Solver::resolve`] can
    /// then solve the input-unconstrained problem for any `x0`, `d`, `c`, `q`, `r`, `q_N` in
    /// `O(N nx^2)`. The solution buffers
    /// are not updated.
    ///
    /// # Errors
    /// As [`Solver::solve`].
    pub fn factorize(&mut self, problem: &Problem<NX, NU>) -> Result<(), LqError> {
        self.reusable = None;
        self.prepare(problem)?;
        self.factor(problem, false)?;
        self.reusable = Some((problem.horizon, self.terminal.nu.len()));
        Ok(())
    }

    /// Re-solves an input-unconstrained problem after changing only `x0`, `d`, `c(k)`, `q(k)`,
    /// `r(k)` or `q_N`, reusing the factorisation of the last [`Solver::solve`] (no `O(N nx^3)`
    /// work; the linear pass and the rollout are `O(N nx^2)`).
    ///
    /// The caller guarantees that `A`, `B`, `Q`, `S`, `R`, `Q_N` and `C` are those of the last
    /// solve; they are not compared.
    ///
    /// # Errors
    /// [`LqError::NoFactorisation`] if the last solve was not an exact solve of a problem of
    /// the same horizon and number of terminal rows, or it failed; every error of
    /// [`Problem::validate`].
    pub fn resolve(&mut self, problem: &Problem<NX, NU>) -> Result<&Solution<NX, NU>, LqError> {
        let nc = problem.terminal_rows();
        if self.reusable != Some((problem.horizon, nc))
            || !matches!(problem.input_constraint, InputConstraint::None)
        {
            return Err(LqError::NoFactorisation);
        }
        self.prepare(problem)?;
        self.linear_and_forward(problem);
        self.finish_exact(problem, Status::Solved);
        Ok(&self.sol)
    }

    /// Exact Riccati solve, ignoring the input constraint.
    pub(crate) fn solve_exact(&mut self, problem: &Problem<NX, NU>) -> Result<(), LqError> {
        self.factor(problem, false)?;
        self.linear_and_forward(problem);
        self.finish_exact(problem, Status::Solved);
        Ok(())
    }

    /// Fills gains, offsets, cost, multiplier and residuals of an exact solve.
    fn finish_exact(&mut self, problem: &Problem<NX, NU>, status: Status) {
        let n = problem.horizon;
        for k in 0..n {
            self.sol.gains[k].copy_from(&self.riccati.gain[k]);
        }
        self.sol.terminal_multiplier.copy_from(&self.terminal.nu);
        self.sol.status = status;
        self.sol.input_multipliers.clear();
        self.sol.iterations = 1;
        self.sol.cost = cost(problem, &self.sol.x, &self.sol.u);
        self.sol.residuals = self
            .kkt
            .residuals(
                problem,
                (&self.sol.x, &self.sol.u),
                &self.terminal.nu,
                InputMultipliers::Zero,
            )
            .residuals;
    }

    /// The backward pass ([`Riccati::factor`]) of `problem`, with the interior point's barrier
    /// Hessians added to `R(k)` if `barrier`.
    pub(crate) fn factor(
        &mut self,
        problem: &Problem<NX, NU>,
        barrier: bool,
    ) -> Result<(), LqError> {
        // With a barrier, H_uu = R + H_b + B'PB is positive definite for any convex problem but
        // carries stiff rank-one terms (ball) whose Schur pivots are tiny relative to the
        // diagonal; only a non-positive pivot is an error there.
        let (hb, tol) = if barrier {
            (Some(&self.ipm.hb[..]), 0.0)
        } else {
            (None, self.settings.pivot_tolerance)
        };
        self.riccati.factor(problem, hb, tol, &mut self.terminal)
    }

    /// The linear pass and the forward pass of an exact solve into the solution buffers.
    pub(crate) fn linear_and_forward(&mut self, problem: &Problem<NX, NU>) {
        self.riccati.linear_pass(problem, None, &mut self.terminal);
        self.riccati
            .forward_exact(problem, &mut self.terminal, &mut self.sol);
    }

    /// [`InputMode::Clip`]: the input-unconstrained optimum's policy, clipped, in closed loop.
    fn solve_clipped(&mut self, problem: &Problem<NX, NU>) -> Result<(), LqError> {
        self.factor(problem, false)?;
        self.linear_and_forward(problem);
        let n = problem.horizon;
        self.sol.x[0].copy_from(&problem.x0);
        for k in 0..n {
            let st = problem.stage(k);
            let (xh, xt) = self.sol.x.split_at_mut(k + 1);
            let uk = &mut self.sol.u[k];
            uk.copy_from(&self.sol.offsets[k]);
            gemv_n(uk, &self.riccati.gain[k], &xh[k], true);
            if let Some(set) = sets::of(&problem.input_constraint) {
                set.project(uk);
            }
            let xn = &mut xt[0];
            xn.copy_from(&st.c);
            gemv_n(xn, &st.a, &xh[k], true);
            gemv_n(xn, &st.b, uk, true);
        }
        self.finish_exact(problem, Status::Clipped);
        Ok(())
    }
}

/// Checks the lengths and values of a warm start against the problem.
fn check_warm_start<NX: Dim, NU: Dim>(
    problem: &Problem<NX, NU>,
    warm: &WarmStart<'_, NU>,
    nu: usize,
) -> Result<(), LqError>
where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    let n = problem.horizon;
    let bad = |field: &'static str, reason: String| LqError::InvalidWarmStart { field, reason };
    let length = |field: &'static str, found: usize, expected: usize| {
        if found == 0 || found == expected {
            Ok(())
        } else {
            Err(bad(
                field,
                format!("has {found} entries; the problem needs {expected} (or none)"),
            ))
        }
    };
    length("u", warm.u.len(), n)?;
    let m = sets::rows(&problem.input_constraint, nu);
    length("input_multipliers", warm.input_multipliers.len(), n * m)?;
    let nc = problem.terminal_rows();
    length("terminal_multiplier", warm.terminal_multiplier.len(), nc)?;
    for (k, uk) in warm.u.iter().enumerate() {
        if uk.nrows() != nu {
            return Err(bad(
                "u",
                format!("entry {k} has {} rows; nu = {nu}", uk.nrows()),
            ));
        }
        if !uk.iter().all(|v| v.is_finite()) {
            return Err(bad("u", format!("entry {k} is not finite")));
        }
    }
    let finite =
        |field: &'static str, values: &[f64]| match values.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(bad(field, format!("entry {i} is not finite"))),
            None => Ok(()),
        };
    finite("input_multipliers", warm.input_multipliers)?;
    finite("terminal_multiplier", warm.terminal_multiplier)
}
