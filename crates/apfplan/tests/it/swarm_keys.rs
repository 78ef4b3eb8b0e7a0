//! The keys of a swarm: `[[uav]]` and `[swarm]`. A good swarm loads with its defaults (the
//! separation `2 r + 1`, priority coordination, the first UAV as the mission); each bad input
//! exits 2 from `check` at `swarm.toml:LINE:COL`, naming both UAVs where two are involved.

#![allow(clippy::float_cmp, reason = "the keys are read exactly as written")]

use crate::common::run;

/// A swarm of three UAVs in an open box with one building; `extra` is appended.
fn swarm(extra: &str) -> String {
    format!(
        r#"name = "swarm"
[space]
min = [-100.0, -100.0, 0.0]
max = [100.0, 100.0, 80.0]
[ground]
kind = "plane"
[[obstacle]]
name = "tower"
kind = "cuboid"
center = [0.0, 50.0, 30.0]
half_extents = [10.0, 10.0, 30.0]
[[uav]]
name = "a"
start = [-80.0, 0.0, 20.0]
target = [80.0, 0.0, 20.0]
[[uav]]
name = "b"
start = [80.0, 5.0, 20.0]
target = [-80.0, 5.0, 20.0]
start_time = 3.0
[[uav]]
name = "c"
start = [0.0, -80.0, 20.0]
target = [0.0, 80.0, 30.0]
[uav.vehicle]
radius = 1.5
u_max = 0.2
{extra}
"#
    )
}

fn load(text: &str) -> Result<apfplan::scenario::Scenario, apfplan::scenario::ScenarioError> {
    apfplan::scenario::from_source(apfplan::scenario::Source {
        file: "swarm.toml".into(),
        dir: ".".into(),
        text: text.into(),
    })
}

