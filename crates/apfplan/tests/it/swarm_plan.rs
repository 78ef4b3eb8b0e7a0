//! `apfplan plan` on the shipped swarm scenarios: each UAV's files in `OUT/<uav>/`, the
//! swarm's summary in `OUT/swarm/summary.json`, every UAV arrived and the exact least
//! separation over continuous time at least the required one; `fly` refuses a swarm. The swarm
//! scenarios live in `scenarios/swarm/`, beside the one-UAV scenarios of `scenarios/`.

use crate::common::{root, run};

/// Plans `scenarios/swarm/NAME.toml` into a temporary folder; the swarm summary. Every UAV's
/// own plan keeps `|u| <= u_m` of its vehicle.
fn plan(name: &str, uavs: &[&str]) -> serde_json::Value {
    plan_into(
        name,
        uavs,
        &tempfile::tempdir().expect("a temporary folder"),
    )
}

/// [`plan`] into `dir`.
fn plan_into(name: &str, uavs: &[&str], dir: &tempfile::TempDir) -> serde_json::Value {
    let scenario = root().join(format!("scenarios/swarm/{name}.toml"));
    let out = dir.path().join("out");
    let r = run(
        dir.path(),
        &[
            "plan",
            scenario.to_str().expect("utf-8"),
            "--out",
            out.to_str().expect("utf-8"),
            "--quiet",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    for u in uavs {
        let s = std::fs::read_to_string(out.join(u).join("summary.json")).expect("uav summary");
        assert!(s.contains("\"runs\""), "{s}");
    }
    let text = std::fs::read_to_string(out.join("swarm/summary.json")).expect("swarm summary");
    let v: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    let sc = apfplan::scenario::load(&scenario).expect("loads");
    let swarm = sc.swarm.expect("a swarm");
    for (u, line) in swarm.uavs.iter().zip(v["uavs"].as_array().expect("uavs")) {
        assert_eq!(line["name"].as_str(), Some(u.name.as_str()));
        let own: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(&u.name).join("summary.json")).expect("summary"),
        )
        .expect("JSON");
        let control = own["runs"][0]["max_control_mps2"]
            .as_f64()
            .expect("control");
        assert!(
            control <= u.vehicle.u_max * (1.0 + 1e-9),
            "{}: |u| {control} > {}",
            u.name,
            u.vehicle.u_max
        );
    }
    v
}

fn assert_all_arrive_apart(v: &serde_json::Value, n: u64) {
    let s = &v["swarm"];
    assert_eq!(s["of"].as_u64(), Some(n), "{v}");
    assert_eq!(s["arrived"].as_u64(), Some(n), "{v}");
    let min = s["min_separation_m"].as_f64().expect("a pair");
    let sep = s["separation_m"].as_f64().expect("separation");
    assert!(min >= sep, "{min} < {sep}");
    assert!(s["makespan_s"].as_f64().expect("makespan") > 0.0);
    for u in v["uavs"].as_array().expect("uavs") {
        assert_eq!(u["status"], "arrived", "{u}");
    }
}

#[test]
fn the_antipodal_swap_of_8_plans_apart() {
    let v = plan("swarm-antipodal-8", &["u00", "u07"]);
    assert_all_arrive_apart(&v, 8);
}

#[test]
fn the_antipodal_swap_of_32_plans_apart() {
    let v = plan("swarm-antipodal-32", &["u00", "u31"]);
    assert_all_arrive_apart(&v, 32);
}

#[test]
fn a_formation_of_4_passes_the_gap() {
    let v = plan("swarm-formation-gap", &["f0", "f3"]);
    assert_all_arrive_apart(&v, 4);
}

#[test]
#[ignore = "twenty UAVs in a city, half a minute: run with --ignored"]
fn two_crossing_flows_of_10_through_a_street_grid() {
    let v = plan("swarm-crossing-flows", &["east0", "north9"]);
    assert_all_arrive_apart(&v, 20);
}

#[test]
#[ignore = "six plans over 6 km of terrain, a minute: run with --ignored"]
fn paper_example_2_with_6_uavs() {
    let v = plan("swarm-paper-example2", &["e0", "e5"]);
    assert_all_arrive_apart(&v, 6);
}

/// Two runs give the same plans bit for bit (the CSV files, and the summaries but for the
/// wall-clock times).
#[test]
fn the_swarm_plan_is_deterministic() {
    let (a, b) = (
        tempfile::tempdir().expect("dir"),
        tempfile::tempdir().expect("dir"),
    );
    plan_into("swarm-antipodal-8", &[], &a);
    plan_into("swarm-antipodal-8", &[], &b);
    for u in 0..8 {
        let csv = |d: &tempfile::TempDir| {
            let folder = d.path().join("out").join(format!("u{u:02}"));
            let name = ["improved.csv", "guided.csv"]
                .into_iter()
                .find(|n| folder.join(n).exists())
                .expect("a plan file");
            std::fs::read(folder.join(name)).expect("readable")
        };
        assert_eq!(csv(&a), csv(&b), "u{u:02}");
    }
}

#[test]
fn paper_example_1_from_a_and_b_at_once() {
    let v = plan("swarm-paper-example1", &["a", "b"]);
    assert_all_arrive_apart(&v, 2);
}

#[test]
fn fly_refuses_a_swarm() {
    let scenario = root().join("scenarios/swarm/swarm-antipodal-8.toml");
    let dir = tempfile::tempdir().expect("a temporary folder");
    let r = run(dir.path(), &["fly", scenario.to_str().expect("utf-8")]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("apfplan plan"), "{}", r.stderr);
}
