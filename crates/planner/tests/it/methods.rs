//! Both methods on scenes built in code: statuses, bounds, determinism, bad input.

use apf_field::{Field, FieldParams, Repulsion};
use nalgebra::Vector3;
use planner::receding::{self, Window};
use planner::{ControlBound, Horizon, PlanError, Settings, Status, improved, traditional};
use proptest::prelude::*;

use crate::common::{assert_threads_agree, ball_field, u_trap, v3};

const PAPER: FieldParams = FieldParams {
    attraction_gain: 1.0,
    damping: 0.2,
    mass: 1.0,
};

fn paper_repulsion() -> Repulsion {
    Repulsion::new(30.0, 0.1, 30.0).expect("valid repulsion")
}

#[test]
fn traditional_arrives_in_free_space_with_zero_control() {
    let field = ball_field(PAPER, v3(300.0, 100.0, 50.0), &[], paper_repulsion(), false);
    let plan = traditional::plan(&field, v3(0.0, 0.0, 50.0), &Settings::default()).expect("valid");
    assert_eq!(plan.status, Status::Arrived, "{}", plan.reason);
    assert!(plan.metrics.final_distance_m <= 1.0);
    assert!(plan.samples.iter().all(|s| s.u == Vector3::zeros()));
    // Cruise speed k_a/mu = 5 m/s is approached from below and never exceeded by much.
    assert!(
        plan.metrics.max_speed_mps < 5.0 * 1.05,
        "{}",
        plan.metrics.max_speed_mps
    );
}

#[test]
fn traditional_is_stuck_in_a_u_trap_and_improved_leaves_it() {
    // The trap 380 m ahead: a heading within asin(0.1) of the target bearing reaches about
    // 0.1 (700 - 380) ln(700/320) = 25 m sideways there, more than the trap's half-width 20 m.
    let field = Field::new(PAPER, v3(700.0, 0.0, 0.0), vec![u_trap(400.0)], None).expect("valid");
    let settings = Settings::default();
    let start = v3(0.0, 0.0, 0.0);
    let trad = traditional::plan(&field, start, &settings).expect("valid");
    assert_eq!(trad.status, Status::Stuck, "{}", trad.reason);
    assert!(trad.metrics.final_distance_m > 200.0);
    let imp = improved::plan(&field, start, &settings).expect("valid");
    assert_eq!(imp.status, Status::Arrived, "{}", imp.reason);
    assert!(imp.metrics.final_distance_m <= settings.arrive_tolerance);
    assert!(imp.metrics.min_clearance_m > 0.0);
    assert!(imp.metrics.max_control_mps2 <= settings.u_max + 1e-12);
}

#[test]
fn a_trap_too_close_for_the_bound_is_reported_not_escaped() {
    // 130 m ahead the same bound reaches only 0.1 (400 - 130) ln(400/270) = 11 m sideways.
    let field = Field::new(PAPER, v3(400.0, 0.0, 0.0), vec![u_trap(150.0)], None).expect("valid");
    let imp = improved::plan(&field, v3(0.0, 0.0, 0.0), &Settings::default()).expect("valid");
    assert_eq!(imp.status, Status::Stuck, "{}", imp.reason);
    assert!(imp.reason.contains("5.7 deg"), "{}", imp.reason);
    assert!(imp.metrics.max_control_mps2 <= 0.1 + 1e-12);
}

#[test]
fn a_fast_start_into_a_ball_collides() {
    let params = FieldParams {
        damping: 0.0,
        ..PAPER
    };
    let field = ball_field(
        params,
        v3(300.0, 0.0, 0.0),
        &[(v3(60.0, 0.0, 0.0), 10.0)],
        paper_repulsion(),
        false,
    );
    let settings = Settings {
        start_velocity: v3(200.0, 0.0, 0.0),
        ..Settings::default()
    };
    let plan = traditional::plan(&field, v3(0.0, 0.0, 0.0), &settings).expect("valid");
    assert_eq!(plan.status, Status::Collided, "{}", plan.reason);
    assert!(plan.reason.contains("obstacle 0"), "{}", plan.reason);
}

#[test]
fn the_step_budget_ends_a_long_flight() {
    let field = ball_field(PAPER, v3(3000.0, 0.0, 0.0), &[], paper_repulsion(), false);
    let settings = Settings {
        max_steps: 10,
        ..Settings::default()
    };
    let plan = traditional::plan(&field, v3(0.0, 0.0, 0.0), &settings).expect("valid");
    assert_eq!(plan.status, Status::MaxSteps);
    assert_eq!(plan.metrics.steps, 10);
}

#[test]
fn bad_input_is_an_error() {
    let field = ball_field(
        PAPER,
        v3(300.0, 0.0, 0.0),
        &[(v3(50.0, 0.0, 0.0), 10.0)],
        paper_repulsion(),
        false,
    );
    let inside = traditional::plan(&field, v3(50.0, 0.0, 0.0), &Settings::default());
    assert!(
        matches!(inside, Err(PlanError::InvalidStart(_))),
        "{inside:?}"
    );
    let nan = improved::plan(&field, v3(f64::NAN, 0.0, 0.0), &Settings::default());
    assert!(matches!(nan, Err(PlanError::InvalidStart(_))), "{nan:?}");
    let zero_dt = Settings {
        dt: 0.0,
        ..Settings::default()
    };
    let e = traditional::plan(&field, v3(0.0, 0.0, 0.0), &zero_dt);
    assert!(
        matches!(e, Err(PlanError::InvalidSetting { name: "dt", .. })),
        "{e:?}"
    );
    let long = Settings {
        horizon: Horizon::Fixed(10_000),
        max_steps: 100,
        ..Settings::default()
    };
    let e = improved::plan(&field, v3(0.0, 0.0, 0.0), &long);
    assert!(
        matches!(
            e,
            Err(PlanError::InvalidSetting {
                name: "horizon",
                ..
            })
        ),
        "{e:?}"
    );
}

