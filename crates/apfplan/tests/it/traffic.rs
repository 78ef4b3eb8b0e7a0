//! Generated moving traffic (`scenes::traffic`) flown by `apfplan fly`: arrival and
//! collisions per method over at least 50 scenes (the table of BENCHMARKS.md), and the
//! condition under which the online improved method never collides
//! (`scenes::traffic::PLATOON_CONDITION`).
//!
//! Both fly hundreds of closed-loop flights: run them on the release build,
//!
//! ```text
//! cargo test --release -p apfplan --test it traffic -- --ignored --nocapture
//! ```

use std::fmt::Write as _;
use std::path::Path;

use scenes::traffic::{Traffic, generate};
use serde_json::Value;

use crate::common::run;

/// Flies `toml` with `args`; the `fly` object of the summary.
fn fly(dir: &Path, name: &str, toml: &str, args: &[&str]) -> Value {
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, toml).expect("writable");
    let out = dir.join(format!("{name}-{}", args.join("")));
    let mut all = vec![
        "fly",
        file.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
        "--json",
        "-q",
    ];
    all.extend_from_slice(args);
    let r = run(dir, &all);
    assert_eq!(r.code, 0, "{name}: {}", r.stderr);
    let j: Value = serde_json::from_str(&r.stdout).expect("summary JSON");
    j["fly"].clone()
}

/// The runs compared: online improved, online traditional (reactive), offline improved.
const RUNS: [(&str, &[&str]); 3] = [
    ("improved, online", &[]),
    (
        "traditional (reactive), online",
        &["--method", "traditional"],
    ),
    ("improved, offline (first plan flown blind)", &["--offline"]),
];

#[derive(Default, Clone, Copy)]
struct Tally {
    scenes: usize,
    arrived: usize,
    collided: usize,
    stuck_or_timeout: usize,
}

#[test]
#[ignore = "hundreds of flights: run on the release build (module doc)"]
fn arrival_and_collisions_per_method_over_generated_traffic() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let mut table = String::from(
        "| traffic | method | scenes | arrived | collided | stuck or timeout |\n|---|---|---|---|---|---|\n",
    );
    for kind in [Traffic::City, Traffic::Open] {
        let scenes: Vec<_> = (0..25).map(|i| generate(kind, 1, i)).collect();
        let mut tallies = [Tally::default(); 3];
        std::thread::scope(|s| {
            let handles: Vec<_> = scenes
                .iter()
                .map(|sc| {
                    let d = dir.path();
                    s.spawn(move || {
                        RUNS.map(|(_, args)| fly(d, &sc.name, &sc.toml, args)["status"].clone())
                    })
                })
                .collect();
            for h in handles {
                let statuses = h.join().expect("a flight");
                for (t, st) in tallies.iter_mut().zip(statuses.iter()) {
                    t.scenes += 1;
                    match st.as_str() {
                        Some("arrived") => t.arrived += 1,
                        Some("collided") => t.collided += 1,
                        _ => t.stuck_or_timeout += 1,
                    }
                }
            }
        });
        for ((label, _), t) in RUNS.iter().zip(tallies) {
            let _ = writeln!(
                table,
                "| {} | {label} | {} | {} | {} | {} |",
                kind.name(),
                t.scenes,
                t.arrived,
                t.collided,
                t.stuck_or_timeout
            );
        }
        assert_eq!(tallies[0].scenes, 25);
    }
    println!("{table}");
}

#[test]
#[ignore = "fifty flights: run on the release build (module doc)"]
fn under_the_platoon_condition_the_online_improved_method_never_collides() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let scenes: Vec<_> = (0..50).map(|i| generate(Traffic::Platoon, 1, i)).collect();
    let results: Vec<(String, Value)> = std::thread::scope(|s| {
        let handles: Vec<_> = scenes
            .iter()
            .map(|sc| {
                let d = dir.path();
                s.spawn(move || (sc.name.clone(), fly(d, &sc.name, &sc.toml, &[])))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a flight"))
            .collect()
    });
    let mut arrived = 0;
    for (name, f) in &results {
        assert_ne!(f["status"], "collided", "{name}: {f}");
        let c = f["min_clearance_m"].as_f64().expect("a clearance");
        assert!(c > 0.0, "{name}: {f}");
        arrived += usize::from(f["status"] == "arrived");
    }
    println!(
        "platoon: {} scenes, {arrived} arrived, none collided",
        results.len()
    );
}
