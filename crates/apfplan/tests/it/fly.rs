//! `apfplan fly`: the closed loop against `plan` + `track` in a world that stands still, its
//! determinism, its outputs, the sensor's range, and every shipped moving scene flown online.

use std::path::Path;

use serde_json::Value;

use crate::common::{root, run};

/// A street with two buildings and, in `tail`, whatever a test adds.
fn street(tail: &str) -> String {
    format!(
        r#"name = "street"
[space]
min = [-20.0, -80.0, 0.0]
max = [220.0, 80.0, 60.0]
[mission]
start = [0.0, 0.0, 20.0]
target = [200.0, 5.0, 20.0]
[planner]
dt = 1.0
[[obstacle]]
name = "tower"
kind = "cuboid"
center = [100.0, -12.0, 30.0]
half_extents = [10.0, 10.0, 30.0]
[[obstacle]]
name = "ball"
kind = "ball"
center = [150.0, 30.0, 20.0]
radius = 8.0
{tail}
"#
    )
}

/// Runs `apfplan ARGS --out out` on `text` written as `scene.toml` in `dir`; the summary.
fn fly_in(dir: &Path, text: &str, args: &[&str]) -> Value {
    std::fs::write(dir.join("scene.toml"), text).expect("writable");
    let mut all = vec!["fly", "scene.toml", "--out", "out", "--json"];
    all.extend_from_slice(args);
    let r = run(dir, &all);
    assert_eq!(r.code, 0, "{}", r.stderr);
    serde_json::from_str(&r.stdout).expect("summary JSON")
}

/// The rows of a CSV file, split at commas (no field of these files holds a comma).
fn rows(path: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .expect("the CSV file")
        .lines()
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect()
}

fn num(s: &str) -> f64 {
    s.parse().expect("a number")
}

