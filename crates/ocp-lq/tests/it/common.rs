//! Generators of well-conditioned problems, the dense KKT reference solve and a direct KKT
//! check.

use nalgebra::{DMatrix, DVector, Dyn};
use ocp_lq::{InputConstraint, Problem, Stage, Terminal, TerminalEquality};

/// A small deterministic generator (SplitMix64), so that a proptest case is a seed.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed ^ 0x9E37_79B9_7F4A_7C15)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[-1, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    pub fn mat(&mut self, r: usize, c: usize) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |_, _| self.unit())
    }
    pub fn vec(&mut self, n: usize) -> DVector<f64> {
        DVector::from_fn(n, |_, _| self.unit())
    }
}

/// Sizes and options of a generated problem.
#[derive(Debug, Clone, Copy)]
pub struct Spec {
    pub nx: usize,
    pub nu: usize,
    pub n: usize,
    /// Rows of the terminal equality (0: none).
    pub nc: usize,
    pub time_varying: bool,
    pub seed: u64,
}

/// A well-conditioned random problem: `A` with entries in `[-1, 1] / sqrt(nx)` (spectral
/// radius about 0.6), `B` in `[-1, 1]`, the stage Hessian `[Q S; S' R] = W W'/n + 0.2 I`
/// (positive definite), linear terms and `c` in `[-0.5, 0.5]`, `Q_N = V V'/nx + 0.1 I`.
pub fn random_problem(spec: Spec, constraint: InputConstraint<Dyn>) -> Problem<Dyn, Dyn> {
    let Spec {
        nx,
        nu,
        n,
        nc,
        time_varying,
        seed,
    } = spec;
    let mut rng = Rng::new(seed);
    let count = if time_varying { n } else { 1 };
    let mut stages = Vec::with_capacity(count);
    for _ in 0..count {
        let a = rng.mat(nx, nx) / (nx as f64).sqrt();
        let b = rng.mat(nx, nu);
        let m = nx + nu;
        let w = rng.mat(m, m);
        let h = &w * w.transpose() / m as f64 + DMatrix::identity(m, m) * 0.2;
        let q = h.view((0, 0), (nx, nx)).into_owned();
        let s = h.view((0, nx), (nx, nu)).into_owned();
        let r = h.view((nx, nx), (nu, nu)).into_owned();
        stages.push(Stage {
            a,
            b,
            c: rng.vec(nx) * 0.5,
            q,
            s,
            r,
            q_lin: rng.vec(nx) * 0.5,
            r_lin: rng.vec(nu) * 0.5,
        });
    }
    let v = rng.mat(nx, nx);
    let qn = &v * v.transpose() / nx as f64 + DMatrix::identity(nx, nx) * 0.1;
    let equality = (nc > 0).then(|| TerminalEquality {
        c: rng.mat(nc, nx),
        d: rng.vec(nc),
    });
    Problem {
        horizon: n,
        x0: rng.vec(nx) * 2.0,
        stages,
        terminal: Terminal {
            q: qn,
            q_lin: rng.vec(nx) * 0.5,
            equality,
        },
        input_constraint: constraint,
    }
}

/// The problem as one dense QP in `z = [u(0..N); x(1..=N)]`:
/// `min 1/2 z'Hz + h'z  s.t.  E z = e` (dynamics and terminal equality).
pub struct DenseQp {
    pub h: DMatrix<f64>,
    pub g: DVector<f64>,
    pub e: DMatrix<f64>,
    pub rhs: DVector<f64>,
    /// The constant part of the cost (terms in `x0` only).
    pub constant: f64,
    pub nx: usize,
    pub nu: usize,
    pub n: usize,
}

impl DenseQp {
    pub fn iu(&self, k: usize) -> usize {
        k * self.nu
    }
    /// Index of `x(k)`, `k >= 1`.
    pub fn ix(&self, k: usize) -> usize {
        self.n * self.nu + (k - 1) * self.nx
    }
}

