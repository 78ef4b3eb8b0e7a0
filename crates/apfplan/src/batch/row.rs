//! One row of `results.csv` (docs/formats.md section 7.2): its columns, its line and the
//! parsing of a line back.

use std::fmt::Write as _;

/// The measured columns, in order, after `job, scenario, hash, name, <sweep keys>, method,
/// status, ran`; `reason` follows them.
pub const METRICS: [&str; 13] = [
    "steps",
    "flight_time_s",
    "path_length_m",
    "final_distance_m",
    "J",
    "J_distance",
    "J_accel",
    "min_clearance_m",
    "max_speed_mps",
    "max_accel_mps2",
    "max_control_mps2",
    "u_max",
    "plan_ms",
];

/// The index of a column in [`Row::metrics`].
#[derive(Clone, Copy, Debug)]
pub enum Metric {
    /// Flight time, s.
    FlightTime = 1,
    /// Path length, m.
    Length = 2,
    /// J.
    Cost = 4,
    /// `u_max` in force, m/s^2.
    UMax = 11,
    /// Planning time, ms.
    PlanMs = 12,
}

/// The status of a row whose scenario did not load or whose planner failed.
pub const ERROR: &str = "error";

/// One row: a scenario file at one sweep point planned with one method.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The job's index in the whole study's fixed order.
    pub job: usize,
    /// The scenario file as named.
    pub scenario: String,
    /// Its content hash (16 hex digits, FNV-1a 64 of the bytes); empty if unreadable.
    pub hash: String,
    /// The scenario's `name`; empty when it did not load.
    pub name: String,
    /// The sweep values, in the order of the sweep keys (TOML syntax).
    pub point: Vec<String>,
    /// The method asked for.
    pub method: String,
    /// The plan's status, or [`ERROR`].
    pub status: String,
    /// The method that made the plan (`auto` runs `improved` or `guided`); empty on error.
    pub ran: String,
    /// The [`METRICS`], `None` where there is no value (an error row, an infinite clearance).
    pub metrics: [Option<f64>; 13],
    /// The plan's reason, or the error with its causes.
    pub reason: String,
}

/// The key that makes a row unique: scenario, content hash, sweep point and method.
pub type Key = (String, String, Vec<String>, String);

impl Row {
    /// Its key.
    pub fn key(&self) -> Key {
        (
            self.scenario.clone(),
            self.hash.clone(),
            self.point.clone(),
            self.method.clone(),
        )
    }

    /// Whether it holds an error rather than a plan.
    pub fn failed(&self) -> bool {
        self.status == ERROR
    }

    /// A metric's value.
    pub fn get(&self, m: Metric) -> Option<f64> {
        self.metrics[m as usize]
    }

    /// The line of `results.csv`, with its final newline.
    pub fn to_line(&self) -> String {
        let mut fields = vec![
            self.job.to_string(),
            self.scenario.clone(),
            self.hash.clone(),
            self.name.clone(),
        ];
        fields.extend(self.point.iter().cloned());
        fields.extend([self.method.clone(), self.status.clone(), self.ran.clone()]);
        fields.extend(self.metrics.iter().map(|m| {
            m.filter(|x| x.is_finite())
                .map(|x| x.to_string())
                .unwrap_or_default()
        }));
        fields.push(self.reason.clone());
        let mut line = String::new();
        for (i, f) in fields.iter().enumerate() {
            if i > 0 {
                line.push(',');
            }
            let _ = write!(line, "{}", quote(f));
        }
        line.push('\n');
        line
    }

    /// Parses a line (without its newline) of a file with `keys` sweep columns.
    pub fn parse(line: &str, keys: usize) -> Option<Row> {
        let fields = split(line)?;
        if fields.len() != 4 + keys + 3 + METRICS.len() + 1 {
            return None;
        }
        let mut it = fields.into_iter();
        let mut next = || it.next().unwrap_or_default();
        let job = next().parse().ok()?;
        let (scenario, hash, name) = (next(), next(), next());
        let point = (0..keys).map(|_| next()).collect();
        let (method, status, ran) = (next(), next(), next());
        let mut metrics = [None; 13];
        for m in &mut metrics {
            let f = next();
            *m = if f.is_empty() {
                None
            } else {
                Some(f.parse::<f64>().ok().filter(|x| x.is_finite())?)
            };
        }
        Some(Row {
            job,
            scenario,
            hash,
            name,
            point,
            method,
            status,
            ran,
            metrics,
            reason: next(),
        })
    }
}

