//! The Riccati recursion with an exact terminal equality: the backward factorisation, its
//! linear pass, the terminal multiplier and the forward rollout (the method is in the
//! documentation of [`Solver`](crate::Solver)).

use nalgebra::{DMatrix, DVector, DefaultAllocator, Dim, Dyn, U1};

use crate::linalg::{
    cholesky_in_place, cholesky_solve, gemm_nn, gemm_tn, gemm_tn_cols, gemm_tn_sym, gemv_n,
    gemv_n_cols, gemv_t, gemv_t_cols, lower_solve, lower_solve_cols, lower_tr_solve,
    lower_tr_solve_cols,
};
use crate::memory::grow;
use crate::solver::{GradientGains, Mat, Vect};
use crate::{LqAllocator, LqError, Problem, Solution};

/// The per-stage factors of the backward pass and its temporaries.
#[derive(Debug, Clone)]
pub(crate) struct Riccati<NX: Dim, NU: Dim>
where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    /// `P(k)`, `k = 0..=N`.
    pub(crate) p_mat: Vec<Mat<NX, NX>>,
    /// `p(k)`, `k = 0..=N`.
    p_vec: Vec<Vect<NX>>,
    /// `K(k)`.
    pub(crate) gain: Vec<Mat<NU, NX>>,
    /// Cholesky factor of `H_uu(k)`, lower triangle.
    chol: Vec<Mat<NU, NU>>,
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
    tu: Vect<NU>,
}

/// The relative miss of `C x(N) = d` above which an exact solve refines its terminal
/// multiplier once (see `Riccati::forward_exact`).
const REFINE_TOLERANCE: f64 = 1e-13;

/// The terminal equality's factor and multipliers.
#[derive(Debug, Clone)]
pub(crate) struct TerminalFactor<NX: Dim>
where
    DefaultAllocator: nalgebra::allocator::Allocator<NX>,
{
    /// Cholesky factor of `-C W(0) C'`.
    mchol: DMatrix<f64>,
    /// The terminal multiplier `nu`.
    pub(crate) nu: DVector<f64>,
    /// The step target (increment) of `nu` in the interior-point method.
    pub(crate) dnu: DVector<f64>,
    /// The terminal multiplier `nu` (or its increment) in the first `nc` entries, for the
    /// gains `K_g`.
    pub(crate) g: Vect<NX>,
    /// `C dx(N)` of the `nu = 0` policy in the interior-point increment problem (first `nc`
    /// entries).
    w_acc: Vect<NX>,
}

impl<NX: Dim> TerminalFactor<NX>
where
    DefaultAllocator: nalgebra::allocator::Allocator<NX>,
{
    /// Empty buffers for state dimension `nx`.
    pub(crate) fn new(nx: NX) -> Self {
        Self {
            mchol: DMatrix::zeros(0, 0),
            nu: DVector::zeros(0),
            dnu: DVector::zeros(0),
            g: Vect::zeros_generic(nx, U1),
            w_acc: Vect::zeros_generic(nx, U1),
        }
    }

    /// Sizes the buffers for `nc` terminal rows (allocates only when `nc` changes).
    pub(crate) fn resize(&mut self, nc: usize) -> bool {
        if self.nu.len() == nc {
            return false;
        }
        self.nu = DVector::zeros(nc);
        self.dnu = DVector::zeros(nc);
        self.mchol = DMatrix::zeros(nc, nc);
        true
    }

    /// The heap bytes the buffers hold.
    #[cfg(test)]
    pub(crate) fn held_bytes(&self) -> usize {
        use crate::memory::heap_bytes;
        heap_bytes::<Dyn, Dyn>(&self.mchol)
            + heap_bytes::<Dyn, U1>(&self.nu)
            + heap_bytes::<Dyn, U1>(&self.dnu)
            + heap_bytes(&self.g)
            + heap_bytes(&self.w_acc)
    }
}

