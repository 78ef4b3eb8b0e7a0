//! The view's loaders on small hand-written run folders.
#![allow(
    clippy::float_cmp,
    reason = "the values read from the files are exact, and so are the interpolations checked"
)]

use std::path::PathBuf;

use super::*;
use crate::scenario::{Source, from_source};

/// A scene with a moving ball `drone-b`, a static cuboid and a convex hull.
fn scene() -> Scenario {
    let text = r#"
name = "movers"
[space]
min = [0.0, 0.0, 0.0]
max = [100.0, 100.0, 50.0]
[mission]
start = [5.0, 5.0, 10.0]
target = [95.0, 95.0, 10.0]
[[obstacle]]
name = "drone-b"
kind = "ball"
center = [50.0, 20.0, 10.0]
radius = 2.0
[[obstacle]]
name = "block"
kind = "cuboid"
center = [50.0, 60.0, 10.0]
half_extents = [5.0, 5.0, 10.0]
[[obstacle]]
name = "hull"
kind = "convex"
points = [[20.0, 70.0, 0.0], [30.0, 70.0, 0.0], [25.0, 80.0, 0.0], [25.0, 75.0, 15.0]]
"#;
    from_source(Source {
        file: "movers.toml".into(),
        dir: PathBuf::from("."),
        text: text.into(),
    })
    .expect("a valid scene")
}

fn file(name: &str, text: &str) -> OutputFile {
    OutputFile::text(name, text.to_owned())
}

const SUMMARY: &str = r#"{"scenario": "movers", "runs": []}"#;

const FLY: &str = "t,x,y,z,vx,vy,vz,ux,uy,uz,clearance\n\
0,5,5,10,1,0,0,0,0,0,3\n\
0.5,5.5,5,10,1,0,0,0.1,0,0,3\n\
1.5,6.5,5.25,10,1,0.25,0,0,0.2,0,3\n";

const OBSTACLES: &str = "t,name,x,y,z\n\
0,drone-b,50,20,10\n\
1,drone-b,48,21,10\n\
2,drone-b,46,22,11\n";

#[test]
fn fly_and_obstacles_csv_become_a_uav_and_a_mover() {
    let sc = scene();
    let files = [
        file("summary.json", SUMMARY),
        file("fly.csv", FLY),
        file("obstacles.csv", OBSTACLES),
    ];
    let v = ViewData::from_files(&sc, &files).expect("a moving world's files");
    assert_eq!(v.uavs.len(), 1);
    let u = &v.uavs[0];
    assert_eq!(u.name, "uav");
    assert_eq!(u.t, vec![0.0, 0.5, 1.5]);
    assert_eq!(u.p[2], [6.5, 5.25, 10.0]);
    assert_eq!(u.v.as_ref().map(|v| v[2]), Some([1.0, 0.25, 0.0]));
    assert_eq!(u.u.as_ref().map(|u| u[1]), Some([0.1, 0.0, 0.0]));
    assert_eq!(u.clearance, None, "no static clearance in a moving world");
    // The moving ball leaves the static obstacles; its shape is relative to its first centre.
    let names: Vec<&str> = v.obstacles.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["block", "hull"]);
    assert_eq!(v.movers.len(), 1);
    let m = &v.movers[0];
    assert_eq!(
        (m.name.as_str(), m.t.clone()),
        ("drone-b", vec![0.0, 1.0, 2.0])
    );
    assert_eq!(m.centre[2], [46.0, 22.0, 11.0]);
    assert_eq!(
        m.shape,
        ShapeView::Ball {
            center: [0.0, 0.0, 0.0],
            radius: 2.0
        }
    );
    // One UAV: no closest approach between UAVs.
    assert_eq!(v.closest_approach, None);
}

