//! The time series of `view.html`, read from a run's files: the plans (`<method>.csv` with the
//! status of `summary.json`), the flown path of `track` (`track.csv`), a moving world's UAV
//! (`fly.csv`: `t,x,y,z,vx,vy,vz`, then any further columns, `ux,uy,uz` used where present)
//! and moving obstacles (`obstacles.csv`, long form `t,name,x,y,z`: an obstacle's centre at
//! `t`).

use nalgebra::Vector3;
use serde::Serialize;

use super::ViewError;
use super::scene::{ShapeView, shape_view};
use crate::scenario::Scenario;

/// One plan as drawn.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlanView {
    /// `traditional`, `improved` or `guided`.
    pub method: String,
    /// Its status in `summary.json` (`arrived`, `stuck`, ...).
    pub status: String,
    /// Why it ended so.
    pub reason: String,
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Sample positions, m.
    pub p: Vec<[f64; 3]>,
    /// `|v|` at each sample, m/s (to 1e-4).
    pub speed: Vec<f64>,
    /// `|u|` at each sample, m/s^2 (to 1e-6).
    pub u: Vec<f64>,
    /// The clearance of each sample from the static scene, m (to 1 mm); `None` when the scene
    /// has neither obstacles nor ground.
    pub clearance: Option<Vec<f64>>,
    /// Where a plan that did not arrive ends (the stuck point), else `None`.
    pub end: Option<[f64; 3]>,
}

/// One UAV along time.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct UavSeries {
    /// Its name (`quadrotor` for the flight of `track`, `uav` for `fly.csv`).
    pub name: String,
    /// Sample times, s, increasing.
    pub t: Vec<f64>,
    /// Positions, m, exactly as in the file.
    pub p: Vec<[f64; 3]>,
    /// Velocities, m/s, where the file has them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub v: Option<Vec<[f64; 3]>>,
    /// Additional controls, m/s^2, where the file has them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub u: Option<Vec<[f64; 3]>>,
    /// The clearance of each sample from the static scene, m (to 1 mm), where known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clearance: Option<Vec<f64>>,
    /// A swarm's UAV: its status in the swarm's summary (`arrived`, `stuck`, `separation`,
    /// ...); `None` outside a swarm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub status: Option<String>,
    /// A swarm's UAV: its target, m; `None` outside a swarm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target: Option<[f64; 3]>,
}

/// A moving obstacle along time.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Mover {
    /// The obstacle's name in the scenario.
    pub name: String,
    /// Its shape at its pose at `t[0]`, relative to its centre then.
    pub shape: ShapeView,
    /// Sample times, s, increasing.
    pub t: Vec<f64>,
    /// Its centre at each time, m.
    pub centre: Vec<[f64; 3]>,
}

/// The closest approach between two UAVs (centre to centre).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Approach {
    /// When, s.
    pub t: f64,
    /// The one UAV.
    pub a: String,
    /// The other.
    pub b: String,
    /// Their distance then, m.
    pub distance: f64,
    /// Where `a` was.
    pub pa: [f64; 3],
    /// Where `b` was.
    pub pb: [f64; 3],
}

/// One run of `summary.json`: what the view needs of it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RunInfo {
    /// `method`.
    pub method: String,
    /// `status`.
    pub status: String,
    /// `reason`.
    pub reason: String,
}

fn malformed(file: &str, line: usize, message: impl Into<String>) -> ViewError {
    ViewError::Malformed {
        file: file.into(),
        line,
        message: message.into(),
    }
}

/// The runs of a run's `summary.json` (named `file` in messages), in the order run.
///
/// # Errors
/// [`ViewError::Missing`] without the file, [`ViewError::Malformed`] if it is not a summary.
pub fn summary_runs(file: &str, bytes: Option<&[u8]>) -> Result<Vec<RunInfo>, ViewError> {
    let bytes = bytes.ok_or_else(|| ViewError::Missing(file.into()))?;
    let v: serde_json::Value =
        serde_json::from_slice(bytes).map_err(|e| malformed(file, e.line(), e.to_string()))?;
    let runs = v
        .get("runs")
        .and_then(serde_json::Value::as_array)
        .ok_or_else(|| malformed(file, 0, "no list `runs`"))?;
    let text = |run: &serde_json::Value, key: &str| {
        run.get(key)
            .and_then(serde_json::Value::as_str)
            .map(str::to_owned)
    };
    runs.iter()
        .enumerate()
        .map(|(i, run)| {
            let method = text(run, "method")
                .filter(|m| matches!(m.as_str(), "traditional" | "improved" | "guided"))
                .ok_or_else(|| malformed(file, 0, format!("runs[{i}] has no known `method`")))?;
            Ok(RunInfo {
                method,
                status: text(run, "status").unwrap_or_default(),
                reason: text(run, "reason").unwrap_or_default(),
            })
        })
        .collect()
}

