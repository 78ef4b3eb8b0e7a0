//! `apfplan batch`: the same results on one thread and two, a rerun skipping what
//! `results.csv` holds, shards merged into the unsharded results, a bad scenario or a bad
//! sweep value a row with its error (exit 4), and a sweep value in force in its row.
//!
//! Small and fast on purpose: generated traps planned with the traditional APF (milliseconds
//! each) and one tiny scene for the improved method.

use std::fs;
use std::path::Path;

use crate::common::run;
use crate::generate::generate;

/// A small scene the improved method plans in a fraction of a second, its control saturating
/// at small `u_max`.
const TINY: &str = r#"name = "tiny"

[space]
min = [0.0, 0.0, 0.0]
max = [100.0, 100.0, 50.0]

[vehicle]
u_max = 0.1 # swept by the test

[mission]
start = [10.0, 10.0, 10.0]
target = [40.0, 12.0, 10.0]

[planner]
max_steps = 200
horizon = 15

[[obstacle]]
kind = "ball"
center = [25.0, 11.0, 10.0]
radius = 3.0
"#;

/// `apfplan batch ARGS -q` in `dir`, its exit code checked.
fn batch(dir: &Path, args: &[&str], code: i32) -> String {
    let mut all = vec!["batch"];
    all.extend(args);
    all.push("-q");
    let r = run(dir, &all);
    assert_eq!(r.code, code, "batch {args:?}: {}", r.stderr);
    r.stderr
}

/// The rows of `OUT/results.csv` (header first) as fields, split on commas outside quotes.
fn rows(dir: &Path, out: &str) -> Vec<Vec<String>> {
    let text = fs::read_to_string(dir.join(out).join("results.csv")).expect("results.csv");
    text.lines()
        .map(|l| {
            let mut fields = vec![String::new()];
            let mut quoted = false;
            for c in l.chars() {
                match c {
                    '"' => quoted = !quoted,
                    ',' if !quoted => fields.push(String::new()),
                    c => fields.last_mut().expect("a field").push(c),
                }
            }
            fields
        })
        .collect()
}

/// The rows without the wall-clock `plan_ms` column (the only one that may differ between
/// two runs of the same study).
fn without_time(rows: &[Vec<String>]) -> Vec<Vec<String>> {
    let at = rows[0]
        .iter()
        .position(|h| h == "plan_ms")
        .expect("plan_ms");
    rows.iter()
        .map(|r| {
            let mut r = r.clone();
            r.remove(at);
            r
        })
        .collect()
}

fn column(rows: &[Vec<String>], name: &str) -> usize {
    rows[0].iter().position(|h| h == name).expect(name)
}

#[test]
fn one_thread_and_two_give_the_same_rows_in_the_same_order() {
    let tmp = tempfile::tempdir().expect("tempdir");
    generate(tmp.path(), "trap", "3", "4", "scenes");
    let args = |out: &'static str, jobs: &'static str| {
        [
            "scenes",
            "--method",
            "traditional",
            "--sweep",
            "field.damping=0.2,0.4",
            "--out",
            out,
            "--jobs",
            jobs,
        ]
    };
    batch(tmp.path(), &args("one", "1"), 0);
    batch(tmp.path(), &args("two", "2"), 0);
    let (one, two) = (rows(tmp.path(), "one"), rows(tmp.path(), "two"));
    assert_eq!(one.len(), 1 + 4 * 2);
    assert_eq!(without_time(&one), without_time(&two));
    let job = column(&one, "job");
    let order: Vec<&str> = one[1..].iter().map(|r| r[job].as_str()).collect();
    assert_eq!(order, ["0", "1", "2", "3", "4", "5", "6", "7"]);
    for f in ["summary.md", "arrival.svg", "j-ratio.svg"] {
        assert!(tmp.path().join("one").join(f).is_file(), "no {f}");
    }
}

