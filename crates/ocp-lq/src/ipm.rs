//! The Riccati-based primal-dual interior-point method for input constraints.
//!
//! Each input constraint is written `g(u) <= 0` with slacks `s > 0` and multipliers `z > 0`:
//! a box as `g = [lower - u; u - upper]` (`2 nu` rows), a ball as the single smooth convex
//! row `g = 1/2 (|u|^2 - radius^2)` (equivalent to the second-order cone
//! `(radius, u) in SOC`). The KKT conditions are
//!
//! ```text
//! R u + S'x + r + B'lambda(k+1) + G(u)'z = 0,    g(u) + s = 0,    s o z = 0,   s, z >= 0
//! ```
//!
//! plus the dynamics, the costate recursion and `C x(N) = d`. A Newton step on them with the
//! complementarity relaxed to `s o z = sigma mu`, after eliminating `ds`, `dz`, is the LQ
//! problem of the original form with
//!
//! ```text
//! R  <-  R + H_b,            H_b = sum_i z_i grad^2 g_i + G' diag(z / s) G
//! r  <-  r + G'w - H_b u,    w   = z + (r_c + z o r_p) / s
//! ```
//!
//! (`r_p = g(u) + s`, `r_c` the complementarity right-hand side), solved by the solver's
//! Riccati recursion for the full-step target `(x+, u+, nu+)`. For a box `H_b` is diagonal,
//! `diag(z_l/s_l + z_u/s_u)`; for a ball `H_b = z I + (z/s) u u'`. Mehrotra's
//! predictor-corrector reuses one factorisation for both solves. Steps keep `s, z > 0` by the
//! fraction-to-boundary rule. Dynamics hold at every iterate; the terminal residual and the
//! ball's primal residual shrink by `(1 - alpha)` per step.
//!
//! Infeasibility is proven, not guessed: with the current multiplier `nu` (which diverges when
//! the problem is infeasible), the solver evaluates
//! `min_{u(k) in U} nu'(C x(N) - d) = mu(0)'x0 + sum_k [mu(k+1)'c(k) + min_{u in U} (B'mu(k+1))'u] - nu'd`
//! with `mu(N) = C'nu`, `mu(k) = A'mu(k+1)` (closed form for a box and a ball); a positive
//! value (for `nu` or `-nu`) is a Farkas certificate that no admissible input reaches
//! `C x(N) = d`.

use nalgebra::{DefaultAllocator, Dim, U1};

use crate::kkt::{InputMultipliers, Kkt, cost, nan_max};
use crate::linalg::gemv_t;
use crate::memory::{grow, resize_exact};
use crate::riccati::Riccati;
use crate::sets::InputSet;
use crate::solver::{Mat, Vect};
use crate::{LqAllocator, LqError, Problem, Residuals, Solver, Status, WarmStart};

/// The interior-point state: slacks, multipliers, their directions, the barrier terms of the
/// Newton systems and the step targets.
#[derive(Debug, Clone)]
pub(crate) struct IpmWorkspace<NX: Dim, NU: Dim>
where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    /// Barrier Hessians `H_b(k)` added to `R(k)`.
    pub(crate) hb: Vec<Mat<NU, NU>>,
    /// Linear terms `r(k)` of the Newton system in increments.
    rb: Vec<Vect<NU>>,
    /// Stationarity residuals `r_d(k)` of the iterate.
    rd: Vec<Vect<NU>>,
    /// Slacks and multipliers, `m` per stage, and directions.
    s: Vec<f64>,
    z: Vec<f64>,
    ds: Vec<f64>,
    dz: Vec<f64>,
    ds_aff: Vec<f64>,
    dz_aff: Vec<f64>,
    /// Primal residuals `g(u) + s`.
    rp: Vec<f64>,
    /// Step targets `dx`, `du`.
    xt: Vec<Vect<NX>>,
    ut: Vec<Vect<NU>>,
    /// `B' mu(k+1)` of the infeasibility certificate.
    tu_cert: Vect<NU>,
}

