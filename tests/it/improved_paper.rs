//! The improved method on the paper scenes, loaded from `scenarios/`: one thread against two,
//! the paper's SDC linearisation against the default Jacobian one, and the margin by which the
//! iteration lowers J.

use apfplan::scenario::Scenario;
use planner::{
    Horizon, IterationStats, Linearisation, Plan, Settings, Status, improved, traditional,
};

use crate::planner_common::assert_threads_agree;
use crate::scenes::load;

/// Paper example 1 from start B: a plan from one steering rollout, horizons searched in pairs;
/// the plan on one thread equals the plan on two, bit for bit.
#[test]
fn one_thread_and_two_give_bit_identical_plans_on_example1_b() {
    let sc = load("paper-example1-b.toml");
    assert_threads_agree(sc.field(), sc.mission.start);
}

/// The improved plan of a scenario with the given linearisation and horizon, and its
/// statistics.
fn plan_with(
    sc: &Scenario,
    linearisation: Linearisation,
    horizon: Horizon,
) -> (Plan, IterationStats) {
    let settings = Settings {
        linearisation,
        horizon,
        ..sc.settings()
    };
    let plan = improved::plan(sc.field(), sc.mission.start, &settings).expect("valid");
    let stats = plan
        .iterations
        .clone()
        .expect("the improved method's statistics");
    (plan, stats)
}

/// Example 1 from start A, where the traditional APF arrives: the Jacobian iteration lowers its
/// J by 8 % or more (measured: 10.4 %, 1708 against 1907) with a different plan; the paper's
/// SDC linearisation arrives but barely lowers it (by under 1 %: measured 0.4 %, 1899), and at
/// the traditional plan's own horizon it finds nothing cheaper, so the traditional plan is
/// returned, while the Jacobian iteration at that horizon still lowers J by 5 % or more
/// (measured: 7.7 %).
#[test]
fn on_example1_a_the_sdc_linearisation_barely_improves_the_traditional_plan() {
    let sc = load("paper-example1-a.toml");
    let settings = sc.settings();
    let trad = traditional::plan(sc.field(), sc.mission.start, &settings).expect("valid");
    assert_eq!(trad.status, Status::Arrived, "{}", trad.reason);
    let j_trad = trad.metrics.cost.total();
    let (jac, jac_stats) = plan_with(&sc, Linearisation::Jacobian, Horizon::Auto);
    let (sdc, sdc_stats) = plan_with(&sc, Linearisation::Sdc, Horizon::Auto);
    for plan in [&jac, &sdc] {
        assert_eq!(plan.status, Status::Arrived, "{}", plan.reason);
        assert!(
            plan.reason.starts_with("reached the target"),
            "{}",
            plan.reason
        );
        assert!(plan.metrics.final_distance_m <= settings.arrive_tolerance);
        assert!(plan.metrics.max_control_mps2 <= settings.u_max * (1.0 + 1e-12));
    }
    // Both grow from the same steering rollout.
    assert_eq!(sdc_stats.candidate, jac_stats.candidate);
    assert!(
        jac_stats.candidate.starts_with("steer-"),
        "{}",
        jac_stats.candidate
    );
    let (j_jac, j_sdc) = (jac.metrics.cost.total(), sdc.metrics.cost.total());
    assert!(
        j_jac <= 0.92 * j_trad,
        "Jacobian J {j_jac}, traditional {j_trad}"
    );
    assert!(
        j_sdc < j_trad && j_sdc > 0.99 * j_trad,
        "SDC J {j_sdc}, traditional {j_trad}"
    );
    // At the traditional plan's horizon.
    let n = Horizon::Fixed(trad.metrics.steps);
    let (sdc, sdc_stats) = plan_with(&sc, Linearisation::Sdc, n);
    assert_eq!(sdc_stats.candidate, "traditional");
    assert!(
        sdc.reason
            .starts_with("arrived; no plan with additional control had a lower J"),
        "{}",
        sdc.reason
    );
    assert_eq!(sdc.samples, trad.samples);
    let (jac, _) = plan_with(&sc, Linearisation::Jacobian, n);
    assert_eq!(jac.status, Status::Arrived, "{}", jac.reason);
    assert!(
        jac.metrics.cost.total() <= 0.95 * j_trad,
        "{} against {j_trad}",
        jac.metrics.cost.total()
    );
}

/// Example 1 from start B, where the traditional APF is stuck: the SDC linearisation leaves the
/// U-building with the search over `n`, at a J 5 % or more above the Jacobian plan's
/// (measured: 7.0 %, 1754 against 1640); at the horizon where the traditional APF stops (389
/// steps) it ends far from the target (measured: 293 m) and says so, where the Jacobian
/// iteration arrives.
#[test]
fn on_example1_b_the_sdc_linearisation_arrives_only_with_the_search_over_n() {
    let sc = load("paper-example1-b.toml");
    let settings = sc.settings();
    let (jac, jac_stats) = plan_with(&sc, Linearisation::Jacobian, Horizon::Auto);
    let (sdc, sdc_stats) = plan_with(&sc, Linearisation::Sdc, Horizon::Auto);
    for plan in [&jac, &sdc] {
        assert_eq!(plan.status, Status::Arrived, "{}", plan.reason);
        assert!(plan.metrics.final_distance_m <= settings.arrive_tolerance);
        assert!(plan.metrics.min_clearance_m > 0.0);
    }
    assert_eq!(sdc_stats.candidate, jac_stats.candidate);
    let (j_jac, j_sdc) = (jac.metrics.cost.total(), sdc.metrics.cost.total());
    assert!(j_sdc >= 1.05 * j_jac, "SDC J {j_sdc}, Jacobian J {j_jac}");
    let trad = traditional::plan(sc.field(), sc.mission.start, &settings).expect("valid");
    assert_eq!(trad.status, Status::Stuck, "{}", trad.reason);
    let n = Horizon::Fixed(trad.metrics.steps);
    let (jac, _) = plan_with(&sc, Linearisation::Jacobian, n);
    let (sdc, _) = plan_with(&sc, Linearisation::Sdc, n);
    assert_eq!(jac.status, Status::Arrived, "{}", jac.reason);
    assert_eq!(sdc.status, Status::Stuck, "{}", sdc.reason);
    assert!(
        sdc.metrics.final_distance_m > 200.0,
        "{}",
        sdc.metrics.final_distance_m
    );
    assert!(
        sdc.reason
            .starts_with("no plan found with |u| <= 0.1 m/s^2 that reaches the target"),
        "{}",
        sdc.reason
    );
}
