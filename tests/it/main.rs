//! Integration tests across the stack, on the library API: the scenario loader of the `cli`
//! crate against the field of `apf-field` and the settings of `planner`. (The tests that run
//! the `apfplan` binary live in `crates/apfplan/tests/it/`, where Cargo provides the executable.)

mod bench_scenes;
mod certificates;
mod families;
mod guided_paper;
mod improved_paper;
mod loader;
mod paper;
mod reference;
mod scenes;
mod space;
mod tidy;

/// The planner tests' trap scenes and guided-plan checks, shared with this crate.
#[allow(
    dead_code,
    reason = "shared with the planner's tests, which use more of it"
)]
#[path = "../../crates/planner/tests/it/traps.rs"]
mod traps;

/// The paper scenes as the planner's guide bench builds them in code.
#[path = "../../crates/planner/tests/it/paper_scenes.rs"]
mod paper_scenes;

/// The planner tests' scenes built in code and shared checks.
#[allow(
    dead_code,
    reason = "shared with the planner's tests, which use more of it"
)]
#[path = "../../crates/planner/tests/it/common.rs"]
mod planner_common;
