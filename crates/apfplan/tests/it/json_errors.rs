//! With `--json`, a failed run prints an error object on stdout
//! (`{"error": {"kind", "exit_code", "message", "causes"}}`) while stderr keeps the message
//! for a person; one case per exit status.

use serde_json::Value;

use crate::common::{Run, root, run};

const SMALL: &str = "crates/apfplan/tests/export/small.toml";

/// The error object of a run that failed with `code`, checked against its stderr.
fn error_object(r: &Run, code: i32, kind: &str) -> Value {
    assert_eq!(r.code, code, "{}", r.stderr);
    let j: Value = serde_json::from_str(&r.stdout)
        .unwrap_or_else(|e| panic!("stdout is not JSON ({e}): {:?}", r.stdout));
    let keys: Vec<&String> = j.as_object().expect("an object").keys().collect();
    assert_eq!(keys, ["error"], "{j}");
    let e = &j["error"];
    assert_eq!(e["kind"].as_str(), Some(kind), "{j}");
    assert_eq!(e["exit_code"].as_i64(), Some(i64::from(code)), "{j}");
    let message = e["message"].as_str().expect("a message");
    assert!(!message.is_empty());
    // The same words reach a person on stderr.
    assert!(
        r.stderr.starts_with(&format!("error: {message}")),
        "stderr {:?} vs message {message:?}",
        r.stderr
    );
    for cause in e["causes"].as_array().expect("a list of causes") {
        let cause = cause.as_str().expect("a string");
        assert!(r.stderr.contains(cause), "{cause:?} not in {:?}", r.stderr);
    }
    j
}

#[test]
fn bad_flags_give_an_invalid_input_object() {
    let r = run(
        &root(),
        &[
            "export",
            SMALL,
            "--format",
            "waypoints",
            "--tolerance",
            "-1",
            "--json",
        ],
    );
    let j = error_object(&r, 2, "invalid_input");
    assert_eq!(
        j["error"]["message"].as_str(),
        Some("invalid value '-1' for '--tolerance <M>': must be > 0, got -1")
    );
    assert_eq!(
        j["error"]["causes"][0].as_str(),
        Some("must be > 0, got -1")
    );
}

#[test]
fn an_unreadable_scenario_gives_an_invalid_input_object() {
    let r = run(&root(), &["check", "no-such-scene.toml", "--json"]);
    let j = error_object(&r, 2, "invalid_input");
    assert!(
        j["error"]["message"]
            .as_str()
            .is_some_and(|m| m.starts_with("no-such-scene.toml: cannot read the file")),
        "{j}"
    );
}

#[test]
fn an_unflyable_plan_gives_an_unflyable_object() {
    // The small scene's plan passes within 18 m of the ball; a 20 m margin cannot be kept.
    let out = tempfile::tempdir().expect("tempdir");
    let file = out.path().join("m.waypoints");
    let r = run(
        &root(),
        &[
            "export",
            SMALL,
            "--format",
            "waypoints",
            "--margin",
            "20",
            "--out",
            file.to_str().expect("utf-8"),
            "--json",
        ],
    );
    let j = error_object(&r, 3, "unflyable");
    assert!(
        j["error"]["message"]
            .as_str()
            .is_some_and(|m| m.contains("closer than the margin of 20 m")),
        "{j}"
    );
    assert!(!file.exists());
}

#[test]
fn an_unwritable_output_folder_gives_an_internal_object_with_its_causes() {
    let cwd = tempfile::tempdir().expect("tempdir");
    std::fs::write(cwd.path().join("file"), "not a folder").expect("write");
    let scene = root().join(SMALL);
    let r = run(
        cwd.path(),
        &[
            "plan",
            scene.to_str().expect("utf-8"),
            "--method",
            "traditional",
            "--out",
            "file/sub",
            "--json",
        ],
    );
    let j = error_object(&r, 1, "internal");
    assert!(
        !j["error"]["causes"].as_array().expect("causes").is_empty(),
        "the system's reason is a cause: {j}"
    );
}

#[test]
fn without_json_stdout_stays_empty() {
    let r = run(&root(), &["check", "no-such-scene.toml"]);
    assert_eq!(r.code, 2);
    assert!(r.stdout.is_empty(), "{:?}", r.stdout);
}
