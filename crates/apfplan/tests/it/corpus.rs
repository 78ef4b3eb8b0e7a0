//! The bad-input corpus: every file exits 2 with its golden message, no panic, no output
//! files (with `--json`, the error object on stdout).

use std::fmt::Write as _;
use std::path::Path;

use crate::common::{golden, root, run, toml_names};

/// The checks every rejected input must pass: exit 2, a message naming the file and a line
/// or a key, no panic, nothing on stdout (the error object with `--json`), no output folder.
fn assert_rejected(dir: &Path, name: &str, expect_line: bool) -> String {
    let out = tempfile::tempdir().expect("tempdir");
    let target = out.path().join("out");
    let target_s = target.to_str().expect("utf-8 path");
    let plan = run(dir, &["plan", name, "--out", target_s]);
    assert_eq!(plan.code, 2, "{name}: plan exit code\n{}", plan.stderr);
    assert!(plan.stdout.is_empty(), "{name}: stdout must be empty");
    assert!(!plan.stderr.contains("panicked"), "{name}: {}", plan.stderr);
    assert!(!target.exists(), "{name}: an output folder was left behind");
    let check = run(dir, &["check", name, "--json"]);
    assert_eq!(check.code, 2, "{name}: check exit code");
    let error: serde_json::Value = serde_json::from_str(&check.stdout)
        .unwrap_or_else(|e| panic!("{name}: with --json stdout holds the error object: {e}"));
    assert_eq!(
        error["error"]["kind"].as_str(),
        Some("invalid_input"),
        "{name}"
    );
    assert_eq!(error["error"]["exit_code"].as_i64(), Some(2), "{name}");
    assert_eq!(
        check.stderr, plan.stderr,
        "{name}: plan and check report alike"
    );
    let first = check.stderr.lines().next().unwrap_or("");
    let prefix = format!("error: {name}:");
    assert!(
        first.starts_with(&prefix),
        "{name}: the message names the file: {first}"
    );
    if expect_line {
        let rest = &first[prefix.len()..];
        assert!(
            rest.starts_with(|c: char| c.is_ascii_digit()),
            "{name}: the message gives line:column: {first}"
        );
    }
    check.stderr
}

#[test]
fn every_corpus_file_is_rejected_with_its_golden_message() {
    let dir = root().join("tests/corpus");
    let names = toml_names(&dir);
    for required in [
        "syntax-error",
        "unknown-key",
        "wrong-type",
        "negative-radius",
        "nan",
        "inf",
        "dt-zero",
        "min-ge-max",
        "start-inside-obstacle",
        "target-below-terrain",
        "degenerate-hull",
        "missing-mesh",
        "missing-grid",
        "malformed-asc",
        "empty",
        "binary-garbage",
    ] {
        assert!(
            names.contains(&format!("{required}.toml")),
            "corpus lacks {required}.toml"
        );
    }
    for name in &names {
        let stderr = assert_rejected(&dir, name, true);
        golden(&dir.join(name.replace(".toml", ".stderr")), &stderr);
    }
}

#[test]
fn a_million_obstacles_are_rejected_before_parsing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut text = String::from(
        "name = \"million\"\n[space]\nmin = [0.0, 0.0, 0.0]\nmax = [1000.0, 1000.0, 1000.0]\n\
         [mission]\nstart = [0.0, 0.0, 0.0]\ntarget = [1000.0, 1000.0, 500.0]\n",
    );
    text.reserve(60_000_000);
    for i in 0..1_000_000u32 {
        let x = f64::from(i % 1000) + 0.5;
        let y = f64::from(i / 1000) + 0.5;
        let _ = write!(
            text,
            "[[obstacle]]\nkind = \"ball\"\ncenter = [{x}, {y}, 100.0]\nradius = 0.25\n"
        );
    }
    std::fs::write(dir.path().join("million.toml"), &text).expect("write");
    drop(text);
    let stderr = assert_rejected(dir.path(), "million.toml", true);
    golden(
        &root().join("tests/corpus/million-obstacles.stderr"),
        &stderr,
    );
}

#[test]
fn a_missing_scenario_file_is_invalid_input() {
    let dir = tempfile::tempdir().expect("tempdir");
    let stderr = assert_rejected(dir.path(), "nowhere.toml", false);
    assert!(stderr.contains("cannot read the file"), "{stderr}");
}
