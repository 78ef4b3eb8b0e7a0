//! The paper's scenarios, shipped in `scenarios/`, planned through the loader: what the paper
//! reports, what this project finds where the paper's claim does not hold, and the flight of
//! the improved plans by the 6-DOF quadrotor.

use apfplan::scenario::Scenario;
use approx::assert_abs_diff_eq;
use planner::{Plan, Status, improved, traditional};

use crate::scenes::load;

fn both(sc: &Scenario) -> (Plan, Plan) {
    let settings = sc.settings();
    let t = traditional::plan(sc.field(), sc.mission.start, &settings).expect("valid");
    let i = improved::plan(sc.field(), sc.mission.start, &settings).expect("valid");
    (t, i)
}

/// Every plan that arrives ends within the tolerance, keeps a positive clearance and its
/// bound on `|u|`.
fn check_arrived(sc: &Scenario, plan: &Plan) {
    assert_eq!(
        plan.status,
        Status::Arrived,
        "{} {}: {}",
        sc.name,
        plan.method,
        plan.reason
    );
    check_reached(sc, plan);
}

/// A plan that reached the target (arrived, or left the space on its way) ends within the
/// tolerance, keeps a positive clearance and its bound on `|u|`.
fn check_reached(sc: &Scenario, plan: &Plan) {
    let tol = sc.settings().arrive_tolerance;
    assert!(
        plan.metrics.final_distance_m <= tol,
        "{}",
        plan.metrics.final_distance_m
    );
    assert!(
        plan.metrics.min_clearance_m > 0.0,
        "{} {}: {}",
        sc.name,
        plan.method,
        plan.metrics.min_clearance_m
    );
    assert!(plan.metrics.max_control_mps2 <= sc.settings().u_max + 1e-12);
}

/// Flies the plan with the default (1 kg class) quadrotor; the largest position error, m.
fn fly(plan: &Plan) -> f64 {
    let reference = apfplan::flight::reference(plan).expect("a plan is a valid reference");
    let tracker = apfplan::flight::default_tracker().expect("valid settings");
    let flight = tracker.fly(&reference, None, None).expect("flyable");
    flight.metrics.max_error_m
}

#[test]
fn example1_from_a_both_arrive_and_the_improved_path_is_shorter() {
    let sc = load("paper-example1-a.toml");
    let (t, i) = both(&sc);
    check_arrived(&sc, &t);
    check_arrived(&sc, &i);
    // The paper: 827.95 m traditional, 820.25 m improved. Here: shorter, and a lower J.
    assert!(
        i.metrics.path_length_m < t.metrics.path_length_m,
        "{} vs {}",
        i.metrics.path_length_m,
        t.metrics.path_length_m
    );
    assert!(i.metrics.cost.total() < t.metrics.cost.total());
    // The paper's tracking claim: below 2 m (this tracker does far better).
    let err = fly(&i);
    assert!(err < 0.5, "max tracking error {err} m");
}

#[test]
fn example1_from_b_traditional_is_stuck_and_improved_arrives() {
    let sc = load("paper-example1-b.toml");
    let (t, i) = both(&sc);
    assert_eq!(t.status, Status::Stuck, "{}", t.reason);
    assert!(t.metrics.final_distance_m > 100.0);
    check_arrived(&sc, &i);
    let err = fly(&i);
    assert!(err < 0.5, "max tracking error {err} m");
}

#[test]
fn example2_with_the_papers_bound_neither_method_leaves_the_ridge() {
    // The evidence for the paper's claim not holding here: with u_max = 0.1 the improved
    // method's best plan still ends on the ridge's flank, about 1 km from the target, and it
    // says why; the same scene with u_max = 0.2 (paper-example2-escape) arrives.
    let sc = load("paper-example2.toml");
    let (t, i) = both(&sc);
    assert_eq!(t.status, Status::Stuck, "{}", t.reason);
    assert_eq!(i.status, Status::Stuck, "{}", i.reason);
    assert!(i.reason.contains("5.7 deg"), "{}", i.reason);
    assert!(i.metrics.max_control_mps2 <= 0.1 + 1e-12);
}

#[test]
fn example2_escape_the_smallest_change_lets_the_improved_method_leave_the_ridge() {
    let base = load("paper-example2.toml");
    let sc = load("paper-example2-escape.toml");
    // One change: u_max.
    assert_eq!(sc.mission.start, base.mission.start);
    assert_eq!(sc.mission.target, base.mission.target);
    assert_abs_diff_eq!(sc.settings().u_max, 0.2, epsilon = 1e-15);
    assert_abs_diff_eq!(base.settings().u_max, 0.1, epsilon = 1e-15);
    let (t, i) = both(&sc);
    assert_eq!(t.status, Status::Stuck, "{}", t.reason);
    // The improved plan slides along the ridge's flank and reaches the target round the
    // ridge's east end, whose peak stands 166 m inside the space's east wall x = 6000: it flies
    // 37 m beyond the wall on its way, so it is not a plan to fly (docs/method.md 11.1).
    check_reached(&sc, &i);
    assert_eq!(i.status, Status::LeftSpace, "{}", i.reason);
    assert!(i.reason.contains("beyond x max 6000"), "{}", i.reason);
    assert!(
        (30.0..40.0).contains(&i.metrics.space_excursion_m),
        "{}",
        i.metrics.space_excursion_m
    );
}