#[test]
fn fly_csv_without_controls_has_none_and_missing_velocity_is_named() {
    let sc = scene();
    let no_u = "t,x,y,z,vx,vy,vz\n0,1,2,3,0,0,0\n1,2,2,3,1,0,0\n";
    let v = ViewData::from_files(&sc, &[file("summary.json", SUMMARY), file("fly.csv", no_u)])
        .expect("valid");
    assert_eq!(v.uavs[0].u, None);
    let no_v = "t,x,y,z\n0,1,2,3\n";
    let e = ViewData::from_files(&sc, &[file("summary.json", SUMMARY), file("fly.csv", no_v)])
        .expect_err("no velocity");
    assert_eq!(e.to_string(), "`fly.csv` line 1: no column `vx`");
}

#[test]
fn an_obstacles_csv_of_a_world_where_nothing_moves_has_no_mover() {
    let sc = scene();
    let fly = "t,x,y,z,vx,vy,vz\n0,1,2,3,0,0,0\n1,2,2,3,1,0,0\n";
    let v = ViewData::from_files(
        &sc,
        &[
            file("summary.json", SUMMARY),
            file("fly.csv", fly),
            file("obstacles.csv", "t,name,x,y,z\n"),
        ],
    )
    .expect("valid");
    assert!(v.movers.is_empty());
    assert_eq!(v.uavs.len(), 1);
}

#[test]
fn malformed_files_are_named_with_their_line() {
    let sc = scene();
    let cases = [
        (
            "t,name,x,y,z\n0,drone-b,50,20,10\n0,drone-b,50,20,10\n",
            "`obstacles.csv` line 3: time 0 of `drone-b` does not increase",
        ),
        (
            "t,name,x,y,z\n0,drone-b,50,x,10\n",
            "`obstacles.csv` line 2: `x` is not a finite number (y)",
        ),
        (
            "t,name,x,y,z\n0,ghost,50,20,10\n",
            "`obstacles.csv` moves `ghost`, which the scenario has no obstacle of that name for",
        ),
        (
            "t,name,x,y,z\n0,drone-b,50,20\n",
            "`obstacles.csv` line 2: 4 fields, the header has 5",
        ),
    ];
    for (text, message) in cases {
        let e = ViewData::from_files(
            &sc,
            &[file("summary.json", SUMMARY), file("obstacles.csv", text)],
        )
        .expect_err(message);
        assert_eq!(e.to_string(), message);
    }
    let fly = "t,x,y,z,vx,vy,vz\n1,0,0,0,0,0,0\n1,0,0,0,0,0,0\n";
    let e = ViewData::from_files(&sc, &[file("summary.json", SUMMARY), file("fly.csv", fly)])
        .expect_err("time repeats");
    assert_eq!(
        e.to_string(),
        "`fly.csv` line 3: time 1 does not increase on 1"
    );
}

#[test]
fn a_run_needs_its_summary_and_the_csv_of_each_run() {
    let sc = scene();
    let e = ViewData::from_files(&sc, &[]).expect_err("no summary");
    assert_eq!(e.to_string(), "the run's folder has no `summary.json`");
    let summary =
        r#"{"scenario": "movers", "runs": [{"method": "improved", "status": "arrived"}]}"#;
    let e = ViewData::from_files(&sc, &[file("summary.json", summary)]).expect_err("no csv");
    assert_eq!(e.to_string(), "the run's folder has no `improved.csv`");
}

