//! Long-horizon LTI: `P(0)` converges to the fixed point of the discrete algebraic Riccati
//! equation.

use nalgebra::{DMatrix, Dyn};
use ocp_lq::{InputConstraint, Settings, Solver};

use crate::common::{Spec, random_problem};

/// `Q + A'PA - (S + A'PB)(R + B'PB)^{-1}(S' + B'PA) - P`, relative to `|P|`.
fn dare_residual(p: &DMatrix<f64>, st: &ocp_lq::Stage<Dyn, Dyn>) -> f64 {
    let (a, b) = (&st.a, &st.b);
    let huu = &st.r + b.transpose() * p * b;
    let hxu = &st.s + a.transpose() * p * b;
    let inv = huu.try_inverse().expect("R + B'PB invertible");
    let f = &st.q + a.transpose() * p * a - &hxu * inv * hxu.transpose();
    (f - p).amax() / p.amax()
}

/// For several seeds and sizes, `P(0)` of a 600-stage LTI problem satisfies the DARE to 1e-9.
#[test]
fn p0_converges_to_the_dare_fixed_point() {
    for (seed, nx, nu) in [(1, 6, 3), (2, 4, 1), (3, 8, 4), (4, 2, 2)] {
        let spec = Spec {
            nx,
            nu,
            n: 600,
            nc: 0,
            time_varying: false,
            seed,
        };
        let p = random_problem(spec, InputConstraint::None);
        let mut solver = Solver::for_problem(&p, Settings::default()).unwrap();
        solver.solve(&p).unwrap();
        let p0 = solver.cost_to_go_hessian(0).unwrap().clone();
        let res = dare_residual(&p0, &p.stages[0]);
        assert!(res <= 1e-9, "seed {seed}: DARE residual {res:e}");
        // and it is not trivially satisfied by the terminal weight: P(N) = Q_N is no fixed point
        let pn = solver.cost_to_go_hessian(600).unwrap().clone();
        assert!(dare_residual(&pn, &p.stages[0]) > 1e-3);
    }
}