/// The scenario's name that `summary.json` records.
///
/// # Errors
/// As [`summary_runs`].
pub fn summary_scenario(bytes: &[u8]) -> Result<String, ViewError> {
    let v: serde_json::Value = serde_json::from_slice(bytes)
        .map_err(|e| malformed("summary.json", e.line(), e.to_string()))?;
    v.get("scenario")
        .and_then(serde_json::Value::as_str)
        .map(str::to_owned)
        .ok_or_else(|| malformed("summary.json", 0, "no string `scenario`"))
}

/// A CSV file of apfplan's: its header's column names and its rows as text fields.
struct Csv<'a> {
    file: &'a str,
    header: Vec<&'a str>,
    rows: Vec<(usize, Vec<&'a str>)>,
}

impl<'a> Csv<'a> {
    fn parse(file: &'a str, bytes: &'a [u8]) -> Result<Self, ViewError> {
        let text = std::str::from_utf8(bytes).map_err(|e| malformed(file, 0, e.to_string()))?;
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let header: Vec<&str> = lines
            .next()
            .ok_or_else(|| malformed(file, 1, "no header"))?
            .1
            .split(',')
            .map(str::trim)
            .collect();
        let mut rows = Vec::new();
        for (i, line) in lines {
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() != header.len() {
                return Err(malformed(
                    file,
                    i + 1,
                    format!("{} fields, the header has {}", fields.len(), header.len()),
                ));
            }
            rows.push((i + 1, fields));
        }
        if rows.is_empty() {
            return Err(malformed(file, 2, "no rows"));
        }
        Ok(Csv { file, header, rows })
    }

    /// The index of a column, or `None`.
    fn find(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| *h == name)
    }

    /// The index of a column that must be there.
    fn column(&self, name: &str) -> Result<usize, ViewError> {
        self.find(name)
            .ok_or_else(|| malformed(self.file, 1, format!("no column `{name}`")))
    }

    /// The finite number in column `c` of a row.
    fn number(&self, line: usize, fields: &[&str], c: usize) -> Result<f64, ViewError> {
        fields[c]
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| {
                malformed(
                    self.file,
                    line,
                    format!(
                        "`{}` is not a finite number ({})",
                        fields[c], self.header[c]
                    ),
                )
            })
    }

    /// The columns `names` of every row, as numbers.
    fn columns<const N: usize>(&self, names: [&str; N]) -> Result<Vec<[f64; N]>, ViewError> {
        let idx = names.map(|n| self.column(n));
        let mut cols = [0; N];
        for (c, i) in cols.iter_mut().zip(idx) {
            *c = i?;
        }
        self.rows
            .iter()
            .map(|(line, f)| {
                let mut out = [0.0; N];
                for (o, &c) in out.iter_mut().zip(&cols) {
                    *o = self.number(*line, f, c)?;
                }
                Ok(out)
            })
            .collect()
    }

    /// Like [`Self::columns`], or `None` when the file lacks one of them.
    fn optional<const N: usize>(
        &self,
        names: [&str; N],
    ) -> Result<Option<Vec<[f64; N]>>, ViewError> {
        if names.iter().all(|n| self.find(n).is_some()) {
            self.columns(names).map(Some)
        } else {
            Ok(None)
        }
    }
}

/// Times must increase strictly, for the page's interpolation.
fn check_times(file: &str, t: &[f64]) -> Result<(), ViewError> {
    match t.windows(2).position(|w| w[1] <= w[0]) {
        Some(i) => Err(malformed(
            file,
            i + 3,
            format!("time {} does not increase on {}", t[i + 1], t[i]),
        )),
        None => Ok(()),
    }
}

fn norm(v: &[f64; 3]) -> f64 {
    Vector3::from(*v).norm()
}

