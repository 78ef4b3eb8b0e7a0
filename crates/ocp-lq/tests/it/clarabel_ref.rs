//! The same QP solved by clarabel (sparse, variables `z = [u(0..N); x(1..=N)]`).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{DVector, Dyn};
use ocp_lq::{InputConstraint, Problem};

/// Clarabel's answer: status, inputs, cost (with the constant terms of `x0`).
pub struct Reference {
    pub status: SolverStatus,
    pub u: Vec<DVector<f64>>,
    pub cost: f64,
}

/// Builds the sparse QP `min 1/2 z'Pz + q'z  s.t.  A z + s = b, s in K`.
pub struct SparseQp {
    pub p: CscMatrix<f64>,
    pub q: Vec<f64>,
    pub a: CscMatrix<f64>,
    pub b: Vec<f64>,
    pub cones: Vec<SupportedConeT<f64>>,
    pub constant: f64,
}

pub fn sparse_qp(pr: &Problem<Dyn, Dyn>) -> SparseQp {
    let (nx, nu, n) = (pr.nx(), pr.nu(), pr.horizon);
    let nz = n * (nx + nu);
    let iu = |k: usize| k * nu;
    let ix = |k: usize| n * nu + (k - 1) * nx;
    let (mut pi, mut pj, mut pv) = (vec![], vec![], vec![]);
    let mut push_p = |i: usize, j: usize, v: f64| {
        if v != 0.0 && i <= j {
            pi.push(i);
            pj.push(j);
            pv.push(v);
        }
    };
    let mut q = vec![0.0; nz];
    let mut constant = 0.0;
    for k in 0..n {
        let st = pr.stage(k);
        for j in 0..nu {
            for i in 0..nu {
                push_p(iu(k) + i, iu(k) + j, st.r[(i, j)]);
            }
            q[iu(k) + j] += st.r_lin[j];
        }
        if k == 0 {
            let su = st.s.transpose() * &pr.x0;
            for j in 0..nu {
                q[j] += su[j];
            }
            constant += 0.5 * pr.x0.dot(&(&st.q * &pr.x0)) + st.q_lin.dot(&pr.x0);
        } else {
            for j in 0..nx {
                for i in 0..nx {
                    push_p(ix(k) + i, ix(k) + j, st.q[(i, j)]);
                }
                q[ix(k) + j] += st.q_lin[j];
            }
            // x'S u: (u row, x col) in the upper triangle since iu < ix
            for i in 0..nx {
                for j in 0..nu {
                    push_p(iu(k) + j, ix(k) + i, st.s[(i, j)]);
                }
            }
        }
    }
    for j in 0..nx {
        for i in 0..nx {
            push_p(ix(n) + i, ix(n) + j, pr.terminal.q[(i, j)]);
        }
        q[ix(n) + j] += pr.terminal.q_lin[j];
    }
    let p = CscMatrix::new_from_triplets(nz, nz, pi, pj, pv);
    let (a, b, cones) = constraints(pr);
    SparseQp {
        p,
        q,
        a,
        b,
        cones,
        constant,
    }
}

/// `A z + s = b`, `s in K`: dynamics and terminal equality (zero cone), then the box
/// (non-negative cone) or one second-order cone `(radius, u(k))` per stage.
fn constraints(pr: &Problem<Dyn, Dyn>) -> (CscMatrix<f64>, Vec<f64>, Vec<SupportedConeT<f64>>) {
    let (nx, nu, n) = (pr.nx(), pr.nu(), pr.horizon);
    let nz = n * (nx + nu);
    let iu = |k: usize| k * nu;
    let ix = |k: usize| n * nu + (k - 1) * nx;
    let (mut ai, mut aj, mut av) = (vec![], vec![], vec![]);
    let mut b = vec![];
    let mut row = 0;
    let mut push_a = |i: usize, j: usize, v: f64| {
        if v != 0.0 {
            ai.push(i);
            aj.push(j);
            av.push(v);
        }
    };
    for k in 0..n {
        let st = pr.stage(k);
        let rhs = if k == 0 {
            &st.c + &st.a * &pr.x0
        } else {
            st.c.clone()
        };
        for i in 0..nx {
            push_a(row + i, ix(k + 1) + i, 1.0);
            for j in 0..nu {
                push_a(row + i, iu(k) + j, -st.b[(i, j)]);
            }
            if k > 0 {
                for j in 0..nx {
                    push_a(row + i, ix(k) + j, -st.a[(i, j)]);
                }
            }
            b.push(rhs[i]);
        }
        row += nx;
    }
    if let Some(eq) = &pr.terminal.equality {
        for i in 0..eq.c.nrows() {
            for j in 0..nx {
                push_a(row + i, ix(n) + j, eq.c[(i, j)]);
            }
            b.push(eq.d[i]);
        }
        row += eq.c.nrows();
    }
    let mut cones = vec![SupportedConeT::ZeroConeT(row)];
    match &pr.input_constraint {
        InputConstraint::None => {}
        InputConstraint::Box { lower, upper } => {
            for k in 0..n {
                for i in 0..nu {
                    push_a(row, iu(k) + i, 1.0);
                    b.push(upper[i]);
                    push_a(row + 1, iu(k) + i, -1.0);
                    b.push(-lower[i]);
                    row += 2;
                }
            }
            cones.push(SupportedConeT::NonnegativeConeT(2 * nu * n));
        }
        InputConstraint::Ball { radius } => {
            for k in 0..n {
                b.push(*radius);
                for i in 0..nu {
                    push_a(row + 1 + i, iu(k) + i, -1.0);
                    b.push(0.0);
                }
                row += 1 + nu;
                cones.push(SupportedConeT::SecondOrderConeT(1 + nu));
            }
        }
    }
    (CscMatrix::new_from_triplets(row, nz, ai, aj, av), b, cones)
}

/// A clarabel solver for the QP, set up (not yet solved), with tight tolerances.
pub fn clarabel_solver(qp: &SparseQp) -> DefaultSolver<f64> {
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .build()
        .expect("valid clarabel settings");
    DefaultSolver::new(&qp.p, &qp.q, &qp.a, &qp.b, &qp.cones, settings).expect("valid QP")
}

pub fn clarabel_solve(pr: &Problem<Dyn, Dyn>) -> Reference {
    let qp = sparse_qp(pr);
    let mut solver = clarabel_solver(&qp);
    solver.solve();
    let z = &solver.solution.x;
    let (nu, n) = (pr.nu(), pr.horizon);
    let u = (0..n)
        .map(|k| DVector::from_column_slice(&z[k * nu..(k + 1) * nu]))
        .collect();
    Reference {
        status: solver.solution.status,
        u,
        cost: solver.solution.obj_val + qp.constant,
    }
}
