//! Integration tests across the stack, on the library API: the scenario loader of the `cli`
//! crate against the field of `apf-field` and the settings of `planner`. (The tests that run
//! the `apfplan` binary live in `crates/cli/tests/it/`, where Cargo provides the executable.)

mod loader;
mod paper;
mod scenes;
mod tidy;