fn round(x: f64, unit: f64) -> f64 {
    (x / unit).round() * unit
}

/// The clearance of each point from the scenario's static scene, to 1 mm.
fn clearances(sc: &Scenario, p: &[[f64; 3]]) -> Option<Vec<f64>> {
    let field = sc.field();
    p.iter()
        .map(|q| {
            field
                .clearance(&Vector3::from(*q))
                .map(|c| round(c.distance, 1e-3))
        })
        .collect()
}

/// A plan from its CSV (`k,t,x,y,z,vx,vy,vz,ax,ay,az,ux,uy,uz`) and its run's status.
///
/// # Errors
/// [`ViewError::Malformed`] for a file that is not a plan CSV.
pub fn plan_view(
    sc: &Scenario,
    run: RunInfo,
    file: &str,
    bytes: &[u8],
) -> Result<PlanView, ViewError> {
    let csv = Csv::parse(file, bytes)?;
    let rows = csv.columns(["t", "x", "y", "z", "vx", "vy", "vz", "ux", "uy", "uz"])?;
    let t: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    check_times(file, &t)?;
    let p: Vec<[f64; 3]> = rows.iter().map(|r| [r[1], r[2], r[3]]).collect();
    let end = (run.status != "arrived").then(|| p[p.len() - 1]);
    Ok(PlanView {
        speed: rows
            .iter()
            .map(|r| round(norm(&[r[4], r[5], r[6]]), 1e-4))
            .collect(),
        u: rows
            .iter()
            .map(|r| round(norm(&[r[7], r[8], r[9]]), 1e-6))
            .collect(),
        clearance: clearances(sc, &p),
        method: run.method,
        status: run.status,
        reason: run.reason,
        t,
        p,
        end,
    })
}

/// The quadrotor's flown path from `track.csv` (`t,x_ref,y_ref,z_ref,x,y,z,...`).
///
/// # Errors
/// [`ViewError::Malformed`] for a file that is not `track.csv`.
pub fn track_series(sc: &Scenario, bytes: &[u8]) -> Result<UavSeries, ViewError> {
    let csv = Csv::parse("track.csv", bytes)?;
    let rows = csv.columns(["t", "x", "y", "z"])?;
    let t: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    check_times("track.csv", &t)?;
    let p: Vec<[f64; 3]> = rows.iter().map(|r| [r[1], r[2], r[3]]).collect();
    Ok(UavSeries {
        name: "quadrotor".into(),
        clearance: clearances(sc, &p),
        t,
        p,
        v: None,
        u: None,
        status: None,
        target: None,
    })
}

/// The UAV `name` of a moving world from its `fly.csv` (`file`: `t,x,y,z,vx,vy,vz`, then any
/// further columns; `ux,uy,uz` where present). No clearance: the world moves, so the static
/// scene's would mislead.
///
/// # Errors
/// [`ViewError::Malformed`] for a file without those columns.
pub fn fly_series(file: &str, name: &str, bytes: &[u8]) -> Result<UavSeries, ViewError> {
    let csv = Csv::parse(file, bytes)?;
    let rows = csv.columns(["t", "x", "y", "z", "vx", "vy", "vz"])?;
    let t: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    check_times(file, &t)?;
    Ok(UavSeries {
        name: name.into(),
        t,
        p: rows.iter().map(|r| [r[1], r[2], r[3]]).collect(),
        v: Some(rows.iter().map(|r| [r[4], r[5], r[6]]).collect()),
        u: csv.optional(["ux", "uy", "uz"])?,
        clearance: None,
        status: None,
        target: None,
    })
}

/// A swarm's UAV `name` along world time from its plan CSV (`file`, the plan format): the
/// plan's sample times are relative to its start, so world time is `start + t` (`start` the
/// UAV's start time and delay). The velocity, the additional control and the clearance from
/// the static scene at every sample.
///
/// # Errors
/// [`ViewError::Malformed`] for a file that is not a plan CSV.
pub fn plan_series(
    sc: &Scenario,
    name: &str,
    file: &str,
    bytes: &[u8],
    start: f64,
) -> Result<UavSeries, ViewError> {
    let csv = Csv::parse(file, bytes)?;
    let rows = csv.columns(["t", "x", "y", "z", "vx", "vy", "vz", "ux", "uy", "uz"])?;
    let t: Vec<f64> = rows.iter().map(|r| start + r[0]).collect();
    check_times(file, &t)?;
    let p: Vec<[f64; 3]> = rows.iter().map(|r| [r[1], r[2], r[3]]).collect();
    Ok(UavSeries {
        name: name.into(),
        clearance: clearances(sc, &p),
        t,
        p,
        v: Some(rows.iter().map(|r| [r[4], r[5], r[6]]).collect()),
        u: Some(rows.iter().map(|r| [r[7], r[8], r[9]]).collect()),
        status: None,
        target: None,
    })
}

