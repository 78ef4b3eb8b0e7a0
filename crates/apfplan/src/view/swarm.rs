//! A swarm's run in the view: the output folder `OUT` of `plan` (or `fly`) on a scenario with
//! `[[uav]]` tables (docs/formats.md sections 3.1.2 and 4.1).
//!
//! The files are named by their path inside `OUT`: `swarm/summary.json` (the swarm's summary),
//! for every UAV of the scenario `<uav>/summary.json` and its series, `<uav>/fly.csv` (a flown
//! UAV, world times) or else the plan CSV its summary's run names (`<uav>/<method>.csv`, times
//! from the UAV's start: world time is its start time plus its delay plus `t`), and a moving
//! world's `obstacles.csv`.
//!
//! The closest approach marked is the one the swarm's summary records (its pair and time) at
//! the positions the files give then; the view computes the exact closest approach over the
//! files itself as well ([`SwarmView::computed`]) so that the page can say when the two differ.

use nalgebra::Vector3;
use planner::swarm::{Track, min_separation, pair_approaches};
use serde::Serialize;
use serde_json::Value;

use super::series::{self, Approach, UavSeries};
use super::{ViewData, ViewError};
use crate::output::OutputFile;
use crate::scenario::Scenario;

/// The swarm's own folder inside the output folder.
pub const SWARM_FOLDER: &str = "swarm";

/// The swarm's summary, by its path inside the output folder.
pub const SWARM_SUMMARY: &str = "swarm/summary.json";

/// The series files a UAV's folder may hold, the flown one first.
const SERIES_FILES: [&str; 4] = ["fly.csv", "traditional.csv", "improved.csv", "guided.csv"];

/// What the page shows of the swarm as a whole.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SwarmView {
    /// How the UAVs deconflicted (`priority`, `decentralized`), as the summary records it.
    pub coordination: String,
    /// The required separation between centres, m.
    pub separation_m: f64,
    /// How many UAVs arrived, as the summary records it.
    pub arrived: Option<u64>,
    /// True when the UAVs' series are flown (`fly.csv`), false when they are plans.
    pub flown: bool,
    /// The exact closest approach over the files' tracks (linear between samples, each UAV
    /// holding at its first sample before it and at its last after it), `None` for one UAV.
    pub computed: Option<Approach>,
}

/// The files of a swarm's output folder the view reads, by their path inside it (those
/// present are read; [`ViewData::from_swarm_files`] says which it needs).
pub fn input_names(sc: &Scenario) -> Vec<String> {
    let mut names = vec![SWARM_SUMMARY.to_owned(), "obstacles.csv".to_owned()];
    for u in sc.swarm.iter().flat_map(|s| &s.uavs) {
        names.push(format!("{}/summary.json", u.name));
        names.extend(SERIES_FILES.iter().map(|f| format!("{}/{f}", u.name)));
    }
    names
}

fn malformed(file: &str, message: impl Into<String>) -> ViewError {
    ViewError::Malformed {
        file: file.into(),
        line: 0,
        message: message.into(),
    }
}

fn json(file: &str, bytes: &[u8]) -> Result<Value, ViewError> {
    serde_json::from_slice(bytes).map_err(|e| ViewError::Malformed {
        file: file.into(),
        line: e.line(),
        message: e.to_string(),
    })
}

/// A UAV's line of the swarm's summary, by name.
fn line_of<'a>(summary: &'a Value, name: &str) -> Option<&'a Value> {
    summary
        .get("uavs")?
        .as_array()?
        .iter()
        .find(|l| l.get("name").and_then(Value::as_str) == Some(name))
}

fn number(v: Option<&Value>, key: &str) -> Option<f64> {
    v?.get(key)?.as_f64().filter(|x| x.is_finite())
}

fn text(v: Option<&Value>, key: &str) -> Option<String> {
    v?.get(key)?.as_str().map(str::to_owned)
}

/// The track of a series: its samples, held outside them.
fn track(u: &UavSeries) -> Result<Track, ViewError> {
    let points = u.p.iter().map(|p| Vector3::from(*p)).collect();
    Track::new(u.t.clone(), points).map_err(|e| malformed(&u.name, e.to_string()))
}

/// The approach of UAVs `a` and `b` at time `t`, at the positions their tracks give.
fn approach_at(uavs: &[UavSeries], tracks: &[Track], a: usize, b: usize, t: f64) -> Approach {
    let (pa, pb) = (tracks[a].at(t), tracks[b].at(t));
    Approach {
        t,
        a: uavs[a].name.clone(),
        b: uavs[b].name.clone(),
        distance: (pa - pb).norm(),
        pa: pa.into(),
        pb: pb.into(),
    }
}

