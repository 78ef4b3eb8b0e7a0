//! One job run: the scenario's text with the sweep point written into it, loaded, planned
//! with one method on one thread, as a [`Row`] (an error is a row too).

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use apfplan::scenario::{self, Scenario, Source};

use super::row::{ERROR, Row, content_hash};
use super::spec::{Job, Method, Plan, Point, Sweep, shown};
use crate::summary::RunSummary;

/// The largest scenario file read, bytes (the loader's own limit, 128 MiB).
const MAX_FILE_BYTES: u64 = 128 * 1024 * 1024;

/// A scenario file as read once for all its jobs.
#[derive(Debug)]
pub struct Input {
    /// The file.
    pub path: PathBuf,
    /// As `results.csv` names it.
    pub shown: String,
    /// Its content hash; empty when it cannot be read.
    pub hash: String,
    /// Its text, `None` if it cannot be read as UTF-8 text of at most 128 MiB (its jobs then
    /// report the loader's own error).
    text: Option<String>,
}

impl Input {
    /// Reads `path` (a regular file only: a FIFO or device is never opened).
    pub fn read(path: &Path) -> Input {
        let bytes = std::fs::metadata(path)
            .ok()
            .filter(|m| m.is_file() && m.len() <= MAX_FILE_BYTES)
            .and_then(|_| std::fs::read(path).ok());
        let hash = bytes.as_deref().map(content_hash).unwrap_or_default();
        Input {
            path: path.to_path_buf(),
            shown: shown(path),
            hash,
            text: bytes.and_then(|b| String::from_utf8(b).ok()),
        }
    }

    /// The scenario at `point` of `sweeps`: the text with each key set, loaded and validated
    /// (a sweep value out of range is the loader's error, with the line of the edited text).
    fn load(&self, sweeps: &[Sweep], point: &Point) -> anyhow::Result<Scenario> {
        let Some(text) = &self.text else {
            // Unreadable, too large or not UTF-8: the loader says which, and where.
            let sc = scenario::load(&self.path)?;
            anyhow::ensure!(
                sweeps.is_empty(),
                "{}: the file changed while the batch read it",
                self.shown
            );
            return Ok(sc);
        };
        let text = if sweeps.is_empty() {
            text.clone()
        } else {
            match text.parse::<toml_edit::DocumentMut>() {
                Ok(mut doc) => {
                    for (s, v) in sweeps.iter().zip(point) {
                        set(&mut doc, &s.key, v)
                            .map_err(|e| anyhow::anyhow!("--sweep {}={v}: {e}", s.key))?;
                    }
                    doc.to_string()
                }
                // Not TOML: the loader reports the syntax error at its line and column.
                Err(_) => text.clone(),
            }
        };
        let dir = match self.path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        Ok(scenario::from_source(Source {
            file: self.shown.clone(),
            dir,
            text,
        })?)
    }
}

/// Sets the dotted `key` of `doc` to the TOML `value`, creating missing tables. A segment
/// that is a number indexes an array of tables (`obstacle.0.epsilon`) or an array. The
/// replaced value's comments are kept; an integer replacing a float is written as a float.
///
/// # Errors
/// A segment that names no table, an index past the end, a value that is not TOML.
pub fn set(doc: &mut toml_edit::DocumentMut, key: &str, value: &str) -> Result<(), String> {
    use toml_edit::{Item, TableLike, Value};
    let mut new: Value = value
        .parse()
        .map_err(|_| format!("`{value}` is not a TOML value"))?;
    let segments: Vec<&str> = key.split('.').collect();
    let (last, parents) = segments.split_last().ok_or("an empty key")?;
    let mut table: &mut dyn TableLike = doc.as_table_mut();
    let mut i = 0;
    while i < parents.len() {
        let seg = parents[i];
        if !table.contains_key(seg) {
            table.insert(seg, toml_edit::table());
        }
        let item = table.get_mut(seg).ok_or_else(|| format!("no `{seg}`"))?;
        let index = parents.get(i + 1).and_then(|s| s.parse::<usize>().ok());
        table = match (item, index) {
            (Item::ArrayOfTables(a), Some(n)) => {
                i += 1;
                let len = a.len();
                a.get_mut(n)
                    .map(|t| t as &mut dyn TableLike)
                    .ok_or_else(|| format!("`{seg}` has {len} entries, no entry {n}"))?
            }
            (Item::Value(Value::Array(a)), Some(n)) => {
                i += 1;
                let len = a.len();
                a.get_mut(n)
                    .and_then(Value::as_inline_table_mut)
                    .map(|t| t as &mut dyn TableLike)
                    .ok_or_else(|| format!("`{seg}` has no table at entry {n} of {len}"))?
            }
            (item, _) => item
                .as_table_like_mut()
                .ok_or_else(|| format!("`{seg}` is not a table"))?,
        };
        i += 1;
    }
    match table.get_mut(last) {
        Some(Item::Value(old)) => {
            if let (Value::Float(_), Value::Integer(n)) = (&*old, &new) {
                // Exact for every integer a scenario key holds (far below 2^53).
                #[allow(clippy::cast_precision_loss)]
                let x = *n.value() as f64;
                new = Value::from(x);
            }
            let decor = old.decor().clone();
            *new.decor_mut() = decor;
            *old = new;
        }
        Some(_) => return Err(format!("`{last}` is a table, not a value")),
        None => {
            table.insert(last, Item::Value(new));
        }
    }
    Ok(())
}