pub fn dense_qp(p: &Problem<Dyn, Dyn>) -> DenseQp {
    let (nx, nu, n) = (p.nx(), p.nu(), p.horizon);
    let nc = p.terminal.equality.as_ref().map_or(0, |e| e.c.nrows());
    let nz = n * (nx + nu);
    let mut qp = DenseQp {
        h: DMatrix::zeros(nz, nz),
        g: DVector::zeros(nz),
        e: DMatrix::zeros(n * nx + nc, nz),
        rhs: DVector::zeros(n * nx + nc),
        constant: 0.0,
        nx,
        nu,
        n,
    };
    for k in 0..n {
        let st = p.stage(k);
        let iu = qp.iu(k);
        qp.h.view_mut((iu, iu), (nu, nu)).copy_from(&st.r);
        qp.g.rows_mut(iu, nu).copy_from(&st.r_lin);
        if k == 0 {
            // x0 is data: x0'S u -> linear in u; 1/2 x0'Qx0 + q'x0 -> constant.
            let su = st.s.transpose() * &p.x0;
            let mut gu = qp.g.rows_mut(iu, nu);
            gu += su;
            qp.constant += 0.5 * p.x0.dot(&(&st.q * &p.x0)) + st.q_lin.dot(&p.x0);
        } else {
            let ix = qp.ix(k);
            qp.h.view_mut((ix, ix), (nx, nx)).copy_from(&st.q);
            qp.h.view_mut((ix, iu), (nx, nu)).copy_from(&st.s);
            qp.h.view_mut((iu, ix), (nu, nx))
                .copy_from(&st.s.transpose());
            qp.g.rows_mut(ix, nx).copy_from(&st.q_lin);
        }
        // x(k+1) - A x(k) - B u(k) = c (+ A x0 for k = 0)
        let row = k * nx;
        let ixn = qp.ix(k + 1);
        qp.e.view_mut((row, ixn), (nx, nx)).fill_with_identity();
        qp.e.view_mut((row, iu), (nx, nu)).copy_from(&(-&st.b));
        if k == 0 {
            qp.rhs.rows_mut(row, nx).copy_from(&(&st.c + &st.a * &p.x0));
        } else {
            let ix = qp.ix(k);
            qp.e.view_mut((row, ix), (nx, nx)).copy_from(&(-&st.a));
            qp.rhs.rows_mut(row, nx).copy_from(&st.c);
        }
    }
    let ixn = qp.ix(n);
    {
        let mut hn = qp.h.view_mut((ixn, ixn), (nx, nx));
        hn += &p.terminal.q;
    }
    {
        let mut gn = qp.g.rows_mut(ixn, nx);
        gn += &p.terminal.q_lin;
    }
    if let Some(eq) = &p.terminal.equality {
        qp.e.view_mut((n * nx, ixn), (nc, nx)).copy_from(&eq.c);
        qp.rhs.rows_mut(n * nx, nc).copy_from(&eq.d);
    }
    qp
}

/// Dense solution of the equality-constrained QP: `(x(0..=N), u, cost, nu)`.
pub struct Dense {
    pub x: Vec<DVector<f64>>,
    pub u: Vec<DVector<f64>>,
    pub cost: f64,
    pub multiplier: DVector<f64>,
    /// An estimate of the 2-norm condition number of the KKT matrix (see [`condition`]).
    pub condition: f64,
}

/// Solves `[H E'; E 0] [z; y] = [-g; e]` by LU.
pub fn dense_kkt_solve(p: &Problem<Dyn, Dyn>) -> Option<Dense> {
    let qp = dense_qp(p);
    let (nz, ne) = (qp.h.nrows(), qp.e.nrows());
    let mut k = DMatrix::zeros(nz + ne, nz + ne);
    k.view_mut((0, 0), (nz, nz)).copy_from(&qp.h);
    k.view_mut((nz, 0), (ne, nz)).copy_from(&qp.e);
    k.view_mut((0, nz), (nz, ne)).copy_from(&qp.e.transpose());
    let mut rhs = DVector::zeros(nz + ne);
    rhs.rows_mut(0, nz).copy_from(&(-&qp.g));
    rhs.rows_mut(nz, ne).copy_from(&qp.rhs);
    // LU with two steps of iterative refinement, so that the reference is accurate to well
    // below the tolerance the tests demand even for a saddle-point matrix.
    let lu = k.clone().lu();
    let mut sol = lu.solve(&rhs)?;
    for _ in 0..2 {
        let r = &rhs - &k * &sol;
        sol += lu.solve(&r)?;
    }
    let z = sol.rows(0, nz).into_owned();
    let cost = 0.5 * z.dot(&(&qp.h * &z)) + qp.g.dot(&z) + qp.constant;
    let nx_rows = qp.n * qp.nx;
    let condition = condition(&k, &lu)?;
    Some(Dense {
        x: unpack_x(&qp, p, &z),
        u: (0..qp.n)
            .map(|k| z.rows(qp.iu(k), qp.nu).into_owned())
            .collect(),
        cost,
        multiplier: sol.rows(nz + nx_rows, ne - nx_rows).into_owned(),
        condition,
    })
}

