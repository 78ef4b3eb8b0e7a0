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