#[test]
fn a_stuck_plan_ends_at_its_last_sample_with_speed_control_and_clearance() {
    let sc = scene();
    let summary = r#"{"scenario": "movers", "runs": [{"method": "traditional", "status": "stuck", "reason": "trapped"}]}"#;
    let csv = "k,t,x,y,z,vx,vy,vz,ax,ay,az,ux,uy,uz\n\
0,0,5,5,10,0,0,0,1,0,0,0,0,0\n\
1,1,6,5,10,3,4,0,0,0,0,0.03,0.04,0\n";
    let v = ViewData::from_files(
        &sc,
        &[file("summary.json", summary), file("traditional.csv", csv)],
    )
    .expect("valid");
    let p = &v.plans[0];
    assert_eq!((p.status.as_str(), p.reason.as_str()), ("stuck", "trapped"));
    assert_eq!(p.end, Some([6.0, 5.0, 10.0]));
    assert_eq!(p.speed, vec![0.0, 5.0]);
    assert!((p.u[1] - 0.05).abs() < 1e-12);
    // No ground; the nearest obstacle to (5, 5, 10) is the ball at (50, 20, 10), radius 2.
    let expected = (45.0f64.hypot(15.0) - 2.0 + 0.0005).floor();
    let c = p.clearance.as_ref().expect("obstacles")[0];
    assert!(
        (c - 45.0f64.hypot(15.0) + 2.0).abs() < 1e-3,
        "{c} {expected}"
    );
}

#[test]
fn the_closest_approach_of_two_uavs_is_found_between_samples() {
    let a = series::UavSeries {
        name: "a".into(),
        t: vec![0.0, 1.0, 2.0],
        p: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
        v: None,
        u: None,
        clearance: None,
        status: None,
        target: None,
    };
    // b passes over a's path at t = 1, 0.5 m above, sampled at t = 0.5 and 1.5 only.
    let b = series::UavSeries {
        name: "b".into(),
        t: vec![0.5, 1.5],
        p: vec![[0.0, 0.0, 0.5], [2.0, 0.0, 0.5]],
        v: None,
        u: None,
        clearance: None,
        status: None,
        target: None,
    };
    let ca = series::closest_approach(&[a, b]).expect("two UAVs");
    assert_eq!((ca.a.as_str(), ca.b.as_str(), ca.t), ("a", "b", 1.0));
    assert!((ca.distance - 0.5).abs() < 1e-12);
    assert_eq!(ca.pb, [1.0, 0.0, 0.5]);
}

#[test]
fn position_at_interpolates_linearly_and_refuses_outside_the_span() {
    let t = [0.0, 1.0, 3.0];
    let p = [[0.0, 0.0, 0.0], [1.0, 2.0, 3.0], [3.0, 2.0, 1.0]];
    assert_eq!(series::position_at(&t, &p, 2.0), Some([2.0, 2.0, 2.0]));
    assert_eq!(series::position_at(&t, &p, 3.0), Some([3.0, 2.0, 1.0]));
    assert_eq!(series::position_at(&t, &p, 0.0), Some([0.0, 0.0, 0.0]));
    assert_eq!(series::position_at(&t, &p, 3.5), None);
}

/// Two UAVs of a swarm crossing in a world with a moving ball, flown (or planned) in the
/// layout of a swarm's output folder.
fn swarm_scene() -> Scenario {
    let text = r#"
name = "pair"
[space]
min = [0.0, 0.0, 0.0]
max = [100.0, 100.0, 50.0]
[sensor]
range = 20.0
[swarm]
separation = 2.0
coordination = "decentralized"
[[uav]]
name = "alpha"
start = [10.0, 50.0, 10.0]
target = [90.0, 50.0, 10.0]
[[uav]]
name = "bravo"
start = [50.0, 10.0, 11.0]
target = [50.0, 90.0, 11.0]
start_time = 2.0
[[obstacle]]
name = "drone-b"
kind = "ball"
center = [50.0, 20.0, 30.0]
radius = 2.0
[[obstacle]]
name = "block"
kind = "cuboid"
center = [20.0, 80.0, 10.0]
half_extents = [5.0, 5.0, 10.0]
"#;
    from_source(Source {
        file: "pair.toml".into(),
        dir: PathBuf::from("."),
        text: text.into(),
    })
    .expect("a valid swarm")
}