/// The header line of `results.csv` for the sweep `keys`, with its final newline.
pub fn header(keys: &[String]) -> String {
    let mut fields: Vec<String> = ["job", "scenario", "hash", "name"]
        .map(String::from)
        .to_vec();
    fields.extend(keys.iter().map(|k| format!("sweep:{k}")));
    fields.extend(["method", "status", "ran"].map(String::from));
    fields.extend(METRICS.map(String::from));
    fields.push("reason".into());
    let quoted: Vec<String> = fields.iter().map(|f| quote(f)).collect();
    format!("{}\n", quoted.join(","))
}

/// The sweep keys a header names, or `None` if it is no header of `results.csv`.
pub fn keys_of_header(line: &str) -> Option<Vec<String>> {
    let fields = split(line)?;
    let keys: Vec<String> = fields
        .iter()
        .filter_map(|f| f.strip_prefix("sweep:").map(str::to_owned))
        .collect();
    (header(&keys).trim_end_matches('\n') == line).then_some(keys)
}

/// A field as CSV writes it: quoted (quotes doubled) when it holds a comma, a quote or a
/// line break.
fn quote(f: &str) -> String {
    if f.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", f.replace('"', "\"\""))
    } else {
        f.to_owned()
    }
}

/// The fields of one CSV line, or `None` if a quote is left open.
fn split(line: &str) -> Option<Vec<String>> {
    let mut fields = Vec::new();
    let mut cur = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                cur.push('"');
            }
            (true, '"') => quoted = false,
            (false, '"') if cur.is_empty() => quoted = true,
            (false, ',') => fields.push(std::mem::take(&mut cur)),
            (_, c) => cur.push(c),
        }
    }
    if quoted {
        return None;
    }
    fields.push(cur);
    Some(fields)
}

/// FNV-1a 64 of `bytes` as 16 hex digits: the content hash of `results.csv`.
pub fn content_hash(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row() -> Row {
        Row {
            job: 7,
            scenario: "dir/a, \"b\".toml".into(),
            hash: content_hash(b"x"),
            name: "a".into(),
            point: vec!["0.5".into(), "\"sdc\"".into()],
            method: "improved".into(),
            status: "arrived".into(),
            ran: "improved".into(),
            metrics: [
                Some(12.0),
                Some(12.5),
                Some(1.0 / 3.0),
                None,
                Some(1e-300),
                Some(2.0),
                Some(3.0),
                None,
                Some(4.0),
                Some(5.0),
                Some(6.0),
                Some(0.5),
                Some(7.25),
            ],
            reason: "arrived, within 1 m".into(),
        }
    }

    #[test]
    fn a_row_reads_back_as_written() {
        let r = row();
        let line = r.to_line();
        assert!(line.ends_with('\n') && line.matches('\n').count() == 1);
        assert_eq!(Row::parse(line.trim_end_matches('\n'), 2), Some(r));
    }

    #[test]
    fn a_torn_or_foreign_line_does_not_parse() {
        let line = row().to_line();
        let line = line.trim_end_matches('\n');
        for cut in [5, line.len() / 2, line.len() - 3] {
            assert_eq!(Row::parse(&line[..cut], 2), None, "cut at {cut}");
        }
        assert_eq!(Row::parse(line, 1), None);
    }

    #[test]
    fn the_header_names_its_sweep_keys() {
        let keys = vec!["vehicle.u_max".to_owned(), "field.epsilon".to_owned()];
        let h = header(&keys);
        assert!(h.starts_with("job,scenario,hash,name,sweep:vehicle.u_max,sweep:field.epsilon,"));
        assert_eq!(keys_of_header(h.trim_end()), Some(keys));
        assert_eq!(keys_of_header("job,scenario"), None);
    }

    #[test]
    fn the_hash_is_fnv1a() {
        // The published FNV-1a 64 test vectors.
        assert_eq!(content_hash(b""), "cbf29ce484222325");
        assert_eq!(content_hash(b"a"), "af63dc4c8601ec8c");
    }
}