/// The 2-norm condition number `|lambda|_max / |lambda|_min` of the symmetric matrix `k`,
/// estimated by power iteration on `k` and on `k^-1` (through its LU factors), 200 steps each
/// from a fixed start: the estimate approaches each extreme eigenvalue's modulus from below,
/// so it is accurate to a few per cent for the problem sizes drawn here. A backward-stable
/// solve of a system with this condition number has a forward error of the order of
/// `condition * f64::EPSILON`, which is what the tests' tolerances follow.
pub fn condition(k: &DMatrix<f64>, lu: &nalgebra::LU<f64, Dyn, Dyn>) -> Option<f64> {
    let n = k.nrows();
    let start = DVector::from_fn(n, |i, _| 1.0 + (i % 7) as f64 / 7.0);
    let extreme = |apply: &dyn Fn(&DVector<f64>) -> Option<DVector<f64>>| -> Option<f64> {
        let mut v = start.normalize();
        let mut lambda = 0.0_f64;
        for _ in 0..200 {
            let w = apply(&v)?;
            lambda = w.norm();
            if lambda == 0.0 || !lambda.is_finite() {
                return Some(lambda);
            }
            v = w / lambda;
        }
        Some(lambda)
    };
    let largest = extreme(&|v| Some(k * v))?;
    let inverse = extreme(&|v| lu.solve(v))?;
    Some(largest * inverse)
}

pub fn unpack_x(qp: &DenseQp, p: &Problem<Dyn, Dyn>, z: &DVector<f64>) -> Vec<DVector<f64>> {
    let mut x = vec![p.x0.clone()];
    for k in 1..=qp.n {
        x.push(z.rows(qp.ix(k), qp.nx).into_owned());
    }
    x
}

/// `max |a - b| / max(1, max |b|)` over a list of vectors.
pub fn rel_err(a: &[DVector<f64>], b: &[DVector<f64>]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(1.0_f64, |m, v| m.max(v.amax()));
    a.iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).amax()))
        / scale
}

/// The KKT conditions of a solution checked directly, independent of the solver's own
/// residuals: dynamics, terminal equality, input feasibility, and stationarity in `u` of the
/// Lagrangian with costates from the adjoint recursion and the input-constraint multipliers
/// recovered by a non-negative fit. Returns (dynamics, terminal, violation, stationarity).
pub fn check_kkt(
    p: &Problem<Dyn, Dyn>,
    x: &[DVector<f64>],
    u: &[DVector<f64>],
    nu_mult: &DVector<f64>,
    active_tol: f64,
) -> (f64, f64, f64, f64) {
    let n = p.horizon;
    let mut dyn_res = (&x[0] - &p.x0).amax();
    for k in 0..n {
        let st = p.stage(k);
        let pred = &st.a * &x[k] + &st.b * &u[k] + &st.c;
        dyn_res = dyn_res.max((&x[k + 1] - pred).amax());
    }
    let term = p
        .terminal
        .equality
        .as_ref()
        .map_or(0.0, |e| (&e.c * &x[n] - &e.d).amax());
    let mut lam = &p.terminal.q * &x[n] + &p.terminal.q_lin;
    if let Some(e) = &p.terminal.equality {
        lam += e.c.transpose() * nu_mult;
    }
    let mut viol = 0.0_f64;
    let mut stat = 0.0_f64;
    for k in (0..n).rev() {
        let st = p.stage(k);
        let grad = &st.r * &u[k] + st.s.transpose() * &x[k] + &st.r_lin + st.b.transpose() * &lam;
        // The gradient must lie in minus the normal cone of the set at u(k).
        let res = match &p.input_constraint {
            InputConstraint::None => grad.amax(),
            InputConstraint::Box { lower, upper } => {
                let mut r = 0.0_f64;
                for i in 0..u[k].len() {
                    viol = viol.max(lower[i] - u[k][i]).max(u[k][i] - upper[i]);
                    let at_lo = u[k][i] - lower[i] <= active_tol;
                    let at_hi = upper[i] - u[k][i] <= active_tol;
                    // grad_i = z_lo - z_hi with z >= 0 only where active
                    let gi = grad[i];
                    let ri = if at_lo && gi >= 0.0 || at_hi && gi <= 0.0 {
                        0.0
                    } else {
                        gi.abs()
                    };
                    r = r.max(ri);
                }
                r
            }
            InputConstraint::Ball { radius } => {
                let nrm = u[k].norm();
                viol = viol.max(nrm - radius);
                if radius - nrm <= active_tol {
                    // grad = -z u with z >= 0: fit z and measure the rest
                    let z = (-grad.dot(&u[k]) / (nrm * nrm)).max(0.0);
                    (&grad + &u[k] * z).amax()
                } else {
                    grad.amax()
                }
            }
        };
        stat = stat.max(res);
        lam = &st.q * &x[k] + &st.s * &u[k] + &st.q_lin + st.a.transpose() * &lam;
    }
    (dyn_res, term, viol, stat)
}
