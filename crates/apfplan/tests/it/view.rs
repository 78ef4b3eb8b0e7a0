//! `apfplan view` and `--view`: the page is written with the run or beside it, the same either
//! way, and it carries the run's data exactly (the browser test, `tests/browser`, opens it).

use std::path::Path;

use crate::common::{root, run};

/// The JSON document embedded in a page.
fn embedded(html: &str) -> serde_json::Value {
    let open = "<script type=\"application/json\" id=\"apfplan-data\">";
    let start = html.find(open).expect("the data element") + open.len();
    let len = html[start..].find("</script>").expect("its end");
    serde_json::from_str(&html[start..start + len]).expect("valid JSON")
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The positions of a plan CSV's rows (`k,t,x,y,z,...`).
fn csv_positions(text: &str) -> Vec<[f64; 3]> {
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|x| x.parse().expect("a number")).collect();
            [f[2], f[3], f[4]]
        })
        .collect()
}

#[test]
fn plan_view_writes_the_page_and_view_rewrites_it_byte_for_byte() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("b");
    let out_s = out.to_str().expect("utf-8");
    let r = run(dir.path(), &["plan", "--view", "--out", out_s, "--quiet"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let written = read(&out.join("view.html"));
    assert!(written.starts_with("<!doctype html>"));
    // The same page again from the files on disk (summary.json names the built-in default).
    std::fs::remove_file(out.join("view.html")).expect("remove");
    let r = run(dir.path(), &["view", out_s, "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let report: serde_json::Value = serde_json::from_str(&r.stdout).expect("JSON on stdout");
    assert_eq!(
        report["plans"],
        serde_json::json!(["traditional", "improved"])
    );
    assert_eq!(report["obstacles"], 8);
    assert_eq!(read(&out.join("view.html")), written);
    // The page is one of the run's files: the next run into the folder replaces it.
    let r = run(dir.path(), &["plan", "--out", out_s, "--quiet"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(!out.join("view.html").exists());
}

#[test]
fn the_page_carries_every_plan_sample_and_the_scene() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scenario = root().join("scenarios/paper-example1-a.toml");
    let out = dir.path().join("a");
    let r = run(
        dir.path(),
        &[
            "plan",
            scenario.to_str().expect("utf-8"),
            "--view",
            "--out",
            out.to_str().expect("utf-8"),
            "--quiet",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let data = embedded(&read(&out.join("view.html")));
    assert_eq!(data["scenario"], "paper-example1-a");
    let sc = apfplan::scenario::load(&scenario).expect("shipped");
    let names: Vec<&str> = data["obstacles"]
        .as_array()
        .expect("a list")
        .iter()
        .map(|o| o["name"].as_str().expect("a name"))
        .collect();
    let expected: Vec<&str> = sc.obstacles.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, expected);
    for plan in data["plans"].as_array().expect("a list") {
        let method = plan["method"].as_str().expect("a method");
        let csv = csv_positions(&read(&out.join(format!("{method}.csv"))));
        let shown: Vec<[f64; 3]> = serde_json::from_value(plan["p"].clone()).expect("positions");
        // Exactly: both are the shortest round-trip text of the same numbers.
        assert_eq!(shown.len(), csv.len(), "{method}");
        for (a, b) in shown.iter().zip(&csv) {
            assert!(
                a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()),
                "{method}: {a:?} {b:?}"
            );
        }
        let arrived = plan["status"] == "arrived";
        assert_eq!(plan["end"].is_null(), arrived, "{method}");
    }
    assert_eq!(data["ground"]["kind"], "plane");
}

#[test]
fn track_view_carries_the_flown_path() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("t");
    let r = run(
        dir.path(),
        &[
            "track",
            "--view",
            "--out",
            out.to_str().expect("utf-8"),
            "--quiet",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let data = embedded(&read(&out.join("view.html")));
    let uavs = data["uavs"].as_array().expect("a list");
    assert_eq!(uavs.len(), 1);
    assert_eq!(uavs[0]["name"], "quadrotor");
    let rows = read(&out.join("track.csv")).lines().count() - 1;
    assert_eq!(uavs[0]["t"].as_array().expect("times").len(), rows);
    assert_eq!(data["plans"].as_array().expect("a list").len(), 1);
}

#[test]
fn view_refuses_a_folder_it_cannot_read_with_exit_2() {
    let dir = tempfile::tempdir().expect("tempdir");
    // No summary.json.
    let r = run(dir.path(), &["view", "."]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("holds no summary.json"), "{}", r.stderr);
    // A run of another scenario than the built-in one needs --scenario, and the right one.
    let scenario = root().join("scenarios/paper-example1-a.toml");
    let out = dir.path().join("a");
    let out_s = out.to_str().expect("utf-8");
    let r = run(
        dir.path(),
        &[
            "plan",
            scenario.to_str().expect("utf-8"),
            "--method",
            "traditional",
            "--out",
            out_s,
            "--quiet",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let r = run(dir.path(), &["view", out_s]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("give its file with --scenario FILE"),
        "{}",
        r.stderr
    );
    let other = root().join("scenarios/paper-example1-b.toml");
    let r = run(
        dir.path(),
        &["view", out_s, "--scenario", other.to_str().expect("utf-8")],
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("is not the one the run planned"),
        "{}",
        r.stderr
    );
    // A damaged CSV is named with its line.
    std::fs::write(out.join("traditional.csv"), "k,t,x\n0,0,zero\n").expect("write");
    let r = run(
        dir.path(),
        &[
            "view",
            out_s,
            "--scenario",
            scenario.to_str().expect("utf-8"),
        ],
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("`traditional.csv` line 1: no column `y`"),
        "{}",
        r.stderr
    );
    assert!(!out.join("view.html").exists());
    let r = run(dir.path(), &["view", "--help"]);
    assert!(r.stdout.contains("Examples:") && r.stdout.contains("apfplan view"));
}
