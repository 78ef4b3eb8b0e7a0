//! `apfplan plan` on the shipped swarm scenarios: each UAV's files in `OUT/<uav>/`, the
//! swarm's summary in `OUT/swarm/summary.json`, every UAV arrived and the exact least
//! separation over continuous time at least the required one; `fly` refuses a swarm. The swarm
//! scenarios live in `scenarios/swarm/`, beside the one-UAV scenarios of `scenarios/`.

use crate::common::{root, run};

/// Plans `scenarios/swarm/NAME.toml` into a temporary folder; the swarm summary.
fn plan(name: &str, uavs: &[&str]) -> serde_json::Value {
    let dir = tempfile::tempdir().expect("a temporary folder");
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
    serde_json::from_str(&text).expect("JSON")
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