#[test]
fn in_a_world_that_stands_still_fly_flies_the_plan() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let d = dir.path();
    let text = street("");
    let j = fly_in(d, &text, &[]);
    assert_eq!(j["fly"]["status"], "arrived", "{j}");
    assert_eq!(j["fly"]["mode"], "online");
    // Every period looked again; nothing new was known and the vehicle kept to the plan,
    // so the plan was kept.
    assert_eq!(j["fly"]["replanner"], "whole", "{j}");
    assert!(j["fly"]["replans_kept"].as_u64().expect("kept") > 10, "{j}");
    // The first replan is `plan`'s improved plan, byte for byte.
    let r = run(
        d,
        &["plan", "scene.toml", "--method", "improved", "--out", "p"],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let first = std::fs::read_to_string(d.join("out/improved.csv")).expect("first plan");
    let plan = std::fs::read_to_string(d.join("p/improved.csv")).expect("plan");
    assert_eq!(first, plan, "the first replan is the plan");
    // The flown route keeps to the plan within the tracking error of `track` (plus the
    // plan's own step, as the flight is compared with the plan's polyline).
    let r = run(d, &["track", "scene.toml", "--out", "t", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let track: Value = serde_json::from_str(&r.stdout).expect("JSON");
    let tracking = track["tracking"]["max_error_m"]
        .as_f64()
        .expect("max error");
    let plan_pts: Vec<[f64; 3]> = rows(&d.join("p/improved.csv"))[1..]
        .iter()
        .map(|r| [num(&r[2]), num(&r[3]), num(&r[4])])
        .collect();
    let fly_rows = rows(&d.join("out/fly.csv"));
    assert_eq!(
        fly_rows[0][..7].join(","),
        "t,x,y,z,vx,vy,vz",
        "fly.csv starts with time and state"
    );
    let mut worst: f64 = 0.0;
    for r in &fly_rows[1..] {
        let p = [num(&r[1]), num(&r[2]), num(&r[3])];
        let near = plan_pts
            .windows(2)
            .map(|w| segment_distance(&p, &w[0], &w[1]))
            .fold(f64::INFINITY, f64::min);
        worst = worst.max(near);
    }
    assert!(
        worst <= tracking + 0.5,
        "the flight strays {worst:.3} m from the plan, tracking error {tracking:.3} m"
    );
}

fn segment_distance(p: &[f64; 3], a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let ab: Vec<f64> = (0..3).map(|i| b[i] - a[i]).collect();
    let ap: Vec<f64> = (0..3).map(|i| p[i] - a[i]).collect();
    let len2: f64 = ab.iter().map(|x| x * x).sum();
    let s = if len2 > 0.0 {
        (ab.iter().zip(&ap).map(|(x, y)| x * y).sum::<f64>() / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (0..3)
        .map(|i| (ap[i] - s * ab[i]).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// `fly.csv` without its one wall-clock column, `replan_ms` (the last).
fn flight_columns(path: &Path) -> String {
    std::fs::read_to_string(path)
        .expect("fly.csv")
        .lines()
        .map(|l| l.rsplit_once(',').map_or(l, |(a, _)| a))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_same_scenario_flies_the_same_flight_bit_for_bit() {
    let text = street(
        "[[obstacle]]\nname = \"car\"\nkind = \"ball\"\ncenter = [100.0, 60.0, 20.0]\nradius = 5.0\nmotion = { velocity = [0.0, -2.0, 0.0] }\n",
    );
    let a = tempfile::tempdir().expect("a temporary folder");
    let b = tempfile::tempdir().expect("a temporary folder");
    let ja = fly_in(a.path(), &text, &[]);
    let jb = fly_in(b.path(), &text, &[]);
    assert_eq!(ja["fly"]["replanner"], "window");
    let fa = flight_columns(&a.path().join("out/fly.csv"));
    assert_eq!(fa, flight_columns(&b.path().join("out/fly.csv")));
    assert!(fa.lines().count() > 100);
    for f in ["obstacles.csv", "first-window.csv"] {
        assert_eq!(
            std::fs::read(a.path().join("out").join(f)).expect("a"),
            std::fs::read(b.path().join("out").join(f)).expect("b"),
            "{f}"
        );
    }
    assert_eq!(ja["fly"]["min_clearance_m"], jb["fly"]["min_clearance_m"]);
    // obstacles.csv: the car's centre in long form, moving at its velocity.
    let obs = rows(&a.path().join("out/obstacles.csv"));
    assert_eq!(obs[0].join(","), "t,name,x,y,z");
    let at10 = obs
        .iter()
        .find(|r| r[0] == "10")
        .expect("a row at t = 10 s");
    assert_eq!(at10[1], "car");
    assert!((num(&at10[3]) - 40.0).abs() < 1e-9, "{at10:?}");
    assert!(
        obs[1..].iter().all(|r| r[1] == "car"),
        "static obstacles are not listed"
    );
}

#[test]
fn an_obstacle_beyond_the_sensors_range_changes_nothing() {
    // A slow mover whose surface stays about 20 m from the flight (inside the repulsion's
    // d0 = 30 m), with a 10 m sensor: never seen.
    let mover = "[[obstacle]]\nname = \"drone\"\nkind = \"ball\"\ncenter = [60.0, 22.0, 20.0]\nradius = 2.0\nmotion = { velocity = [0.2, 0.0, 0.0] }\n";
    let sensor = "[sensor]\nrange = 10.0\n";
    let a = tempfile::tempdir().expect("a temporary folder");
    let b = tempfile::tempdir().expect("a temporary folder");
    let c = tempfile::tempdir().expect("a temporary folder");
    fly_in(a.path(), &street(sensor), &["--method", "traditional"]);
    fly_in(
        b.path(),
        &street(&format!("{sensor}{mover}")),
        &["--method", "traditional"],
    );
    // Seen (no sensor: everything is known), it repels the plan.
    fly_in(c.path(), &street(mover), &["--method", "traditional"]);
    // Time, state, reference and command: every column before `nearest`.
    let cut = |p: &Path| -> Vec<String> { rows(p).iter().map(|r| r[..16].join(",")).collect() };
    let unseen = cut(&b.path().join("out/fly.csv"));
    assert_eq!(cut(&a.path().join("out/fly.csv")), unseen);
    assert_ne!(cut(&c.path().join("out/fly.csv")), unseen);
}

#[test]
fn offline_flies_the_first_plan_blind_into_crossing_traffic() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let text = std::fs::read_to_string(root().join("scenarios/moving-crossing.toml"))
        .expect("the shipped scene");
    let j = fly_in(dir.path(), &text, &["--offline"]);
    let f = &j["fly"];
    assert_eq!(f["mode"], "offline");
    assert_eq!(f["replans"], 1, "{f}");
    assert_eq!(f["status"], "collided", "{f}");
    assert_eq!(f["collided_with"], "truck");
    let c = &f["collision"];
    assert_eq!(c["obstacle"], "truck");
    assert!(c["depth_m"].as_f64().expect("depth") > 0.0, "{c}");
    assert!(f["min_clearance_m"].as_f64().expect("min") < 0.0);
    for file in [
        "fly.csv",
        "obstacles.csv",
        "improved.csv",
        "summary.json",
        "fly-top.svg",
        "fly-profiles.svg",
    ] {
        assert!(dir.path().join("out").join(file).is_file(), "{file}");
    }
}

#[test]
fn every_shipped_moving_scene_is_flown_online_clear_of_every_obstacle_and_arrives() {
    let mut scenes: Vec<_> = crate::common::shipped()
        .into_iter()
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("moving-"))
        })
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 7, "{scenes:?}");
    std::thread::scope(|s| {
        for file in &scenes {
            s.spawn(move || {
                let dir = tempfile::tempdir().expect("a temporary folder");
                let text = std::fs::read_to_string(file).expect("readable");
                let j = fly_in(dir.path(), &text, &[]);
                let f = &j["fly"];
                assert_eq!(f["status"], "arrived", "{}: {f}", file.display());
                let c = f["min_clearance_m"].as_f64().expect("a clearance");
                assert!(c > 0.0, "{}: {f}", file.display());
            });
        }
    });
}

/// The U-building seen only 50 m ahead (`moving-sensor-u`): the online improved flight
/// searches a guide over what it knows when it first sees the U (`fly::escape`), goes round
/// the U instead of into it, and arrives. Without the escape the windows, attracting to the
/// target, flew into the cavity and stopped there 7.6 m from its walls. Checked on the flown
/// path: no sample of `fly.csv` lies in the cavity.
#[test]
fn the_u_seen_late_is_escaped_by_a_guide_over_what_the_sensor_saw() {
    let text = std::fs::read_to_string(root().join("scenarios/moving-sensor-u.toml"))
        .expect("the shipped scene");
    let dir = tempfile::tempdir().expect("a temporary folder");
    let j = fly_in(dir.path(), &text, &[]);
    let f = &j["fly"];
    assert_eq!(f["status"], "arrived", "{f}");
    assert!(
        f["min_clearance_m"].as_f64().expect("a clearance") > 0.0,
        "{f}"
    );
    // The U's frame (the scenario's comment): axis along yaw 30.256 deg through the origin
    // below, the cavity x' in [-20, 12], |y'| < 12 (the arms' inner faces), 100 m tall.
    let (c, s) = (30.256_f64.to_radians().cos(), 30.256_f64.to_radians().sin());
    let origin = (345.50, 451.50);
    let table = rows(&dir.path().join("out/fly.csv"));
    let col = |name: &str| table[0].iter().position(|h| h == name).expect(name);
    let (ix, iy, iz) = (col("x"), col("y"), col("z"));
    for r in &table[1..] {
        let (dx, dy) = (num(&r[ix]) - origin.0, num(&r[iy]) - origin.1);
        let (xl, yl) = (c * dx + s * dy, -s * dx + c * dy);
        let inside = (-20.0..=12.0).contains(&xl) && yl.abs() < 12.0 && num(&r[iz]) < 100.0;
        assert!(
            !inside,
            "in the U's cavity at t = {}: ({xl:.1}, {yl:.1})",
            r[0]
        );
    }
}

#[test]
fn a_sensor_that_looked_only_at_take_off_never_sees_the_pop_up() {
    let text = std::fs::read_to_string(root().join("scenarios/moving-popup.toml"))
        .expect("the shipped scene");
    let a = tempfile::tempdir().expect("a temporary folder");
    let b = tempfile::tempdir().expect("a temporary folder");
    // Looking at every replan, the reactive flight sees the balloon appear and passes it.
    let seen = fly_in(a.path(), &text, &["--method", "traditional"]);
    assert_eq!(seen["fly"]["status"], "arrived", "{seen}");
    // Looking once every 1000 s, the only look is at take-off, before the balloon exists.
    let once = fly_in(
        b.path(),
        &format!("{text}\n[sensor]\nrate = 0.001\n"),
        &["--method", "traditional"],
    );
    assert_eq!(once["fly"]["status"], "collided", "{once}");
    assert_eq!(once["fly"]["collided_with"], "pop-up");
}
