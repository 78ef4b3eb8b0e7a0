//! `--method guided` and `auto` from the command line: a target sealed inside a hollow
//! building has no path at any margin, and the run says so with a status, not a loop.

use crate::common::run;

const ENCLOSED: &str = r#"
name = "enclosed"
[space]
min = [-50.0, -100.0, 0.0]
max = [200.0, 100.0, 120.0]
[mission]
start = [0.0, 0.0, 50.0]
target = [100.0, 0.0, 50.0]
[[obstacle]]
name = "sealed-hall"
kind = "compound"
parts = [
  { kind = "cuboid", center = [78.0, 0.0, 50.0], half_extents = [2.0, 24.0, 24.0] },
  { kind = "cuboid", center = [122.0, 0.0, 50.0], half_extents = [2.0, 24.0, 24.0] },
  { kind = "cuboid", center = [100.0, 22.0, 50.0], half_extents = [24.0, 2.0, 24.0] },
  { kind = "cuboid", center = [100.0, -22.0, 50.0], half_extents = [24.0, 2.0, 24.0] },
  { kind = "cuboid", center = [100.0, 0.0, 28.0], half_extents = [24.0, 24.0, 2.0] },
  { kind = "cuboid", center = [100.0, 0.0, 72.0], half_extents = [24.0, 24.0, 2.0] },
]
"#;

#[test]
fn an_enclosed_target_is_reported_by_guided_and_auto() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    std::fs::write(dir.path().join("enclosed.toml"), ENCLOSED).expect("writable");
    for (method, expect_reason) in [
        ("guided", "the target is enclosed"),
        ("auto", "improved did not arrive"),
    ] {
        let out = format!("out-{method}");
        let r = run(
            dir.path(),
            &[
                "plan",
                "enclosed.toml",
                "--method",
                method,
                "--json",
                "--out",
                &out,
            ],
        );
        assert_eq!(r.code, 0, "{method}: {}", r.stderr);
        let json: serde_json::Value = serde_json::from_str(&r.stdout).expect("summary JSON");
        let run = &json["runs"][0];
        assert_eq!(run["method"], "guided", "{method}: {run}");
        assert_eq!(run["status"], "stuck", "{method}: {run}");
        let reason = run["reason"].as_str().expect("a reason");
        assert!(reason.contains(expect_reason), "{method}: {reason}");
        assert!(reason.contains("no path at margin"), "{method}: {reason}");
    }
}
