//! The improved method on the paper scenes, loaded from `scenarios/`.

use crate::planner_common::assert_threads_agree;
use crate::scenes::load;

/// Paper example 1 from start B: a plan from one steering rollout, horizons searched in pairs;
/// the plan on one thread equals the plan on two, bit for bit.
#[test]
fn one_thread_and_two_give_bit_identical_plans_on_example1_b() {
    let sc = load("paper-example1-b.toml");
    assert_threads_agree(sc.field(), sc.mission.start);
}
