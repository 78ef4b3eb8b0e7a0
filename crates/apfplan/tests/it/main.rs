//! Acceptance tests of the `apfplan` binary: they run the real executable
//! (`CARGO_BIN_EXE_apfplan`, which Cargo provides to this crate's own integration tests) on
//! the shipped scenarios, the test scenes of `tests/data/` and the bad-input corpus of
//! `tests/corpus/`.
//!
//! Golden messages: `tests/corpus/NAME.stderr` holds the exact stderr of
//! `apfplan check NAME.toml` run in `tests/corpus/`; `crates/apfplan/tests/export/` holds the
//! export tests' scenes, golden WPL file and bad inputs (`bad/*.stderr`). After an intended change of a message,
//! run the tests once with `APFPLAN_BLESS=1` to rewrite the golden files, and review the diff.

mod args;
mod batch;
mod common;
mod corpus;
mod export;
mod fly;
mod fuzz;
mod generate;
mod guide_keys;
mod guided;
mod json_errors;
mod moving_keys;
mod moving_offline;
mod numbers;
mod probe;
mod readme;
mod scenarios;
mod swarm_export;
mod swarm_fly;
mod swarm_keys;
mod swarm_plan;
mod swarm_scenes;
mod terminal_zero;
mod traffic;
mod view;
mod warnings;
mod whole;
mod wording;
