//! The offline commands in a world that moves (docs/method.md section 13.8): `plan` plans
//! against the obstacles at their poses at the plan's times, `track` reports the flight's
//! clearance to them, `check` says what the theorem covers, `export` keeps a mission clear of
//! where they can be. Every clearance here is recomputed independently of the fields: each
//! obstacle's shape at rest ([`apf_field::Obstacle::proximity`]) moved by its
//! [`apf_field::Motion`], sampled finely along the plan.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use serde_json::Value;

use crate::common::{root, run, shipped};

/// The shipped scenarios with an obstacle that moves, appears or vanishes.
fn moving_scenes() -> Vec<PathBuf> {
    let v: Vec<PathBuf> = shipped()
        .into_iter()
        .filter(|f| {
            let sc = apfplan::scenario::load(f).expect("loads");
            !apfplan::timed::movers(&sc).is_empty()
        })
        .collect();
    assert!(v.len() >= 6, "the shipped moving scenes: {v:?}");
    v
}

/// The rows `(t, p)` of a plan CSV.
fn plan_rows(path: &Path) -> Vec<(f64, Vector3<f64>)> {
    let text = std::fs::read_to_string(path).expect("the plan CSV");
    let mut lines = text.lines();
    assert!(lines.next().expect("a header").starts_with("k,t,x,y,z,"));
    lines
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|x| x.parse().expect("a number")).collect();
            (f[1], Vector3::new(f[2], f[3], f[4]))
        })
        .collect()
}

/// The signed distance from `p` to obstacle `i` of `sc` at its true pose at `t`; `None` while
/// it does not exist.
fn true_distance(
    sc: &apfplan::scenario::Scenario,
    i: usize,
    t: f64,
    p: &Vector3<f64>,
) -> Option<f64> {
    let m = &sc.obstacles[i].motion;
    m.present(t).then(|| {
        sc.field().obstacles()[i]
            .proximity(&(p - m.displacement(t)))
            .signed_distance
    })
}

/// The smallest distance of the plan `rows` to the obstacles `which` at their true poses,
/// sampled 50 times per segment (linearly in place and time), and its time.
fn sampled_min(
    sc: &apfplan::scenario::Scenario,
    which: &[usize],
    rows: &[(f64, Vector3<f64>)],
) -> (f64, f64) {
    let mut best = (f64::INFINITY, f64::NAN);
    for w in rows.windows(2) {
        let ((t0, a), (t1, b)) = (w[0], w[1]);
        for s in 0..=50 {
            let f = f64::from(s) / 50.0;
            let (t, p) = (t0 + (t1 - t0) * f, a + (b - a) * f);
            for &i in which {
                if let Some(d) = true_distance(sc, i, t, &p)
                    && d < best.0
                {
                    best = (d, t);
                }
            }
        }
    }
    best
}

/// Runs `apfplan COMMAND FILE --out DIR --json EXTRA..`, which must succeed; returns its
/// stderr and the summary it printed.
fn run_json(command: &str, file: &Path, dir: &Path, extra: &[&str]) -> (String, Value) {
    let mut args = vec![
        command,
        file.to_str().expect("utf-8"),
        "--out",
        dir.to_str().expect("utf-8"),
        "--json",
    ];
    args.extend_from_slice(extra);
    let r = run(&root(), &args);
    assert_eq!(r.code, 0, "{}: {}", file.display(), r.stderr);
    (
        r.stderr,
        serde_json::from_str(&r.stdout).expect("JSON on stdout"),
    )
}

/// Runs `apfplan plan FILE --method METHOD --json` into a temporary folder; returns the
/// summary and the rows of the run's CSV.
fn plan(file: &Path, method: &str) -> (Value, Vec<(f64, Vector3<f64>)>) {
    let out = tempfile::tempdir().expect("tempdir");
    let dir = out.path().join("o");
    let (_, summary) = run_json("plan", file, &dir, &["--method", method, "--quiet"]);
    let name = summary["runs"][0]["method"].as_str().expect("a method");
    let rows = plan_rows(&dir.join(format!("{name}.csv")));
    (summary, rows)
}

/// One scene, one method: the plan arrives, clears every moving obstacle at its true pose
/// (sampled 50 times a step), and its summary's closest approach is the sampled one within
/// the sampling's reach.
fn clears_every_mover(file: &Path, method: &str) {
    let sc = apfplan::scenario::load(file).expect("loads");
    let movers = apfplan::timed::movers(&sc);
    let (summary, rows) = plan(file, method);
    let r = &summary["runs"][0];
    assert_eq!(
        r["status"].as_str(),
        Some("arrived"),
        "{} {method}",
        sc.name
    );
    let (d, t) = sampled_min(&sc, &movers, &rows);
    assert!(
        d > 0.0,
        "{} {method}: {d} m from a mover at t = {t} s",
        sc.name
    );
    let m = &r["moving"];
    assert_eq!(m["obstacles"].as_u64(), Some(movers.len() as u64));
    let reported = m["min_clearance_m"].as_f64().expect("a clearance");
    let bound = m["min_clearance_bound_m"].as_f64().expect("a bound");
    assert!(bound <= d + 1e-9, "{} {method}: {bound} > {d}", sc.name);
    assert!(
        (reported - d).abs() <= 0.25,
        "{} {method}: reported {reported}, sampled {d}",
        sc.name
    );
}

