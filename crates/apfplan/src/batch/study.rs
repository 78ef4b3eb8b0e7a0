//! `summary.md` (docs/formats.md section 7.3): arrival rates and the distributions of J, flight
//! time, path length and planning time per method, per sweep value, and the ratio of J
//! improved/traditional on the scenes both methods crossed.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::row::{Metric, Row};

/// The `q`-quantile of `xs` by linear interpolation between order statistics (the "type 7"
/// estimate of most statistics packages): `x(h)` at `h = (n - 1) q` of the sorted values.
/// `None` for no values.
pub fn quantile(xs: &[f64], q: f64) -> Option<f64> {
    let mut v: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let h = (v.len() - 1) as f64 * q.clamp(0.0, 1.0);
    // 0 <= h <= n - 1.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(v.len() - 1);
    Some(v[lo] + (h - lo as f64) * (v[hi] - v[lo]))
}

/// A number for the table: 4 significant digits at most, no exponent below 1e6.
fn num(x: f64) -> String {
    let a = x.abs();
    if a >= 1000.0 {
        format!("{x:.0}")
    } else if a >= 10.0 {
        format!("{x:.1}")
    } else if a >= 1.0 {
        format!("{x:.2}")
    } else {
        format!("{x:.3}")
    }
}

/// `median / p90 / max` of `xs`, `-` without values.
fn spread(xs: &[f64]) -> String {
    match (quantile(xs, 0.5), quantile(xs, 0.9), quantile(xs, 1.0)) {
        (Some(m), Some(p), Some(x)) => format!("{} / {} / {}", num(m), num(p), num(x)),
        _ => "-".into(),
    }
}

/// The share of `part` in `whole` as a percentage, `-` for none.
fn rate(part: usize, whole: usize) -> String {
    if whole == 0 {
        "-".into()
    } else {
        format!("{:.1} %", 100.0 * part as f64 / whole as f64)
    }
}

/// The figures of a group of rows.
struct Group<'a> {
    rows: Vec<&'a Row>,
}

impl Group<'_> {
    fn arrived(&self) -> impl Iterator<Item = &&Row> {
        self.rows.iter().filter(|r| r.status == "arrived")
    }

    fn of_arrived(&self, m: Metric) -> Vec<f64> {
        self.arrived().filter_map(|r| r.get(m)).collect()
    }

    /// The table line: rows, failed, arrived, arrival rate, J, flight time, length, plan ms.
    fn line(&self, label: &str) -> String {
        let ran: Vec<&&Row> = self.rows.iter().filter(|r| !r.failed()).collect();
        let arrived = self.arrived().count();
        let plan_ms: Vec<f64> = ran.iter().filter_map(|r| r.get(Metric::PlanMs)).collect();
        format!(
            "| {label} | {} | {} | {arrived} | {} | {} | {} | {} | {} |\n",
            self.rows.len(),
            self.rows.len() - ran.len(),
            rate(arrived, ran.len()),
            spread(&self.of_arrived(Metric::Cost)),
            spread(&self.of_arrived(Metric::FlightTime)),
            spread(&self.of_arrived(Metric::Length)),
            spread(&plan_ms),
        )
    }
}

const TABLE_HEAD: &str = "| {} | rows | failed | arrived | arrival rate | J (median / p90 / max) | flight time s | path length m | plan ms |\n|---|---|---|---|---|---|---|---|---|\n";

fn table_head(first: &str) -> String {
    TABLE_HEAD.replacen("{}", first, 1)
}

/// The methods in the order they first appear.
pub fn methods(rows: &[Row]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for r in rows {
        if !out.contains(&r.method) {
            out.push(r.method.clone());
        }
    }
    out
}

/// The values of sweep key `k` in the order they first appear.
pub fn values(rows: &[Row], k: usize) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for r in rows {
        if !out.contains(&r.point[k]) {
            out.push(r.point[k].clone());
        }
    }
    out
}

/// The J ratios improved/traditional over the (scenario, sweep point) pairs where both
/// arrived, with the sweep point of each.
pub fn ratios(rows: &[Row]) -> Vec<(Vec<String>, f64)> {
    type Pair = (Option<f64>, Option<f64>);
    let mut pairs: BTreeMap<(String, String, Vec<String>), Pair> = BTreeMap::new();
    for r in rows.iter().filter(|r| r.status == "arrived") {
        let e = pairs
            .entry((r.scenario.clone(), r.hash.clone(), r.point.clone()))
            .or_default();
        match r.method.as_str() {
            "traditional" => e.0 = r.get(Metric::Cost),
            "improved" => e.1 = r.get(Metric::Cost),
            _ => {}
        }
    }
    pairs
        .into_iter()
        .filter_map(|((_, _, point), pair)| match pair {
            (Some(t), Some(i)) if t > 0.0 => Some((point, i / t)),
            _ => None,
        })
        .collect()
}

