//! The shipped problem files through the `ocp-lq-solve` binary's own code (the README's main job).

#[allow(dead_code, reason = "the binary's `main` is not called here")]
#[path = "../../src/bin/solve.rs"]
mod solve;

fn file(name: &str) -> String {
    format!("{}/problems/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// A matrix or vector of the JSON as rows of numbers.
fn rows(v: &serde_json::Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| match r.as_array() {
            Some(r) => r.iter().map(|x| x.as_f64().unwrap()).collect(),
            None => vec![r.as_f64().unwrap()],
        })
        .collect()
}

/// The answer against the problem file itself: `x(0) = x0`, every step
/// `x(k+1) = A x(k) + B u(k) + c`, the input bound, `C x(N) = d`, and the cost recomputed
/// from the stage and terminal weights.
fn check_answer(path: &str, answer: &serde_json::Value) {
    let p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let x = rows(&answer["x"]);
    let u = rows(&answer["u"]);
    let x0: Vec<f64> = rows(&p["x0"]).into_iter().flatten().collect();
    assert_eq!(x[0], x0, "{path}: x(0)");
    let stages = p["stages"].as_array().unwrap();
    let mat = |st: &serde_json::Value, key: &str| (!st[key].is_null()).then(|| rows(&st[key]));
    let mul = |m: &[Vec<f64>], v: &[f64]| -> Vec<f64> {
        m.iter()
            .map(|r| r.iter().zip(v).map(|(a, b)| a * b).sum())
            .collect()
    };
    let dot = |a: &[f64], b: &[f64]| -> f64 { a.iter().zip(b).map(|(x, y)| x * y).sum() };
    let mut cost = 0.0;
    for k in 0..u.len() {
        let st = &stages[if stages.len() == 1 { 0 } else { k }];
        let (a, b) = (mat(st, "A").unwrap(), mat(st, "B").unwrap());
        let c: Vec<f64> =
            mat(st, "c").map_or(vec![0.0; x0.len()], |c| c.into_iter().flatten().collect());
        let next: Vec<f64> = mul(&a, &x[k])
            .iter()
            .zip(mul(&b, &u[k]))
            .zip(&c)
            .map(|((a, b), c)| a + b + c)
            .collect();
        for (got, want) in x[k + 1].iter().zip(&next) {
            assert!(
                (got - want).abs() <= 1e-9 * (1.0 + want.abs()),
                "{path}: step {k}"
            );
        }
        let q = mat(st, "Q").unwrap();
        let r = mat(st, "R").unwrap();
        cost += 0.5 * dot(&x[k], &mul(&q, &x[k])) + 0.5 * dot(&u[k], &mul(&r, &u[k]));
        if let Some(s) = mat(st, "S") {
            cost += dot(&x[k], &mul(&s, &u[k]));
        }
        if let Some(q_lin) = mat(st, "q") {
            cost += dot(&q_lin.into_iter().flatten().collect::<Vec<_>>(), &x[k]);
        }
        if let Some(r_lin) = mat(st, "r") {
            cost += dot(&r_lin.into_iter().flatten().collect::<Vec<_>>(), &u[k]);
        }
    }
    let xn = &x[u.len()];
    let t = &p["terminal"];
    cost += 0.5 * dot(xn, &mul(&rows(&t["Q"]), xn));
    if !t["q"].is_null() {
        cost += dot(&rows(&t["q"]).into_iter().flatten().collect::<Vec<_>>(), xn);
    }
    let j = answer["cost"].as_f64().unwrap();
    assert!(
        (j - cost).abs() <= 1e-8 * (1.0 + cost.abs()),
        "{path}: cost {j} vs {cost}"
    );
    if let Some(eq) = t.get("equality").filter(|e| !e.is_null()) {
        let d: Vec<f64> = rows(&eq["d"]).into_iter().flatten().collect();
        for (got, want) in mul(&rows(&eq["C"]), xn).iter().zip(&d) {
            assert!((got - want).abs() < 1e-8, "{path}: C x(N) = d");
        }
    }
    match p["u_bounds"]["kind"].as_str() {
        Some("ball") => {
            let radius = p["u_bounds"]["radius"].as_f64().unwrap();
            assert!(
                u.iter().all(|uk| dot(uk, uk).sqrt() <= radius + 1e-9),
                "{path}: ball"
            );
        }
        Some("box") => {
            let lo: Vec<f64> = rows(&p["u_bounds"]["lower"])
                .into_iter()
                .flatten()
                .collect();
            let hi: Vec<f64> = rows(&p["u_bounds"]["upper"])
                .into_iter()
                .flatten()
                .collect();
            for uk in &u {
                for ((x, l), h) in uk.iter().zip(&lo).zip(&hi) {
                    assert!(*l - 1e-9 <= *x && *x <= *h + 1e-9, "{path}: box");
                }
            }
        }
        _ => {}
    }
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
            check_answer(&file(name), &v);
        } else {
            assert!(v["error"].is_string());
            // The last iterate of an unsolved problem has no meaningful cost.
            assert!(v["cost"].is_null(), "{name}: {v}");
        }
    }
}

/// A horizon inside `MAX_HORIZON` whose solver would need more memory than the budget is
/// refused before any allocation, with the estimate in the message; a larger budget admits a
/// problem the default refuses (checked by the estimate alone, without solving it).
#[test]
fn a_horizon_beyond_the_memory_budget_is_refused_with_the_estimate() {
    let dir = std::env::temp_dir().join(format!("ocp-lq-budget-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("long.json");
    let text = std::fs::read_to_string(file("point-mass-ball.json")).unwrap();
    let mut p: serde_json::Value = serde_json::from_str(&text).unwrap();
    p["horizon"] = serde_json::json!(10_000_000);
    std::fs::write(&path, p.to_string()).unwrap();
    let (v, c) = solve::run(path.to_str().unwrap());
    assert_eq!((v["status"].as_str(), c), (Some("invalid"), 2), "{v}");
    let msg = v["error"].as_str().unwrap();
    let need = ocp_lq::Solver::workspace_bytes(
        ocp_lq::nalgebra::Dyn(6),
        ocp_lq::nalgebra::Dyn(3),
        10_000_000,
        6,
    );
    assert!(need > solve::DEFAULT_BUDGET, "{need}");
    let gib = format!("{:.2} GiB", need as f64 / f64::from(1_u32 << 30));
    assert!(
        msg.contains(&gib) && msg.contains("--memory-budget"),
        "{msg}"
    );
    // A tiny budget refuses even the shipped problem; the default admits it.
    let (v, c) = solve::run_within(&file("point-mass-ball.json"), 1000);
    assert_eq!((v["status"].as_str(), c), (Some("invalid"), 2), "{v}");
    assert_eq!(solve::run(&file("point-mass-ball.json")).1, 0);
    std::fs::remove_dir_all(&dir).unwrap();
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
