//! Batch throughput on two threads against one (BENCHMARKS.md, "Batch throughput"):
//! `apfplan generate` writes the scenes, then `apfplan batch` plans them with `--jobs 1` and
//! with `--jobs 2`, each into a fresh folder; the two `results.csv` must agree but for the
//! wall-clock `plan_ms` column. Prints the wall time, the rows per second and the speed-up.
//!
//! ```text
//! cargo build --release -p apfplan --bin apfplan --example batch_throughput
//! target/release/examples/batch_throughput [FAMILY] [COUNT] [METHODS]
//! ```
//!
//! Defaults: `trap 200 traditional,improved,guided,auto`. The binary is the `apfplan` beside the
//! example's folder (`target/release/apfplan`), or `$APFPLAN`.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let family = args.first().map_or("trap", String::as_str);
    let count = args.get(1).map_or("200", String::as_str);
    let methods = args
        .get(2)
        .map_or("traditional,improved,guided,auto", String::as_str);
    let bin = std::env::var_os("APFPLAN").map_or_else(beside_me, PathBuf::from);
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let dir = tmp.path();
    let scenes = dir.join("scenes");
    let scenes_arg = scenes.display().to_string();
    apfplan(
        &bin,
        &[
            "generate",
            family,
            "--seed",
            "2026",
            "--count",
            count,
            "--out",
            &scenes_arg,
            "-q",
        ],
    );
    let mut times = Vec::new();
    for jobs in ["1", "2"] {
        let out = dir.join(format!("jobs{jobs}"));
        let out_arg = out.display().to_string();
        let t = Instant::now();
        apfplan(
            &bin,
            &[
                "batch",
                &scenes_arg,
                "--method",
                methods,
                "--jobs",
                jobs,
                "--out",
                &out_arg,
                "-q",
            ],
        );
        let secs = t.elapsed().as_secs_f64();
        let rows = results(&out).len();
        println!(
            "--jobs {jobs}: {rows} rows in {secs:.1} s, {:.2} rows/s",
            rows as f64 / secs
        );
        times.push(secs);
    }
    assert_eq!(
        results(&dir.join("jobs1")),
        results(&dir.join("jobs2")),
        "one thread and two disagree"
    );
    println!(
        "{count} {family} scenes x {methods}: speed-up of 2 threads over 1: {:.2}x",
        times[0] / times[1]
    );
}

/// `target/<profile>/apfplan`, beside `target/<profile>/examples/`.
fn beside_me() -> PathBuf {
    let me = std::env::current_exe().expect("the example's path");
    me.parent()
        .and_then(Path::parent)
        .expect("target/<profile>/examples")
        .join("apfplan")
}

/// Runs the binary; a batch with failed rows (exit 4) still counts (its rows are results).
fn apfplan(bin: &Path, args: &[&str]) {
    let status = Command::new(bin)
        .args(args)
        .status()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", bin.display()));
    assert!(
        status.success() || status.code() == Some(4),
        "apfplan {args:?}: {status}"
    );
}

/// The rows of `results.csv` without the `plan_ms` field (found by the header).
fn results(out: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(out.join("results.csv")).expect("results.csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let at = header
        .iter()
        .position(|h| *h == "plan_ms")
        .expect("plan_ms");
    lines
        .map(|l| {
            // Every field before plan_ms is free of commas but the scenario path and the
            // reason (last); the paths here have none.
            let mut fields: Vec<&str> = l.splitn(at + 2, ',').collect();
            fields.remove(at);
            fields.join(",")
        })
        .collect()
}
