//! The solver: workspace, Riccati recursion with a terminal equality, dispatch.

use nalgebra::{DMatrix, DVector, DefaultAllocator, Dim, Dyn, OMatrix, OVector, U1};

use crate::linalg::{
    cholesky_in_place, cholesky_solve, gemm_nn, gemm_tn, gemm_tn_cols, gemm_tn_sym, gemv_n,
    gemv_n_cols, gemv_t, gemv_t_cols, lower_solve, lower_solve_cols, lower_tr_solve,
    lower_tr_solve_cols,
};
use crate::{
    InputConstraint, InputMode, LqAllocator, LqError, Problem, Residuals, Settings, Solution,
    Status, WarmStart,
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
    /// `P(k)`, `k = 0..=N`.
    pub(crate) p_mat: Vec<Mat<NX, NX>>,
    /// `p(k)`, `k = 0..=N`.
    pub(crate) p_vec: Vec<Vect<NX>>,
    /// `K(k)`.
    pub(crate) gain: Vec<Mat<NU, NX>>,
    /// Cholesky factor of `H_uu(k)`, lower triangle.
    pub(crate) chol: Vec<Mat<NU, NU>>,
    /// `K_g(k)`, gains on the terminal multiplier `nu` (first `nc` columns).
    pub(crate) gain_g: Vec<Mat<NU, NX>>,
    /// `k0(k)`.
    pub(crate) kff: Vec<Vect<NU>>,
    // temporaries of the backward pass
    pa: Mat<NX, NX>,
    pb: Mat<NX, NU>,
    hux: Mat<NU, NX>,
    acl: Mat<NX, NX>,
    gam: Mat<NX, NX>,
    gam2: Mat<NX, NX>,
    btg: Mat<NU, NX>,
    tx: Vect<NX>,
    /// `C dx(N)` of the `nu = 0` policy in the interior-point increment problem (first `nc`
    /// entries).
    w_acc: Vect<NX>,
    tu: Vect<NU>,
    tu2: Vect<NU>,
    pub(crate) tu_cert: Vect<NU>,
    /// The terminal multiplier `nu` (or its increment) in the first `nc` entries, for the
    /// gains `K_g`.
    pub(crate) g: Vect<NX>,
    /// Cholesky factor of `-C W(0) C'`.
    mchol: DMatrix<f64>,
    /// `C C'` for the rank check of validation.
    gram: DMatrix<f64>,
    pub(crate) nu_vec: DVector<f64>,
    /// Barrier Hessians `H_b(k)` and linear terms added to `r(k)` by the interior-point method.
    pub(crate) hb: Vec<Mat<NU, NU>>,
    pub(crate) rb: Vec<Vect<NU>>,
    /// Stationarity residuals `r_d(k)` of the interior-point iterate.
    pub(crate) rd: Vec<Vect<NU>>,
    /// Interior-point slacks and multipliers, `m` per stage, and directions.
    pub(crate) s: Vec<f64>,
    pub(crate) z: Vec<f64>,
    pub(crate) ds: Vec<f64>,
    pub(crate) dz: Vec<f64>,
    pub(crate) ds_aff: Vec<f64>,
    pub(crate) dz_aff: Vec<f64>,
    /// Primal residuals `g(u) + s` of the interior-point method.
    pub(crate) rp: Vec<f64>,
    /// Scale of the stationarity residual (largest term), set by `residuals`.
    pub(crate) stat_scale: f64,
    /// Step targets of the interior-point method.
    pub(crate) xt: Vec<Vect<NX>>,
    pub(crate) ut: Vec<Vect<NU>>,
    pub(crate) nu_t: DVector<f64>,
    /// Costates `lambda(k)`, `k = 0..=N`.
    pub(crate) lam: Vec<Vect<NX>>,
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
            p_mat: Vec::new(),
            p_vec: Vec::new(),
            gain: Vec::new(),
            chol: Vec::new(),
            gain_g: Vec::new(),
            kff: Vec::new(),
            pa: Mat::zeros_generic(nx, nx),
            pb: Mat::zeros_generic(nx, nu),
            hux: Mat::zeros_generic(nu, nx),
            acl: Mat::zeros_generic(nx, nx),
            gam: Mat::zeros_generic(nx, nx),
            gam2: Mat::zeros_generic(nx, nx),
            btg: Mat::zeros_generic(nu, nx),
            tx: Vect::zeros_generic(nx, U1),
            w_acc: Vect::zeros_generic(nx, U1),
            tu: Vect::zeros_generic(nu, U1),
            tu2: Vect::zeros_generic(nu, U1),
            tu_cert: Vect::zeros_generic(nu, U1),
            g: Vect::zeros_generic(nx, U1),
            mchol: DMatrix::zeros(0, 0),
            gram: DMatrix::zeros(0, 0),
            nu_vec: DVector::zeros_generic(Dyn(0), U1),
            hb: Vec::new(),
            rb: Vec::new(),
            rd: Vec::new(),
            s: Vec::new(),
            z: Vec::new(),
            ds: Vec::new(),
            dz: Vec::new(),
            ds_aff: Vec::new(),
            dz_aff: Vec::new(),
            rp: Vec::new(),
            stat_scale: 0.0,
            xt: Vec::new(),
            ut: Vec::new(),
            nu_t: DVector::zeros_generic(Dyn(0), U1),
            lam: Vec::new(),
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
            self.p_mat.get(k)
        } else {
            None
        }
    }

    /// Grows every per-stage buffer to `n` stages.
    fn reserve(&mut self, n: usize) {
        let (nx, nu) = (self.nx, self.nu);
        let zx = || Vect::<NX>::zeros_generic(nx, U1);
        let zu = || Vect::<NU>::zeros_generic(nu, U1);
        while self.p_mat.len() < n + 1 {
            self.p_mat.push(Mat::zeros_generic(nx, nx));
        }
        while self.p_vec.len() < n + 1 {
            self.p_vec.push(zx());
        }
        while self.lam.len() < n + 1 {
            self.lam.push(zx());
        }
        while self.xt.len() < n + 1 {
            self.xt.push(zx());
        }
        while self.gain.len() < n {
            self.gain.push(Mat::zeros_generic(nu, nx));
        }
        while self.gain_g.len() < n {
            self.gain_g.push(Mat::zeros_generic(nu, nx));
        }
        while self.chol.len() < n {
            self.chol.push(Mat::zeros_generic(nu, nu));
        }
        while self.hb.len() < n {
            self.hb.push(Mat::zeros_generic(nu, nu));
        }
        while self.kff.len() < n {
            self.kff.push(zu());
        }
        while self.rb.len() < n {
            self.rb.push(zu());
        }
        while self.rd.len() < n {
            self.rd.push(zu());
        }
        while self.ut.len() < n {
            self.ut.push(zu());
        }
        self.sol.x.resize_with(n + 1, zx);
        self.sol.u.resize_with(n, zu);
        self.sol.offsets.resize_with(n, zu);
        self.sol.gains.resize_with(n, || Mat::zeros_generic(nu, nx));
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
        if self.p_mat.len() < n + 1 {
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
        let nc = problem
            .terminal
            .equality
            .as_ref()
            .map_or(0, |e| e.c.nrows());
        if self.nu_vec.len() != nc {
            self.nu_vec = DVector::zeros_generic(Dyn(nc), U1);
            self.nu_t = DVector::zeros_generic(Dyn(nc), U1);
            self.sol.terminal_multiplier = DVector::zeros_generic(Dyn(nc), U1);
            self.mchol = DMatrix::zeros(nc, nc);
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
        self.solve_from(problem, None)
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
        self.solve_from(problem, Some(warm))
    }

    /// [`Solver::solve`] with an optional warm start of the interior point.
    fn solve_from(
        &mut self,
        problem: &Problem<NX, NU>,
        warm: Option<&WarmStart<'_, NU>>,
    ) -> Result<&Solution<NX, NU>, LqError> {
        self.reusable = None;
        self.prepare(problem)?;
        if let Some(w) = warm {
            check_warm_start(problem, w, self.nu.value())?;
        }
        match (&problem.input_constraint, self.settings.input_mode) {
            (InputConstraint::None, _) => {
                self.solve_exact(problem)?;
                let nc = self.nu_vec.len();
                self.reusable = Some((problem.horizon, nc));
            }
            (_, InputMode::Clip) => self.solve_clipped(problem)?,
            (_, InputMode::Optimal) => self.solve_ipm(problem, warm)?,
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
        self.reusable = Some((problem.horizon, self.nu_vec.len()));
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
        let nc = problem
            .terminal
            .equality
            .as_ref()
            .map_or(0, |e| e.c.nrows());
        if self.reusable != Some((problem.horizon, nc))
            || !matches!(problem.input_constraint, InputConstraint::None)
        {
            return Err(LqError::NoFactorisation);
        }
        self.prepare(problem)?;
        self.linear_pass(problem, false);
        self.forward_exact(problem);
        self.finish_exact(problem, Status::Solved);
        Ok(&self.sol)
    }

    /// Exact Riccati solve, ignoring the input constraint.
    pub(crate) fn solve_exact(&mut self, problem: &Problem<NX, NU>) -> Result<(), LqError> {
        self.factor(problem, false)?;
        self.linear_pass(problem, false);
        self.forward_exact(problem);
        self.finish_exact(problem, Status::Solved);
        Ok(())
    }

    /// Fills gains, offsets, cost, multiplier and residuals of an exact solve.
    fn finish_exact(&mut self, problem: &Problem<NX, NU>, status: Status) {
        let n = problem.horizon;
        for k in 0..n {
            self.sol.gains[k].copy_from(&self.gain[k]);
        }
        self.sol.terminal_multiplier.copy_from(&self.nu_vec);
        self.sol.status = status;
        self.sol.input_multipliers.clear();
        self.sol.iterations = 1;
        self.sol.cost = cost(problem, &self.sol.x, &self.sol.u);
        self.sol.residuals = self.residuals(problem, None);
    }

    /// Backward pass: `P(k)`, `K(k)`, Cholesky factors of `H_uu(k)`, and for a terminal
    /// equality `K_g(k)` and the Cholesky factor of `-C W(0) C'`. With `barrier`, `H_b(k)` is
    /// added to `R(k)`.
    pub(crate) fn factor(
        &mut self,
        problem: &Problem<NX, NU>,
        barrier: bool,
    ) -> Result<(), LqError> {
        let n = problem.horizon;
        // With a barrier, H_uu = R + H_b + B'PB is positive definite for any convex problem but
        // carries stiff rank-one terms (ball) whose Schur pivots are tiny relative to the
        // diagonal; only a non-positive pivot is an error there.
        let tol = if barrier {
            0.0
        } else {
            self.settings.pivot_tolerance
        };
        let eq = problem.terminal.equality.as_ref();
        let nc = eq.map_or(0, |e| e.c.nrows());
        self.p_mat[n].copy_from(&problem.terminal.q);
        if let Some(eq) = eq {
            // Gamma(N) = C' in the first nc columns.
            self.gam.fill(0.0);
            for i in 0..nc {
                for j in 0..eq.c.ncols() {
                    self.gam[(j, i)] = eq.c[(i, j)];
                }
            }
            self.mchol.fill(0.0);
        }
        let mut gamma_dead = false;
        for k in (0..n).rev() {
            let st = problem.stage(k);
            let (head, tail) = self.p_mat.split_at_mut(k + 1);
            let p_next = &tail[0];
            let p_k = &mut head[k];
            // PA, PB
            gemm_nn(&mut self.pa, p_next, &st.a, false);
            gemm_nn(&mut self.pb, p_next, &st.b, false);
            // H_uu = R (+ H_b) + B'PB, into chol[k]
            let l = &mut self.chol[k];
            l.copy_from(&st.r);
            if barrier {
                *l += &self.hb[k];
            }
            gemm_tn(l, 1.0, &st.b, &self.pb, true);
            // H_ux = S' + B'PA
            self.hux.tr_copy_from(&st.s);
            gemm_tn(&mut self.hux, 1.0, &st.b, &self.pa, true);
            // P(k) = Q + A'PA (symmetric)
            p_k.copy_from(&st.q);
            gemm_tn_sym(p_k, 1.0, &st.a, &self.pa, true);
            if !cholesky_in_place(l, tol) {
                return Err(LqError::NotPositiveDefinite { stage: k });
            }
            // Y = L^{-1} H_ux;  P(k) -= Y'Y;  K = -L^{-T} Y = -H_uu^{-1} H_ux
            lower_solve(l, &mut self.hux);
            gemm_tn_sym(p_k, -1.0, &self.hux, &self.hux, true);
            let kg = &mut self.gain[k];
            kg.copy_from(&self.hux);
            lower_tr_solve(l, kg);
            kg.neg_mut();
            if eq.is_some() && gamma_dead {
                self.gain_g[k].fill(0.0);
            } else if eq.is_some() {
                // Gamma(k+1) = G(k+1)' C' is `gam` (nc columns); A_cl = A + B K;
                // Gamma(k) = A_cl' Gamma(k+1).
                self.acl.copy_from(&st.a);
                gemm_nn(&mut self.acl, &st.b, kg, true);
                gemm_tn_cols(&mut self.gam2, &self.acl, &self.gam, nc);
                // Y_g = L^{-1} B' Gamma(k+1);  M += Y_g'Y_g;  K_g = -L^{-T} Y_g
                gemm_tn_cols(&mut self.btg, &st.b, &self.gam, nc);
                lower_solve_cols(l, &mut self.btg, nc);
                let y = self.btg.as_slice();
                let nu = l.nrows();
                for j in 0..nc {
                    for i in 0..=j {
                        let d: f64 = y[i * nu..(i + 1) * nu]
                            .iter()
                            .zip(&y[j * nu..(j + 1) * nu])
                            .map(|(a, b)| a * b)
                            .sum();
                        self.mchol[(i, j)] += d;
                    }
                }
                let kgg = &mut self.gain_g[k];
                kgg.copy_from(&self.btg);
                lower_tr_solve_cols(l, kgg, nc);
                kgg.neg_mut();
                std::mem::swap(&mut self.gam, &mut self.gam2);
                // A stable closed loop makes G(k) decay geometrically with N - k. Once every
                // entry is below 1e-150 its contributions (of order |G|^2 to M, |G| to K_g)
                // are far below rounding, and continuing would only produce subnormal numbers
                // (very slow arithmetic): G is set to zero from here on.
                if self.gam.as_slice()[..nc * self.gam.nrows()]
                    .iter()
                    .all(|v| v.abs() < 1e-150)
                {
                    gamma_dead = true;
                }
            }
        }
        if eq.is_some() {
            // M = -C W(0) C' = sum_k Y_g(k)'Y_g(k), accumulated in the upper triangle.
            for j in 0..nc {
                for i in 0..j {
                    self.mchol[(j, i)] = self.mchol[(i, j)];
                }
            }
            if !cholesky_in_place(&mut self.mchol, tol) {
                return Err(LqError::UnreachableConstraint);
            }
        }
        Ok(())
    }

    /// Linear part of the backward pass: `p(k)` and `k0(k)`. With `delta` (the
    /// interior-point Newton step in increments), the problem's `c`, `q`, `r`, `q_N` are
    /// replaced by zero except for `r(k) = rb(k)`.
    pub(crate) fn linear_pass(&mut self, problem: &Problem<NX, NU>, delta: bool) {
        let n = problem.horizon;
        if delta {
            self.p_vec[n].fill(0.0);
        } else {
            self.p_vec[n].copy_from(&problem.terminal.q_lin);
        }
        let nc = problem
            .terminal
            .equality
            .as_ref()
            .map_or(0, |e| e.c.nrows());
        let with_g = delta && nc > 0;
        self.w_acc.fill(0.0);
        for k in (0..n).rev() {
            let st = problem.stage(k);
            // t = P c + p
            self.tx.copy_from(&self.p_vec[k + 1]);
            // h_u = r + B' t
            if delta {
                self.tu.copy_from(&self.rb[k]);
            } else {
                gemv_n(&mut self.tx, &self.p_mat[k + 1], &st.c, true);
                self.tu.copy_from(&st.r_lin);
            }
            gemv_t(&mut self.tu, &st.b, &self.tx, true);
            if with_g {
                // C dx(N) of the nu = 0 policy from dx(0) = 0 with c = 0:
                // sum_k C G(k+1) B k0(k) = sum_k K_g(k)' h_u(k).
                gemv_t_cols(&mut self.w_acc, &self.gain_g[k], &self.tu, nc);
            }
            // k0 = -H_uu^{-1} h_u
            let kf = &mut self.kff[k];
            kf.copy_from(&self.tu);
            cholesky_solve(&self.chol[k], kf);
            kf.neg_mut();
            // p(k) = q + A' t + K' h_u
            let (head, _) = self.p_vec.split_at_mut(k + 1);
            let pk = &mut head[k];
            if delta {
                gemv_t(pk, &st.a, &self.tx, false);
            } else {
                pk.copy_from(&st.q_lin);
                gemv_t(pk, &st.a, &self.tx, true);
            }
            gemv_t(pk, &self.gain[k], &self.tu, true);
        }
    }

    /// Forward pass of an exact solve into the solution buffers: the multiplier (if any), the
    /// trajectory and the offsets `k(k) = k0(k) + K_g(k) nu`.
    pub(crate) fn forward_exact(&mut self, problem: &Problem<NX, NU>) {
        let n = problem.horizon;
        self.solve_multiplier(problem, false);
        let nc = problem
            .terminal
            .equality
            .as_ref()
            .map_or(0, |e| e.c.nrows());
        for k in 0..n {
            let off = &mut self.sol.offsets[k];
            off.copy_from(&self.kff[k]);
            if nc > 0 {
                gemv_n_cols(off, &self.gain_g[k], &self.g, nc);
            }
        }
        rollout(
            problem,
            &self.gain,
            &self.sol.offsets,
            None,
            false,
            &mut self.sol.x,
            &mut self.sol.u,
        );
    }

    /// Computes `nu` (also into the first `nc` entries of `self.g`; zero without an
    /// equality): rolls the `nu = 0` policy out into the solution buffers, then solves
    /// `(-C W C') nu = C x0(N) - d`; writes `self.nu_vec`. With `delta` (interior-point increments) it rolls out from `dx(0) = 0`
    /// with `c = 0` into the step buffers and solves for the increment `dnu` of the
    /// multiplier that makes `C (x(N) + dx(N)) = d`; writes `self.nu_t`.
    pub(crate) fn solve_multiplier(&mut self, problem: &Problem<NX, NU>, delta: bool) {
        self.g.fill(0.0);
        let Some(eq) = problem.terminal.equality.as_ref() else {
            return;
        };
        let n = problem.horizon;
        let nuv = if delta {
            // dnu = M^{-1} (C dx0(N) + C x(N) - d), C dx0(N) accumulated by the linear pass.
            let nuv = &mut self.nu_t;
            for (i, v) in nuv.iter_mut().enumerate() {
                *v = self.w_acc[i] - eq.d[i];
            }
            nuv.gemv(1.0, &eq.c, &self.sol.x[n], 1.0);
            nuv
        } else {
            // nu = M^{-1} (C x0(N) - d) with x0(N) from a rollout of the g = 0 policy.
            rollout(
                problem,
                &self.gain,
                &self.kff,
                None,
                false,
                &mut self.sol.x,
                &mut self.sol.u,
            );
            let nuv = &mut self.nu_vec;
            nuv.copy_from(&eq.d);
            nuv.gemv(1.0, &eq.c, &self.sol.x[n], -1.0);
            nuv
        };
        cholesky_solve::<Dyn, U1>(&self.mchol, nuv);
        for (g, v) in self.g.iter_mut().zip(nuv.iter()) {
            *g = *v;
        }
    }

    /// KKT residuals of the solution buffers with multiplier `self.nu_vec` and, for the
    /// interior-point method, the constraint multipliers `z` (given as `Some`).
    pub(crate) fn residuals(&mut self, problem: &Problem<NX, NU>, ipm: Option<()>) -> Residuals {
        let n = problem.horizon;
        let x = &self.sol.x;
        let u = &self.sol.u;
        // lambda(N) = Q_N x(N) + q_N + C' nu
        let lam = &mut self.lam;
        lam[n].copy_from(&problem.terminal.q_lin);
        gemv_n(&mut lam[n], &problem.terminal.q, &x[n], true);
        let mut terminal = 0.0_f64;
        if let Some(eq) = &problem.terminal.equality {
            lam[n].gemv_tr(1.0, &eq.c, &self.nu_vec, 1.0);
            for i in 0..eq.c.nrows() {
                let v = eq.c.row(i).tr_dot(&x[n]) - eq.d[i];
                terminal = nan_max(terminal, v.abs());
            }
        }
        let mut stationarity = 0.0_f64;
        let mut scale = 0.0_f64;
        let m = constraint_rows(&problem.input_constraint, self.nu.value());
        for k in (0..n).rev() {
            let st = problem.stage(k);
            // r_d = R u + S'x + r + B' lambda(k+1) (+ G'z)
            let t = &mut self.tu;
            t.copy_from(&st.r_lin);
            gemv_n(t, &st.r, &u[k], true);
            gemv_t(t, &st.s, &x[k], true);
            scale = scale.max(t.amax());
            gemv_t(&mut self.tu2, &st.b, &lam[k + 1], false);
            scale = scale.max(self.tu2.amax());
            *t += &self.tu2;
            if ipm.is_some() {
                add_constraint_gradient(
                    &problem.input_constraint,
                    &u[k],
                    &self.z[k * m..(k + 1) * m],
                    t,
                );
            }
            stationarity = t.iter().fold(stationarity, |m, v| nan_max(m, v.abs()));
            if ipm.is_some() {
                self.rd[k].copy_from(t);
            }
            // lambda(k) = Q x + S u + q + A' lambda(k+1)
            let (head, tail) = lam.split_at_mut(k + 1);
            let lk = &mut head[k];
            lk.copy_from(&st.q_lin);
            gemv_n(lk, &st.q, &x[k], true);
            gemv_n(lk, &st.s, &u[k], true);
            gemv_t(lk, &st.a, &tail[0], true);
        }
        let input_violation = input_violation(&problem.input_constraint, u);
        let complementarity = if ipm.is_some() {
            self.s[..n * m]
                .iter()
                .zip(&self.z[..n * m])
                .fold(0.0_f64, |a, (s, z)| nan_max(a, (s * z).abs()))
        } else {
            0.0
        };
        self.stat_scale = scale;
        Residuals {
            stationarity,
            terminal,
            input_violation,
            complementarity,
        }
    }

    /// [`InputMode::Clip`]: the input-unconstrained optimum's policy, clipped, in closed loop.
    fn solve_clipped(&mut self, problem: &Problem<NX, NU>) -> Result<(), LqError> {
        self.factor(problem, false)?;
        self.linear_pass(problem, false);
        self.forward_exact(problem);
        let n = problem.horizon;
        self.sol.x[0].copy_from(&problem.x0);
        for k in 0..n {
            let st = problem.stage(k);
            let (xh, xt) = self.sol.x.split_at_mut(k + 1);
            let uk = &mut self.sol.u[k];
            uk.copy_from(&self.sol.offsets[k]);
            gemv_n(uk, &self.gain[k], &xh[k], true);
            project(&problem.input_constraint, uk);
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
    let m = constraint_rows(&problem.input_constraint, nu);
    length("input_multipliers", warm.input_multipliers.len(), n * m)?;
    let nc = problem
        .terminal
        .equality
        .as_ref()
        .map_or(0, |e| e.c.nrows());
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

/// `max(a, b)` that keeps a NaN (`f64::max` drops it), so that a residual of a non-finite
/// iterate is NaN and never passes a tolerance test.
pub(crate) fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// Rows of the input constraint per stage: `2 nu` for a box, 1 for a ball, 0 for none.
pub(crate) fn constraint_rows<NU: Dim>(c: &InputConstraint<NU>, nu: usize) -> usize
where
    DefaultAllocator: nalgebra::allocator::Allocator<NU>,
{
    match c {
        InputConstraint::None => 0,
        InputConstraint::Box { .. } => 2 * nu,
        InputConstraint::Ball { .. } => 1,
    }
}

/// `t += G(u)' z` for the constraint functions `g(u) <= 0`: box `g = [lower - u; u - upper]`,
/// ball `g = 1/2 (|u|^2 - radius^2)`.
pub(crate) fn add_constraint_gradient<NU: Dim>(
    c: &InputConstraint<NU>,
    u: &Vect<NU>,
    z: &[f64],
    t: &mut Vect<NU>,
) where
    DefaultAllocator: nalgebra::allocator::Allocator<NU>,
{
    match c {
        InputConstraint::None => {}
        InputConstraint::Box { .. } => {
            let nu = u.nrows();
            for i in 0..nu {
                t[i] += z[nu + i] - z[i];
            }
        }
        InputConstraint::Ball { .. } => {
            t.axpy(z[0], u, 1.0);
        }
    }
}

/// Largest violation of the input constraint over all stages.
pub(crate) fn input_violation<NU: Dim>(c: &InputConstraint<NU>, u: &[Vect<NU>]) -> f64
where
    DefaultAllocator: nalgebra::allocator::Allocator<NU>,
{
    match c {
        InputConstraint::None => 0.0,
        InputConstraint::Box { lower, upper } => u.iter().fold(0.0_f64, |a, uk| {
            let mut v = a;
            for i in 0..uk.nrows() {
                v = v.max(lower[i] - uk[i]).max(uk[i] - upper[i]);
            }
            v
        }),
        InputConstraint::Ball { radius } => {
            u.iter().fold(0.0_f64, |a, uk| a.max(uk.norm() - radius))
        }
    }
}

/// Projects `u` on the input set: componentwise clamp (box), radial scaling (ball).
pub(crate) fn project<NU: Dim>(c: &InputConstraint<NU>, u: &mut Vect<NU>)
where
    DefaultAllocator: nalgebra::allocator::Allocator<NU>,
{
    match c {
        InputConstraint::None => {}
        InputConstraint::Box { lower, upper } => {
            for i in 0..u.nrows() {
                u[i] = u[i].clamp(lower[i], upper[i]);
            }
        }
        InputConstraint::Ball { radius } => {
            let nrm = u.norm();
            if nrm > *radius {
                *u *= *radius / nrm;
            }
        }
    }
}

/// Rolls out `u(k) = K(k) x(k) + off(k) [+ K_g(k) g]`, `x(k+1) = A x + B u + c` from `x0`
/// (with `delta`: from `0` with `c = 0`).
pub(crate) fn rollout<NX: Dim, NU: Dim>(
    problem: &Problem<NX, NU>,
    gain: &[Mat<NU, NX>],
    off: &[Vect<NU>],
    with_g: Option<GradientGains<'_, NX, NU>>,
    delta: bool,
    x: &mut [Vect<NX>],
    u: &mut [Vect<NU>],
) where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    if delta {
        x[0].fill(0.0);
    } else {
        x[0].copy_from(&problem.x0);
    }
    for k in 0..problem.horizon {
        let st = problem.stage(k);
        let (xh, xt) = x.split_at_mut(k + 1);
        let uk = &mut u[k];
        uk.copy_from(&off[k]);
        gemv_n(uk, &gain[k], &xh[k], true);
        if let Some((gg, g, nc)) = with_g {
            gemv_n_cols(uk, &gg[k], g, nc);
        }
        let xn = &mut xt[0];
        if delta {
            gemv_n(xn, &st.a, &xh[k], false);
        } else {
            xn.copy_from(&st.c);
            gemv_n(xn, &st.a, &xh[k], true);
        }
        gemv_n(xn, &st.b, uk, true);
    }
}

/// The cost `J(x, u)` of the problem.
pub(crate) fn cost<NX: Dim, NU: Dim>(
    problem: &Problem<NX, NU>,
    x: &[Vect<NX>],
    u: &[Vect<NU>],
) -> f64
where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    let n = problem.horizon;
    let mut j = 0.0;
    for k in 0..n {
        let st = problem.stage(k);
        let (xk, uk) = (&x[k], &u[k]);
        j += 0.5 * bilinear(xk, &st.q, xk)
            + bilinear(xk, &st.s, uk)
            + 0.5 * bilinear(uk, &st.r, uk)
            + st.q_lin.dot(xk)
            + st.r_lin.dot(uk);
    }
    let t = &problem.terminal;
    j + 0.5 * bilinear(&x[n], &t.q, &x[n]) + t.q_lin.dot(&x[n])
}

/// `a' M b` without temporaries.
fn bilinear<R: Dim, C: Dim>(a: &Vect<R>, m: &Mat<R, C>, b: &Vect<C>) -> f64
where
    DefaultAllocator: nalgebra::allocator::Allocator<R, C>
        + nalgebra::allocator::Allocator<R>
        + nalgebra::allocator::Allocator<C>,
{
    let nr = m.nrows();
    let a = a.as_slice();
    m.as_slice()
        .chunks_exact(nr)
        .zip(b.as_slice())
        .map(|(col, bj)| col.iter().zip(a).map(|(x, y)| x * y).sum::<f64>() * bj)
        .sum()
}
