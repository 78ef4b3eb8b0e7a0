//! `view.html`: one self-contained page that shows a run in 3-D and in time (docs/formats.md
//! section 4.1), written by `apfplan view` and by `--view` on `plan`, `track` and `fly`.
//!
//! The page holds everything it needs: the scene and the run as one JSON document ([`ViewData`],
//! built here from the scenario and the run's output files, the same whether they are still in
//! memory or read back from the folder), three.js (vendored in `assets/three/`) and the viewer's
//! own JavaScript (`view/js/`), inlined by [`html`]. It opens from disk with no server and no
//! network.
//!
//! * [`scene`]: the static scene: obstacle shapes as solids, the terrain decimated for display,
//!   the ground plane, the planning space.
//! * [`series`]: the time series read from the run's CSV files: the plans, the flown path of
//!   `track` (`track.csv`), and a moving world's `fly.csv` and `obstacles.csv` when present;
//!   the closest approach between UAVs.
//! * [`swarm`]: a swarm's output folder (every UAV's series, the closest approach).
//! * [`html`]: the page itself.

pub mod html;
pub mod scene;
pub mod series;
pub mod swarm;

use serde::Serialize;

use crate::output::OutputFile;
use crate::scenario::Scenario;

pub use scene::{GroundView, ObstacleView, ShapeView, TerrainView};
pub use series::{Approach, Mover, PlanView, UavSeries};
pub use swarm::SwarmView;

/// The name of the page in a run's folder.
pub const VIEW_FILE: &str = "view.html";

/// Why a view could not be built from a run's files.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// A file the run's `summary.json` names, or `summary.json` itself, is missing.
    #[error("the run's folder has no `{0}`")]
    Missing(String),
    /// A file is not what apfplan writes.
    #[error("`{file}` line {line}: {message}")]
    Malformed {
        /// The file's name.
        file: String,
        /// 1-based line (0: the file as a whole).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// `obstacles.csv` names an obstacle the scenario does not have.
    #[error("`obstacles.csv` moves `{0}`, which the scenario has no obstacle of that name for")]
    UnknownMover(String),
}

/// Everything the page shows, embedded in it as JSON (docs/formats.md section 4.1). Positions
/// are in the scenario's frame (m, z up), times in s.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ViewData {
    /// The format's version (1).
    pub version: u32,
    /// The scenario's name.
    pub scenario: String,
    /// The scenario's description.
    pub description: String,
    /// The planning space: `[min, max]` corners.
    pub space: [[f64; 3]; 2],
    /// The mission's start.
    pub start: [f64; 3],
    /// The mission's target.
    pub target: [f64; 3],
    /// The bound `u_m` on the additional control, m/s^2 (for `|u| / u_m`).
    pub u_max: f64,
    /// The static obstacles (every obstacle the run does not move), in file order.
    pub obstacles: Vec<ObstacleView>,
    /// The ground, if the scenario has one.
    pub ground: Option<GroundView>,
    /// The plans, in the order they were run.
    pub plans: Vec<PlanView>,
    /// Flown vehicles along time: the quadrotor of `track`, the UAV(s) of a moving world.
    pub uavs: Vec<UavSeries>,
    /// Moving obstacles along time.
    pub movers: Vec<Mover>,
    /// The UAVs' sensor range, m, drawn as a sphere round each; `None` without one.
    pub sensor_range: Option<f64>,
    /// The closest approach between two UAVs, when there are several.
    pub closest_approach: Option<Approach>,
    /// A swarm's run: how it deconflicted and the closest approach the view computes over its
    /// files; `None` for one UAV's run.
    pub swarm: Option<SwarmView>,
}

impl ViewData {
    /// The view of a run: the scenario's scene, and the series of the run's `files` (at least
    /// `summary.json`; the plan CSVs it names; `track.csv`, `fly.csv` and `obstacles.csv`
    /// where present).
    ///
    /// # Errors
    /// [`ViewError`] for a missing or malformed file, or a mover the scenario lacks.
    pub fn from_files(sc: &Scenario, files: &[OutputFile]) -> Result<Self, ViewError> {
        let find = |name: &str| files.iter().find(|f| f.name == name).map(|f| &f.bytes[..]);
        let runs = series::summary_runs("summary.json", find("summary.json"))?;
        let mut plans = Vec::with_capacity(runs.len());
        for run in runs {
            let file = format!("{}.csv", run.method);
            let bytes = find(&file).ok_or_else(|| ViewError::Missing(file.clone()))?;
            plans.push(series::plan_view(sc, run, &file, bytes)?);
        }
        let mut uavs = Vec::new();
        if let Some(bytes) = find("track.csv") {
            uavs.push(series::track_series(sc, bytes)?);
        }
        if let Some(bytes) = find("fly.csv") {
            uavs.push(series::fly_series("fly.csv", "uav", bytes)?);
        }
        let movers = match find("obstacles.csv") {
            Some(bytes) => series::movers(sc, bytes)?,
            None => Vec::new(),
        };
        let closest_approach = series::closest_approach(&uavs);
        Ok(Self::assemble(
            sc,
            plans,
            uavs,
            movers,
            // Drawn round the UAV of a flight, where the sensor limits what it sees.
            if find("fly.csv").is_some() {
                sc.sensor.as_ref().and_then(|s| s.range)
            } else {
                None
            },
            closest_approach,
            None,
        ))
    }

    /// The view of the scenario's scene with these series: every obstacle that no mover moves
    /// drawn static.
    fn assemble(
        sc: &Scenario,
        plans: Vec<PlanView>,
        uavs: Vec<UavSeries>,
        movers: Vec<Mover>,
        sensor_range: Option<f64>,
        closest_approach: Option<Approach>,
        swarm: Option<SwarmView>,
    ) -> Self {
        let moving = |name: &str| movers.iter().any(|m| m.name == name);
        let obstacles = sc
            .obstacles
            .iter()
            .filter(|o| !moving(&o.name))
            .map(scene::obstacle_view)
            .collect();
        ViewData {
            version: 1,
            scenario: sc.name.clone(),
            description: sc.description.clone(),
            space: [sc.space.min.into(), sc.space.max.into()],
            start: sc.mission.start.into(),
            target: sc.mission.target.into(),
            u_max: sc.vehicle.u_max,
            obstacles,
            ground: sc.ground.as_ref().map(|g| scene::ground_view(g, &sc.space)),
            plans,
            uavs,
            movers,
            sensor_range,
            closest_approach,
            swarm,
        }
    }

    /// The page: [`html::page`] of this data.
    pub fn to_html(&self) -> String {
        html::page(self)
    }
}

/// `view.html` for a run's `files`, as one more output file of the run.
///
/// # Errors
/// As [`ViewData::from_files`].
pub fn view_file(sc: &Scenario, files: &[OutputFile]) -> Result<OutputFile, ViewError> {
    Ok(OutputFile::text(
        VIEW_FILE,
        ViewData::from_files(sc, files)?.to_html(),
    ))
}

#[cfg(test)]
mod tests;