#[test]
fn improved_and_auto_plans_clear_every_mover_at_its_true_pose() {
    let files = moving_scenes();
    std::thread::scope(|s| {
        for file in &files {
            for method in ["improved", "auto"] {
                s.spawn(move || clears_every_mover(file, method));
            }
        }
    });
}

/// The reactive APF flies down the street canyon into the oncoming aircraft: the plan stops
/// `collided`, its reason naming the aircraft and the time, and its closest approach is
/// inside it, as sampled against the aircraft's true motion.
#[test]
fn a_plan_that_meets_a_mover_is_reported_so() {
    let file = root().join("scenarios/moving-head-on.toml");
    let sc = apfplan::scenario::load(&file).expect("loads");
    let (summary, rows) = plan(&file, "traditional");
    let r = &summary["runs"][0];
    assert_eq!(r["status"].as_str(), Some("collided"), "{r}");
    let reason = r["reason"].as_str().expect("a reason");
    assert!(
        reason.contains("(oncoming)") && reason.contains(" at t = "),
        "{reason}"
    );
    let m = &r["moving"];
    assert_eq!(m["obstacle"].as_str(), Some("oncoming"));
    let reported = m["min_clearance_m"].as_f64().expect("a clearance");
    let movers = apfplan::timed::movers(&sc);
    let (d, t) = sampled_min(&sc, &movers, &rows);
    assert!(
        d < 0.0 && reported < 0.0,
        "{d} at {t} s, reported {reported}"
    );
    assert!((reported - d).abs() <= 0.25, "{reported} vs {d}");
}

/// `moving-crossing` with the truck frozen where it is written: its plan is another one, and
/// flown at its times against the truck's true motion it comes closer to the truck than the
/// plan made with the motion (which clears it); the motions are not ignored.
#[test]
fn a_crossing_mover_changes_the_plan() {
    let file = root().join("scenarios/moving-crossing.toml");
    let text = std::fs::read_to_string(&file).expect("reads");
    let frozen_text = text.replace("motion = { velocity = [0.0, 4.0, 0.0] }\n", "");
    assert_ne!(frozen_text, text, "the truck's motion line is removed");
    let dir = tempfile::tempdir().expect("tempdir");
    let frozen = dir.path().join("frozen.toml");
    std::fs::write(&frozen, frozen_text).expect("writes");
    let sc = apfplan::scenario::load(&file).expect("loads");
    let (_, moving_rows) = plan(&file, "improved");
    let (frozen_summary, frozen_rows) = plan(&frozen, "improved");
    assert!(frozen_summary["runs"][0].get("moving").is_none());
    assert_ne!(moving_rows, frozen_rows);
    let (d_moving, _) = sampled_min(&sc, &[0], &moving_rows);
    let (d_frozen, t_frozen) = sampled_min(&sc, &[0], &frozen_rows);
    assert!(d_moving > 0.0, "{d_moving}");
    assert!(
        d_frozen < d_moving,
        "the frozen plan passes {d_frozen} m from the moving truck at t = {t_frozen} s, the \
         moving one {d_moving} m"
    );
}

/// `track` on a moving scene: the flight's clearance to every obstacle at its true pose is
/// reported, at most the clearance at the recorded rows of `track.csv` (recomputed here)
/// and within their spacing of it; a still scene has no such figure.
#[test]
fn track_reports_the_clearance_to_the_movers_at_the_tracked_times() {
    let file = root().join("scenarios/moving-crossing.toml");
    let sc = apfplan::scenario::load(&file).expect("loads");
    let out = tempfile::tempdir().expect("tempdir");
    let dir = out.path().join("o");
    let (stderr, summary) = run_json("track", &file, &dir, &[]);
    let m = &summary["tracking"]["moving"];
    let reported = m["min_clearance_m"].as_f64().expect("a clearance");
    assert!(m["collided_with"].is_null(), "{m}");
    assert!(reported > 0.0, "{reported}");
    let text = std::fs::read_to_string(dir.join("track.csv")).expect("track.csv");
    let mut rows_min = f64::INFINITY;
    for line in text.lines().skip(1) {
        let f: Vec<f64> = line
            .split(',')
            .map(|x| x.parse().expect("a number"))
            .collect();
        let p = Vector3::new(f[4], f[5], f[6]);
        for i in 0..sc.obstacles.len() {
            if let Some(d) = true_distance(&sc, i, f[0], &p) {
                rows_min = rows_min.min(d - sc.vehicle.radius);
            }
        }
    }
    assert!(reported <= rows_min + 1e-9, "{reported} > {rows_min}");
    // Between rows 0.1 s apart the vehicle (< 7 m/s) and the truck (4 m/s) close in by less
    // than 1.1 m.
    assert!(reported >= rows_min - 1.1, "{reported} vs {rows_min}");
    assert!(stderr.contains("tracking: clearance to every obstacle at its true pose"));
    let still = root().join("scenarios/paper-example1-b.toml");
    let (_, summary) = run_json("track", &still, &out.path().join("still"), &["--quiet"]);
    assert!(summary["tracking"].get("moving").is_none());
    assert!(summary["runs"][0].get("moving").is_none());
}