impl<NX: Dim, NU: Dim> IpmWorkspace<NX, NU>
where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    /// Empty buffers.
    pub(crate) fn new(nu: NU) -> Self {
        Self {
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
            xt: Vec::new(),
            ut: Vec::new(),
            tu_cert: Vect::zeros_generic(nu, U1),
        }
    }

    /// Grows the per-stage buffers to `n` stages (the slacks and multipliers are sized by
    /// each run, for its number of constraint rows).
    pub(crate) fn reserve(&mut self, nx: NX, nu: NU, n: usize) {
        grow(&mut self.xt, n + 1, || Vect::zeros_generic(nx, U1));
        grow(&mut self.hb, n, || Mat::zeros_generic(nu, nu));
        for v in [&mut self.rb, &mut self.rd, &mut self.ut] {
            grow(v, n, || Vect::zeros_generic(nu, U1));
        }
    }

    /// The heap bytes the buffers hold.
    #[cfg(test)]
    pub(crate) fn held_bytes(&self) -> usize {
        use crate::memory::{heap_bytes, list_bytes};
        let scalars: usize = [
            &self.s,
            &self.z,
            &self.ds,
            &self.dz,
            &self.ds_aff,
            &self.dz_aff,
            &self.rp,
        ]
        .iter()
        .map(|v| v.capacity() * std::mem::size_of::<f64>())
        .sum();
        list_bytes(&self.hb, self.hb.capacity())
            + list_bytes(&self.rb, self.rb.capacity())
            + list_bytes(&self.rd, self.rd.capacity())
            + list_bytes(&self.xt, self.xt.capacity())
            + list_bytes(&self.ut, self.ut.capacity())
            + scalars
            + heap_bytes(&self.tu_cert)
    }
}

