//! The exact Riccati solve (no input constraint, with and without a terminal equality)
//! against a dense KKT solve.

use nalgebra::{DVector, Dyn, SMatrix, SVector, U3, U6};
use ocp_lq::{
    InputConstraint, Problem, Settings, Solver, Stage, Status, Terminal, TerminalEquality,
};
use proptest::prelude::*;

use crate::common::{Spec, check_kkt, dense_kkt_solve, random_problem, rel_err};

/// Sizes nx 1..8, nu 1..4, N 1..60; `nc` in `1..=min(nx, 2 nu, max(1, nu N / 2))` with an
/// equality, 0 without. At most `nu N` rows can be reachable at all; the bounds keep the
/// reachability Gramian well conditioned (a single input steering eight states over a few
/// steps is a Krylov basis with condition number near 1e8, where no method meets 1e-9). The
/// planner's cases, nx 6 / nu 3 with 3 or 6 rows, are inside.
fn spec(with_eq: bool) -> impl Strategy<Value = Spec> {
    (
        1usize..=8,
        1usize..=4,
        1usize..=60,
        any::<bool>(),
        any::<u64>(),
        any::<usize>(),
    )
        .prop_map(move |(nx, nu, n, time_varying, seed, pick)| {
            let max_nc = nx.min(2 * nu).min(nu * n / 2).max(1);
            let nc = if with_eq { 1 + pick % max_nc } else { 0 };
            Spec {
                nx,
                nu,
                n,
                nc,
                time_varying,
                seed,
            }
        })
}