#[test]
fn a_rerun_skips_the_rows_it_holds_and_runs_a_torn_one_again() {
    let tmp = tempfile::tempdir().expect("tempdir");
    generate(tmp.path(), "trap", "4", "3", "scenes");
    let args = ["batch", "scenes", "--method", "traditional", "--out", "out"];
    batch(tmp.path(), &args[1..], 0);
    let csv = tmp.path().join("out/results.csv");
    let first = fs::read_to_string(&csv).expect("results.csv");
    // Nothing left to run: the file is the same, byte for byte (plan_ms included).
    let r = run(tmp.path(), &args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.contains("3 rows already in"), "{}", r.stderr);
    assert_eq!(fs::read_to_string(&csv).expect("results.csv"), first);
    // A kill mid-row leaves a torn last line: it is left out and that row runs again.
    let torn = &first[..first.len() - 10];
    fs::write(&csv, torn).expect("write");
    let r = run(tmp.path(), &args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.contains("2 rows already in"), "{}", r.stderr);
    let again = fs::read_to_string(&csv).expect("results.csv");
    assert_eq!(again.lines().count(), 4);
    assert_eq!(
        again.lines().take(3).collect::<Vec<_>>(),
        first.lines().take(3).collect::<Vec<_>>(),
        "the held rows are kept as they were"
    );
    // An edited scenario file is a new key: its old row goes, its new one runs.
    let scene = tmp.path().join("scenes/trap-s4-001.toml");
    let mut text = fs::read_to_string(&scene).expect("scene");
    text.push_str("# edited\n");
    fs::write(&scene, text).expect("write");
    let r = run(tmp.path(), &args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.contains("2 rows already in"), "{}", r.stderr);
    assert!(
        r.stderr.contains("dropped 1 row of scenario files changed"),
        "{}",
        r.stderr
    );
    let edited = fs::read_to_string(&csv).expect("results.csv");
    assert_eq!(edited.lines().count(), 4);
    assert_eq!(edited.lines().nth(1), first.lines().nth(1));
    assert_ne!(edited.lines().nth(2), first.lines().nth(2));
    // Another study in the same folder is refused.
    batch(
        tmp.path(),
        &["scenes", "--sweep", "planner.dt=1.0", "--out", "out"],
        2,
    );
}

#[test]
fn shards_merged_are_the_unsharded_results() {
    let tmp = tempfile::tempdir().expect("tempdir");
    generate(tmp.path(), "trap", "5", "3", "scenes");
    let base = [
        "scenes",
        "--method",
        "traditional",
        "--sweep",
        "vehicle.mass=1,2",
    ];
    let with = |extra: &[&str]| -> Vec<String> {
        base.iter().chain(extra).map(|s| (*s).to_owned()).collect()
    };
    let all = with(&["--out", "all"]);
    batch(
        tmp.path(),
        &all.iter().map(String::as_str).collect::<Vec<_>>(),
        0,
    );
    for i in 0..3 {
        let (shard, out) = (format!("{i}/3"), format!("s{i}"));
        let args = with(&["--shard", &shard, "--out", &out]);
        batch(
            tmp.path(),
            &args.iter().map(String::as_str).collect::<Vec<_>>(),
            0,
        );
        assert_eq!(
            rows(tmp.path(), &out).len(),
            1 + 2,
            "shard {i} holds a third"
        );
    }
    batch(
        tmp.path(),
        &["--merge", "s0", "s1", "s2", "--out", "merged"],
        0,
    );
    assert_eq!(
        without_time(&rows(tmp.path(), "merged")),
        without_time(&rows(tmp.path(), "all"))
    );
}

