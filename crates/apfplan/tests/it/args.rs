//! Flags: bad ones exit 2, every subcommand's help shows an example.

use crate::common::{root, run};

#[test]
fn bad_flags_exit_2() {
    let dir = root();
    for args in [
        &["plan", "--method", "sideways"][..],
        &["frobnicate"],
        &[],
        &["probe", "scenarios/paper-example1-b.toml", "--at", "1,2"],
        &[
            "probe",
            "scenarios/paper-example1-b.toml",
            "--at",
            "1,2,nan",
        ],
        &["probe", "scenarios/paper-example1-b.toml"],
        &["check"],
        &["plan", "--no-such-flag"],
    ] {
        let r = run(&dir, args);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert!(r.stdout.is_empty(), "{args:?}");
        assert!(!r.stderr.contains("panicked"), "{args:?}");
    }
}

#[test]
fn every_subcommand_help_shows_an_example() {
    let dir = root();
    for sub in ["plan", "track", "check", "probe", "table", "export"] {
        let r = run(&dir, &[sub, "--help"]);
        assert_eq!(r.code, 0, "{sub} --help");
        assert!(
            r.stdout.contains("Examples:"),
            "{sub} --help:\n{}",
            r.stdout
        );
        assert!(
            r.stdout.contains(&format!("apfplan {sub}")),
            "{sub} --help:\n{}",
            r.stdout
        );
    }
    let r = run(&dir, &["--help"]);
    assert_eq!(r.code, 0);
    assert!(r.stdout.contains("Examples:"));
}