impl<NX: Dim, NU: Dim> Solver<NX, NU>
where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    /// Solves the input-constrained problem to optimality (see the module documentation),
    /// from `warm` if given. A warm start that does not end in [`Status::Solved`] or a proof of
    /// [`Status::Infeasible`] (an error, a breakdown, the iteration limit: a guess of absurd
    /// magnitude, say) is dropped and the cold start decides, so a warm start never changes
    /// what a problem is reported to be; without `fallback` the warm run's end is the answer.
    pub(crate) fn solve_ipm<S: InputSet<NU> + ?Sized>(
        &mut self,
        problem: &Problem<NX, NU>,
        set: &S,
        warm: Option<&WarmStart<'_, NU>>,
        fallback: bool,
    ) -> Result<(), LqError> {
        if warm.is_some() {
            let run = self.ipm_run(problem, set, warm);
            if !fallback
                || matches!(
                    run,
                    Ok(()) if matches!(self.sol.status, Status::Solved | Status::Infeasible)
                )
            {
                return run;
            }
        }
        self.ipm_run(problem, set, None)
    }

    /// One run of the interior-point method from `warm` or the cold start.
    fn ipm_run<S: InputSet<NU> + ?Sized>(
        &mut self,
        problem: &Problem<NX, NU>,
        set: &S,
        warm: Option<&WarmStart<'_, NU>>,
    ) -> Result<(), LqError> {
        let n = problem.horizon;
        let nu = self.nu.value();
        let m = set.rows(nu);
        let nm = n * m;
        for v in [
            &mut self.ipm.s,
            &mut self.ipm.z,
            &mut self.ipm.ds,
            &mut self.ipm.dz,
            &mut self.ipm.ds_aff,
            &mut self.ipm.dz_aff,
            &mut self.ipm.rp,
        ] {
            resize_exact(v, nm);
        }
        let has_eq = problem.terminal.equality.is_some();
        let d_scale = problem
            .terminal
            .equality
            .as_ref()
            .map_or(0.0, |e| e.d.amax());
        let value_scale = set.value_scale();
        self.ipm_initial_point(problem, set, m, warm);
        let tau = self.settings.step_fraction;
        let mut status = Status::MaxIterations;
        let mut iterations = 0;
        let mut stalls = 0;
        // The residuals of the last convergence test while the iterate has not moved since
        // (the final report then reuses them instead of computing them again).
        let mut tested = None;
        for it in 0..=self.settings.max_iterations {
            let (check, residuals) = self.ipm_converged(problem, set, m, d_scale, value_scale);
            tested = Some(residuals);
            match check {
                Check::Converged => {
                    status = Status::Solved;
                    break;
                }
                // A non-finite iterate (from a warm start of absurd magnitude, say) is a
                // breakdown, never a solution.
                Check::NonFinite => {
                    status = Status::NumericalError;
                    break;
                }
                Check::Continue => {}
            }
            if it == self.settings.max_iterations {
                break;
            }
            iterations = it + 1;
            // Barrier Hessians and the factorisation.
            for k in 0..n {
                set.barrier_hessian(
                    &self.sol.u[k],
                    &self.ipm.s[k * m..(k + 1) * m],
                    &self.ipm.z[k * m..(k + 1) * m],
                    &mut self.ipm.hb[k],
                );
            }
            if let Err(e) = self.factor(problem, true) {
                // On the first iteration of a cold start the problem itself is not convex in
                // u (of a warm start, its barrier terms may be what fails: `solve_ipm` then
                // tries the cold start); later, a factorisation that fails after succeeding is
                // a numerical breakdown (the barrier terms span too many orders of magnitude).
                if it == 0 {
                    return Err(e);
                }
                status = if has_eq && self.infeasibility_certificate(problem, set) {
                    Status::Infeasible
                } else {
                    Status::NumericalError
                };
                break;
            }
            let alpha = self.mehrotra_step(problem, set, m, tau);
            if !alpha.is_finite() {
                // A non-finite direction: keep the last finite iterate.
                status = Status::NumericalError;
                break;
            }
            self.ipm_update(problem, m, alpha);
            tested = None;
            // Infeasibility shows as short steps (the terminal residual cannot shrink): look
            // for a certificate then, not on every healthy iteration.
            if has_eq && alpha < 0.5 && self.infeasibility_certificate(problem, set) {
                status = Status::Infeasible;
                break;
            }
            stalls = if alpha < 1e-10 { stalls + 1 } else { 0 };
            if stalls >= 5 {
                status = Status::NumericalError;
                break;
            }
        }
        if status == Status::MaxIterations && has_eq && self.infeasibility_certificate(problem, set)
        {
            status = Status::Infeasible;
        }
        self.ipm_finish(problem, status, iterations, tested);
        Ok(())
    }

    /// One Mehrotra predictor-corrector step on the current factorisation: leaves the
    /// directions in `xt`, `ut`, `nu_t`, `ds`, `dz` and returns the step length.
    fn mehrotra_step<S: InputSet<NU> + ?Sized>(
        &mut self,
        problem: &Problem<NX, NU>,
        set: &S,
        m: usize,
        tau: f64,
    ) -> f64 {
        let nm = problem.horizon * m;
        let mu = self.ipm.s[..nm]
            .iter()
            .zip(&self.ipm.z[..nm])
            .map(|(s, z)| s * z)
            .sum::<f64>()
            / nm as f64;
        // Predictor: r_c = -s o z.
        for i in 0..nm {
            self.ipm.ds[i] = -self.ipm.s[i] * self.ipm.z[i];
        }
        self.newton_step(problem, set, m);
        self.directions(problem, set, m, true);
        let a_aff = max_step(&self.ipm.s[..nm], &self.ipm.ds_aff[..nm])
            .min(max_step(&self.ipm.z[..nm], &self.ipm.dz_aff[..nm]))
            .min(1.0);
        let mu_aff = self.ipm.s[..nm]
            .iter()
            .zip(&self.ipm.z[..nm])
            .zip(self.ipm.ds_aff[..nm].iter().zip(&self.ipm.dz_aff[..nm]))
            .map(|((s, z), (ds, dz))| (s + a_aff * ds) * (z + a_aff * dz))
            .sum::<f64>()
            / nm as f64;
        let sigma = if mu > 0.0 {
            (mu_aff / mu).clamp(0.0, 1.0).powi(3)
        } else {
            0.0
        };
        // Corrector: r_c = sigma mu - s o z - ds_aff o dz_aff.
        for i in 0..nm {
            self.ipm.ds[i] = sigma * mu
                - self.ipm.s[i] * self.ipm.z[i]
                - self.ipm.ds_aff[i] * self.ipm.dz_aff[i];
        }
        self.newton_step(problem, set, m);
        self.directions(problem, set, m, false);
        let a_max = max_step(&self.ipm.s[..nm], &self.ipm.ds[..nm])
            .min(max_step(&self.ipm.z[..nm], &self.ipm.dz[..nm]));
        (tau * a_max).min(1.0)
    }

    /// Computes the residuals (`r_p` into `self.ipm.rp`) and tests them against the tolerance;
    /// the verdict and the residuals.
    /// Every part of the iterate (`x`, `u`, `s`, `z`, `nu`) enters some residual, and the
    /// residuals keep a NaN ([`nan_max`]), so a non-finite iterate shows here.
    fn ipm_converged<S: InputSet<NU> + ?Sized>(
        &mut self,
        problem: &Problem<NX, NU>,
        set: &S,
        m: usize,
        d_scale: f64,
        value_scale: f64,
    ) -> (Check, Residuals) {
        let n = problem.horizon;
        let nm = n * m;
        let tol = self.settings.tolerance;
        // Residuals at the current iterate.
        let Kkt {
            residuals: res,
            stationarity_scale,
        } = self.ipm_residuals(problem);
        for k in 0..n {
            let r = &mut self.ipm.rp[k * m..(k + 1) * m];
            set.values(&self.sol.u[k], r);
            for (ri, si) in r.iter_mut().zip(&self.ipm.s[k * m..(k + 1) * m]) {
                *ri += si;
            }
        }
        let rp_max = self.ipm.rp[..nm]
            .iter()
            .fold(0.0_f64, |a, v| nan_max(a, v.abs()));
        let scale = 1.0 + stationarity_scale;
        let parts = [res.stationarity, res.terminal, rp_max, res.complementarity];
        let check = if parts.iter().any(|v| v.is_nan()) {
            Check::NonFinite
        } else if res.stationarity <= tol * scale
            && res.terminal <= tol * (1.0 + d_scale)
            && rp_max <= tol * (1.0 + value_scale)
            && res.complementarity <= tol * scale
        {
            Check::Converged
        } else {
            Check::Continue
        };
        (check, res)
    }

    /// Takes the step `alpha` towards the targets and along `ds`, `dz`.
    fn ipm_update(&mut self, problem: &Problem<NX, NU>, m: usize, alpha: f64) {
        let n = problem.horizon;
        let nm = n * m;
        // Update.
        for k in 0..=n {
            let (x, xt) = (&mut self.sol.x[k], &self.ipm.xt[k]);
            x.axpy(alpha, xt, 1.0);
        }
        for k in 0..n {
            let (u, ut) = (&mut self.sol.u[k], &self.ipm.ut[k]);
            u.axpy(alpha, ut, 1.0);
        }
        for i in 0..nm {
            self.ipm.s[i] += alpha * self.ipm.ds[i];
            self.ipm.z[i] += alpha * self.ipm.dz[i];
        }
        self.terminal.nu.axpy(alpha, &self.terminal.dnu, 1.0);
    }

    /// The initial point: `u` inside the set (the given warm start, else the
    /// input-unconstrained optimum, else the centre of the set), its open-loop rollout,
    /// `s = -g(u)`, `z` from the warm start (at least [`WarmStart::MULTIPLIER_FLOOR`]) or 1.
    fn ipm_initial_point<S: InputSet<NU> + ?Sized>(
        &mut self,
        problem: &Problem<NX, NU>,
        set: &S,
        m: usize,
        warm: Option<&WarmStart<'_, NU>>,
    ) {
        let n = problem.horizon;
        let nm = n * m;
        let given = warm.filter(|w| !w.u.is_empty());
        // Without a given input guess: the input-unconstrained optimum (when its Riccati
        // recursion exists) and its terminal multiplier, pulled into the set so that every
        // slack is at least 5 % of the box half-width or of the radius (10 % of the
        // half-width, 19 % of the squared radius). Otherwise the centre of the set.
        let (guess, shrink) = match given {
            Some(w) => {
                for (uk, wk) in self.sol.u[..n].iter_mut().zip(w.u) {
                    uk.copy_from(wk);
                }
                (true, WARM_SHRINK)
            }
            None => (self.warm_start(problem), COLD_SHRINK),
        };
        for uk in &mut self.sol.u[..n] {
            if guess {
                set.pull_inside(uk, shrink);
            } else {
                set.centre(uk);
            }
        }
        open_loop(problem, &mut self.sol.x, &self.sol.u);
        for k in 0..n {
            set.values(&self.sol.u[k], &mut self.ipm.s[k * m..(k + 1) * m]);
        }
        for v in &mut self.ipm.s[..nm] {
            *v = -*v;
        }
        match warm.filter(|w| !w.input_multipliers.is_empty()) {
            Some(w) => {
                for (z, wz) in self.ipm.z[..nm].iter_mut().zip(w.input_multipliers) {
                    *z = wz.max(WarmStart::<NU>::MULTIPLIER_FLOOR);
                }
            }
            None => self.ipm.z[..nm].fill(1.0),
        }
        match warm.filter(|w| !w.terminal_multiplier.is_empty()) {
            Some(w) => self.terminal.nu.copy_from_slice(w.terminal_multiplier),
            None if given.is_some() || !guess => self.terminal.nu.fill(0.0),
            None => {}
        }
    }

    /// The input-unconstrained optimum into `sol.u` and `nu_vec`; `false` if its Riccati
    /// recursion does not exist (e.g. `R + B'PB` singular without the barrier).
    fn warm_start(&mut self, problem: &Problem<NX, NU>) -> bool {
        if self.factor(problem, false).is_err() {
            return false;
        }
        self.linear_and_forward(problem);
        true
    }

    /// Policy, multiplier, cost and residuals of the last interior-point iterate (`tested`: its
    /// residuals, when the last convergence test was made on it).
    fn ipm_finish(
        &mut self,
        problem: &Problem<NX, NU>,
        status: Status,
        iterations: usize,
        tested: Option<Residuals>,
    ) {
        let n = problem.horizon;
        // The policy of the final factorisation, with k(k) = u(k) - K(k) x(k).
        for k in 0..n {
            self.sol.gains[k].copy_from(&self.riccati.gain[k]);
            let off = &mut self.sol.offsets[k];
            off.copy_from(&self.sol.u[k]);
            off.gemv(-1.0, &self.riccati.gain[k], &self.sol.x[k], 1.0);
        }
        self.sol.terminal_multiplier.copy_from(&self.terminal.nu);
        let nm = self.ipm.s.len();
        self.sol.input_multipliers.clear();
        // Exactly `nm` entries when it grows (see `Solver::workspace_bytes`).
        self.sol.input_multipliers.reserve_exact(nm);
        self.sol
            .input_multipliers
            .extend_from_slice(&self.ipm.z[..nm]);
        self.sol.status = status;
        self.sol.iterations = iterations;
        self.sol.cost = cost(problem, &self.sol.x, &self.sol.u);
        self.sol.residuals = match tested {
            Some(residuals) => residuals,
            None => self.ipm_residuals(problem).residuals,
        };
    }

    /// The KKT residuals of the interior-point iterate (`r_d(k)` into the workspace).
    fn ipm_residuals(&mut self, problem: &Problem<NX, NU>) -> Kkt {
        let ipm = &mut self.ipm;
        self.kkt.residuals(
            problem,
            (&self.sol.x, &self.sol.u),
            &self.terminal.nu,
            InputMultipliers::InteriorPoint {
                s: &ipm.s,
                z: &ipm.z,
                rd: &mut ipm.rd,
            },
        )
    }

    /// With `self.ipm.ds` holding `r_c`: sets `rb(k) = r_d(k) + G'((r_c + z o r_p) / s)`, runs the
    /// linear pass and the forward pass of the increment problem into `xt = dx`, `ut = du`,
    /// `nu_t = dnu`.
    fn newton_step<S: InputSet<NU> + ?Sized>(
        &mut self,
        problem: &Problem<NX, NU>,
        set: &S,
        m: usize,
    ) {
        let n = problem.horizon;
        let ipm = &mut self.ipm;
        for k in 0..n {
            let rb = &mut ipm.rb[k];
            rb.copy_from(&ipm.rd[k]);
            let u = &self.sol.u[k];
            let (s, z) = (&ipm.s[k * m..(k + 1) * m], &ipm.z[k * m..(k + 1) * m]);
            let (rc, rp) = (&ipm.ds[k * m..(k + 1) * m], &ipm.rp[k * m..(k + 1) * m]);
            set.add_newton_term(u, (s, z), (rc, rp), rb);
        }
        let (ric, term) = (&mut self.riccati, &mut self.terminal);
        ric.linear_pass(problem, Some(&ipm.rb), term);
        Riccati::solve_multiplier_step(problem, term, &self.sol.x[n]);
        ric.rollout_step(problem, term, &mut ipm.xt, &mut ipm.ut);
    }

    /// `ds = -r_p - G du`, `dz = (r_c - z o ds) / s` with `du = ut`, into the affine
    /// (`aff`) or the final direction buffers. Reads `r_c` from `self.ipm.ds`.
    fn directions<S: InputSet<NU> + ?Sized>(
        &mut self,
        problem: &Problem<NX, NU>,
        set: &S,
        m: usize,
        aff: bool,
    ) {
        for k in 0..problem.horizon {
            let (u, ut) = (&self.sol.u[k], &self.ipm.ut[k]);
            for j in 0..m {
                let idx = k * m + j;
                let gdu = set.jacobian_row_dot(u, ut, j);
                let ds = -self.ipm.rp[idx] - gdu;
                let dz = (self.ipm.ds[idx] - self.ipm.z[idx] * ds) / self.ipm.s[idx];
                if aff {
                    self.ipm.ds_aff[idx] = ds;
                    self.ipm.dz_aff[idx] = dz;
                } else {
                    self.ipm.ds[idx] = ds;
                    self.ipm.dz[idx] = dz;
                }
            }
        }
    }

    /// Whether the current terminal multiplier (or its negative) proves infeasibility.
    fn infeasibility_certificate<S: InputSet<NU> + ?Sized>(
        &mut self,
        problem: &Problem<NX, NU>,
        set: &S,
    ) -> bool {
        let Some(eq) = problem.terminal.equality.as_ref() else {
            return false;
        };
        if self.terminal.nu.amax() == 0.0 {
            return false;
        }
        let n = problem.horizon;
        // mu(N) = C' nu, mu(k) = A' mu(k+1); accumulate value and magnitude.
        self.kkt.lam[n].gemv_tr(1.0, &eq.c, &self.terminal.nu, 0.0);
        let nud = self.terminal.nu.dot(&eq.d);
        let mut lin = -nud; // the nu-linear part, independent of u
        let mut mag = nud.abs();
        let mut support_pos = 0.0; // sum_k min_u (B'mu)'u
        let mut support_neg = 0.0; // sum_k min_u -(B'mu)'u
        for k in (0..n).rev() {
            let st = problem.stage(k);
            let (head, tail) = self.kkt.lam.split_at_mut(k + 1);
            let mu_next = &tail[0];
            let t = st.c.dot(mu_next);
            lin += t;
            mag += t.abs();
            gemv_t(&mut self.ipm.tu_cert, &st.b, mu_next, false);
            let (lo, hi) = set.support(&self.ipm.tu_cert);
            support_pos += lo;
            support_neg += -hi;
            mag += lo.abs().max(hi.abs());
            gemv_t(&mut head[k], &st.a, mu_next, false);
        }
        let t = self.kkt.lam[0].dot(&problem.x0);
        lin += t;
        mag += t.abs();
        let thresh = 1e-9 * mag;
        // nu'(C x - d) >= lin + support_pos > 0, or -nu'(C x - d) >= -lin + support_neg > 0.
        lin + support_pos > thresh || -lin + support_neg > thresh
    }
}

