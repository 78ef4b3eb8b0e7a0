//! The shipped problem files through the `solve` example's own code (the README's main job).

#[allow(dead_code, reason = "the example's `main` is not called here")]
#[path = "../../examples/solve.rs"]
mod solve;

fn file(name: &str) -> String {
    format!("{}/problems/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn shipped_problems_answer_as_documented() {
    for (name, status, code) in [
        ("double-integrator.json", "solved", 0),
        ("point-mass-ball.json", "solved", 0),
        ("infeasible.json", "infeasible", 1),
    ] {
        let (v, c) = solve::run(&file(name));
        assert_eq!(v["status"], status, "{name}: {v}");
        assert_eq!(c, code, "{name}");
        if status == "solved" {
            let n = v["u"].as_array().unwrap().len();
            assert_eq!(v["x"].as_array().unwrap().len(), n + 1);
            assert!(v["cost"].as_f64().unwrap().is_finite());
            assert!(v["residuals"]["terminal"].as_f64().unwrap() < 1e-8);
        } else {
            assert!(v["error"].is_string());
        }
    }
}

#[test]
fn bad_files_are_invalid_with_exit_code_two() {
    let (v, c) = solve::run(&file("no-such-file.json"));
    assert_eq!((v["status"].as_str(), c), (Some("invalid"), 2));
    let dir = std::env::temp_dir().join(format!("ocp-lq-example-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (i, text) in [
        r#"{ "horizon": 3 }"#,
        r#"{ "horizon": 3, "x0": [0.0], "stages": [ { "A": [[1.0]], "B": [[1.0]], "Q": [[1.0]], "R": [[1.0]], "typo": 1 } ], "terminal": { "Q": [[1.0]] } }"#,
        r#"{ "horizon": 3, "x0": [0.0, 1.0], "stages": [ { "A": [[1.0]], "B": [[1.0]], "Q": [[1.0]], "R": [[1.0]] } ], "terminal": { "Q": [[1.0]] } }"#,
        r#"{ "horizon": 3, "x0": [0.0], "stages": [ { "A": [[1.0]], "B": [[1.0]], "Q": [[1.0]], "R": [[1.0]] } ], "terminal": { "Q": [[1.0]] }, "u_bounds": { "kind": "ball", "radius": -1.0 } }"#,
    ]
    .iter()
    .enumerate()
    {
        let path = dir.join(format!("bad{i}.json"));
        std::fs::write(&path, text).unwrap();
        let (v, c) = solve::run(path.to_str().unwrap());
        assert_eq!((v["status"].as_str(), c), (Some("invalid"), 2), "case {i}: {v}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