/// `fly.csv` of a UAV moving from `a` at `t0` to `b` at `t0 + steps` s, a row a second.
fn straight_flight(a: [f64; 3], b: [f64; 3], t0: f64, steps: u32) -> String {
    use std::fmt::Write as _;
    let mut s = String::from("t,x,y,z,vx,vy,vz,nearest,nearest_clearance_m,replan_ms\n");
    let n = f64::from(steps);
    let v = [0, 1, 2].map(|k| (b[k] - a[k]) / n);
    for i in 0..=steps {
        let f = f64::from(i) / n;
        let p = [0, 1, 2].map(|k| a[k] + f * (b[k] - a[k]));
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},block,3.5,",
            t0 + f64::from(i),
            p[0],
            p[1],
            p[2],
            v[0],
            v[1],
            v[2]
        );
    }
    s
}

const SWARM_SUMMARY_FLY: &str = r#"{"scenario": "pair", "swarm": {"coordination": "decentralized",
 "arrived": 2, "of": 2, "separation_m": 2.0, "min_separation_m": 1.0,
 "pair_at_min": ["alpha", "bravo"], "t_at_min_s": 22.0},
 "uavs": [{"name": "alpha", "status": "arrived"}, {"name": "bravo", "status": "timeout"}]}"#;

#[test]
fn a_flown_swarm_folder_shows_every_uav_in_world_time_and_the_recorded_closest_approach() {
    let sc = swarm_scene();
    // alpha flies east along y = 50 from t = 2 to 42 (its flight held it at its start till
    // then); bravo north along x = 50 from t = 2 to 42, 1 m above: at t = 22 both are at
    // (50, 50), 1 m apart.
    let alpha = straight_flight([10.0, 50.0, 10.0], [90.0, 50.0, 10.0], 2.0, 40);
    let bravo = straight_flight([50.0, 10.0, 11.0], [50.0, 90.0, 11.0], 2.0, 40);
    let files = [
        file("swarm/summary.json", SWARM_SUMMARY_FLY),
        file(
            "alpha/summary.json",
            r#"{"scenario": "pair/alpha", "runs": [], "fly": {"status": "arrived"}}"#,
        ),
        file("alpha/fly.csv", &alpha),
        file(
            "bravo/summary.json",
            r#"{"scenario": "pair/bravo", "runs": [], "fly": {"status": "timeout"}}"#,
        ),
        file("bravo/fly.csv", &bravo),
        file(
            "obstacles.csv",
            "t,name,x,y,z\n0,drone-b,50,20,30\n40,drone-b,50,60,30\n",
        ),
    ];
    let v = ViewData::from_swarm_files(&sc, &files).expect("a flown swarm's folder");
    let names: Vec<&str> = v.uavs.iter().map(|u| u.name.as_str()).collect();
    assert_eq!(names, ["alpha", "bravo"]);
    let b = &v.uavs[1];
    assert_eq!(
        (b.t[0], b.t[40]),
        (2.0, 42.0),
        "fly.csv's times are world times"
    );
    assert_eq!(b.p[20], [50.0, 50.0, 11.0]);
    assert_eq!(b.v.as_ref().map(|v| v[0]), Some([0.0, 2.0, 0.0]));
    assert_eq!(b.status.as_deref(), Some("timeout"));
    assert_eq!(b.target, Some([50.0, 90.0, 11.0]));
    assert_eq!(b.clearance, None, "no static clearance in a moving world");
    // The ball moves: a mover, not a static obstacle; each flown UAV has its sensor range.
    assert_eq!(v.movers.len(), 1);
    let statics: Vec<&str> = v.obstacles.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(statics, ["block"]);
    assert_eq!(v.sensor_range, Some(20.0));
    let sw = v.swarm.as_ref().expect("a swarm");
    assert_eq!(
        (
            sw.coordination.as_str(),
            sw.separation_m,
            sw.arrived,
            sw.flown
        ),
        ("decentralized", 2.0, Some(2), true)
    );
    // The recorded pair and time, at the files' positions; the view's own exact computation
    // finds the same.
    let ca = v.closest_approach.as_ref().expect("two UAVs");
    assert_eq!(
        (ca.a.as_str(), ca.b.as_str(), ca.t),
        ("alpha", "bravo", 22.0)
    );
    assert_eq!((ca.pa, ca.pb), ([50.0, 50.0, 10.0], [50.0, 50.0, 11.0]));
    assert!((ca.distance - 1.0).abs() < 1e-12, "{ca:?}");
    let c = sw.computed.as_ref().expect("computed");
    assert_eq!((c.a.as_str(), c.b.as_str()), ("alpha", "bravo"));
    assert!(
        (c.t - 22.0).abs() < 1e-9 && (c.distance - 1.0).abs() < 1e-9,
        "{c:?}"
    );
}