#[test]
fn a_bad_scenario_and_a_bad_sweep_value_are_rows_with_their_error() {
    let tmp = tempfile::tempdir().expect("tempdir");
    generate(tmp.path(), "trap", "6", "2", "scenes");
    fs::write(
        tmp.path().join("scenes/bad.toml"),
        "name = \"bad\"\n[space\n",
    )
    .expect("write");
    let r = run(
        tmp.path(),
        &[
            "batch",
            "scenes",
            "--method",
            "traditional",
            "--sweep",
            "vehicle.u_max=-1,0.2",
            "--out",
            "out",
            "--json",
        ],
    );
    assert_eq!(r.code, 4, "{}", r.stderr);
    assert!(
        r.stdout.contains("\"kind\": \"rows_failed\""),
        "{}",
        r.stdout
    );
    let rows = rows(tmp.path(), "out");
    let (status, reason, point) = (
        column(&rows, "status"),
        column(&rows, "reason"),
        column(&rows, "sweep:vehicle.u_max"),
    );
    assert_eq!(rows.len(), 1 + 3 * 2);
    for row in &rows[1..] {
        let bad_file = row[column(&rows, "scenario")].ends_with("bad.toml");
        if bad_file {
            assert_eq!(row[status], "error");
            assert!(row[reason].contains("bad.toml:2:"), "{}", row[reason]);
        } else if row[point] == "-1" {
            assert_eq!(row[status], "error");
            assert!(row[reason].contains("u_max"), "{}", row[reason]);
        } else {
            assert_ne!(row[status], "error", "{}", row[reason]);
        }
    }
}

#[test]
fn a_swept_u_max_is_the_bound_of_its_rows_control() {
    let tmp = tempfile::tempdir().expect("tempdir");
    fs::write(tmp.path().join("tiny.toml"), TINY).expect("write");
    batch(
        tmp.path(),
        &[
            "tiny.toml",
            "--method",
            "improved",
            "--sweep",
            "vehicle.u_max=0.05,0.5",
            "--out",
            "out",
            "--keep",
        ],
        0,
    );
    let rows = rows(tmp.path(), "out");
    let (u, max_u) = (column(&rows, "u_max"), column(&rows, "max_control_mps2"));
    let got: Vec<(f64, f64)> = rows[1..]
        .iter()
        .map(|r| {
            (
                r[u].parse().expect("u_max"),
                r[max_u].parse().expect("max |u|"),
            )
        })
        .collect();
    assert_eq!(got.len(), 2);
    assert!((got[0].0 - 0.05).abs() < 1e-12 && (got[1].0 - 0.5).abs() < 1e-12);
    for (bound, max) in &got {
        assert!(
            *max <= bound * (1.0 + 1e-9),
            "max |u| {max} above u_max {bound}"
        );
    }
    // The larger bound is used: the plan's control goes beyond the smaller one.
    assert!(got[1].1 > 2.0 * got[0].0, "{got:?}");
    for p in ["tiny-p0-improved.csv", "tiny-p1-improved.csv"] {
        assert!(
            tmp.path().join("out/plans").join(p).is_file(),
            "no plans/{p}"
        );
    }
}

/// A batch plans in the world that moves as `apfplan plan` does: the reactive APF down the
/// street canyon of `moving-head-on` meets the oncoming aircraft, and its row says so (planned
/// against the aircraft where the scenario writes it, it would fly past where it was).
#[test]
fn a_batch_plans_against_the_obstacles_motions() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let scenes = tmp.path().join("scenes");
    fs::create_dir(&scenes).expect("a folder");
    let shipped = crate::common::root().join("scenarios/moving-head-on.toml");
    fs::copy(&shipped, scenes.join("moving-head-on.toml")).expect("copied");
    batch(
        tmp.path(),
        &["scenes", "--method", "traditional", "--out", "out"],
        0,
    );
    let rows = rows(tmp.path(), "out");
    assert_eq!(rows.len(), 2, "{rows:?}");
    let (status, reason) = (column(&rows, "status"), column(&rows, "reason"));
    assert_eq!(rows[1][status], "collided", "{}", rows[1][reason]);
    assert!(
        rows[1][reason].contains("(oncoming)"),
        "{}",
        rows[1][reason]
    );
}
