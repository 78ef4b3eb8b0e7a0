//! The paper's state-dependent-coefficient linearisation (`Linearisation::Sdc`, eq. 19) on a
//! U-trap, against the default Jacobian linearisation. Its model `G_p = f(p̄) ē'/(ē'ē)` is
//! exact at the linearisation point but has rank one: it carries the field's value along the
//! trajectory and none of its variation across it. With the search over `n` it still leaves
//! the trap, at a higher cost and with more LQ solves; at a horizon fixed where the Jacobian
//! iteration arrives it does not. (Paper example 1, loaded from its files, is in the workspace
//! `tests` crate.)

use apf_field::{Field, FieldParams};
use nalgebra::Vector3;
use planner::{
    Horizon, IterationStats, Linearisation, Plan, Settings, Status, improved, traditional,
};

use crate::common::{u_trap, v3};

const PAPER: FieldParams = FieldParams {
    attraction_gain: 1.0,
    damping: 0.2,
    mass: 1.0,
};

/// The improved plan with the given linearisation and horizon, and its statistics.
fn plan_with(
    field: &Field,
    start: Vector3<f64>,
    linearisation: Linearisation,
    horizon: Horizon,
) -> (Plan, IterationStats) {
    let settings = Settings {
        linearisation,
        horizon,
        ..Settings::default()
    };
    let plan = improved::plan(field, start, &settings).expect("valid");
    let stats = plan
        .iterations
        .clone()
        .expect("the improved method's statistics");
    (plan, stats)
}

/// The trap 380 m ahead of a target 700 m away: the traditional APF stops in it, the improved
/// method leaves it (`methods.rs`).
fn trap() -> (Field, Vector3<f64>) {
    let field = Field::new(PAPER, v3(700.0, 0.0, 0.0), vec![u_trap(400.0)], None).expect("valid");
    (field, v3(0.0, 0.0, 0.0))
}

#[test]
fn sdc_leaves_the_trap_with_the_search_over_n_at_a_higher_cost() {
    let (field, start) = trap();
    let settings = Settings::default();
    let (jac, jac_stats) = plan_with(&field, start, Linearisation::Jacobian, Horizon::Auto);
    let (sdc, sdc_stats) = plan_with(&field, start, Linearisation::Sdc, Horizon::Auto);
    for plan in [&jac, &sdc] {
        assert_eq!(plan.status, Status::Arrived, "{}", plan.reason);
        assert!(plan.metrics.final_distance_m <= settings.arrive_tolerance);
        assert!(plan.metrics.max_control_mps2 <= settings.u_max * (1.0 + 1e-12));
        assert!(plan.metrics.min_clearance_m > 0.0);
    }
    // Both grow from the same steering rollout, and search the same horizons.
    assert_eq!(sdc_stats.candidate, jac_stats.candidate);
    assert!(
        sdc_stats.candidate.starts_with("steer-"),
        "{}",
        sdc_stats.candidate
    );
    assert_eq!(sdc_stats.horizons_tried, jac_stats.horizons_tried);
    // The SDC plan costs 5 % more or worse (measured: 6.8 %, J 1727 against 1617), after more
    // LQ solves (measured: 16 against 10).
    let (j_jac, j_sdc) = (jac.metrics.cost.total(), sdc.metrics.cost.total());
    assert!(j_sdc >= 1.05 * j_jac, "SDC J {j_sdc}, Jacobian J {j_jac}");
    assert!(
        sdc_stats.lq_solves > jac_stats.lq_solves,
        "SDC {} LQ solves, Jacobian {}",
        sdc_stats.lq_solves,
        jac_stats.lq_solves
    );
}

#[test]
fn sdc_does_not_arrive_at_the_horizon_where_the_jacobian_iteration_does() {
    let (field, start) = trap();
    // The horizon: the steps the traditional APF flies before it stops (389).
    let trad = traditional::plan(&field, start, &Settings::default()).expect("valid");
    assert_eq!(trad.status, Status::Stuck, "{}", trad.reason);
    let n = Horizon::Fixed(trad.metrics.steps);
    let (jac, jac_stats) = plan_with(&field, start, Linearisation::Jacobian, n);
    let (sdc, sdc_stats) = plan_with(&field, start, Linearisation::Sdc, n);
    assert_eq!(jac.status, Status::Arrived, "{}", jac.reason);
    // From the same steering rollout, the SDC iteration ends far from the target (measured:
    // 298 m) and the plan says so, with the evidence of the bound.
    assert_eq!(sdc_stats.candidate, jac_stats.candidate);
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
    assert!(
        sdc.reason.contains(&format!(
            "the best ends {:.1} m away",
            sdc.metrics.final_distance_m
        )),
        "{}",
        sdc.reason
    );
    assert!(sdc.metrics.max_control_mps2 <= 0.1 * (1.0 + 1e-12));
}
