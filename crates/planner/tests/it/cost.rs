//! The improved method lowers `J` itself, not only by falling back to the traditional plan
//! (which it returns when nothing beats it, so "improved J <= traditional J" holds by
//! construction).

use apf_field::{Field, FieldParams};
use approx::assert_relative_eq;
use planner::{Settings, Status, improved, traditional};

use crate::common::{cost_of, v3};

/// In free space the improved plan grows from the traditional rollout (its initial trajectory,
/// whose `J` is the traditional plan's) and the iteration lowers that `J` by 5 % or more
/// (measured: 9.6 %, 688 against 761): a different plan, with controls, that arrives.
#[test]
fn the_iteration_lowers_the_j_of_its_initial_trajectory() {
    let params = FieldParams {
        attraction_gain: 1.0,
        damping: 0.2,
        mass: 1.0,
    };
    let field = Field::new(params, v3(300.0, 100.0, 50.0), vec![], None).expect("valid");
    let start = v3(0.0, 0.0, 50.0);
    let settings = Settings::default();
    let trad = traditional::plan(&field, start, &settings).expect("valid");
    let imp = improved::plan(&field, start, &settings).expect("valid");
    assert_eq!(trad.status, Status::Arrived, "{}", trad.reason);
    assert_eq!(imp.status, Status::Arrived, "{}", imp.reason);
    let stats = imp.iterations.as_ref().expect("statistics");
    // Grown from the traditional rollout, and not the traditional plan itself returned.
    assert_eq!(stats.candidate, "traditional");
    assert!(
        imp.reason.starts_with("reached the target"),
        "{}",
        imp.reason
    );
    assert!(
        imp.samples
            .iter()
            .any(|s| s.u.norm() > 0.5 * settings.u_max)
    );
    // J as the plans report it is J recomputed from their samples.
    for plan in [&trad, &imp] {
        assert_relative_eq!(
            plan.metrics.cost.total(),
            cost_of(plan, &settings),
            max_relative = 1e-12
        );
    }
    let (j0, j) = (trad.metrics.cost.total(), imp.metrics.cost.total());
    assert!(j <= 0.95 * j0, "J {j} from {j0}");
}
