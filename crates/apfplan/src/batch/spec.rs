//! What a batch runs: the scenario files, the sweep points, the methods and the jobs they make
//! in their fixed order, and the share of them a shard runs.

use std::path::{Path, PathBuf};

use crate::engine::Run;

/// A method of `--method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, clap::ValueEnum)]
pub enum Method {
    /// The traditional APF (u = 0).
    Traditional,
    /// The improved method (optimal additional control).
    Improved,
    /// The improved method along a global guide through free space.
    Guided,
    /// The improved method, falling back to guided when it does not arrive.
    Auto,
}

impl Method {
    /// The planner run it names.
    pub fn run(self) -> Run {
        match self {
            Method::Traditional => Run::Traditional,
            Method::Improved => Run::Improved,
            Method::Guided => Run::Guided,
            Method::Auto => Run::Auto,
        }
    }

    /// Its name in `results.csv`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Traditional => "traditional",
            Method::Improved => "improved",
            Method::Guided => "guided",
            Method::Auto => "auto",
        }
    }
}

/// One `--sweep KEY=V1,V2,...`: a dotted scenario key and the TOML values it takes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Sweep {
    /// The dotted key as given (`vehicle.u_max`, `obstacle.0.epsilon`).
    pub key: String,
    /// The values in TOML syntax, canonical (`0.5`, `"sdc"`), in the order given.
    pub values: Vec<String>,
}

/// `--sweep KEY=V1,V2,...`: each value is TOML (`0.5`, `200`, `true`, `"sdc"`); a bare word
/// that is not TOML is a string (`sdc` is `"sdc"`).
///
/// # Errors
/// A message for clap: no `=`, an empty key or key segment, no value.
pub fn parse_sweep(s: &str) -> Result<Sweep, String> {
    let (key, values) = s
        .split_once('=')
        .ok_or_else(|| format!("`{s}` is not KEY=V1,V2,...: no `=`"))?;
    let key = key.trim();
    if key.is_empty() || key.split('.').any(|seg| seg.trim().is_empty()) {
        return Err(format!(
            "`{key}` is not a dotted scenario key such as `vehicle.u_max`"
        ));
    }
    let values: Vec<String> = values
        .split(',')
        .map(str::trim)
        .filter(|v| !v.is_empty())
        .map(canonical_value)
        .collect();
    if values.is_empty() {
        return Err(format!("`{s}` gives no value after `=`"));
    }
    Ok(Sweep {
        key: key.to_owned(),
        values,
    })
}

/// A value in TOML syntax: as typed if it parses as a TOML value, else a quoted string.
fn canonical_value(v: &str) -> String {
    match v.parse::<toml_edit::Value>() {
        Ok(value) => value.to_string().trim().to_owned(),
        Err(_) => toml_edit::Value::from(v).to_string().trim().to_owned(),
    }
}

/// One sweep point: a value for every sweep key, in the order of the `--sweep` flags.
pub type Point = Vec<String>;

/// Every sweep point: the Cartesian product of the sweeps' values, the first sweep outermost;
/// one empty point without sweeps.
pub fn points(sweeps: &[Sweep]) -> Vec<Point> {
    let mut out: Vec<Point> = vec![Vec::new()];
    for s in sweeps {
        out = out
            .iter()
            .flat_map(|p| {
                s.values.iter().map(move |v| {
                    let mut q = p.clone();
                    q.push(v.clone());
                    q
                })
            })
            .collect();
    }
    out
}

/// `--shard I/N`: the jobs whose index is `I` modulo `N` (`0 <= I < N`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// `I`, 0-based.
    pub index: usize,
    /// `N`.
    pub count: usize,
}

impl Shard {
    /// Whether the job of index `job` is this shard's.
    pub fn holds(self, job: usize) -> bool {
        job % self.count == self.index
    }
}

/// `--shard I/N` with `0 <= I < N`.
///
/// # Errors
/// A message for clap.
pub fn parse_shard(s: &str) -> Result<Shard, String> {
    let bad = || format!("`{s}` is not I/N with 0 <= I < N (0-based, e.g. 0/4 to 3/4)");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let index: usize = i.trim().parse().map_err(|_| bad())?;
    let count: usize = n.trim().parse().map_err(|_| bad())?;
    if count == 0 || index >= count {
        return Err(bad());
    }
    Ok(Shard { index, count })
}