impl ViewData {
    /// The view of a swarm's run: the scenario's scene (its `[[uav]]` tables name the UAVs),
    /// and `files` by their path inside the output folder (module doc; at least
    /// `swarm/summary.json` and, per UAV, `<uav>/fly.csv` or `<uav>/summary.json` with the plan
    /// CSV it names).
    ///
    /// # Errors
    /// [`ViewError`] for a missing or malformed file, a summary that lacks a UAV of the
    /// scenario or names a pair it does not have, or a mover the scenario lacks.
    pub fn from_swarm_files(sc: &Scenario, files: &[OutputFile]) -> Result<Self, ViewError> {
        let find = |name: &str| files.iter().find(|f| f.name == name).map(|f| &f.bytes[..]);
        let summary = json(
            SWARM_SUMMARY,
            find(SWARM_SUMMARY).ok_or_else(|| ViewError::Missing(SWARM_SUMMARY.into()))?,
        )?;
        let figures = summary.get("swarm");
        let scenario_uavs = sc.swarm.as_ref().map_or(&[][..], |s| &s.uavs[..]);
        let mut uavs = Vec::with_capacity(scenario_uavs.len());
        let mut flown = false;
        for u in scenario_uavs {
            let line = line_of(&summary, &u.name)
                .ok_or_else(|| malformed(SWARM_SUMMARY, format!("no line for uav `{}`", u.name)))?;
            let own = format!("{}/summary.json", u.name);
            let own_summary = find(&own).map(|b| json(&own, b)).transpose()?;
            let fly = format!("{}/fly.csv", u.name);
            let mut series = if let Some(bytes) = find(&fly) {
                flown = true;
                series::fly_series(&fly, &u.name, bytes)?
            } else {
                let run = series::summary_runs(&own, find(&own))?
                    .into_iter()
                    .next()
                    .ok_or_else(|| malformed(&own, "no run in `runs`"))?;
                let file = format!("{}/{}.csv", u.name, run.method);
                let bytes = find(&file).ok_or_else(|| ViewError::Missing(file.clone()))?;
                let start = number(Some(line), "start_time_s").unwrap_or(u.start_time)
                    + number(Some(line), "delay_s").unwrap_or(0.0);
                series::plan_series(sc, &u.name, &file, bytes, start)?
            };
            series.status = text(Some(line), "status")
                .or_else(|| text(own_summary.as_ref().and_then(|s| s.get("fly")), "status"));
            series.target = Some(u.mission.target.into());
            uavs.push(series);
        }
        let tracks = uavs.iter().map(track).collect::<Result<Vec<_>, _>>()?;
        let computed = min_separation(&pair_approaches(&tracks, 1))
            .map(|c| approach_at(&uavs, &tracks, c.pair.0, c.pair.1, c.approach.t));
        let index = |name: &str| uavs.iter().position(|u| u.name == name);
        let recorded = match (
            figures.and_then(|f| f.get("pair_at_min")),
            number(figures, "t_at_min_s"),
        ) {
            (Some(Value::Array(pair)), Some(t)) if pair.len() == 2 => {
                let name = |k: usize| pair[k].as_str().and_then(index);
                let (Some(a), Some(b)) = (name(0), name(1)) else {
                    return Err(malformed(
                        SWARM_SUMMARY,
                        format!("`pair_at_min` {pair:?} names a uav the scenario lacks"),
                    ));
                };
                Some(approach_at(&uavs, &tracks, a, b, t))
            }
            _ => None,
        };
        let movers = match find("obstacles.csv") {
            Some(bytes) => series::movers(sc, bytes)?,
            None => Vec::new(),
        };
        let swarm = SwarmView {
            coordination: text(figures, "coordination").unwrap_or_else(|| "priority".into()),
            separation_m: sc.swarm.as_ref().map_or(0.0, |s| s.separation),
            arrived: figures
                .and_then(|f| f.get("arrived"))
                .and_then(Value::as_u64),
            flown,
            computed: computed.clone(),
        };
        Ok(ViewData::assemble(
            sc,
            Vec::new(),
            uavs,
            movers,
            // Drawn round the UAVs of a flight, where the sensor limits what they see.
            flown
                .then(|| sc.sensor.as_ref().and_then(|s| s.range))
                .flatten(),
            recorded.or(computed),
            Some(swarm),
        ))
    }
}
