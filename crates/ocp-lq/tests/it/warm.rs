//! Warm starts of the interior-point method: the same optimum as a cold solve, fewer
//! iterations from the solution of a nearby problem, and bad warm starts rejected.

use nalgebra::{DVector, Dyn};
use ocp_lq::{InputConstraint, LqError, Problem, Settings, Solver, Status, WarmStart};
use proptest::prelude::*;

use crate::common::{Spec, random_problem};
use crate::constrained::{constrained_problem, kkt};

/// The same problem with `x0` and every `c(k)` moved by 2 %: the next problem of a sequential
/// scheme, roughly.
fn nearby(p: &Problem<Dyn, Dyn>) -> Problem<Dyn, Dyn> {
    let mut q = p.clone();
    q.x0 *= 1.02;
    for st in &mut q.stages {
        st.c *= 1.02;
    }
    q
}

fn planner_sized(seed: u64, ball: bool) -> Problem<Dyn, Dyn> {
    constrained_problem(
        Spec {
            nx: 6,
            nu: 3,
            n: 100,
            nc: 3,
            time_varying: true,
            seed,
        },
        ball,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Warm-started from the solution of a nearby problem, the solve reaches the same optimum
    /// as a cold solve: cost within 1e-8 relative, inputs within 1e-5 (the tolerance of
    /// the interior point, 1e-10 on the scaled residuals, bounds both), KKT conditions to
    /// 1e-8 (scaled).
    #[test]
    fn warm_start_reaches_the_cold_optimum(seed in any::<u64>(), n in 1usize..=40, ball in any::<bool>(), with_eq in any::<bool>()) {
        let spec = Spec { nx: 4, nu: 2, n, nc: usize::from(with_eq && n >= 2) * 2, time_varying: true, seed };
        let p = constrained_problem(spec, ball);
        let q = nearby(&p);
        let mut solver = Solver::for_problem(&p, Settings::default()).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let first = solver.solve(&p).map_err(|e| TestCaseError::fail(e.to_string()))?.clone();
        prop_assume!(first.status == Status::Solved);
        let cold = solver.solve(&q).map_err(|e| TestCaseError::fail(e.to_string()))?.clone();
        prop_assume!(cold.status == Status::Solved);
        let warm = solver.solve_warm(&q, &WarmStart::from_solution(&first)).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(warm.status, Status::Solved, "residuals {:?}", warm.residuals);
        let rel = (warm.cost - cold.cost).abs() / cold.cost.abs().max(1.0);
        prop_assert!(rel <= 1e-8, "cost {} warm vs {} cold (rel {rel:e})", warm.cost, cold.cost);
        let du = crate::common::rel_err(&warm.u, &cold.u);
        prop_assert!(du <= 1e-5, "inputs differ by {du:e}");
        prop_assert!(warm.residuals.input_violation <= 1e-9);
        let scale = warm.x.iter().fold(1.0_f64, |m, v| m.max(v.amax()));
        let (stat, comp) = kkt(&q, warm);
        prop_assert!(stat <= 1e-8 * scale, "stationarity {stat:e}");
        prop_assert!(comp <= 1e-8 * scale, "complementarity {comp:e}");
        prop_assert!(warm.residuals.terminal <= 1e-9 * scale);
    }
}

/// On problems of the planner's size (6 states, 3 inputs, 100 stages, 3 terminal rows), a warm
/// start from the solution of the nearby problem takes fewer interior-point iterations than
/// the cold start, in total over 12 problems and for most of them.
#[test]
fn warm_start_from_a_nearby_solution_saves_iterations() {
    let problems: Vec<(u64, bool)> = (0..6)
        .flat_map(|seed| [(seed, false), (seed, true)])
        .collect();
    let (mut cold_total, mut warm_total, mut fewer) = (0, 0, 0);
    for &(seed, ball) in &problems {
        let p = planner_sized(seed, ball);
        let q = nearby(&p);
        let mut solver = Solver::for_problem(&p, Settings::default()).unwrap();
        let first = solver.solve(&p).unwrap().clone();
        assert_eq!(first.status, Status::Solved);
        let cold = solver.solve(&q).unwrap().iterations;
        let warm = solver
            .solve_warm(&q, &WarmStart::from_solution(&first))
            .unwrap();
        assert_eq!(warm.status, Status::Solved);
        cold_total += cold;
        warm_total += warm.iterations;
        fewer += usize::from(warm.iterations < cold);
    }
    assert!(
        warm_total * 10 <= cold_total * 7,
        "warm {warm_total} vs cold {cold_total} iterations"
    );
    // Most: at least three in four.
    assert!(
        fewer * 4 >= problems.len() * 3,
        "fewer iterations in only {fewer} of {}",
        problems.len()
    );
}

/// Guesses of absurd magnitude (finite, so valid) never change the reported outcome: the
/// warm start breaks down or stalls, is dropped, and the cold start decides, with the same
/// status and cost; the result is never a `Solved` with non-finite numbers.
#[test]
fn absurd_warm_starts_fall_back_to_the_cold_start() {
    for (ball, nc) in [(true, 3), (false, 3), (true, 6), (false, 0)] {
        let p = constrained_problem(
            Spec {
                nx: 6,
                nu: 3,
                n: 40,
                nc,
                time_varying: true,
                seed: 5,
            },
            ball,
        );
        let mut solver = Solver::for_problem(&p, Settings::default()).unwrap();
        let cold = solver.solve(&p).unwrap().clone();
        assert_eq!(cold.status, Status::Solved);
        let m = cold.input_multipliers.len();
        let nus = [vec![1e300; nc], vec![1e200; nc], vec![1e50; nc]];
        let zs = [vec![f64::MAX; m], vec![1e300; m], vec![1e20; m]];
        let mut cases: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
        for nu in &nus {
            cases.push((Vec::new(), nu.clone()));
        }
        for z in &zs {
            cases.push((z.clone(), Vec::new()));
        }
        for (z, nu) in &cases {
            let warm = WarmStart {
                u: &cold.u,
                input_multipliers: z,
                terminal_multiplier: if nc == 0 { &[] } else { nu },
            };
            let sol = solver.solve_warm(&p, &warm).unwrap();
            assert_eq!(sol.status, Status::Solved, "ball {ball}, nc {nc}");
            assert!(sol.cost.is_finite());
            let rel = (sol.cost - cold.cost).abs() / cold.cost.abs().max(1.0);
            assert!(
                rel <= 1e-8,
                "ball {ball}, nc {nc}: cost {} vs {}",
                sol.cost,
                cold.cost
            );
        }
    }
}

/// A warm start with every list empty is the cold start: the same solution, bit for bit.
#[test]
fn an_empty_warm_start_is_the_cold_start() {
    for ball in [false, true] {
        let p = planner_sized(3, ball);
        let mut solver = Solver::for_problem(&p, Settings::default()).unwrap();
        let cold = solver.solve(&p).unwrap().clone();
        let empty = WarmStart::<Dyn> {
            u: &[],
            input_multipliers: &[],
            terminal_multiplier: &[],
        };
        let warm = solver.solve_warm(&p, &empty).unwrap();
        assert_eq!(&cold, warm);
    }
}

/// Without an input constraint the warm start is checked and the solve is the exact one.
#[test]
fn without_an_input_constraint_the_solve_is_exact() {
    let spec = Spec {
        nx: 4,
        nu: 2,
        n: 30,
        nc: 2,
        time_varying: true,
        seed: 11,
    };
    let p = random_problem(spec, InputConstraint::None);
    let mut solver = Solver::for_problem(&p, Settings::default()).unwrap();
    let exact = solver.solve(&p).unwrap().clone();
    let guess = vec![DVector::from_element(2, 0.3); 30];
    let warm = WarmStart {
        u: &guess,
        input_multipliers: &[],
        terminal_multiplier: &[],
    };
    assert_eq!(&exact, solver.solve_warm(&p, &warm).unwrap());
}

/// Lists of the wrong length, rows of the wrong size and non-finite values are errors that
/// name the field.
#[test]
fn bad_warm_starts_are_errors() {
    let p = planner_sized(1, true);
    let mut solver = Solver::for_problem(&p, Settings::default()).unwrap();
    let sol = solver.solve(&p).unwrap().clone();
    let nu = sol.terminal_multiplier.as_slice().to_vec();
    let short = &sol.u[..99];
    let wrong_rows = vec![DVector::zeros(2); 100];
    let mut nan_u = sol.u.clone();
    nan_u[7][1] = f64::NAN;
    let mut inf_z = sol.input_multipliers.clone();
    inf_z[3] = f64::INFINITY;
    let cases: Vec<(WarmStart<'_, Dyn>, &str, &str)> = vec![
        (
            WarmStart {
                u: short,
                input_multipliers: &[],
                terminal_multiplier: &[],
            },
            "u",
            "has 99 entries; the problem needs 100 (or none)",
        ),
        (
            WarmStart {
                u: &wrong_rows,
                input_multipliers: &[],
                terminal_multiplier: &[],
            },
            "u",
            "entry 0 has 2 rows; nu = 3",
        ),
        (
            WarmStart {
                u: &nan_u,
                input_multipliers: &[],
                terminal_multiplier: &[],
            },
            "u",
            "entry 7 is not finite",
        ),
        (
            WarmStart {
                u: &[],
                input_multipliers: &sol.input_multipliers[..5],
                terminal_multiplier: &[],
            },
            "input_multipliers",
            "has 5 entries; the problem needs 100 (or none)",
        ),
        (
            WarmStart {
                u: &[],
                input_multipliers: &inf_z,
                terminal_multiplier: &[],
            },
            "input_multipliers",
            "entry 3 is not finite",
        ),
        (
            WarmStart {
                u: &[],
                input_multipliers: &[],
                terminal_multiplier: &nu[..2],
            },
            "terminal_multiplier",
            "has 2 entries; the problem needs 3 (or none)",
        ),
    ];
    for (warm, field, reason) in cases {
        match solver.solve_warm(&p, &warm) {
            Err(LqError::InvalidWarmStart {
                field: f,
                reason: r,
            }) => {
                assert_eq!((f, r.as_str()), (field, reason));
            }
            other => panic!("expected an InvalidWarmStart error for {field}, got {other:?}"),
        }
    }
    let err = LqError::InvalidWarmStart {
        field: "u",
        reason: "entry 7 is not finite".into(),
    };
    assert_eq!(err.to_string(), "warm start: u entry 7 is not finite");
}

/// `solve_warm_once` is `solve_warm` where the warm run converges (bit for bit), and where it
/// runs out of iterations it reports that run's own end: `MaxIterations` after exactly the
/// limit, at an iterate other than the cold start's, which `solve_warm` falls back on.
#[test]
fn a_warm_run_once_ends_where_it_ends() {
    for ball in [false, true] {
        let p = planner_sized(5, ball);
        let q = nearby(&p);
        let mut solver = Solver::for_problem(&p, Settings::default()).unwrap();
        let first = solver.solve(&p).unwrap().clone();
        assert_eq!(first.status, Status::Solved);
        let warm = WarmStart::from_solution(&first);
        let fallback = solver.solve_warm(&q, &warm).unwrap().clone();
        assert_eq!(fallback.status, Status::Solved, "ball {ball}");
        assert_eq!(&fallback, solver.solve_warm_once(&q, &warm).unwrap());

        // Two iterations are too few from either start.
        let limit = 2;
        let capped = Settings {
            max_iterations: limit,
            ..Settings::default()
        };
        solver.set_settings(capped).unwrap();
        let cold = solver.solve(&q).unwrap().clone();
        assert_eq!(cold.status, Status::MaxIterations, "ball {ball}");
        assert_eq!(&cold, solver.solve_warm(&q, &warm).unwrap(), "ball {ball}");
        let once = solver.solve_warm_once(&q, &warm).unwrap();
        assert_eq!(once.status, Status::MaxIterations, "ball {ball}");
        assert_eq!(once.iterations, limit);
        assert_ne!(once.u, cold.u, "ball {ball}: the warm run's iterate");
    }
}
