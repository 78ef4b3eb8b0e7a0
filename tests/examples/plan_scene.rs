//! One method on generated family scenes, for profiling: each scene planned once, its time
//! and a fingerprint of the plan printed.
//!
//! ```text
//! cargo run --release -p tests --example plan_scene -- [--method M] [--seed S] [FAMILY INDEX]...
//! ```
//!
//! `--method` is `traditional`, `improved` (the default), `guided` or `auto`; `--seed` is the
//! families' seed (2026, as `family_table`). Without scenes, every scene of the family table
//! (indices 0-7 of each family) is planned. Per scene one line: the status, the steps, the plan
//! time, the cost `J`, the path length and a hash of every sample's position, velocity and
//! control bits, so that a change meant to leave the plans alone can be checked to do so
//! (the same hash, bit for bit). Under a profiler, `valgrind --tool=callgrind` on a
//! `--profile profiling` build, name one to three scenes.

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};
use std::path::PathBuf;
use std::process::ExitCode;

use apfplan::scenario::{self, Source};
use planner::Plan;
use scenes::{Family, generate};

/// The hash of every sample's position, velocity and control, bit for bit.
fn fingerprint(plan: &Plan) -> u64 {
    let mut h = DefaultHasher::new();
    for s in &plan.samples {
        for x in s.p.iter().chain(s.v.iter()).chain(s.u.iter()) {
            x.to_bits().hash(&mut h);
        }
    }
    h.finish()
}

/// `--method`, `--seed` and the scenes named.
struct Args {
    method: String,
    seed: u64,
    scenes: Vec<(Family, u64)>,
}

fn args() -> Result<Args, String> {
    let mut out = Args {
        method: "improved".to_owned(),
        seed: 2026,
        scenes: Vec::new(),
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        let value = it.next().ok_or_else(|| format!("{a} needs a value"))?;
        match a.as_str() {
            "--method" => out.method = value,
            "--seed" => out.seed = value.parse().map_err(|e| format!("--seed {value}: {e}"))?,
            family => {
                let family: Family = family.parse()?;
                let index = value.parse().map_err(|e| format!("index {value}: {e}"))?;
                out.scenes.push((family, index));
            }
        }
    }
    if out.scenes.is_empty() {
        out.scenes = Family::ALL
            .into_iter()
            .flat_map(|f| (0..8).map(move |i| (f, i)))
            .collect();
    }
    Ok(out)
}

fn main() -> ExitCode {
    let Args {
        method,
        seed,
        scenes,
    } = match args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("error: {e}; usage: [--method M] [--seed S] [FAMILY INDEX]...");
            return ExitCode::from(2);
        }
    };
    for (family, index) in scenes {
        let g = generate(family, seed, index);
        let sc = match scenario::from_source(Source {
            file: format!("{}.toml", g.name),
            dir: PathBuf::from("."),
            text: g.toml,
        }) {
            Ok(sc) => sc,
            Err(e) => {
                eprintln!("error: {} does not load: {e}", g.name);
                return ExitCode::FAILURE;
            }
        };
        let (field, start, settings) = (sc.field(), sc.mission.start, sc.settings());
        let guide = planner::guide::GuideSettings {
            bounds: Some(apf_field::Bounds {
                min: sc.space.min,
                max: sc.space.max,
            }),
            ..planner::guide::GuideSettings::default()
        };
        let plan = match method.as_str() {
            "traditional" => planner::traditional::plan(field, start, &settings),
            "improved" => planner::improved::plan(field, start, &settings),
            "guided" => planner::guided::plan(field, start, &settings, &guide),
            "auto" => planner::guided::auto(field, start, &settings, &guide),
            other => {
                eprintln!("error: unknown method {other}");
                return ExitCode::from(2);
            }
        };
        match plan {
            Ok(p) => println!(
                "{:<18} {method} {:?} steps {} {:.1} ms J {:.9e} length {:.6} m hash {:016x}",
                g.name,
                p.status,
                p.metrics.steps,
                p.plan_time_ms,
                p.metrics.cost.total(),
                p.metrics.path_length_m,
                fingerprint(&p)
            ),
            Err(e) => println!("{:<18} {method} error: {e}", g.name),
        }
    }
    ExitCode::SUCCESS
}