impl<NX: Dim, NU: Dim> Riccati<NX, NU>
where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    /// Empty per-stage buffers and sized temporaries.
    pub(crate) fn new(nx: NX, nu: NU) -> Self {
        Self {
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
            tu: Vect::zeros_generic(nu, U1),
        }
    }

    /// The number of stages the buffers hold.
    pub(crate) fn capacity(&self) -> usize {
        self.gain.len()
    }

    /// Grows the per-stage buffers to `n` stages.
    pub(crate) fn reserve(&mut self, nx: NX, nu: NU, n: usize) {
        grow(&mut self.p_mat, n + 1, || Mat::zeros_generic(nx, nx));
        grow(&mut self.p_vec, n + 1, || Vect::zeros_generic(nx, U1));
        for v in [&mut self.gain, &mut self.gain_g] {
            grow(v, n, || Mat::zeros_generic(nu, nx));
        }
        grow(&mut self.chol, n, || Mat::zeros_generic(nu, nu));
        grow(&mut self.kff, n, || Vect::zeros_generic(nu, U1));
    }

    /// The heap bytes the buffers hold.
    #[cfg(test)]
    pub(crate) fn held_bytes(&self) -> usize {
        use crate::memory::{heap_bytes, list_bytes};
        list_bytes(&self.p_mat, self.p_mat.capacity())
            + list_bytes(&self.p_vec, self.p_vec.capacity())
            + list_bytes(&self.gain, self.gain.capacity())
            + list_bytes(&self.chol, self.chol.capacity())
            + list_bytes(&self.gain_g, self.gain_g.capacity())
            + list_bytes(&self.kff, self.kff.capacity())
            + [&self.pa, &self.acl, &self.gam, &self.gam2]
                .iter()
                .map(|m| heap_bytes(m))
                .sum::<usize>()
            + heap_bytes(&self.pb)
            + heap_bytes(&self.hux)
            + heap_bytes(&self.btg)
            + heap_bytes(&self.tx)
            + heap_bytes(&self.tu)
    }

    /// Backward pass: `P(k)`, `K(k)`, Cholesky factors of `H_uu(k)`, and for a terminal
    /// equality `K_g(k)` and the Cholesky factor of `-C W(0) C'` (into `term`). With
    /// `barrier`, `H_b(k)` is added to `R(k)`. `tol` is the pivot tolerance.
    pub(crate) fn factor(
        &mut self,
        problem: &Problem<NX, NU>,
        barrier: Option<&[Mat<NU, NU>]>,
        tol: f64,
        term: &mut TerminalFactor<NX>,
    ) -> Result<(), LqError> {
        let n = problem.horizon;
        let eq = problem.terminal.equality.as_ref();
        let nc = eq.map_or(0, |e| e.c.nrows());
        let mchol = &mut term.mchol;
        self.p_mat[n].copy_from(&problem.terminal.q);
        if let Some(eq) = eq {
            // Gamma(N) = C' in the first nc columns.
            self.gam.fill(0.0);
            for i in 0..nc {
                for j in 0..eq.c.ncols() {
                    self.gam[(j, i)] = eq.c[(i, j)];
                }
            }
            mchol.fill(0.0);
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
            if let Some(hb) = barrier {
                *l += &hb[k];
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
                        mchol[(i, j)] += d;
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
                    mchol[(j, i)] = mchol[(i, j)];
                }
            }
            if !cholesky_in_place(mchol, tol) {
                return Err(LqError::UnreachableConstraint);
            }
        }
        Ok(())
    }

    /// Linear part of the backward pass: `p(k)` and `k0(k)`. With `delta = Some(rb)` (the
    /// interior-point Newton step in increments), the problem's `c`, `q`, `r`, `q_N` are
    /// replaced by zero except for `r(k) = rb(k)`, and `C dx(N)` of the `nu = 0` policy is
    /// accumulated into `term`.
    pub(crate) fn linear_pass(
        &mut self,
        problem: &Problem<NX, NU>,
        delta: Option<&[Vect<NU>]>,
        term: &mut TerminalFactor<NX>,
    ) {
        let n = problem.horizon;
        if delta.is_some() {
            self.p_vec[n].fill(0.0);
        } else {
            self.p_vec[n].copy_from(&problem.terminal.q_lin);
        }
        let nc = problem.terminal_rows();
        let with_g = delta.is_some() && nc > 0;
        term.w_acc.fill(0.0);
        for k in (0..n).rev() {
            let st = problem.stage(k);
            // t = P c + p
            self.tx.copy_from(&self.p_vec[k + 1]);
            // h_u = r + B' t
            if let Some(rb) = delta {
                self.tu.copy_from(&rb[k]);
            } else {
                gemv_n(&mut self.tx, &self.p_mat[k + 1], &st.c, true);
                self.tu.copy_from(&st.r_lin);
            }
            gemv_t(&mut self.tu, &st.b, &self.tx, true);
            if with_g {
                // C dx(N) of the nu = 0 policy from dx(0) = 0 with c = 0:
                // sum_k C G(k+1) B k0(k) = sum_k K_g(k)' h_u(k).
                gemv_t_cols(&mut term.w_acc, &self.gain_g[k], &self.tu, nc);
            }
            // k0 = -H_uu^{-1} h_u
            let kf = &mut self.kff[k];
            kf.copy_from(&self.tu);
            cholesky_solve(&self.chol[k], kf);
            kf.neg_mut();
            // p(k) = q + A' t + K' h_u
            let (head, _) = self.p_vec.split_at_mut(k + 1);
            let pk = &mut head[k];
            if delta.is_some() {
                gemv_t(pk, &st.a, &self.tx, false);
            } else {
                pk.copy_from(&st.q_lin);
                gemv_t(pk, &st.a, &self.tx, true);
            }
            gemv_t(pk, &self.gain[k], &self.tu, true);
        }
    }

    /// Forward pass of an exact solve into `sol`: the multiplier (if any, into `term`), the
    /// trajectory and the offsets `k(k) = k0(k) + K_g(k) nu`. When the rollout misses
    /// `C x(N) = d` by more than [`REFINE_TOLERANCE`] (relative), which happens only when
    /// `-C W C'` is ill-conditioned (a few inputs steering many terminal rows), one step of
    /// iterative refinement corrects the multiplier by `M^{-1} (C x(N) - d)` and rolls out
    /// again: `x(N)` is affine in `nu`, so the step removes the error the factorisation of `M`
    /// left, to the order of its condition number times the rounding unit.
    pub(crate) fn forward_exact(
        &self,
        problem: &Problem<NX, NU>,
        term: &mut TerminalFactor<NX>,
        sol: &mut Solution<NX, NU>,
    ) {
        self.solve_multiplier(problem, term, &mut sol.x, &mut sol.u);
        self.roll_out_with_multiplier(problem, term, sol);
        let Some(eq) = problem.terminal.equality.as_ref() else {
            return;
        };
        let xn = &sol.x[problem.horizon];
        let r = &mut term.dnu;
        r.copy_from(&eq.d);
        r.gemv(1.0, &eq.c, xn, -1.0);
        let scale = 1.0 + eq.d.amax() + xn.amax() * eq.c.amax();
        if r.amax() <= REFINE_TOLERANCE * scale {
            return;
        }
        cholesky_solve::<Dyn, U1>(&term.mchol, r);
        term.nu += &*r;
        for (g, v) in term.g.iter_mut().zip(term.nu.iter()) {
            *g = *v;
        }
        self.roll_out_with_multiplier(problem, term, sol);
    }

    /// The offsets `k0(k) + K_g(k) nu` for the multiplier in `term.g`, and the rollout of the
    /// policy into `sol`.
    fn roll_out_with_multiplier(
        &self,
        problem: &Problem<NX, NU>,
        term: &TerminalFactor<NX>,
        sol: &mut Solution<NX, NU>,
    ) {
        let nc = problem.terminal_rows();
        for k in 0..problem.horizon {
            let off = &mut sol.offsets[k];
            off.copy_from(&self.kff[k]);
            if nc > 0 {
                gemv_n_cols(off, &self.gain_g[k], &term.g, nc);
            }
        }
        rollout(
            problem,
            &self.gain,
            &sol.offsets,
            None,
            false,
            &mut sol.x,
            &mut sol.u,
        );
    }

    /// Computes `nu` into `term.nu` (also into the first `nc` entries of `term.g`; zero
    /// without an equality): rolls the `nu = 0` policy out into `x`, `u`, then solves
    /// `(-C W C') nu = C x0(N) - d`.
    pub(crate) fn solve_multiplier(
        &self,
        problem: &Problem<NX, NU>,
        term: &mut TerminalFactor<NX>,
        x: &mut [Vect<NX>],
        u: &mut [Vect<NU>],
    ) {
        term.g.fill(0.0);
        let Some(eq) = problem.terminal.equality.as_ref() else {
            return;
        };
        // nu = M^{-1} (C x0(N) - d) with x0(N) from a rollout of the g = 0 policy.
        rollout(problem, &self.gain, &self.kff, None, false, x, u);
        let nuv = &mut term.nu;
        nuv.copy_from(&eq.d);
        nuv.gemv(1.0, &eq.c, &x[problem.horizon], -1.0);
        cholesky_solve::<Dyn, U1>(&term.mchol, nuv);
        for (g, v) in term.g.iter_mut().zip(nuv.iter()) {
            *g = *v;
        }
    }

    /// The interior-point increment of the multiplier into `term.dnu` (and `term.g`): the
    /// `dnu` that makes `C (x(N) + dx(N)) = d`, with `x_n = x(N)` of the iterate and
    /// `C dx0(N)` accumulated by the linear pass of the increment problem.
    pub(crate) fn solve_multiplier_step(
        problem: &Problem<NX, NU>,
        term: &mut TerminalFactor<NX>,
        x_n: &Vect<NX>,
    ) {
        term.g.fill(0.0);
        let Some(eq) = problem.terminal.equality.as_ref() else {
            return;
        };
        // dnu = M^{-1} (C dx0(N) + C x(N) - d).
        let nuv = &mut term.dnu;
        for (i, v) in nuv.iter_mut().enumerate() {
            *v = term.w_acc[i] - eq.d[i];
        }
        nuv.gemv(1.0, &eq.c, x_n, 1.0);
        cholesky_solve::<Dyn, U1>(&term.mchol, nuv);
        for (g, v) in term.g.iter_mut().zip(nuv.iter()) {
            *g = *v;
        }
    }

    /// The rollout of the increment problem from `dx(0) = 0` with `c = 0`, the multiplier
    /// step `term.g` applied through `K_g`, into `dx`, `du`.
    pub(crate) fn rollout_step(
        &self,
        problem: &Problem<NX, NU>,
        term: &TerminalFactor<NX>,
        dx: &mut [Vect<NX>],
        du: &mut [Vect<NU>],
    ) {
        let nc = problem.terminal.equality.as_ref().map(|e| e.c.nrows());
        rollout(
            problem,
            &self.gain,
            &self.kff,
            nc.map(|nc| (&self.gain_g[..], &term.g, nc)),
            true,
            dx,
            du,
        );
    }
}

/// Rolls out `u(k) = K(k) x(k) + off(k) [+ K_g(k) g]`, `x(k+1) = A x + B u + c` from `x0`
/// (with `delta`: from `0` with `c = 0`).
fn rollout<NX: Dim, NU: Dim>(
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