#[test]
fn a_planned_swarm_folder_puts_each_plan_at_its_start_time_plus_delay() {
    let sc = swarm_scene();
    let plan = "k,t,x,y,z,vx,vy,vz,ax,ay,az,ux,uy,uz\n\
0,0,50,10,11,0,0,0,0,0,0,0,0,0\n\
1,1,50,12,11,0,2,0,0,0,0,0,0.1,0\n";
    let alpha = "k,t,x,y,z,vx,vy,vz,ax,ay,az,ux,uy,uz\n\
0,0,10,50,10,0,0,0,0,0,0,0,0,0\n\
1,1,12,50,10,2,0,0,0,0,0,0,0,0\n";
    let summary = r#"{"scenario": "pair", "swarm": {"coordination": "priority", "arrived": 1,
      "pair_at_min": ["alpha", "bravo"], "t_at_min_s": 3.0},
      "uavs": [{"name": "alpha", "status": "arrived", "start_time_s": 0.0, "delay_s": 0.0},
               {"name": "bravo", "status": "stuck", "start_time_s": 2.0, "delay_s": 5.0}]}"#;
    let run = |m: &str, st: &str| {
        format!(r#"{{"scenario": "pair/x", "runs": [{{"method": "{m}", "status": "{st}"}}]}}"#)
    };
    let files = [
        file("swarm/summary.json", summary),
        file("alpha/summary.json", &run("improved", "arrived")),
        file("alpha/improved.csv", alpha),
        file("bravo/summary.json", &run("guided", "stuck")),
        file("bravo/guided.csv", plan),
    ];
    let v = ViewData::from_swarm_files(&sc, &files).expect("a planned swarm's folder");
    let b = &v.uavs[1];
    assert_eq!(b.t, vec![7.0, 8.0], "start time 2 s and delay 5 s");
    assert_eq!(b.u.as_ref().map(|u| u[1]), Some([0.0, 0.1, 0.0]));
    assert!(
        b.clearance.is_some(),
        "a plan's clearance from the static scene"
    );
    assert_eq!(v.sensor_range, None, "a plan is not flown");
    assert!(!v.swarm.as_ref().expect("a swarm").flown);
    // At t = 3 alpha holds at its end (12, 50, 10) and bravo waits at its start (50, 10, 11).
    let ca = v.closest_approach.as_ref().expect("two UAVs");
    assert_eq!((ca.pa, ca.pb), ([12.0, 50.0, 10.0], [50.0, 10.0, 11.0]));
    // A folder without a UAV's files, or a summary without its line, is named.
    let e = ViewData::from_swarm_files(&sc, &files[..4]).expect_err("no bravo/guided.csv");
    assert_eq!(e.to_string(), "the run's folder has no `bravo/guided.csv`");
    let short = r#"{"scenario": "pair", "swarm": {}, "uavs": [{"name": "alpha"}]}"#;
    let mut files = files.to_vec();
    files[0] = file("swarm/summary.json", short);
    let e = ViewData::from_swarm_files(&sc, &files).expect_err("no bravo line");
    assert_eq!(
        e.to_string(),
        "`swarm/summary.json` line 0: no line for uav `bravo`"
    );
}