/// Runs `job` of `plan` on the scenario `input`, with a memory budget of `memory_budget`
/// bytes per plan; the plan itself when `keep`.
pub fn run(
    plan: &Plan,
    job: &Job,
    input: &Input,
    memory_budget: u64,
) -> (Row, Option<planner::Plan>) {
    let point = &plan.points[job.point];
    let mut row = Row {
        job: job.index,
        scenario: input.shown.clone(),
        hash: input.hash.clone(),
        name: String::new(),
        point: point.clone(),
        method: job.method.name().into(),
        status: ERROR.into(),
        ran: String::new(),
        metrics: [None; 13],
        reason: String::new(),
    };
    let sc = match input.load(&plan.sweeps, point) {
        Ok(sc) => sc,
        Err(e) => {
            row.reason = causes(&e);
            return (row, None);
        }
    };
    row.name.clone_from(&sc.name);
    match plan_serial(&sc, job.method, memory_budget) {
        Ok(p) => {
            let s = RunSummary::of(&p);
            row.status = s.status;
            row.ran = s.method;
            row.metrics = [
                Some(s.steps as f64),
                Some(s.flight_time_s),
                Some(s.path_length_m),
                Some(s.final_distance_m),
                Some(s.cost.total),
                Some(s.cost.distance),
                Some(s.cost.accel),
                s.min_clearance_m,
                Some(s.max_speed_mps),
                Some(s.max_accel_mps2),
                Some(s.max_control_mps2),
                Some(sc.vehicle.u_max),
                Some(s.plan_time_ms),
            ];
            row.reason = s.reason;
            (row, Some(p))
        }
        Err(e) => {
            row.metrics[super::row::Metric::UMax as usize] = Some(sc.vehicle.u_max);
            row.reason = causes(&e.context(format!("the {} planner failed", job.method.name())));
            (row, None)
        }
    }
}

/// Plans `sc` with `method` on the calling thread alone (the batch spreads its jobs over the
/// threads; the plan is the same either way, `planner::Settings::parallel`), in the field with
/// the obstacles' motions as `apfplan plan` does ([`apfplan::timed::planning_field`]).
fn plan_serial(sc: &Scenario, method: Method, memory_budget: u64) -> anyhow::Result<planner::Plan> {
    let settings = planner::Settings {
        memory_budget,
        parallel: false,
        ..sc.settings()
    };
    let field = apfplan::timed::planning_field(sc)
        .context("the field of the moving obstacles could not be built")?;
    Ok(crate::engine::plan_on(
        &field,
        sc.mission.start,
        &settings,
        method.run(),
        &crate::engine::guide_settings(sc),
    )?)
}

/// The error and its causes on one line: the first line of each (a scenario error's snippet
/// is left out; its file, line and column stay), joined by `: `.
fn causes(e: &anyhow::Error) -> String {
    e.chain()
        .map(|c| c.to_string().lines().next().unwrap_or_default().to_owned())
        .collect::<Vec<_>>()
        .join(": ")
}

#[cfg(test)]
mod tests {
    use super::set;

    fn edited(text: &str, key: &str, value: &str) -> Result<String, String> {
        let mut doc: toml_edit::DocumentMut = text.parse().expect("toml");
        set(&mut doc, key, value).map(|()| doc.to_string())
    }

    #[test]
    fn a_sweep_replaces_a_value_in_place_keeping_lines_and_comments() {
        let text = "name = \"a\"\n[vehicle]\nu_max = 0.1 # the bound\nmass = 1.0\n";
        let out = edited(text, "vehicle.u_max", "2").expect("set");
        assert_eq!(
            out,
            "name = \"a\"\n[vehicle]\nu_max = 2.0 # the bound\nmass = 1.0\n"
        );
    }

    #[test]
    fn a_sweep_adds_missing_keys_and_tables_and_indexes_arrays_of_tables() {
        let text =
            "name = \"a\"\n\n[[obstacle]]\nkind = \"ball\"\n\n[[obstacle]]\nkind = \"ball\"\n";
        let out = edited(text, "obstacle.1.epsilon", "5.0").expect("set");
        let doc: toml::Table = toml::from_str(&out).expect("toml");
        assert_eq!(doc["obstacle"][1]["epsilon"].as_float(), Some(5.0));
        assert!(doc["obstacle"][0].get("epsilon").is_none());
        let out = edited(text, "planner.dt", "0.5").expect("set");
        let doc: toml::Table = toml::from_str(&out).expect("toml");
        assert_eq!(doc["planner"]["dt"].as_float(), Some(0.5));
        assert!(edited(text, "obstacle.2.epsilon", "5.0").is_err());
        assert!(edited(text, "name.x", "5.0").is_err());
    }
}