/// What the convergence test of an interior-point iterate found.
enum Check {
    Converged,
    Continue,
    /// A residual is NaN: the iterate is not finite.
    NonFinite,
}

/// The fraction of the box half-width or of the radius a cold start's inputs are pulled to.
const COLD_SHRINK: f64 = 0.9;
/// The same for a warm start's inputs: closer to the bound, where an earlier solution's active
/// inputs lie.
const WARM_SHRINK: f64 = 0.99;

/// `x(k+1) = A x + B u + c` from `x0` for fixed inputs.
fn open_loop<NX: Dim, NU: Dim>(problem: &Problem<NX, NU>, x: &mut [Vect<NX>], u: &[Vect<NU>])
where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    x[0].copy_from(&problem.x0);
    for k in 0..problem.horizon {
        let st = problem.stage(k);
        let (xh, xt) = x.split_at_mut(k + 1);
        let xn = &mut xt[0];
        xn.copy_from(&st.c);
        xn.gemv(1.0, &st.a, &xh[k], 1.0);
        xn.gemv(1.0, &st.b, &u[k], 1.0);
    }
}

/// Largest `a <= 1/tau`-free step with `v + a dv >= 0` (infinity if `dv >= 0`).
fn max_step(v: &[f64], dv: &[f64]) -> f64 {
    v.iter().zip(dv).fold(
        f64::INFINITY,
        |a, (v, d)| {
            if *d < 0.0 { a.min(-v / d) } else { a }
        },
    )
}
