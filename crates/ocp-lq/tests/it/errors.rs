//! Every class of bad input gets its specific error, and no input panics.

use nalgebra::{DMatrix, DVector, Dyn, U1, U2};
use ocp_lq::{
    InputConstraint, Location, LqError, Problem, Settings, Solver, Stage, Terminal,
    TerminalEquality,
};

/// A valid 2-state, 1-input double integrator over 10 steps, position to 1, velocity to 0.
fn base() -> Problem<Dyn, Dyn> {
    let stage = Stage::new(
        DMatrix::from_row_slice(2, 2, &[1.0, 0.1, 0.0, 1.0]),
        DMatrix::from_row_slice(2, 1, &[0.005, 0.1]),
        DMatrix::identity(2, 2),
        DMatrix::identity(1, 1) * 0.1,
    );
    let mut terminal = Terminal::new(DMatrix::identity(2, 2));
    terminal.equality = Some(TerminalEquality {
        c: DMatrix::identity(2, 2),
        d: DVector::from_vec(vec![1.0, 0.0]),
    });
    Problem {
        horizon: 10,
        x0: DVector::zeros(2),
        stages: vec![stage],
        terminal,
        input_constraint: InputConstraint::None,
    }
}

fn solve(p: &Problem<Dyn, Dyn>) -> Result<ocp_lq::Status, LqError> {
    let mut s = Solver::new(Dyn(2), Dyn(1), 10, Settings::default())?;
    s.solve(p).map(|sol| sol.status)
}

#[test]
fn the_base_problem_is_valid() {
    assert_eq!(solve(&base()), Ok(ocp_lq::Status::Solved));
}

#[test]
fn zero_horizon() {
    let mut p = base();
    p.horizon = 0;
    assert_eq!(solve(&p), Err(LqError::ZeroHorizon));
}

#[test]
fn a_horizon_beyond_the_limit_is_an_error_not_an_abort() {
    let mut p = base();
    p.horizon = usize::MAX;
    let limit = LqError::HorizonTooLong {
        horizon: usize::MAX,
        max: ocp_lq::MAX_HORIZON,
    };
    assert_eq!(solve(&p), Err(limit.clone()));
    assert_eq!(p.validate(), Err(limit.clone()));
    assert_eq!(
        Solver::new(Dyn(2), Dyn(1), usize::MAX, Settings::default()).err(),
        Some(limit)
    );
}

#[test]
fn wrong_stage_count() {
    let mut p = base();
    p.stages.push(p.stages[0].clone());
    assert_eq!(
        solve(&p),
        Err(LqError::StageCount {
            horizon: 10,
            found: 2
        })
    );
}

#[test]
fn mismatched_dimensions_name_the_stage_and_the_matrix() {
    let mut p = base();
    p.stages = vec![p.stages[0].clone(); 10];
    p.stages[4].a = DMatrix::identity(3, 3);
    assert_eq!(
        solve(&p),
        Err(LqError::Dimension {
            location: Location::Stage(4),
            matrix: "A",
            expected: (2, 2),
            found: (3, 3)
        })
    );
    let mut p = base();
    p.stages[0].s = DMatrix::zeros(2, 2);
    assert!(matches!(
        solve(&p),
        Err(LqError::Dimension {
            location: Location::Stage(0),
            matrix: "S",
            ..
        })
    ));
    let mut p = base();
    p.stages[0].r_lin = DVector::zeros(3);
    assert!(matches!(
        solve(&p),
        Err(LqError::Dimension { matrix: "r", .. })
    ));
    let mut p = base();
    p.x0 = DVector::zeros(3);
    assert!(matches!(
        solve(&p),
        Err(LqError::Dimension {
            location: Location::InitialState,
            ..
        })
    ));
    let mut p = base();
    p.terminal.q = DMatrix::identity(3, 3);
    assert!(matches!(
        solve(&p),
        Err(LqError::Dimension {
            location: Location::Terminal,
            matrix: "Q_N",
            ..
        })
    ));
    let mut p = base();
    p.terminal.equality.as_mut().unwrap().d = DVector::zeros(1);
    assert!(matches!(
        solve(&p),
        Err(LqError::Dimension {
            location: Location::TerminalEquality,
            matrix: "d",
            ..
        })
    ));
    let mut p = base();
    p.input_constraint = InputConstraint::Box {
        lower: DVector::zeros(2),
        upper: DVector::zeros(2),
    };
    assert!(matches!(
        solve(&p),
        Err(LqError::Dimension {
            location: Location::InputConstraint,
            ..
        })
    ));
}

#[test]
fn solver_size_mismatch() {
    let p = base();
    let mut s = Solver::new(Dyn(3), Dyn(1), 10, Settings::default()).unwrap();
    assert!(matches!(
        s.solve(&p),
        Err(LqError::SolverSize {
            solver_nx: 3,
            nx: 2,
            ..
        })
    ));
}

#[test]
fn non_finite_data_is_an_error() {
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut p = base();
        p.stages[0].b[(1, 0)] = v;
        assert_eq!(
            solve(&p),
            Err(LqError::NonFinite {
                location: Location::Stage(0),
                matrix: "B",
                row: 1,
                col: 0
            })
        );
        let mut p = base();
        p.x0[1] = v;
        assert!(matches!(
            solve(&p),
            Err(LqError::NonFinite {
                location: Location::InitialState,
                ..
            })
        ));
        let mut p = base();
        p.terminal.equality.as_mut().unwrap().d[0] = v;
        assert!(matches!(
            solve(&p),
            Err(LqError::NonFinite {
                location: Location::TerminalEquality,
                ..
            })
        ));
        let mut p = base();
        p.input_constraint = InputConstraint::Ball { radius: v };
        assert!(matches!(
            solve(&p),
            Err(LqError::NonFinite {
                location: Location::InputConstraint,
                ..
            })
        ));
    }
}