/// Asserts that `apfplan check` exits 2 on `text` at the line holding the `nth` (0-based)
/// occurrence of `needle`, column of `at` in it, with a message holding every one of `says`.
fn refused(text: &str, needle: &str, nth: usize, at: &str, says: &[&str]) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    std::fs::write(dir.path().join("swarm.toml"), text).expect("writable");
    let r = run(dir.path(), &["check", "swarm.toml"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    for s in says {
        assert!(r.stderr.contains(s), "`{s}` not in {}", r.stderr);
    }
    let (line, body) = text
        .lines()
        .enumerate()
        .filter(|(_, l)| l.contains(needle))
        .nth(nth)
        .expect("the needle is in the scene");
    let place = format!(
        "swarm.toml:{}:{}:",
        line + 1,
        body.find(at).expect("at") + 1
    );
    assert!(r.stderr.contains(&place), "{place} not in {}", r.stderr);
}

#[test]
fn a_swarm_loads_with_its_defaults() {
    let sc = load(&swarm("")).expect("loads");
    let s = sc.swarm.as_ref().expect("a swarm");
    assert_eq!(s.uavs.len(), 3);
    let names: Vec<&str> = s.uavs.iter().map(|u| u.name.as_str()).collect();
    assert_eq!(names, ["a", "b", "c"]);
    // 2 r + 1 with the largest radius, 1.5 m.
    assert_eq!(s.separation, 4.0);
    assert_eq!(s.coordination, apfplan::scenario::Coordination::Priority);
    assert!(s.order.is_empty());
    assert_eq!(
        s.repulsion.safety_distance,
        sc.field.repulsion.safety_distance
    );
    // The mission is the first UAV's, so every one-UAV command still has one.
    assert_eq!(sc.mission.start, s.uavs[0].mission.start);
    assert_eq!(s.uavs[1].start_time, 3.0);
    assert_eq!(s.uavs[2].vehicle.radius, 1.5);
    assert_eq!(s.uavs[2].vehicle.u_max, 0.2);
    assert_eq!(s.uavs[0].vehicle.u_max, sc.vehicle.u_max);
    let settings = sc.uav_settings(1).expect("uav 1");
    assert_eq!(settings.start_time, 3.0);
    assert_eq!(sc.uav_settings(2).expect("uav 2").u_max, 0.2);
    assert!(sc.uav_settings(3).is_none());
    // `[space]` bounds every UAV's plan as it bounds a single plan's.
    for i in 0..3 {
        let space = sc.uav_settings(i).expect("a uav").space.expect("the space");
        assert_eq!(space.min, nalgebra::Vector3::new(-100.0, -100.0, 0.0));
        assert_eq!(space.max, nalgebra::Vector3::new(100.0, 100.0, 80.0));
    }
}

#[test]
fn swarm_keys_are_read() {
    let sc = load(&swarm(
        "[swarm]\nseparation = 6.0\ncoordination = \"decentralized\"\norder = [\"c\", \"a\"]\n\
         epsilon = 10.0\nsafety_distance = 12.0\n",
    ))
    .expect("loads");
    let s = sc.swarm.expect("a swarm");
    assert_eq!(s.separation, 6.0);
    assert_eq!(
        s.coordination,
        apfplan::scenario::Coordination::Decentralized
    );
    assert_eq!(s.order, [2, 0]);
    assert_eq!(s.repulsion.epsilon, 10.0);
    assert_eq!(s.repulsion.safety_distance, 12.0);
    assert_eq!(s.repulsion.decay, sc.field.repulsion.decay);
}

#[test]
fn a_duplicate_name_names_both() {
    let text = swarm("").replace("name = \"c\"", "name = \"a\"");
    refused(
        &text,
        "name = \"a\"",
        1,
        "\"a\"",
        &["uav[2].name", "`a`", "uav[0]"],
    );
}

#[test]
fn starts_closer_than_the_separation_name_both() {
    let text = swarm("").replace("start = [80.0, 5.0, 20.0]", "start = [-78.0, 0.0, 20.0]");
    refused(
        &text,
        "start = [-78.0",
        0,
        "[",
        &[
            "uav[1].start",
            "uav `b`",
            "uav `a`",
            "uav[0]",
            "separation 4 m",
        ],
    );
}

#[test]
fn targets_closer_than_the_separation_are_refused() {
    let text = swarm("").replace("target = [0.0, 80.0, 30.0]", "target = [80.0, 1.0, 20.0]");
    refused(
        &text,
        "target = [80.0, 1.0",
        0,
        "[",
        &["uav[2].target", "uav `a`"],
    );
}

#[test]
fn a_uav_inside_an_obstacle_names_both() {
    let text = swarm("").replace("target = [0.0, 80.0, 30.0]", "target = [0.0, 50.0, 30.0]");
    refused(
        &text,
        "target = [0.0, 50.0",
        0,
        "[",
        &["uav[2].target", "uav `c`", "obstacle[0] `tower`"],
    );
}

#[test]
fn mission_and_uav_together_are_refused() {
    let text = swarm("").replace(
        "[[obstacle]]",
        "[mission]\nstart = [0.0, 0.0, 10.0]\ntarget = [10.0, 0.0, 10.0]\n[[obstacle]]",
    );
    refused(&text, "[[uav]]", 0, "[", &["uav[0]", "not both"]);
}

#[test]
fn bad_swarm_values_are_refused() {
    refused(
        &swarm("[swarm]\norder = [\"a\", \"z\"]\n"),
        "order",
        0,
        "\"z\"",
        &["swarm.order[1]", "`z`"],
    );
    refused(
        &swarm("[swarm]\norder = [\"a\", \"a\"]\n"),
        "order",
        0,
        "\"a\"]",
        &["swarm.order[1]", "twice"],
    );
    refused(
        &swarm("[swarm]\nseparation = 1.9\n"),
        "separation",
        0,
        "1.9",
        &["swarm.separation", "two largest radii"],
    );
    refused(
        &swarm("").replace("start_time = 3.0", "start_time = -1.0"),
        "start_time",
        0,
        "-1.0",
        &["uav[1].start_time", ">= 0"],
    );
    refused(
        &swarm("").replace("name = \"b\"", "name = \"b/c\""),
        "b/c",
        0,
        "\"b/c\"",
        &["uav[1].name", "usable name"],
    );
}

#[test]
fn a_swarm_table_without_uavs_is_refused() {
    let text = "name = \"one\"\n[space]\nmin = [0.0, 0.0, 0.0]\nmax = [10.0, 10.0, 10.0]\n\
                [mission]\nstart = [1.0, 1.0, 1.0]\ntarget = [9.0, 9.0, 9.0]\n[swarm]\n\
                separation = 3.0\n";
    refused(text, "[swarm]", 0, "[", &["`[swarm]` needs `[[uav]]`"]);
}