#[test]
fn identical_input_gives_bit_identical_plans() {
    let field = Field::new(PAPER, v3(400.0, 0.0, 0.0), vec![u_trap(150.0)], None).expect("valid");
    let settings = Settings::default();
    let a = improved::plan(&field, v3(0.0, 0.0, 0.0), &settings).expect("valid");
    let b = improved::plan(&field, v3(0.0, 0.0, 0.0), &settings).expect("valid");
    assert_eq!(a.samples, b.samples);
    assert_eq!(a.metrics, b.metrics);
    assert_eq!(a.status, b.status);
}

/// The improved method's two threads change nothing: on a U-trap the improved method leaves
/// (a plan from one steering rollout, horizons searched in pairs) and on a U-trap whose initial
/// trajectories do not arrive by themselves (every one iterated, in pairs), the plan on one
/// thread equals the plan on two, bit for bit. (Paper example 1 from start B, loaded from its
/// file, is checked likewise in the workspace `tests` crate.)
#[test]
fn one_thread_and_two_give_bit_identical_plans() {
    let leaves = Field::new(PAPER, v3(700.0, 0.0, 0.0), vec![u_trap(400.0)], None).expect("valid");
    let trap = Field::new(PAPER, v3(400.0, 0.0, 0.0), vec![u_trap(150.0)], None).expect("valid");
    for field in [&leaves, &trap] {
        assert_threads_agree(field, v3(0.0, 0.0, 0.0));
    }
}

#[test]
fn receding_horizon_keeps_the_bound_and_arrives_in_free_space() {
    let field = ball_field(
        PAPER,
        v3(200.0, 80.0, 40.0),
        &[(v3(100.0, 60.0, 40.0), 8.0)],
        paper_repulsion(),
        false,
    );
    for window in [Window::Shrinking, Window::Fixed(60)] {
        let plan = receding::plan(&field, v3(0.0, 0.0, 40.0), &Settings::default(), window)
            .expect("valid");
        assert_eq!(plan.status, Status::Arrived, "{window:?}: {}", plan.reason);
        assert!(plan.metrics.final_distance_m <= 1.0);
        assert!(plan.samples.iter().all(|s| s.u.norm() <= 0.1 + 1e-12));
    }
}

/// A random scene: 1-3 balls (radius 4-12 m) near the line from the origin to a target
/// 120-220 m away, centred 25-75 % of the way along it: 30 m or more from the start and the
/// target horizontally, so both lie 12 m or more outside every ball by construction (no scene
/// is rejected).
fn scene() -> impl Strategy<Value = (Field, Vector3<f64>)> {
    (
        120.0..220.0f64,
        -0.6..0.6f64,
        prop::collection::vec(
            (0.25..0.75f64, -20.0..20.0f64, -10.0..10.0f64, 4.0..12.0f64),
            1..4,
        ),
    )
        .prop_map(|(dist, heading, balls)| {
            let target = v3(dist * heading.cos(), dist * heading.sin(), 30.0);
            let balls: Vec<_> = balls
                .into_iter()
                .map(|(s, lat, up, r)| {
                    (
                        target * s + v3(-heading.sin() * lat, heading.cos() * lat, up),
                        r,
                    )
                })
                .collect();
            let start = v3(0.0, 0.0, 30.0);
            for (c, r) in &balls {
                for p in [start, target] {
                    assert!(
                        (p - c).norm() > r + 12.0,
                        "the construction keeps {p} clear"
                    );
                }
            }
            (
                ball_field(PAPER, target, &balls, paper_repulsion(), false),
                start,
            )
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// Arrival means the plan ends within the tolerance; every applied control keeps its bound;
    /// the improved plan's J is never above a traditional plan that arrives.
    #[test]
    fn arrival_bounds_and_no_regression((field, start) in scene(), bound in prop_oneof![
        Just(ControlBound::Ball), Just(ControlBound::Box), Just(ControlBound::PaperClip)]) {
        let settings = Settings { control_bound: bound, max_iterations: 8, ..Settings::default() };
        let trad = traditional::plan(&field, start, &settings).expect("valid");
        let imp = improved::plan(&field, start, &settings).expect("valid");
        for plan in [&trad, &imp] {
            if plan.status == Status::Arrived {
                prop_assert!(plan.metrics.final_distance_m <= settings.arrive_tolerance + 1e-9,
                    "{}: {}", plan.method, plan.metrics.final_distance_m);
                prop_assert!(plan.metrics.min_clearance_m > 0.0);
            }
        }
        for s in &imp.samples {
            match bound {
                ControlBound::Ball => prop_assert!(s.u.norm() <= settings.u_max + 1e-12),
                _ => prop_assert!(s.u.amax() <= settings.u_max + 1e-12),
            }
        }
        if trad.status == Status::Arrived {
            prop_assert_eq!(imp.status, Status::Arrived, "{}", imp.reason);
            prop_assert!(imp.metrics.cost.total() <= trad.metrics.cost.total() + 1e-9);
        }
    }
}