/// `summary.md` of the rows with sweep keys `keys`.
pub fn markdown(keys: &[String], rows: &[Row]) -> String {
    let mut s = String::from("# Batch summary\n\n");
    let failed = rows.iter().filter(|r| r.failed()).count();
    let scenes: std::collections::BTreeSet<(&str, &str)> = rows
        .iter()
        .map(|r| (r.scenario.as_str(), r.hash.as_str()))
        .collect();
    let _ = writeln!(
        s,
        "{} rows ({} scenario files x {} sweep points x {} methods), {failed} failed.\n",
        rows.len(),
        scenes.len(),
        rows.iter()
            .map(|r| &r.point)
            .collect::<std::collections::BTreeSet<_>>()
            .len(),
        methods(rows).len(),
    );
    s.push_str(
        "The arrival rate counts the rows that ran (failed rows are left out); J, flight time \
         and path length are over the arrived rows; plan ms over the rows that ran. Each \
         cell gives the median, the 90th percentile and the largest value (quantiles \
         interpolated linearly between order statistics).\n\n## Per method\n\n",
    );
    let methods = methods(rows);
    s.push_str(&table_head("method"));
    for m in &methods {
        let g = Group {
            rows: rows.iter().filter(|r| &r.method == m).collect(),
        };
        s.push_str(&g.line(m));
    }
    for (k, key) in keys.iter().enumerate() {
        let _ = write!(s, "\n## Per value of `{key}`\n\n");
        s.push_str(&table_head(&format!("`{key}`, method")));
        for v in values(rows, k) {
            for m in &methods {
                let g = Group {
                    rows: rows
                        .iter()
                        .filter(|r| &r.method == m && r.point[k] == v)
                        .collect(),
                };
                s.push_str(&g.line(&format!("{v}, {m}")));
            }
        }
    }
    let ratios = ratios(rows);
    s.push_str("\n## J improved / traditional\n\n");
    if ratios.is_empty() {
        s.push_str(
            "No scene at a sweep point where both the traditional and the improved method \
             arrived.\n",
        );
        return s;
    }
    s.push_str(
        "Over the scenes (at each sweep point) where both methods arrived; below 1 the \
         improved plan costs less.\n\n| group | pairs | below 1 | median | p90 | max |\n\
         |---|---|---|---|---|---|\n",
    );
    let line = |label: &str, xs: &[f64]| {
        let below = xs.iter().filter(|&&x| x < 1.0).count();
        let q = |p| quantile(xs, p).map_or_else(|| "-".into(), num);
        format!(
            "| {label} | {} | {} | {} | {} | {} |\n",
            xs.len(),
            rate(below, xs.len()),
            q(0.5),
            q(0.9),
            q(1.0)
        )
    };
    let all: Vec<f64> = ratios.iter().map(|r| r.1).collect();
    s.push_str(&line("all", &all));
    for (k, key) in keys.iter().enumerate() {
        for v in values(rows, k) {
            let xs: Vec<f64> = ratios
                .iter()
                .filter(|(p, _)| p[k] == v)
                .map(|r| r.1)
                .collect();
            s.push_str(&line(&format!("`{key}` = {v}"), &xs));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::quantile;

    #[test]
    // The quantiles of these values are exact in binary.
    #[allow(clippy::float_cmp)]
    fn quantiles_interpolate_between_order_statistics() {
        let xs = [4.0, 1.0, 3.0, 2.0];
        assert_eq!(quantile(&xs, 0.5), Some(2.5));
        assert_eq!(quantile(&xs, 1.0), Some(4.0));
        assert_eq!(quantile(&xs, 0.0), Some(1.0));
        // h = 3 * 0.9 = 2.7: 3 + 0.7 * (4 - 3).
        assert!((quantile(&xs, 0.9).expect("q") - 3.7).abs() < 1e-12);
        assert_eq!(quantile(&[], 0.5), None);
        assert_eq!(quantile(&[5.0], 0.9), Some(5.0));
    }
}
