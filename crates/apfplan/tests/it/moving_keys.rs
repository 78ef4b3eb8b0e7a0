//! The keys of a world that moves: an obstacle's `motion`, `appear` and `vanish`, `[sensor]`
//! and `[fly]`. Good values load into the motion the waypoints describe (centre positions
//! turned into displacements of the written shape); each bad value exits 2 from `check`
//! with `file:line:col` pointing at the offending value.

#![allow(clippy::float_cmp, reason = "the keys are read exactly as written")]

use crate::common::run;
use nalgebra::Vector3;

/// A small scene with `obstacle` (the body of one `[[obstacle]]` table) and `tail`.
fn scene(obstacle: &str, tail: &str) -> String {
    format!(
        r#"name = "moving"
[space]
min = [-50.0, -100.0, 0.0]
max = [250.0, 100.0, 60.0]
[mission]
start = [0.0, 0.0, 20.0]
target = [200.0, 0.0, 20.0]
[ground]
kind = "plane"
{tail}
[[obstacle]]
name = "car"
kind = "ball"
center = [100.0, -50.0, 20.0]
radius = 5.0
{obstacle}
"#
    )
}

fn load(text: &str) -> Result<apfplan::scenario::Scenario, apfplan::scenario::ScenarioError> {
    apfplan::scenario::from_source(apfplan::scenario::Source {
        file: "moving.toml".into(),
        dir: ".".into(),
        text: text.into(),
    })
}

/// `apfplan check` on `text`: exit code and stderr.
fn check(text: &str) -> (i32, String) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    std::fs::write(dir.path().join("moving.toml"), text).expect("writable");
    let r = run(dir.path(), &["check", "moving.toml"]);
    (r.code, r.stderr)
}

/// The line (1-based) of the first occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .expect("the needle is in the scene")
        + 1
}

/// Asserts that `check` refuses `text` (exit 2) with a message holding `says`; its stderr.
fn fails_with(text: &str, says: &str) -> String {
    let (code, stderr) = check(text);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains(says), "`{says}` not in {stderr}");
    stderr
}

/// Asserts that `check` refuses `text` with exit 2 at `moving.toml:LINE:COL` on the line
/// holding `needle`, the column being that of `at` in it, and a message holding `says`.
fn refused(text: &str, needle: &str, at: &str, says: &str) {
    let stderr = fails_with(text, says);
    let line = line_of(text, needle);
    let col = text.lines().nth(line - 1).unwrap().find(at).expect("at") + 1;
    let place = format!("moving.toml:{line}:{col}:");
    assert!(stderr.contains(&place), "{place} not in {stderr}");
}

#[test]
fn a_velocity_moves_the_obstacle_from_where_it_is_written() {
    let sc = load(&scene("motion = { velocity = [0.0, 4.0, 0.0] }", "")).expect("loads");
    let m = &sc.obstacles[0].motion;
    assert!(!m.is_still() && m.is_permanent());
    assert_eq!(m.displacement(10.0), Vector3::new(0.0, 40.0, 0.0));
    assert!((m.max_speed() - 4.0).abs() < 1e-12);
    // Defaults: no sensor, replan at dt, 500 Hz physics, a 100-step window.
    assert!(sc.sensor.is_none());
    assert_eq!(sc.fly.replan_period, sc.planner.dt);
    assert_eq!(sc.fly.physics_rate, 500.0);
    assert_eq!(sc.fly.window_steps, 100);
    // 3 T + 30 s, T = 200 m at k_a / mu = 5 m/s.
    assert!(
        (sc.fly.max_time - 150.0).abs() < 1e-9,
        "{}",
        sc.fly.max_time
    );
}

#[test]
fn waypoints_give_the_centre_and_repeat_as_asked() {
    let text = scene(
        "motion = { waypoints = [[0.0, 100.0, -50.0, 20.0], [10.0, 100.0, 50.0, 20.0]], repeat = \"bounce\" }\nappear = 2.0\nvanish = 30.0",
        "[sensor]\nrange = 50.0\nrate = 10.0\n[fly]\nreplan_period = 0.5\nphysics_rate = 1000.0\nmax_time = 90.0\nwindow_steps = 40",
    );
    let sc = load(&text).expect("loads");
    let m = &sc.obstacles[0].motion;
    // The centre is at the waypoint: the displacement is waypoint - written centre.
    assert_eq!(m.displacement(0.0), Vector3::zeros());
    assert!((m.displacement(5.0) - Vector3::new(0.0, 50.0, 0.0)).norm() < 1e-9);
    // Bounce: back at the start after two legs.
    assert!((m.displacement(20.0) - Vector3::zeros()).norm() < 1e-9);
    assert!(!m.present(1.9) && m.present(2.0) && !m.present(30.0));
    let s = sc.sensor.expect("a sensor");
    assert_eq!((s.range, s.rate), (Some(50.0), Some(10.0)));
    assert_eq!(sc.fly.replan_period, 0.5);
    assert_eq!(sc.fly.physics_rate, 1000.0);
    assert_eq!(sc.fly.max_time, 90.0);
    assert_eq!(sc.fly.window_steps, 40);
}