#[test]
fn non_symmetric_cost() {
    let mut p = base();
    p.stages[0].q[(0, 1)] = 0.5;
    assert_eq!(
        solve(&p),
        Err(LqError::NotSymmetric {
            location: Location::Stage(0),
            matrix: "Q"
        })
    );
}

#[test]
fn r_plus_bpb_not_positive_definite() {
    // R = -1 and no terminal weight on the last stage: H_uu(N-1) = R + B'Q_N B < 0.
    let mut p = base();
    p.terminal.equality = None;
    p.terminal.q = DMatrix::zeros(2, 2);
    p.stages[0].r = DMatrix::from_element(1, 1, -1.0);
    assert_eq!(solve(&p), Err(LqError::NotPositiveDefinite { stage: 9 }));
    // R = 0 with P = 0: singular, also rejected.
    p.stages[0].r = DMatrix::zeros(1, 1);
    p.stages[0].q = DMatrix::zeros(2, 2);
    assert_eq!(solve(&p), Err(LqError::NotPositiveDefinite { stage: 9 }));
}

#[test]
fn rank_deficient_terminal_constraint() {
    let mut p = base();
    p.terminal.equality.as_mut().unwrap().c = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
    assert_eq!(solve(&p), Err(LqError::RankDeficientConstraint));
}

#[test]
fn unreachable_terminal_constraint() {
    // One step cannot set both position and velocity with one input.
    let mut p = base();
    p.horizon = 1;
    let mut s = Solver::new(Dyn(2), Dyn(1), 1, Settings::default()).unwrap();
    assert_eq!(s.solve(&p).map(|_| ()), Err(LqError::UnreachableConstraint));
    // No input acts on the state at all.
    let mut p = base();
    p.stages[0].b = DMatrix::zeros(2, 1);
    p.terminal.equality.as_mut().unwrap().c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
    p.terminal.equality.as_mut().unwrap().d = DVector::from_vec(vec![1.0]);
    assert_eq!(solve(&p), Err(LqError::UnreachableConstraint));
}

#[test]
fn too_many_or_no_constraint_rows() {
    let mut p = base();
    p.terminal.equality = Some(TerminalEquality {
        c: DMatrix::identity(3, 2),
        d: DVector::zeros(3),
    });
    assert_eq!(solve(&p), Err(LqError::ConstraintRows { rows: 3, nx: 2 }));
    p.terminal.equality = Some(TerminalEquality {
        c: DMatrix::zeros(0, 2),
        d: DVector::zeros(0),
    });
    assert_eq!(solve(&p), Err(LqError::ConstraintRows { rows: 0, nx: 2 }));
}

#[test]
fn invalid_input_constraints() {
    let mut p = base();
    p.input_constraint = InputConstraint::Box {
        lower: DVector::from_element(1, 1.0),
        upper: DVector::from_element(1, 1.0),
    };
    assert!(matches!(
        solve(&p),
        Err(LqError::InvalidInputConstraint { .. })
    ));
    p.input_constraint = InputConstraint::Ball { radius: 0.0 };
    assert!(matches!(
        solve(&p),
        Err(LqError::InvalidInputConstraint { .. })
    ));
    p.input_constraint = InputConstraint::Ball { radius: -1.0 };
    assert!(matches!(
        solve(&p),
        Err(LqError::InvalidInputConstraint { .. })
    ));
}

#[test]
fn invalid_settings() {
    let bad = [
        Settings {
            max_iterations: 0,
            ..Settings::default()
        },
        Settings {
            tolerance: 0.0,
            ..Settings::default()
        },
        Settings {
            tolerance: f64::NAN,
            ..Settings::default()
        },
        Settings {
            step_fraction: 1.0,
            ..Settings::default()
        },
        Settings {
            pivot_tolerance: -1.0,
            ..Settings::default()
        },
    ];
    for s in bad {
        assert!(matches!(s.validate(), Err(LqError::InvalidSettings { .. })));
        assert!(matches!(
            Solver::new(U2, U1, 5, s),
            Err(LqError::InvalidSettings { .. })
        ));
    }
    assert_eq!(Settings::default().validate(), Ok(()));
}

#[test]
fn resolve_needs_a_factorisation() {
    let p = base();
    let mut s = Solver::new(Dyn(2), Dyn(1), 10, Settings::default()).unwrap();
    assert_eq!(s.resolve(&p).map(|_| ()), Err(LqError::NoFactorisation));
    s.solve(&p).unwrap();
    let mut q = p.clone();
    q.horizon = 5;
    assert_eq!(s.resolve(&q).map(|_| ()), Err(LqError::NoFactorisation));
}

#[test]
fn errors_display_the_location() {
    let e = LqError::Dimension {
        location: Location::Stage(4),
        matrix: "A",
        expected: (2, 2),
        found: (3, 3),
    };
    assert_eq!(e.to_string(), "stage 4: A is 3x3, expected 2x2");
}
