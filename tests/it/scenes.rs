//! The shipped scenarios of `scenarios/`, loaded through the `cli` loader.

use std::path::PathBuf;

use apfplan::scenario::{self, Scenario};

/// Loads `scenarios/<name>`; panics with the loader's message if it fails.
pub fn load(name: &str) -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../scenarios")
        .join(name);
    scenario::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}