#[test]
fn a_compound_moves_by_the_centre_of_its_bounding_box() {
    let text = r#"name = "c"
[space]
min = [-50.0, -100.0, 0.0]
max = [250.0, 100.0, 60.0]
[mission]
start = [0.0, 0.0, 20.0]
target = [200.0, 0.0, 20.0]
[[obstacle]]
kind = "compound"
parts = [
  { kind = "cuboid", center = [100.0, 10.0, 20.0], half_extents = [2.0, 2.0, 2.0] },
  { kind = "ball", center = [110.0, 30.0, 20.0], radius = 2.0 },
]
motion = { waypoints = [[0.0, 105.0, 20.0, 20.0], [1.0, 106.0, 20.0, 20.0]] }
"#;
    let sc = load(text).expect("loads");
    // Box: x [98, 112], y [8, 32], z [18, 22]: centre (105, 20, 20).
    let m = &sc.obstacles[0].motion;
    assert!(m.displacement(0.0).norm() < 1e-12);
    assert!((m.displacement(5.0) - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-12);
}

#[test]
fn a_motion_on_the_ground_is_refused() {
    let text = scene("", "motion = { velocity = [1.0, 0.0, 0.0] }");
    refused(
        &text,
        "motion = { velocity = [1.0",
        "{",
        "the ground does not move",
    );
}

#[test]
fn waypoint_times_must_increase() {
    let text = scene(
        "motion = { waypoints = [[0.0, 100.0, -50.0, 20.0], [5.0, 100.0, 0.0, 20.0], [5.0, 100.0, 50.0, 20.0]] }",
        "",
    );
    let stderr = fails_with(&text, "strictly increase");
    let line = line_of(&text, "waypoints");
    let l = text.lines().nth(line - 1).unwrap();
    // The third waypoint's time.
    let col = l.rfind("[5.0").unwrap() + 2;
    assert!(
        stderr.contains(&format!("moving.toml:{line}:{col}:")),
        "{line}:{col} {stderr}"
    );
    assert!(
        stderr.contains("obstacle[0].motion.waypoints[2][0]"),
        "{stderr}"
    );
}

#[test]
fn vanish_must_follow_appear() {
    let text = scene("appear = 10.0\nvanish = 10.0", "");
    refused(
        &text,
        "vanish = 10.0",
        "10.0",
        "must be after appear = 10 s",
    );
}

#[test]
fn a_sensor_range_must_be_positive() {
    for r in ["0.0", "-5.0"] {
        let text = scene("", &format!("[sensor]\nrange = {r}"));
        refused(&text, "range = ", r, "must be > 0");
    }
}

#[test]
fn a_replan_period_must_be_a_whole_number_of_physics_steps() {
    let text = scene("", "[fly]\nreplan_period = 0.0033");
    refused(
        &text,
        "replan_period",
        "0.0033",
        "is not a whole multiple of the physics step",
    );
    // Without the key, the period is dt: the message points at dt.
    let text = scene("", "[planner]\ndt = 0.0031");
    refused(&text, "dt = 0.0031", "0.0031", "the replan period 0.0031 s");
    // And the flag is checked the same way (no place in the file: exit 2).
    let dir = tempfile::tempdir().expect("a temporary folder");
    std::fs::write(dir.path().join("moving.toml"), scene("", "")).expect("writable");
    let r = run(
        dir.path(),
        &["fly", "moving.toml", "--replan-period", "0.0007"],
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("--replan-period 0.0007"), "{}", r.stderr);
}

#[test]
fn a_physics_rate_must_be_a_multiple_of_the_attitude_loop() {
    let text = scene("", "[fly]\nphysics_rate = 750.0");
    refused(&text, "physics_rate", "750.0", "whole multiple of 500 Hz");
}

#[test]
fn a_motion_is_velocity_or_waypoints() {
    let text = scene(
        "motion = { velocity = [1.0, 0.0, 0.0], waypoints = [[0.0, 1.0, 2.0, 3.0]] }",
        "",
    );
    fails_with(&text, "not both");
    let text = scene(
        "motion = { velocity = [1.0, 0.0, 0.0], repeat = \"loop\" }",
        "",
    );
    fails_with(&text, "applies to `waypoints` only");
    let text = scene("motion = { speed = 3.0 }", "");
    fails_with(&text, "unknown field `speed`");
}

/// `[field] velocity_gain` turns on the velocity-aware repulsion with that gain (off by
/// default); a negative, too large or non-number gain exits 2 at the value.
#[test]
fn velocity_gain_sets_the_velocity_aware_repulsion() {
    let plain = load(&scene("", "")).expect("loads");
    assert!(plain.field().velocity_repulsion().is_none());
    let text = scene("", "[field]\nvelocity_gain = 0.5");
    let sc = load(&text).expect("loads");
    assert_eq!(
        sc.field().velocity_repulsion().map(|v| v.gain),
        Some(0.5),
        "the gain as written"
    );
    // Closing in on the ball (its nearest point 5 m ahead) the field pushes back harder with
    // the term; at rest the two fields agree.
    let p = Vector3::new(90.0, -50.0, 20.0);
    let v = Vector3::new(4.0, 0.0, 0.0);
    let (with, without) = (
        sc.field().acceleration_at(&p, &v, 0.0),
        plain.field().acceleration_at(&p, &v, 0.0),
    );
    assert!(with.x < without.x - 1e-6, "{with} against {without}");
    let rest = Vector3::zeros();
    assert_eq!(
        sc.field().acceleration_at(&p, &rest, 0.0),
        plain.field().acceleration_at(&p, &rest, 0.0)
    );
    for bad in ["-0.5", "2000.0", "\"fast\""] {
        let text = scene("", &format!("[field]\nvelocity_gain = {bad}"));
        refused(&text, "velocity_gain", bad, "velocity_gain");
    }
}

/// `fly` flies the velocity-aware field when the scenario asks for it: the flight of the
/// crossing truck changes, and still ends clear of it.
#[test]
fn fly_flies_the_velocity_aware_field() {
    let file = crate::common::root().join("scenarios/moving-crossing.toml");
    let text = std::fs::read_to_string(&file).expect("reads");
    let dir = tempfile::tempdir().expect("a temporary folder");
    let with = text.replacen("[field]\n", "[field]\nvelocity_gain = 0.5\n", 1);
    assert_ne!(
        with, text,
        "the scene has a [field] table to put the key in"
    );
    std::fs::write(dir.path().join("plain.toml"), &text).expect("writes");
    std::fs::write(dir.path().join("with.toml"), &with).expect("writes");
    let fly = |name: &str| -> (serde_json::Value, String) {
        let out = dir.path().join(format!("out-{name}"));
        let r = run(
            dir.path(),
            &[
                "fly",
                &format!("{name}.toml"),
                "--out",
                out.to_str().expect("utf-8"),
                "--json",
                "--quiet",
            ],
        );
        assert_eq!(r.code, 0, "{}", r.stderr);
        let rows = std::fs::read_to_string(out.join("fly.csv")).expect("fly.csv");
        // The flown states, without the wall-clock column.
        let states: String = rows
            .lines()
            .map(|l| l.split(',').take(7).collect::<Vec<_>>().join(","))
            .collect::<Vec<_>>()
            .join("\n");
        (serde_json::from_str(&r.stdout).expect("JSON"), states)
    };
    let (plain, plain_rows) = fly("plain");
    let (aware, aware_rows) = fly("with");
    assert_ne!(plain_rows, aware_rows, "the term changes the flight");
    for j in [&plain, &aware] {
        let f = &j["fly"];
        assert!(
            f["min_clearance_m"].as_f64().expect("a clearance") > 0.0,
            "{f}"
        );
    }
}

/// `check` guarantees nothing with the velocity-aware repulsion (its `C1` bounds the paper's
/// repulsion only) and says why; the same scene without it keeps its verdict.
#[test]
fn check_guarantees_nothing_with_the_velocity_aware_repulsion() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let plain = scene("", "[vehicle]\nu_max = 0.01\n[field]\nepsilon = 1.0");
    let aware = scene(
        "",
        "[vehicle]\nu_max = 0.01\n[field]\nepsilon = 1.0\nvelocity_gain = 0.5",
    );
    let verdict = |text: &str| -> serde_json::Value {
        std::fs::write(dir.path().join("s.toml"), text).expect("writes");
        let r = run(dir.path(), &["check", "s.toml", "--json"]);
        assert_eq!(r.code, 0, "{}", r.stderr);
        serde_json::from_str(&r.stdout).expect("JSON")
    };
    let p = verdict(&plain);
    assert_eq!(p["theorem"]["bounds_guaranteed"], true, "{p}");
    let a = verdict(&aware);
    assert_eq!(a["theorem"]["bounds_guaranteed"], false, "{a}");
    let reason = a["theorem"]["largest_u_max_reason"]
        .as_str()
        .expect("a reason");
    assert!(reason.contains("velocity_gain"), "{reason}");
}