/// The moving obstacles of `obstacles.csv` (`t,name,x,y,z`, long form), in the order their
/// names first appear, each with its scenario shape taken relative to its first centre.
///
/// # Errors
/// [`ViewError::Malformed`] for a malformed file or times that do not increase per obstacle,
/// [`ViewError::UnknownMover`] for a name the scenario lacks.
pub fn movers(sc: &Scenario, bytes: &[u8]) -> Result<Vec<Mover>, ViewError> {
    const FILE: &str = "obstacles.csv";
    // A flight where nothing moves (what it hides, its sensor hides) writes the header alone.
    if std::str::from_utf8(bytes).is_ok_and(|s| s.lines().skip(1).all(|l| l.trim().is_empty())) {
        return Ok(Vec::new());
    }
    let csv = Csv::parse(FILE, bytes)?;
    let [ct, cn, cx, cy, cz] = ["t", "name", "x", "y", "z"].map(|n| csv.column(n));
    let (ct, cn, cx, cy, cz) = (ct?, cn?, cx?, cy?, cz?);
    let mut out: Vec<Mover> = Vec::new();
    for (line, f) in &csv.rows {
        let name = f[cn];
        let t = csv.number(*line, f, ct)?;
        let c = [
            csv.number(*line, f, cx)?,
            csv.number(*line, f, cy)?,
            csv.number(*line, f, cz)?,
        ];
        let i = if let Some(i) = out.iter().position(|m| m.name == name) {
            i
        } else {
            let o = sc
                .obstacles
                .iter()
                .find(|o| o.name == name)
                .ok_or_else(|| ViewError::UnknownMover(name.into()))?;
            out.push(Mover {
                name: name.into(),
                shape: shape_view(&o.shape).translated(c.map(|x| -x)),
                t: Vec::new(),
                centre: Vec::new(),
            });
            out.len() - 1
        };
        let m = &mut out[i];
        if m.t.last().is_some_and(|&last| t <= last) {
            return Err(malformed(
                FILE,
                *line,
                format!("time {t} of `{name}` does not increase"),
            ));
        }
        m.t.push(t);
        m.centre.push(c);
    }
    Ok(out)
}

/// The position of a series at `t`, interpolated linearly between its samples; `None` outside
/// its time span.
pub fn position_at(ts: &[f64], ps: &[[f64; 3]], t: f64) -> Option<[f64; 3]> {
    let (first, last) = (*ts.first()?, *ts.last()?);
    if !(first..=last).contains(&t) {
        return None;
    }
    if ts.len() == 1 {
        return Some(ps[0]);
    }
    let i = ts.partition_point(|&x| x <= t).clamp(1, ts.len() - 1);
    let (t0, t1) = (ts[i - 1], ts[i]);
    let s = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
    let (a, b) = (ps[i - 1], ps[i]);
    Some([0, 1, 2].map(|k| a[k] + s * (b[k] - a[k])))
}

/// The closest approach between any two UAVs, centre to centre, over the samples of the first
/// of each pair (the other interpolated there); `None` with fewer than two.
pub fn closest_approach(uavs: &[UavSeries]) -> Option<Approach> {
    let mut best: Option<Approach> = None;
    for (i, a) in uavs.iter().enumerate() {
        for b in &uavs[i + 1..] {
            for (&t, pa) in a.t.iter().zip(&a.p) {
                let Some(pb) = position_at(&b.t, &b.p, t) else {
                    continue;
                };
                let d = (Vector3::from(*pa) - Vector3::from(pb)).norm();
                if best.as_ref().is_none_or(|x| d < x.distance) {
                    best = Some(Approach {
                        t,
                        a: a.name.clone(),
                        b: b.name.clone(),
                        distance: d,
                        pa: *pa,
                        pb,
                    });
                }
            }
        }
    }
    best
}
