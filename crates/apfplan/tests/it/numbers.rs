//! Negative numbers given to numeric flags reach the flag's own check, whose message says
//! what the flag accepts (rather than being read as an unknown flag).

use crate::common::{root, run};

#[test]
fn a_negative_value_gets_the_flags_own_message() {
    let small = "crates/apfplan/tests/export/small.toml";
    let export = ["export", small, "--format", "waypoints"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        export
            .iter()
            .copied()
            .chain(extra.iter().copied())
            .collect()
    };
    for (args, flag, message) in [
        (
            with(&["--tolerance", "-1"]),
            "--tolerance <M>",
            "must be > 0, got -1",
        ),
        (
            with(&["--margin", "-1"]),
            "--margin <M>",
            "must be >= 0, got -1",
        ),
        (
            with(&["--takeoff-alt", "-2.5"]),
            "--takeoff-alt <M>",
            "must be >= 0.5 m, got -2.5",
        ),
        (
            vec!["check", small, "--memory-budget", "-1"],
            "--memory-budget <GIB>",
            "must be a number of GiB from 1/1024 (1 MiB) to 1048576, got `-1`",
        ),
        (
            vec!["plan", small, "--memory-budget", "-0.5"],
            "--memory-budget <GIB>",
            "got `-0.5`",
        ),
    ] {
        let r = run(&root(), &args);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        let value = args.last().expect("a value");
        assert!(
            r.stderr
                .starts_with(&format!("error: invalid value '{value}' for '{flag}': ")),
            "{args:?}: {}",
            r.stderr
        );
        assert!(r.stderr.contains(message), "{args:?}: {}", r.stderr);
        assert!(!r.stderr.contains("unexpected argument"), "{}", r.stderr);
    }
}

#[test]
fn a_flag_after_a_numeric_flag_is_still_a_flag() {
    // `--tolerance --json` is a missing value, not the value `--json`.
    let r = run(
        &root(),
        &[
            "export",
            "crates/apfplan/tests/export/small.toml",
            "--format",
            "waypoints",
            "--tolerance",
            "--json",
        ],
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("a value is required for '--tolerance <M>'"),
        "{}",
        r.stderr
    );
}

#[test]
fn probe_takes_negative_coordinates() {
    let r = run(
        &root(),
        &[
            "probe",
            "scenarios/paper-example1-b.toml",
            "--at",
            "-10,20,30",
            "--velocity",
            "-1,0,0",
            "--json",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let j: serde_json::Value = serde_json::from_str(&r.stdout).expect("JSON");
    assert_eq!(j["position"][0].as_f64(), Some(-10.0));
    assert_eq!(j["velocity"][0].as_f64(), Some(-1.0));
}