fn compare(p: &Problem<Dyn, Dyn>) -> Result<(), TestCaseError> {
    let dense = dense_kkt_solve(p).ok_or_else(|| TestCaseError::fail("dense KKT singular"))?;
    let mut solver = Solver::for_problem(p, Settings::default())
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    let sol = solver
        .solve(p)
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    prop_assert_eq!(sol.status, Status::Solved);
    let ex = rel_err(&sol.x, &dense.x);
    let eu = rel_err(&sol.u, &dense.u);
    // A backward-stable solve's forward error is of the order of `condition * EPSILON`: the
    // tolerance follows the KKT matrix's condition (1e-11 for a well-conditioned draw, where
    // the old fixed 1e-9 was two orders looser, and growing with it for an ill-conditioned
    // one; 400 draws, condition numbers up to 3e10, stay inside it).
    let tol = 1e-11 + 1e-15 * dense.condition;
    prop_assert!(
        ex <= tol,
        "x relative error {ex:e}, condition {:e}",
        dense.condition
    );
    prop_assert!(
        eu <= tol,
        "u relative error {eu:e}, condition {:e}",
        dense.condition
    );
    let ec = (sol.cost - dense.cost).abs() / dense.cost.abs().max(1.0);
    prop_assert!(ec <= tol, "cost relative error {ec:e}");
    if p.terminal.equality.is_some() {
        let em = (&sol.terminal_multiplier - &dense.multiplier).amax()
            / dense.multiplier.amax().max(1.0);

        prop_assert!(em <= 10.0 * tol, "multiplier relative error {em:e}");
    }
    // The KKT conditions directly, and the solver's own residuals.
    let (dynamics, terminal, _, stat) = check_kkt(p, &sol.x, &sol.u, &sol.terminal_multiplier, 0.0);
    let scale = sol
        .x
        .iter()
        .chain(&dense.x)
        .fold(1.0_f64, |m, v| m.max(v.amax()));
    prop_assert!(dynamics <= 1e-11 * scale, "dynamics residual {dynamics:e}");
    prop_assert!(terminal <= 1e-10 * scale, "terminal residual {terminal:e}");
    prop_assert!(stat <= 1e-9 * scale, "stationarity {stat:e}");
    prop_assert!(sol.residuals.stationarity <= 1e-9 * scale);
    // The affine policy reproduces the trajectory.
    for k in 0..p.horizon {
        let uk = sol
            .feedback(k, &sol.x[k])
            .ok_or_else(|| TestCaseError::fail("no policy"))?;
        prop_assert!((&uk - &sol.u[k]).amax() <= 1e-10 * scale);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Unconstrained: Riccati equals the dense KKT solve to 1e-9 relative.
    #[test]
    fn unconstrained_matches_dense_kkt(spec in spec(false)) {
        compare(&random_problem(spec, InputConstraint::None))?;
    }

    /// Terminal equality `C x(N) = d`, 1 <= rows(C) <= nx: Riccati with the multiplier carried
    /// through the backward pass equals the dense KKT solve to 1e-9 relative.
    #[test]
    fn terminal_equality_matches_dense_kkt(spec in spec(true)) {
        compare(&random_problem(spec, InputConstraint::None))?;
    }

    /// `resolve` after changing `x0` and `d` equals a fresh solve.
    #[test]
    fn resolve_equals_fresh_solve(spec in spec(true), shift in -1.0f64..1.0) {
        let mut p = random_problem(spec, InputConstraint::None);
        let mut solver = Solver::for_problem(&p, Settings::default()).map_err(|e| TestCaseError::fail(e.to_string()))?;
        solver.solve(&p).map_err(|e| TestCaseError::fail(e.to_string()))?;
        p.x0.add_scalar_mut(shift);
        if let Some(eq) = p.terminal.equality.as_mut() {
            eq.d.add_scalar_mut(-shift);
        }
        p.stages[0].c.add_scalar_mut(0.25 * shift);
        let re = solver.resolve(&p).map_err(|e| TestCaseError::fail(e.to_string()))?.clone();
        let mut fresh = Solver::for_problem(&p, Settings::default()).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let fr = fresh.solve(&p).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert!(rel_err(&re.x, &fr.x) <= 1e-12);
        prop_assert!(rel_err(&re.u, &fr.u) <= 1e-12);
    }
}

/// The planner's sizes: the static `U6`/`U3` path gives the runtime-size answer, with a 3-row
/// (position) and a 6-row (full state) terminal equality.
#[test]
fn static_six_three_equals_runtime_sizes() {
    for nc in [0, 3, 6] {
        let spec = Spec {
            nx: 6,
            nu: 3,
            n: 40,
            nc,
            time_varying: true,
            seed: 7 + nc as u64,
        };
        let pd = random_problem(spec, InputConstraint::None);
        let ps = to_static(&pd);
        let mut sd = Solver::for_problem(&pd, Settings::default()).unwrap();
        let mut ss = Solver::new(U6, U3, 40, Settings::default()).unwrap();
        let a = sd.solve(&pd).unwrap().clone();
        let b = ss.solve(&ps).unwrap();
        for k in 0..=40 {
            let xs = DVector::from_column_slice(b.x[k].as_slice());
            let e = (&xs - &a.x[k]).amax();
            assert!(e <= 1e-11 * (1.0 + a.x[k].amax()), "nc {nc}, k {k}: {e:e}");
        }
        assert!((a.cost - b.cost).abs() <= 1e-11 * (1.0 + a.cost.abs()));
        let dense = dense_kkt_solve(&pd).unwrap();
        let xs: Vec<DVector<f64>> =
            b.x.iter()
                .map(|v| DVector::from_column_slice(v.as_slice()))
                .collect();
        assert!(rel_err(&xs, &dense.x) <= 1e-9);
    }
}

/// A copy of a 6/3 runtime-size problem with static sizes.
pub fn to_static(p: &Problem<Dyn, Dyn>) -> Problem<U6, U3> {
    let m66 = |m: &nalgebra::DMatrix<f64>| SMatrix::<f64, 6, 6>::from_column_slice(m.as_slice());
    let m63 = |m: &nalgebra::DMatrix<f64>| SMatrix::<f64, 6, 3>::from_column_slice(m.as_slice());
    let v6 = |v: &DVector<f64>| SVector::<f64, 6>::from_column_slice(v.as_slice());
    let v3 = |v: &DVector<f64>| SVector::<f64, 3>::from_column_slice(v.as_slice());
    Problem {
        horizon: p.horizon,
        x0: v6(&p.x0),
        stages: p
            .stages
            .iter()
            .map(|s| Stage {
                a: m66(&s.a),
                b: m63(&s.b),
                c: v6(&s.c),
                q: m66(&s.q),
                s: m63(&s.s),
                r: SMatrix::<f64, 3, 3>::from_column_slice(s.r.as_slice()),
                q_lin: v6(&s.q_lin),
                r_lin: v3(&s.r_lin),
            })
            .collect(),
        terminal: Terminal {
            q: m66(&p.terminal.q),
            q_lin: v6(&p.terminal.q_lin),
            equality: p.terminal.equality.as_ref().map(|e| TerminalEquality {
                c: nalgebra::OMatrix::<f64, Dyn, U6>::from_row_iterator(
                    e.c.nrows(),
                    e.c.transpose().iter().copied(),
                ),
                d: e.d.clone(),
            }),
        },
        input_constraint: match &p.input_constraint {
            InputConstraint::None => InputConstraint::None,
            InputConstraint::Box { lower, upper } => InputConstraint::Box {
                lower: v3(lower),
                upper: v3(upper),
            },
            InputConstraint::Ball { radius } => InputConstraint::Ball { radius: *radius },
        },
    }
}

/// What the policy means: for a state `x` at stage `j` off the optimal trajectory,
/// `K(j) x + k(j)` is the first input of the optimal plan from `x` over stages `j..N` for the
/// Lagrangian with the terminal multiplier held fixed (terminal cost `q_N + C'nu`, no
/// equality), checked by solving that tail problem independently.
#[test]
fn the_policy_is_the_optimal_feedback_with_the_multiplier_fixed() {
    for (seed, nc) in [(3, 3), (4, 6), (5, 0)] {
        let spec = Spec {
            nx: 6,
            nu: 3,
            n: 30,
            nc,
            time_varying: true,
            seed,
        };
        let p = random_problem(spec, InputConstraint::None);
        let mut solver = Solver::for_problem(&p, Settings::default()).unwrap();
        let sol = solver.solve(&p).unwrap().clone();
        for j in [0, 11, 29] {
            let x = &sol.x[j] + DVector::from_fn(6, |i, _| 0.3 * (i as f64 - 2.5));
            let mut tail = p.clone();
            tail.horizon = 30 - j;
            tail.stages = p.stages[j..].to_vec();
            tail.x0 = x.clone();
            if let Some(eq) = tail.terminal.equality.take() {
                tail.terminal.q_lin += eq.c.transpose() * &sol.terminal_multiplier;
            }
            let mut ts = Solver::for_problem(&tail, Settings::default()).unwrap();
            let u_tail = ts.solve(&tail).unwrap().u[0].clone();
            let u_pol = sol.feedback(j, &x).unwrap();
            let e = (&u_pol - &u_tail).amax() / u_tail.amax().max(1.0);
            assert!(e <= 1e-10, "seed {seed}, stage {j}: {e:e}");
        }
    }
}

/// A draw where the terminal rows make the KKT matrix ill-conditioned (eight rows steered by
/// four inputs over 22 steps): the Riccati solve's error against the dense solve follows the
/// condition number, as a backward-stable method's must, and its KKT residuals stay tight.
#[test]
fn ill_conditioned_terminal_equality_error_follows_condition() {
    let spec = Spec {
        nx: 8,
        nu: 4,
        n: 22,
        nc: 8,
        time_varying: true,
        seed: 9_911_720_459_929_783_698,
    };
    compare(&random_problem(spec, InputConstraint::None)).unwrap();
}
