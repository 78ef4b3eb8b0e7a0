//! Every planner on scenes nobody tuned it on: the generated families of `scenes` (city,
//! forest, terrain, trap, mixed), planned with the traditional APF (the baseline), the
//! improved method, the guided one and `auto`, in the same run.
//!
//! ```text
//! cargo run --release -p tests --example family_table -- [--count N] [--seed S] [--write DIR]
//! ```
//!
//! `--count` scenes per family (8), `--seed` (2026); `--write DIR` also writes every scene's
//! TOML there, to plan one again with `apfplan`. One line per plan goes to stderr.
//!
//! Per method: the arrival rate, the median, p90 and largest plan time (ms; the median also
//! relative to the traditional APF's), and, over the plans that arrived, the median and the
//! largest path length over the scene's shortest-path reference: string-pulled A* at 1 m
//! clearance on the guide's lattice over the space, tautened, every segment proven clear by
//! the field's `segment_is_clear` (`support/shortest.rs`). A ratio below 1 means a plan that
//! comes closer than 1 m to an obstacle somewhere. Then the arrival rate per family and
//! method.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use apfplan::scenario::{self, Scenario, Source};
use planner::{Plan, Status};
use scenes::{Family, generate};

#[path = "support/shortest.rs"]
mod shortest;

const METHODS: [&str; 4] = ["traditional", "improved", "guided", "auto"];

/// The clearance of the shortest-path reference, m.
const REFERENCE_CLEARANCE: f64 = 1.0;

/// The most lattice points of the reference's search.
const REFERENCE_CELLS: usize = 4_000_000;

/// The guide's lattice over the scenario's `[space]`, the rest at its defaults (as `apfplan`).
fn guide(sc: &Scenario) -> planner::guide::GuideSettings {
    planner::guide::GuideSettings {
        bounds: Some(apf_field::Bounds {
            min: sc.space.min,
            max: sc.space.max,
        }),
        ..planner::guide::GuideSettings::default()
    }
}

fn plan(sc: &Scenario, method: &str) -> Result<Plan, planner::PlanError> {
    let (field, start, settings) = (sc.field(), sc.mission.start, sc.settings());
    match method {
        "traditional" => planner::traditional::plan(field, start, &settings),
        "improved" => planner::improved::plan(field, start, &settings),
        "guided" => planner::guided::plan(field, start, &settings, &guide(sc)),
        _ => planner::guided::auto(field, start, &settings, &guide(sc)),
    }
}

/// The `q`-quantile (nearest rank) of a sorted, non-empty slice.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let rank = (q * sorted.len() as f64).ceil().max(1.0);
    // rank is in 1..=len.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    sorted[(rank as usize).min(sorted.len()) - 1]
}

/// What one method did over every scene.
#[derive(Default)]
struct Tally {
    times: Vec<f64>,
    ratios: Vec<f64>,
    statuses: [usize; 7],
    per_family: [(usize, usize); 5],
}

/// `--count`, `--seed`, `--write`.
struct Args {
    count: u64,
    seed: u64,
    write: Option<PathBuf>,
}

impl Tally {
    /// Counts one plan of a scene of family `fi` whose shortest-path reference is `reference`
    /// m long; a line for a person.
    fn record(
        &mut self,
        fi: usize,
        plan: Result<Plan, planner::PlanError>,
        reference: f64,
    ) -> String {
        self.per_family[fi].1 += 1;
        match plan {
            Ok(p) => {
                self.times.push(p.plan_time_ms);
                let s = match p.status {
                    Status::Arrived => 0,
                    Status::Stuck => 1,
                    Status::MaxSteps => 2,
                    Status::Collided => 3,
                    Status::Diverged => 4,
                    Status::LeftSpace => 5,
                };
                self.statuses[s] += 1;
                let why = if p.status == Status::Arrived {
                    self.per_family[fi].0 += 1;
                    let ratio = p.metrics.path_length_m / reference;
                    self.ratios.push(ratio);
                    format!("ratio {ratio:.3}")
                } else {
                    p.reason
                };
                format!("{:?} {:.0} ms {why}", p.status, p.plan_time_ms)
            }
            Err(e) => {
                self.statuses[6] += 1;
                format!("error: {e}")
            }
        }
    }
}

fn args() -> Result<Args, String> {
    let mut out = Args {
        count: 8,
        seed: 2026,
        write: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        let value = it.next().ok_or_else(|| format!("{a} needs a value"))?;
        let number = || value.parse().map_err(|e| format!("{a} {value}: {e}"));
        match a.as_str() {
            "--count" => out.count = number()?,
            "--seed" => out.seed = number()?,
            "--write" => out.write = Some(PathBuf::from(&value)),
            _ => {
                return Err(format!(
                    "unknown argument {a}: --count N, --seed S, --write DIR"
                ));
            }
        }
    }
    Ok(out)
}

