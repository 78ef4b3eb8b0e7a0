//! Prints the comparison table of BENCHMARKS.md, "guided planning": the traditional APF, the
//! improved method, guided traditional legs and guided planning on the 52 seeded trap scenes
//! of `tests/it/traps.rs`, per kind of trap.
//!
//! `cargo run --release -p planner --example trap_table`

use planner::{Plan, Settings, Status, guided, improved, traditional};

#[allow(dead_code, reason = "shared with the tests, which use more of it")]
#[path = "../tests/it/traps.rs"]
mod traps;

use traps::{Kind, SEED, Scene, trap_scenes};

fn main() {
    type Run = fn(&Scene, &Settings) -> Plan;
    let settings = Settings::default();
    let scenes = trap_scenes(SEED);
    let kinds = [
        ("U-buildings", Some(Kind::UBuilding)),
        ("walls with a far gap", Some(Kind::WallGap)),
        ("terrain bowls", Some(Kind::Bowl)),
        ("all", None),
    ];
    let methods: [(&str, Run); 4] = [
        ("traditional", |s, st| {
            traditional::plan(&s.field, s.start, st).expect("valid")
        }),
        ("improved", |s, st| {
            improved::plan(&s.field, s.start, st).expect("valid")
        }),
        ("guided traditional", |s, st| {
            guided::traditional(&s.field, s.start, st, &s.guide).expect("valid")
        }),
        ("guided", |s, st| {
            guided::plan(&s.field, s.start, st, &s.guide).expect("valid")
        }),
    ];
    let results: Vec<Vec<Plan>> = methods
        .iter()
        .map(|(_, run)| scenes.iter().map(|s| run(s, &settings)).collect())
        .collect();
    println!(
        "| scenes | n | method | arrived | mean path length of its arrivals (m) | \
         mean path length where all four arrive (m) | mean plan time (ms) |"
    );
    println!("|---|---:|---|---:|---:|---:|---:|");
    let mean = |v: &[f64]| {
        if v.is_empty() {
            "–".to_string()
        } else {
            format!("{:.1}", v.iter().sum::<f64>() / v.len() as f64)
        }
    };
    for (kname, kind) in kinds {
        let idx: Vec<usize> = (0..scenes.len())
            .filter(|&i| kind.is_none_or(|k| scenes[i].kind == k))
            .collect();
        let common: Vec<usize> = idx
            .iter()
            .copied()
            .filter(|&i| results.iter().all(|r| r[i].status == Status::Arrived))
            .collect();
        for (m, (mname, _)) in methods.iter().enumerate() {
            let arrived: Vec<f64> = idx
                .iter()
                .map(|&i| &results[m][i])
                .filter(|p| p.status == Status::Arrived)
                .map(|p| p.metrics.path_length_m)
                .collect();
            let mean_len = mean(&arrived);
            let common_len = mean(
                &common
                    .iter()
                    .map(|&i| results[m][i].metrics.path_length_m)
                    .collect::<Vec<_>>(),
            );
            let time =
                idx.iter().map(|&i| results[m][i].plan_time_ms).sum::<f64>() / idx.len() as f64;
            println!(
                "| {kname} | {} | {mname} | {} ({:.0} %) | {mean_len} | {common_len} ({} scenes) | \
                 {time:.1} |",
                idx.len(),
                arrived.len(),
                100.0 * arrived.len() as f64 / idx.len() as f64,
                common.len()
            );
        }
    }
}
