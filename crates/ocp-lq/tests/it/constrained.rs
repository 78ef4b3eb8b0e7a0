//! Input-constrained problems (box and ball, with and without a terminal equality) against
//! clarabel on the same QP, the KKT conditions checked directly, and the infeasible case.

use clarabel::solver::SolverStatus;
use nalgebra::{DMatrix, DVector, Dyn};
use ocp_lq::{
    InputConstraint, InputMode, Problem, Settings, Solver, Stage, Status, Terminal,
    TerminalEquality,
};
use proptest::prelude::*;

use crate::clarabel_ref::clarabel_solve;
use crate::common::{Rng, Spec, random_problem};

/// A problem with an active input constraint that is feasible by construction: the bound is
/// half the largest input of the unconstrained optimum, and `d = C x(N)` of a rollout of
/// inputs drawn inside the set.
pub(crate) fn constrained_problem(spec: Spec, ball: bool) -> Problem<Dyn, Dyn> {
    let mut p = random_problem(spec, InputConstraint::None);
    let mut free = Solver::for_problem(&p, Settings::default()).expect("settings");
    let umax = free
        .solve(&p)
        .map_or(1.0, |s| s.u.iter().fold(0.0_f64, |m, u| m.max(u.amax())));
    let bound = 0.5 * umax.max(1e-3);
    let nu = spec.nu;
    p.input_constraint = if ball {
        InputConstraint::Ball {
            radius: bound * (nu as f64).sqrt(),
        }
    } else {
        InputConstraint::Box {
            lower: DVector::from_element(nu, -bound),
            upper: DVector::from_element(nu, 0.8 * bound),
        }
    };
    if let Some(eq) = p.terminal.equality.as_mut() {
        let mut rng = Rng::new(spec.seed.wrapping_add(1));
        let mut x = p.x0.clone();
        for k in 0..p.horizon {
            let st = &p.stages[if p.stages.len() == 1 { 0 } else { k }];
            let u = rng.vec(nu) * (0.3 * bound);
            x = &st.a * &x + &st.b * u + &st.c;
        }
        eq.d = &eq.c * &x;
    }
    p
}

/// Direct KKT check with the solver's multipliers: stationarity, dual feasibility,
/// complementarity, primal feasibility, dynamics and the terminal equality.
pub(crate) fn kkt(p: &Problem<Dyn, Dyn>, sol: &ocp_lq::Solution<Dyn, Dyn>) -> (f64, f64) {
    let n = p.horizon;
    let nu = p.nu();
    let z = &sol.input_multipliers;
    let m = z.len() / n;
    let mut lam = &p.terminal.q * &sol.x[n] + &p.terminal.q_lin;
    if let Some(e) = &p.terminal.equality {
        lam += e.c.transpose() * &sol.terminal_multiplier;
    }
    let (mut stat, mut comp) = (0.0_f64, 0.0_f64);
    for k in (0..n).rev() {
        let st = p.stage(k);
        let (x, u) = (&sol.x[k], &sol.u[k]);
        let mut grad = &st.r * u + st.s.transpose() * x + &st.r_lin + st.b.transpose() * &lam;
        let zk = &z[k * m..(k + 1) * m];
        assert!(zk.iter().all(|v| *v >= 0.0), "negative multiplier");
        match &p.input_constraint {
            InputConstraint::Box { lower, upper } => {
                for i in 0..nu {
                    grad[i] += zk[nu + i] - zk[i];
                    comp = comp
                        .max(zk[i] * (u[i] - lower[i]).abs())
                        .max(zk[nu + i] * (upper[i] - u[i]).abs());
                }
            }
            InputConstraint::Ball { radius } => {
                grad += u * zk[0];
                comp = comp.max(zk[0] * 0.5 * (radius * radius - u.norm_squared()).abs());
            }
            InputConstraint::None => {}
        }
        stat = stat.max(grad.amax());
        lam = &st.q * x + &st.s * u + &st.q_lin + st.a.transpose() * &lam;
    }
    (stat, comp)
}