fn main() -> ExitCode {
    let Args { count, seed, write } = match args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let mut tallies: Vec<Tally> = METHODS.iter().map(|_| Tally::default()).collect();
    for (fi, family) in Family::ALL.into_iter().enumerate() {
        for index in 0..count {
            let g = generate(family, seed, index);
            let sc = match scenario::from_source(Source {
                file: format!("{}.toml", g.name),
                dir: PathBuf::from("."),
                text: g.toml.clone(),
            }) {
                Ok(sc) => sc,
                Err(e) => {
                    eprintln!("error: a generated scene does not load: {e}");
                    return ExitCode::FAILURE;
                }
            };
            if let Some(dir) = &write {
                let path = dir.join(format!("{}.toml", g.name));
                if let Err(e) =
                    std::fs::create_dir_all(dir).and_then(|()| std::fs::write(&path, &g.toml))
                {
                    eprintln!("error: cannot write {}: {e}", path.display());
                    return ExitCode::FAILURE;
                }
            }
            let clock = Instant::now();
            let space = apf_field::Bounds {
                min: sc.space.min,
                max: sc.space.max,
            };
            let reference = match shortest::shortest(
                sc.field(),
                sc.mission.start,
                &space,
                REFERENCE_CLEARANCE,
                REFERENCE_CELLS,
            ) {
                Ok(Some(r)) => {
                    eprintln!(
                        "{:<18} reference   {:.1} m (string-pulled lattice path {:.1} m, lattice \
                         {} m, {} points; certificate {:.1} m) in {:.0} ms",
                        g.name,
                        r.length_m,
                        r.lattice_length_m,
                        r.resolution,
                        r.points.len(),
                        g.certificate.length(),
                        clock.elapsed().as_secs_f64() * 1e3
                    );
                    r.length_m
                }
                Ok(None) => {
                    eprintln!("error: {}: no reference path at 1 m clearance", g.name);
                    return ExitCode::FAILURE;
                }
                Err(e) => {
                    eprintln!("error: {}: {e}", g.name);
                    return ExitCode::FAILURE;
                }
            };
            for (m, method) in METHODS.iter().enumerate() {
                let line = tallies[m].record(fi, plan(&sc, method), reference);
                eprintln!("{:<18} {method:<11} {line}", g.name);
            }
        }
    }
    print(&tallies, count, seed);
    ExitCode::SUCCESS
}

fn print(tallies: &[Tally], count: u64, seed: u64) {
    let scenes = count * Family::ALL.len() as u64;
    println!(
        "{scenes} generated scenes ({count} per family, seed {seed}); baseline: traditional APF"
    );
    println!(
        "path ratio = plan length / shortest-path reference (string-pulled A* at 1 m clearance,"
    );
    println!("tautened, every segment proven clear), over arrived plans\n");
    println!(
        "| method | arrived | stuck | max steps | collided | diverged | left space | error | median ms | x baseline | p90 ms | max ms | ratio median | ratio max |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut base = f64::NAN;
    for (method, t) in METHODS.iter().zip(tallies) {
        let mut times = t.times.clone();
        times.sort_by(f64::total_cmp);
        let mut ratios = t.ratios.clone();
        ratios.sort_by(f64::total_cmp);
        let q = |v: &[f64], p: f64| {
            if v.is_empty() {
                f64::NAN
            } else {
                quantile(v, p)
            }
        };
        let median = q(&times, 0.5);
        if *method == "traditional" {
            base = median;
        }
        let [a, s, ms, c, d, l, e] = t.statuses;
        println!(
            "| {method} | {a}/{scenes} ({:.0} %) | {s} | {ms} | {c} | {d} | {l} | {e} | {median:.1} | {:.1} | {:.1} | {:.1} | {:.2} | {:.2} |",
            100.0 * a as f64 / scenes as f64,
            median / base,
            q(&times, 0.9),
            q(&times, 1.0),
            q(&ratios, 0.5),
            q(&ratios, 1.0),
        );
    }
    println!("\narrived per family\n");
    println!("| family | {} |", METHODS.join(" | "));
    println!("|---|{}", "---|".repeat(METHODS.len()));
    for (fi, family) in Family::ALL.into_iter().enumerate() {
        let cells: Vec<String> = tallies
            .iter()
            .map(|t| format!("{}/{}", t.per_family[fi].0, t.per_family[fi].1))
            .collect();
        println!("| {} | {} |", family.name(), cells.join(" | "));
    }
}