/// The scenario files named: each file as given, each folder's `*.toml` files (not its
/// sub-folders) sorted by name; a file named twice counts once, where it first appears.
///
/// # Errors
/// A folder that cannot be read, a path that does not exist.
pub fn scenario_files(inputs: &[PathBuf]) -> Result<Vec<PathBuf>, String> {
    let mut out: Vec<PathBuf> = Vec::new();
    for input in inputs {
        if input.is_dir() {
            let entries = std::fs::read_dir(input)
                .map_err(|e| format!("cannot read the folder `{}`: {e}", input.display()))?;
            let mut found: Vec<PathBuf> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "toml"))
                .collect();
            found.sort();
            if found.is_empty() {
                return Err(format!(
                    "the folder `{}` holds no scenario file (*.toml)",
                    input.display()
                ));
            }
            out.extend(found);
        } else if std::fs::symlink_metadata(input).is_ok() {
            // A file that cannot be loaded is a row with its error, not the end of the batch.
            out.push(input.clone());
        } else {
            return Err(format!("`{}` does not exist", input.display()));
        }
    }
    let mut seen = std::collections::HashSet::new();
    out.retain(|p| seen.insert(p.clone()));
    Ok(out)
}

/// One job: a scenario file at one sweep point planned with one method.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Job {
    /// Its index in the whole study's fixed order (scenario, then sweep point, then method).
    pub index: usize,
    /// The index of its scenario file in [`Plan::files`].
    pub file: usize,
    /// The index of its sweep point in [`Plan::points`].
    pub point: usize,
    /// The method.
    pub method: Method,
}

/// The whole study: its files, sweeps, points, methods and jobs in their fixed order.
#[derive(Debug)]
pub struct Plan {
    /// The scenario files.
    pub files: Vec<PathBuf>,
    /// The sweeps.
    pub sweeps: Vec<Sweep>,
    /// The sweep points.
    pub points: Vec<Point>,
    /// Every job: for each file, each point, each method.
    pub jobs: Vec<Job>,
}

impl Plan {
    /// The study of `files` x the points of `sweeps` x `methods`.
    pub fn new(files: Vec<PathBuf>, sweeps: Vec<Sweep>, methods: &[Method]) -> Self {
        let points = points(&sweeps);
        let mut jobs = Vec::with_capacity(files.len() * points.len() * methods.len());
        for file in 0..files.len() {
            for point in 0..points.len() {
                for &method in methods {
                    jobs.push(Job {
                        index: jobs.len(),
                        file,
                        point,
                        method,
                    });
                }
            }
        }
        Plan {
            files,
            sweeps,
            points,
            jobs,
        }
    }

    /// The sweep keys, in order.
    pub fn keys(&self) -> Vec<String> {
        self.sweeps.iter().map(|s| s.key.clone()).collect()
    }
}

/// The path of a scenario as `results.csv` records it.
pub fn shown(path: &Path) -> String {
    path.display().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_are_the_cartesian_product_first_sweep_outermost() {
        let a = parse_sweep("vehicle.u_max=0.1,2").expect("sweep");
        let b = parse_sweep("planner.linearisation=jacobian,\"sdc\"").expect("sweep");
        assert_eq!(b.values, ["\"jacobian\"", "\"sdc\""]);
        let p = points(&[a, b]);
        assert_eq!(
            p,
            [
                ["0.1", "\"jacobian\""],
                ["0.1", "\"sdc\""],
                ["2", "\"jacobian\""],
                ["2", "\"sdc\""]
            ]
        );
        assert_eq!(points(&[]), [Vec::<String>::new()]);
    }

    #[test]
    fn bad_sweeps_and_shards_are_refused() {
        assert!(parse_sweep("vehicle.u_max").is_err());
        assert!(parse_sweep("vehicle..u_max=1").is_err());
        assert!(parse_sweep("vehicle.u_max=").is_err());
        assert!(parse_shard("2/2").is_err());
        assert!(parse_shard("0/0").is_err());
        assert!(parse_shard("1").is_err());
        assert_eq!(parse_shard("1/3"), Ok(Shard { index: 1, count: 3 }));
    }

    #[test]
    fn shards_partition_the_jobs() {
        let n = 3;
        for job in 0..20 {
            let holders = (0..n)
                .filter(|&index| Shard { index, count: n }.holds(job))
                .count();
            assert_eq!(holders, 1, "job {job}");
        }
    }
}
