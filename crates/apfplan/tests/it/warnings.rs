//! A scene whose discrete dynamics are unstable (`mu dt > m`) is planned with a warning on
//! stderr and in the summary JSON; a stable one has neither.

use std::path::Path;

use serde_json::Value;

use crate::common::{Run, root, run};

/// `mu dt = 1.5 > m = 1`.
const UNSTABLE: &str = r#"
name = "unstable"
[space]
min = [0.0, 0.0, 0.0]
max = [200.0, 200.0, 60.0]
[mission]
start = [10.0, 20.0, 10.0]
target = [180.0, 150.0, 30.0]
[field]
damping = 1.5
[planner]
dt = 1.0
max_steps = 500
"#;

const WARNING: &str = "the discrete dynamics are unstable: mu dt = 1.5 > m = 1 ([field] \
                       damping = 1.5 N s/m, [planner] dt = 1 s, [vehicle] mass = 1 kg)";

/// `apfplan plan unstable.toml --method traditional --out o --json EXTRA..` in `dir`.
fn plan_unstable(dir: &Path, extra: &[&str]) -> Run {
    let mut args = vec![
        "plan",
        "unstable.toml",
        "--method",
        "traditional",
        "--out",
        "o",
        "--json",
    ];
    args.extend_from_slice(extra);
    run(dir, &args)
}

#[test]
fn an_unstable_scene_is_planned_with_a_warning() {
    let tmp = tempfile::tempdir().expect("tempdir");
    std::fs::write(tmp.path().join("unstable.toml"), UNSTABLE).expect("write");
    let r = plan_unstable(tmp.path(), &[]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stderr.starts_with(&format!("warning: {WARNING}")),
        "{}",
        r.stderr
    );
    let stdout: Value = serde_json::from_str(&r.stdout).expect("JSON");
    let file: Value = serde_json::from_str(
        &std::fs::read_to_string(tmp.path().join("o/summary.json")).expect("summary.json"),
    )
    .expect("JSON");
    assert_eq!(stdout, file);
    let warnings = stdout["warnings"].as_array().expect("warnings is an array");
    assert_eq!(warnings.len(), 1);
    assert!(
        warnings[0].as_str().expect("text").starts_with(WARNING),
        "{}",
        warnings[0]
    );
    // --quiet silences the warning on stderr, not in the JSON.
    let r = plan_unstable(tmp.path(), &["--quiet"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.is_empty(), "{}", r.stderr);
    assert!(r.stdout.contains(WARNING));
}

#[test]
fn a_stable_scene_has_no_warning() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let scene = root().join("scenarios/paper-example1-b.toml");
    let r = run(
        tmp.path(),
        &[
            "plan",
            scene.to_str().expect("utf-8"),
            "--method",
            "traditional",
            "--out",
            "o",
            "--json",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(!r.stderr.contains("warning"), "{}", r.stderr);
    let j: Value = serde_json::from_str(&r.stdout).expect("JSON");
    assert!(j.get("warnings").is_none(), "{j}");
}