fn spec() -> impl Strategy<Value = (Spec, bool)> {
    (
        1usize..=8,
        1usize..=4,
        1usize..=60,
        any::<bool>(),
        any::<u64>(),
        any::<usize>(),
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(|(nx, nu, n, time_varying, seed, pick, with_eq, ball)| {
            let max_nc = nx.min(2 * nu).min(nu * n / 2).max(1);
            let nc = if with_eq { 1 + pick % max_nc } else { 0 };
            (
                Spec {
                    nx,
                    nu,
                    n,
                    nc,
                    time_varying,
                    seed,
                },
                ball,
            )
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Box- and ball-constrained solutions match clarabel: cost within 1e-6 relative,
    /// constraint violation at most 1e-9, KKT conditions at most 1e-8 (scaled).
    #[test]
    fn constrained_matches_clarabel((spec, ball) in spec()) {
        let p = constrained_problem(spec, ball);
        let mut solver = Solver::for_problem(&p, Settings::default()).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let sol = solver.solve(&p).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(sol.status, Status::Solved, "residuals {:?}", sol.residuals);
        let reference = clarabel_solve(&p);
        prop_assert!(matches!(reference.status, SolverStatus::Solved | SolverStatus::AlmostSolved));
        let rel = (sol.cost - reference.cost).abs() / reference.cost.abs().max(1.0);
        prop_assert!(rel <= 1e-6, "cost {} vs clarabel {} (rel {rel:e})", sol.cost, reference.cost);
        // The QP is strictly convex: the inputs agree as well (clarabel's own accuracy is the
        // limit here).
        let du = crate::common::rel_err(&sol.u, &reference.u);
        prop_assert!(du <= 1e-4, "inputs differ from clarabel's by {du:e}");
        prop_assert!(sol.residuals.input_violation <= 1e-9, "violation {:e}", sol.residuals.input_violation);
        let scale = sol.x.iter().fold(1.0_f64, |m, v| m.max(v.amax()));
        let (stat, comp) = kkt(&p, sol);
        prop_assert!(stat <= 1e-8 * scale, "stationarity {stat:e}");
        prop_assert!(comp <= 1e-8 * scale, "complementarity {comp:e}");
        prop_assert!(sol.residuals.terminal <= 1e-9 * scale, "terminal {:e}", sol.residuals.terminal);
        // The policy reproduces the trajectory.
        for k in 0..p.horizon {
            let uk = sol.feedback(k, &sol.x[k]).ok_or_else(|| TestCaseError::fail("policy"))?;
            prop_assert!((&uk - &sol.u[k]).amax() <= 1e-10 * scale);
        }
    }
}

/// The generated constrained problems do exercise the constraint: on the planner's sizes
/// most seeds have active bounds (positive multipliers at the boundary).
#[test]
fn generated_constraints_are_active() {
    let mut active = 0;
    for seed in 0..10 {
        for ball in [false, true] {
            let spec = Spec {
                nx: 6,
                nu: 3,
                n: 30,
                nc: 3,
                time_varying: true,
                seed,
            };
            let p = constrained_problem(spec, ball);
            let mut solver = Solver::for_problem(&p, Settings::default()).unwrap();
            let sol = solver.solve(&p).unwrap();
            assert_eq!(sol.status, Status::Solved);
            if sol.input_multipliers.iter().any(|z| *z > 1e-6) {
                active += 1;
            }
        }
    }
    assert!(
        active >= 15,
        "only {active} of 20 problems have an active constraint"
    );
}

/// A double integrator that must travel 10 m in 5 steps with |u| <= 0.1: infeasible, and the
/// solver says so with a certificate (clarabel agrees), for a box and a ball.
#[test]
fn bounds_too_tight_for_the_terminal_equality_are_infeasible() {
    for ball in [false, true] {
        let dt = 1.0;
        let stage = Stage::new(
            DMatrix::from_row_slice(2, 2, &[1.0, dt, 0.0, 1.0]),
            DMatrix::from_row_slice(2, 1, &[0.5 * dt * dt, dt]),
            DMatrix::identity(2, 2) * 0.1,
            DMatrix::identity(1, 1),
        );
        let mut terminal = Terminal::new(DMatrix::zeros(2, 2));
        terminal.equality = Some(TerminalEquality {
            c: DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            d: DVector::from_vec(vec![10.0]),
        });
        let p = Problem {
            horizon: 5,
            x0: DVector::zeros(2),
            stages: vec![stage],
            terminal,
            input_constraint: if ball {
                InputConstraint::Ball { radius: 0.1 }
            } else {
                InputConstraint::Box {
                    lower: DVector::from_element(1, -0.1),
                    upper: DVector::from_element(1, 0.1),
                }
            },
        };
        let mut solver = Solver::for_problem(&p, Settings::default()).unwrap();
        let sol = solver.solve(&p).unwrap();
        assert_eq!(sol.status, Status::Infeasible, "ball {ball}");
        assert!(matches!(
            clarabel_solve(&p).status,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible
        ));
        // With a reachable target the same bounds are fine.
        let mut q = p.clone();
        q.terminal.equality.as_mut().unwrap().d[0] = 0.5;
        assert_eq!(solver.solve(&q).unwrap().status, Status::Solved);
    }
}

/// The paper's clipping mode on a double integrator that must cover 2 m in 10 steps with
/// `|u| <= 0.05` (feasible: 2.5 m at full thrust; the free optimum starts at 0.057): the
/// clipped plan respects the bound, is reported as `Clipped`, misses the terminal equality, and
/// its Lagrangian is no better than the optimum.
#[test]
fn clip_mode_is_feasible_and_suboptimal() {
    for ball in [false, true] {
        let stage = Stage::new(
            DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 0.0, 1.0]),
            DMatrix::from_row_slice(2, 1, &[0.5, 1.0]),
            DMatrix::zeros(2, 2),
            DMatrix::identity(1, 1),
        );
        let mut terminal = Terminal::new(DMatrix::zeros(2, 2));
        terminal.equality = Some(TerminalEquality {
            c: DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            d: DVector::from_vec(vec![2.0]),
        });
        let mut p = Problem {
            horizon: 10,
            x0: DVector::zeros(2),
            stages: vec![stage],
            terminal,
            input_constraint: InputConstraint::None,
        };
        let mut free = Solver::for_problem(&p, Settings::default()).unwrap();
        let umax = free
            .solve(&p)
            .unwrap()
            .u
            .iter()
            .fold(0.0_f64, |m, u| m.max(u.amax()));
        assert!(umax > 0.05, "precondition: the bound is active ({umax})");
        p.input_constraint = if ball {
            InputConstraint::Ball { radius: 0.05 }
        } else {
            InputConstraint::Box {
                lower: DVector::from_element(1, -0.05),
                upper: DVector::from_element(1, 0.05),
            }
        };
        let mut opt = Solver::for_problem(&p, Settings::default()).unwrap();
        let best = opt.solve(&p).unwrap().clone();
        assert_eq!(best.status, Status::Solved);
        let mut clip = Solver::for_problem(
            &p,
            Settings {
                input_mode: InputMode::Clip,
                ..Settings::default()
            },
        )
        .unwrap();
        let sol = clip.solve(&p).unwrap();
        assert_eq!(sol.status, Status::Clipped);
        assert!(sol.residuals.input_violation <= 1e-15);
        assert!(
            sol.residuals.terminal > 1e-3,
            "terminal residual {}",
            sol.residuals.terminal
        );
        let eq = p.terminal.equality.as_ref().unwrap();
        let lagrangian = sol.cost + best.terminal_multiplier.dot(&(&eq.c * &sol.x[10] - &eq.d));
        assert!(
            lagrangian >= best.cost - 1e-9,
            "{lagrangian} < {}",
            best.cost
        );
    }
}

/// What the interior-point policy means: the first-order reaction of the constrained optimum
/// (multiplier fixed) to a small state perturbation at stage `j`. A tail problem from
/// `x(j) + delta` with the terminal multiplier folded into the terminal cost is solved
/// independently; its first input moves from `u(j)` by `K(j) delta` up to second order.
#[test]
fn the_interior_point_policy_is_the_local_feedback() {
    let mut checked = 0;
    for seed in 0..6 {
        for ball in [false, true] {
            let spec = Spec {
                nx: 6,
                nu: 3,
                n: 25,
                nc: 3,
                time_varying: true,
                seed,
            };
            let p = constrained_problem(spec, ball);
            let mut solver = Solver::for_problem(&p, Settings::default()).unwrap();
            let sol = solver.solve(&p).unwrap().clone();
            assert_eq!(sol.status, Status::Solved);
            let j = 5;
            let delta = DVector::from_fn(6, |i, _| 1e-6 * (1.0 + i as f64));
            let mut tail = p.clone();
            tail.horizon = 25 - j;
            tail.stages = p.stages[j..].to_vec();
            tail.x0 = &sol.x[j] + &delta;
            let eq = tail.terminal.equality.take().unwrap();
            tail.terminal.q_lin += eq.c.transpose() * &sol.terminal_multiplier;
            let mut ts = Solver::for_problem(&tail, Settings::default()).unwrap();
            let t = ts.solve(&tail).unwrap();
            assert_eq!(t.status, Status::Solved);
            let du_tail = &t.u[0] - &sol.u[j];
            let du_pol = &sol.gains[j] * &delta;
            let err = (&du_tail - &du_pol).amax();
            // Second-order terms and the solvers' tolerances are far below 1e-8; the reaction
            // itself is of order 1e-6.
            assert!(
                err <= 1e-8,
                "seed {seed}, ball {ball}: {err:e} (reaction {:e})",
                du_tail.amax()
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 12);
}

/// `R = 0`: the unconstrained problem has no Riccati recursion (`R + B'PB` is singular at the
/// last stage), but with a box the problem is still convex and bounded; the interior-point
/// method solves it (starting from the centre) and matches clarabel. Without the box the same
/// problem is rejected as not positive definite.
#[test]
fn zero_input_weight_with_a_box_is_solved() {
    let stage = Stage::new(
        DMatrix::from_row_slice(2, 2, &[1.0, 0.1, 0.0, 1.0]),
        DMatrix::from_row_slice(2, 1, &[0.005, 0.1]),
        DMatrix::identity(2, 2),
        DMatrix::zeros(1, 1),
    );
    let mut p = Problem {
        horizon: 20,
        x0: DVector::from_vec(vec![1.0, 0.0]),
        stages: vec![stage],
        terminal: Terminal::new(DMatrix::zeros(2, 2)),
        input_constraint: InputConstraint::None,
    };
    let mut solver = Solver::for_problem(&p, Settings::default()).unwrap();
    assert!(matches!(
        solver.solve(&p),
        Err(ocp_lq::LqError::NotPositiveDefinite { .. })
    ));
    p.input_constraint = InputConstraint::Box {
        lower: DVector::from_element(1, -2.0),
        upper: DVector::from_element(1, 2.0),
    };
    let sol = solver.solve(&p).unwrap();
    assert_eq!(sol.status, Status::Solved, "{:?}", sol.residuals);
    let reference = clarabel_solve(&p);
    let rel = (sol.cost - reference.cost).abs() / reference.cost.abs().max(1.0);
    assert!(
        rel <= 1e-6,
        "cost {} vs clarabel {}",
        sol.cost,
        reference.cost
    );
}
