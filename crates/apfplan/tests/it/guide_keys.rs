//! `[guide]` and `[vehicle] radius` from the command line: a 14 m gap in a wall across the
//! whole space is closed at the default 15 m margin, so the guide narrows its margin and the
//! run's reason names the margin it kept; a floor above the gap's half-width is no path, and
//! the reason names every margin tried.

use crate::common::run;

/// The scenario with extra `tail` text (a `[guide]` or `[vehicle]` table).
fn gap_scene(tail: &str) -> String {
    format!(
        r#"
name = "gap"
[space]
min = [-50.0, -100.0, 0.0]
max = [200.0, 100.0, 100.0]
[mission]
start = [0.0, 0.0, 50.0]
target = [180.0, 0.0, 50.0]
[[obstacle]]
name = "wall"
kind = "compound"
parts = [
  {{ kind = "cuboid", center = [100.0, -53.5, 50.0], half_extents = [5.0, 46.5, 50.0] }},
  {{ kind = "cuboid", center = [100.0, 53.5, 50.0], half_extents = [5.0, 46.5, 50.0] }},
]
{tail}
"#
    )
}

/// The first run of `apfplan plan scene.toml --method guided --json`.
fn guided_run(text: &str) -> serde_json::Value {
    let dir = tempfile::tempdir().expect("a temporary folder");
    std::fs::write(dir.path().join("scene.toml"), text).expect("writable");
    let r = run(
        dir.path(),
        &[
            "plan",
            "scene.toml",
            "--method",
            "guided",
            "--json",
            "--out",
            "out",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let json: serde_json::Value = serde_json::from_str(&r.stdout).expect("summary JSON");
    json["runs"][0].clone()
}

#[test]
fn a_narrow_gap_is_guided_at_a_smaller_margin() {
    let run = guided_run(&gap_scene(""));
    let reason = run["reason"].as_str().expect("a reason");
    // The guide was found (the reason describes it), at a margin below the gap's half-width
    // after the default 15 m failed.
    assert!(reason.contains("a guide of"), "{reason}");
    assert!(reason.contains("no path at margin 15, 7.5"), "{reason}");
    assert!(!reason.contains("margin 15 m,"), "{reason}");
}

#[test]
fn the_floor_and_the_first_margin_come_from_the_scenario() {
    // A floor of 8 m (a radius of 8 m) cannot pass a 14 m gap: no path at 12 m nor 8 m.
    let run = guided_run(&gap_scene(
        "[vehicle]\nradius = 8.0\n[guide]\nmargin = 12.0\n",
    ));
    assert_eq!(run["status"], "stuck", "{run}");
    let reason = run["reason"].as_str().expect("a reason");
    assert!(
        reason.contains("no path at margin 12 m") && reason.contains("nor at 8 m"),
        "{reason}"
    );
    // `[guide] min_margin` overrides the radius.
    let run = guided_run(&gap_scene(
        "[vehicle]\nradius = 8.0\n[guide]\nmin_margin = 10.0\n",
    ));
    let reason = run["reason"].as_str().expect("a reason");
    assert!(reason.contains("nor at 10 m"), "{reason}");
}