/// Runs `apfplan export FILE --format qgc-plan --json` into a temporary folder; returns the
/// run and the file when written.
fn export(file: &Path) -> (crate::common::Run, Option<String>) {
    let out = tempfile::tempdir().expect("tempdir");
    let target = out.path().join("mission.plan");
    let r = run(
        &root(),
        &[
            "export",
            file.to_str().expect("utf-8"),
            "--format",
            "qgc-plan",
            "--out",
            target.to_str().expect("utf-8"),
            "--json",
        ],
    );
    (r, std::fs::read_to_string(&target).ok())
}

/// The crossing truck's plan clears it (it passes after the truck left), but its mission
/// would cross the truck's path at whatever time it is flown: refused with exit 3, nothing
/// written. The same scene with the truck driving parallel to the route, 150 m aside: the
/// mission is written and keeps the margin from the truck at every time it is anywhere.
#[test]
fn export_refuses_a_mission_across_a_movers_path_and_writes_one_clear_of_it() {
    let file = root().join("scenarios/moving-crossing.toml");
    let (r, text) = export(&file);
    assert_eq!(r.code, 3, "{}", r.stderr);
    assert!(text.is_none(), "no mission file");
    assert!(
        r.stderr
            .contains("from where obstacle[0] `truck` moves (the box it sweeps from t = 0 on)"),
        "{}",
        r.stderr
    );
    let e: Value = serde_json::from_str(&r.stdout).expect("an error object");
    assert_eq!(e["error"]["kind"].as_str(), Some("unflyable"));

    let parallel = std::fs::read_to_string(&file)
        .expect("reads")
        .replace(
            "center = [200.0, -196.0, 20.0]",
            "center = [0.0, -150.0, 20.0]",
        )
        .replace("velocity = [0.0, 4.0, 0.0]", "velocity = [4.0, 0.0, 0.0]");
    let dir = tempfile::tempdir().expect("tempdir");
    let scene = dir.path().join("parallel.toml");
    std::fs::write(&scene, parallel).expect("writes");
    let (r, text) = export(&scene);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let report: Value = serde_json::from_str(&r.stdout).expect("the report");
    assert_eq!(report["moving_obstacles"].as_u64(), Some(1));
    let sc = apfplan::scenario::load(&scene).expect("loads");
    let m = mission::qgc_plan::parse_plan(&text.expect("written")).expect("parses");
    let frame = sc.geo.as_ref().expect("[geo]").frame;
    let flown = m.flown_path_local(&frame).expect("flown");
    // Every leg, sampled every metre, against the truck at every second of 200 s.
    for w in flown.windows(2) {
        let length = (w[1] - w[0]).norm();
        let mut points = vec![w[1]];
        let mut s = 0.0;
        while s < length {
            points.push(w[0] + (w[1] - w[0]) * (s / length));
            s += 1.0;
        }
        for k in 0..=200 {
            let t = f64::from(k);
            for p in &points {
                let d = true_distance(&sc, 0, t, p).expect("present");
                assert!(d >= 2.0, "{d} m from the truck at t = {t} s at {p:?}");
            }
        }
    }
    // A still scene's report has no such key.
    let (r, _) = export(&root().join("scenarios/paper-example1-b.toml"));
    assert_eq!(r.code, 0, "{}", r.stderr);
    let report: Value = serde_json::from_str(&r.stdout).expect("the report");
    assert!(report.get("moving_obstacles").is_none());
}

