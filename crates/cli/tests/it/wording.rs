//! What the binary says to a person: counts agree with their nouns.

use crate::common::{root, run};

#[test]
fn check_counts_obstacles_in_agreement() {
    for (file, expected) in [
        (
            "crates/cli/tests/export/small.toml",
            "export-small: valid (1 obstacle, ground: plane)",
        ),
        (
            "scenarios/paper-example2.toml",
            "paper-example2: valid (0 obstacles, ground: terrain)",
        ),
        (
            "tests/data/all-kinds.toml",
            "all-kinds: valid (6 obstacles, ground: terrain)",
        ),
    ] {
        let r = run(&root(), &["check", file]);
        assert_eq!(r.code, 0, "{file}: {}", r.stderr);
        assert_eq!(r.stderr.lines().next(), Some(expected), "{file}");
    }
}
