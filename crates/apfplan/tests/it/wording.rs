//! What the binary says to a person: counts agree with their nouns, the help speaks to a
//! user and says what the commands do.

use crate::common::{root, run};

#[test]
fn check_counts_obstacles_in_agreement() {
    for (file, expected) in [
        (
            "crates/apfplan/tests/export/small.toml",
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

/// Every help text the binary has: the top level's and each subcommand's, short and long.
fn help_texts() -> Vec<(String, String)> {
    let mut texts = Vec::new();
    for sub in [
        None,
        Some("plan"),
        Some("track"),
        Some("table"),
        Some("check"),
        Some("export"),
        Some("probe"),
    ] {
        for flag in ["-h", "--help"] {
            let args: Vec<&str> = sub.into_iter().chain([flag]).collect();
            let r = run(&root(), &args);
            assert_eq!(r.code, 0, "{args:?}: {}", r.stderr);
            texts.push((args.join(" "), r.stdout));
        }
    }
    texts
}

#[test]
fn help_speaks_to_the_user() {
    for (args, text) in help_texts() {
        let lower = text.to_lowercase();
        for word in ["an addition", "contract", "interfaces.md"] {
            assert!(
                !lower.contains(word),
                "`apfplan {args}` says {word:?}:\n{text}"
            );
        }
        // The method is docs/method.md, a path a user can open.
        assert_eq!(
            lower.matches("method.md").count(),
            lower.matches("docs/method.md").count(),
            "`apfplan {args}`:\n{text}"
        );
    }
}

#[test]
fn table_does_what_its_help_says() {
    let help = run(&root(), &["table", "--help"]).stdout;
    assert!(
        help.contains("Print the runs' summaries as one JSON list on stdout instead of the table"),
        "{help}"
    );
    assert!(!help.contains("tables still go to stderr"), "{help}");
    let scene = "crates/apfplan/tests/export/small.toml";
    // --json: the JSON list on stdout, nothing on stderr.
    let r = run(&root(), &["table", scene, "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.is_empty(), "{}", r.stderr);
    let j: serde_json::Value = serde_json::from_str(&r.stdout).expect("JSON");
    assert_eq!(j.as_array().map(Vec::len), Some(1), "{j}");
    // Without it: the Markdown table on stdout, nothing on stderr.
    let r = run(&root(), &["table", scene]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.is_empty(), "{}", r.stderr);
    assert!(
        r.stdout.starts_with("| scenario | method |"),
        "{}",
        r.stdout
    );
    assert_eq!(
        r.stdout.lines().count(),
        4,
        "header, rule, two runs:\n{}",
        r.stdout
    );
}