/// `check` on a moving scene says what the theorem covers: its moving obstacles, the plans'
/// time span, and `C1` of the swept zones at least `C1` at rest.
#[test]
fn check_says_what_the_theorem_covers_with_moving_obstacles() {
    let file = root().join("scenarios/moving-crossing.toml");
    let sc = apfplan::scenario::load(&file).expect("loads");
    let r = run(&root(), &["check", file.to_str().expect("utf-8"), "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let j: Value = serde_json::from_str(&r.stdout).expect("JSON");
    let m = &j["moving"];
    assert_eq!(m["obstacles"].as_u64(), Some(1));
    let steps = f64::from(u32::try_from(sc.planner.max_steps).expect("steps"));
    assert_eq!(m["horizon_s"].as_f64(), Some(steps * sc.planner.dt));
    let c1 = j["theorem"]["c1_n"].as_f64().expect("C1");
    assert!(c1 >= m["c1_at_rest_n"].as_f64().expect("C1 at rest"));
    assert!(
        m["covers"]
            .as_str()
            .expect("words")
            .contains("swept over the plans' times"),
        "{m}"
    );
}

/// A swarm planned by priority meets the scenario's movers at their poses at its times, as a
/// single plan does: a ball crossing UAV `a`'s line at the moment `a` gets there (planned
/// against the ball where it is written, `a` flew through it, 0.9 m deep at a sample).
#[test]
fn a_swarm_plans_against_the_obstacles_motions() {
    const SCENE: &str = r#"name = "swarm-mover"

[space]
min = [-50.0, -100.0, 0.0]
max = [250.0, 150.0, 80.0]

[swarm]
separation = 2.0

[[uav]]
name = "a"
start = [0.0, 0.0, 30.0]
target = [200.0, 0.0, 30.0]

[[uav]]
name = "b"
start = [0.0, 60.0, 30.0]
target = [200.0, 60.0, 30.0]

[[obstacle]]
name = "truck"
kind = "ball"
center = [100.0, 100.0, 30.0]
radius = 6.0
motion = { velocity = [0.0, -4.0, 0.0] }
"#;
    let dir = tempfile::tempdir().expect("a temporary folder");
    let file = dir.path().join("swarm-mover.toml");
    std::fs::write(&file, SCENE).expect("writable");
    let out = dir.path().join("out");
    let r = run(
        dir.path(),
        &[
            "plan",
            file.to_str().expect("utf-8"),
            "--out",
            out.to_str().expect("utf-8"),
            "--quiet",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let sc = apfplan::scenario::load(&file).expect("loads");
    for uav in ["a", "b"] {
        let rows = plan_rows(&out.join(uav).join("improved.csv"));
        let (d, t) = sampled_min(&sc, &[0], &rows);
        assert!(d > 0.0, "{uav} meets the truck: {d} m at {t} s");
    }
}

/// The marked times `t = X s` in a top view's legend.
fn marked_times(svg: &str) -> Vec<f64> {
    svg.split("t = ")
        .skip(1)
        .filter_map(|rest| rest.split(" s").next()?.trim().parse().ok())
        .collect()
}

/// `plan-top.svg` draws a moving obstacle along its track with its footprint at five times
/// spread over the longest plan, and the plans where they are then; a scene where nothing
/// moves draws neither (its obstacles where they are written).
#[test]
fn the_plan_top_view_draws_the_movers_where_they_are_at_marked_times() {
    let file = root().join("scenarios/moving-crossing.toml");
    let text = std::fs::read_to_string(&file).expect("reads");
    let frozen_text = text.replace("motion = { velocity = [0.0, 4.0, 0.0] }\n", "");
    let dir = tempfile::tempdir().expect("tempdir");
    let frozen = dir.path().join("frozen.toml");
    std::fs::write(&frozen, frozen_text).expect("writes");
    let top = |scene: &Path, out: &str| -> (String, f64) {
        let out = dir.path().join(out);
        let (_, summary) = run_json("plan", scene, &out, &["--quiet"]);
        let mut t_end = 0.0_f64;
        for r in summary["runs"].as_array().expect("runs") {
            let name = r["method"].as_str().expect("a method");
            let rows = plan_rows(&out.join(format!("{name}.csv")));
            t_end = t_end.max(rows.last().expect("a row").0);
        }
        (
            std::fs::read_to_string(out.join("plan-top.svg")).expect("plan-top.svg"),
            t_end,
        )
    };
    let legend = "moving obstacle: track, footprint at a marked time";
    let (svg, t_end) = top(&file, "moving");
    assert!(svg.contains(legend), "the movers' legend entry");
    let marks = marked_times(&svg);
    assert_eq!(marks.len(), 5, "{marks:?}");
    assert!(marks[0].abs() < 1e-9, "{marks:?}");
    assert!(
        (marks[4] - t_end).abs() <= 0.05,
        "{marks:?} against {t_end}"
    );
    let (still, _) = top(&frozen, "frozen");
    assert!(!still.contains(legend), "nothing moves in the frozen scene");
    assert!(marked_times(&still).is_empty());
}
