//! `apfplan export`: an arriving plan taken to the aircraft as a mission file.
//!
//! [`export`] turns a plan of a scenario with a `[geo]` origin into the text of one file:
//!
//! 1. the plan (of any method; `apfplan export` runs the improved method unless `--method`
//!    says guided or auto) must have arrived ([`planner::Status::Arrived`]); a plan that stopped short of
//!    its target is no mission;
//! 2. its samples are simplified to waypoints by [`mission::simplify::simplify`]: every
//!    waypoint segment lies within `tolerance` of the plan points it replaces and is proven
//!    clear of every obstacle and the ground by `margin`
//!    ([`apf_field::Field::segment_is_clear`]), or else it is one of the plan's own segments,
//!    kept point for point;
//! 3. plan segments closer than `margin` are accepted only in the stretch that begins at the
//!    start and in the stretch that ends at the target (a take-off from the ground has
//!    clearance 0, a target beside a wall is the user's choice); anywhere else the plan itself
//!    passes too close, and the export is refused ([`Unflyable::TooClose`]);
//! 4. the waypoints become a [`mission::Mission`] (home on the ground below the start when the
//!    scenario has a ground there, take-off 22, waypoints 16, land 21 at the target, frame 3)
//!    written as a QGroundControl `.plan`, a `QGC WPL 110` file, or GeoJSON (the waypoint path
//!    as a `LineString` with altitudes and each obstacle's bounding footprint as a `Polygon`).
//!
//! The geodetic frame, the simplification and the writers are the `mission` crate's; this
//! module only chooses and checks.

use std::fmt::{self, Write as _};

use mission::simplify::SimplifySettings;
use mission::{Mission, MissionError, MissionSettings};
use nalgebra::Vector3;
use serde::Serialize;

use cli::scenario::{ErrorKind, Geo, Scenario, ScenarioError};

/// The file formats of `apfplan export --format`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `qgc-plan`: QGroundControl's `.plan` JSON.
    QgcPlan,
    /// `waypoints`: the `QGC WPL 110` text file (Mission Planner, MAVSDK, QGroundControl).
    Waypoints,
    /// `geojson`: RFC 7946 GeoJSON for GIS tools.
    GeoJson,
}

impl Format {
    /// The name of the format on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            Format::QgcPlan => "qgc-plan",
            Format::Waypoints => "waypoints",
            Format::GeoJson => "geojson",
        }
    }

    /// The default file name: `mission.plan`, `mission.waypoints`, `mission.geojson`.
    pub fn default_file_name(self) -> &'static str {
        match self {
            Format::QgcPlan => "mission.plan",
            Format::Waypoints => "mission.waypoints",
            Format::GeoJson => "mission.geojson",
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// What `export` does: the format and the simplification's two distances.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExportSettings {
    /// The file format.
    pub format: Format,
    /// Largest distance (m) of a plan point from its waypoint segment, `> 0`; default 1 m.
    pub tolerance: f64,
    /// Clearance (m) every waypoint segment keeps from every obstacle and the ground, `>= 0`;
    /// default 2 m.
    pub margin: f64,
}

impl Default for ExportSettings {
    fn default() -> Self {
        let s = SimplifySettings::default();
        Self {
            format: Format::QgcPlan,
            tolerance: s.tolerance,
            margin: s.margin,
        }
    }
}

/// Why an arriving plan of a valid scenario cannot be exported (`apfplan export` exits 3).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Unflyable {
    /// The plan did not reach its target.
    #[error(
        "the {method} plan did not reach the target ({status}: {reason}); no mission file was \
         written"
    )]
    NotArrived {
        /// The method of the plan (`improved`, `guided`).
        method: &'static str,
        /// The plan's status (`stuck`, `max_steps`, `collided`).
        status: &'static str,
        /// The planner's reason.
        reason: String,
    },
    /// The plan itself comes closer than the margin to an obstacle or the ground away from
    /// its start and target, so no waypoint path within the tolerance keeps the margin there.
    #[error(
        "the plan passes {clearance:.3} m from {what} between ({ax:.1}, {ay:.1}, {az:.1}) and \
         ({bx:.1}, {by:.1}, {bz:.1}), closer than the margin of {margin} m away from its start \
         and target; no mission file was written (a smaller --margin accepts it)",
        ax = from.x, ay = from.y, az = from.z, bx = to.x, by = to.y, bz = to.z
    )]
    TooClose {
        /// The segment's first point (local, m).
        from: Vector3<f64>,
        /// Its last point (local, m).
        to: Vector3<f64>,
        /// A proven lower bound of its clearance (m).
        clearance: f64,
        /// The nearest obstacle or the ground, in words.
        what: String,
        /// The margin asked for (m).
        margin: f64,
    },
}

/// Why [`export`] failed.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The scenario cannot be exported (no `[geo]`): invalid input.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The plan cannot be flown as asked.
    #[error(transparent)]
    Unflyable(#[from] Unflyable),
    /// The mission crate rejected a value (settings out of range, a conversion).
    #[error("cannot build the mission: {0}")]
    Mission(#[from] MissionError),
}

/// What an export produced, for the report (`apfplan export --json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExportReport {
    /// The scenario's name.
    pub scenario: String,
    /// `qgc-plan`, `waypoints` or `geojson`.
    pub format: String,
    /// Samples of the plan.
    pub plan_points: usize,
    /// Waypoints kept, start and target included.
    pub waypoints: usize,
    /// The tolerance asked for, m.
    pub tolerance_m: f64,
    /// The margin asked for, m.
    pub margin_m: f64,
    /// Largest distance of a plan point from its waypoint segment, m.
    pub max_deviation_m: f64,
    /// Smallest proven clearance (m) from obstacles and ground of the waypoint segments that
    /// keep the margin (all but the `segments_below_margin`); `null` without obstacles and
    /// ground, or when no segment keeps the margin.
    pub min_clearance_m: Option<f64>,
    /// Plan segments closer than the margin, kept point for point at the start or target.
    pub segments_below_margin: usize,
    /// The home position `[lat, lon, alt]` (degrees, degrees, m above mean sea level).
    pub home: [f64; 3],
    /// What the export found doubtful about the scene ([`crate::report::warnings`]); absent
    /// when there is nothing.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// An exported mission: the file's text and how it was made.
#[derive(Clone, Debug)]
pub struct Export {
    /// The file's contents.
    pub text: String,
    /// The figures of the export.
    pub report: ExportReport,
}

/// The scenario's `[geo]`, or the invalid-input error that export needs it.
///
/// # Errors
/// A [`ScenarioError`] naming the file and the key `geo` when the scenario has none.
pub fn require_geo(sc: &Scenario) -> Result<&Geo, ScenarioError> {
    sc.geo.as_ref().ok_or_else(|| ScenarioError {
        file: sc.source.file.clone(),
        key: Some("geo".into()),
        position: None,
        message: "missing: export needs the `[geo]` table with `origin = { lat = .., lon = .., \
                  alt = .. }` (WGS-84 degrees and metres above mean sea level of the local \
                  point (0, 0, 0))"
            .into(),
        kind: ErrorKind::Schema,
    })
}

/// The nearest obstacle or the ground of `p`, in words.
fn nearest_name(sc: &Scenario, p: &Vector3<f64>) -> String {
    match sc.field().clearance(p).map(|c| c.source) {
        Some(apf_field::Source::Obstacle(i)) => sc.obstacles.get(i).map_or_else(
            || format!("obstacle[{i}]"),
            |o| format!("obstacle[{i}] `{}`", o.name),
        ),
        Some(apf_field::Source::Ground) => "the ground".into(),
        None => "nothing".into(),
    }
}

/// The mission of `plan` (a plan of `sc`) as one file, as the module documentation
/// describes.
///
/// # Errors
/// [`ExportError::Scenario`] without `[geo]`, [`ExportError::Unflyable`] for a plan that did
/// not arrive or passes closer than the margin away from its ends, [`ExportError::Mission`]
/// for settings out of range (a tolerance that is not `> 0`, a negative margin).
pub fn export(
    sc: &Scenario,
    plan: &planner::Plan,
    settings: &ExportSettings,
) -> Result<Export, ExportError> {
    let geo = require_geo(sc)?;
    if plan.status != planner::Status::Arrived {
        return Err(Unflyable::NotArrived {
            method: plan.method.as_str(),
            status: plan.status.as_str(),
            reason: plan.reason.clone(),
        }
        .into());
    }
    let points: Vec<Vector3<f64>> = plan.samples.iter().map(|s| s.p).collect();
    let simplify_settings = SimplifySettings {
        tolerance: settings.tolerance,
        margin: settings.margin,
        ..SimplifySettings::default()
    };
    let simplified = mission::simplify::simplify(&points, sc.field(), &simplify_settings)?;
    let segs = &simplified.segments;
    // The runs of segments below the margin that touch the start and the target.
    let lead = segs.iter().take_while(|s| !s.clears_margin).count();
    let trail = segs[lead..]
        .iter()
        .rev()
        .take_while(|s| !s.clears_margin)
        .count();
    if let Some(s) = segs[lead..segs.len() - trail]
        .iter()
        .find(|s| !s.clears_margin)
    {
        let (a, b) = (points[s.from], points[s.to]);
        let mid = (a + b) / 2.0;
        return Err(Unflyable::TooClose {
            from: a,
            to: b,
            clearance: s.min_clearance.unwrap_or(f64::INFINITY),
            what: nearest_name(sc, &mid),
            margin: settings.margin,
        }
        .into());
    }
    let start = points[0];
    // Home on the ground below the start (the start lies on or above it, up to the loader's
    // 1 micrometre); without a ground there, the start itself.
    let home_z = sc
        .field()
        .ground_height(start.x, start.y)
        .map(|h| h.min(start.z));
    let mission = Mission::from_local(
        &geo.frame,
        &simplified.points,
        &MissionSettings {
            home_z,
            ..MissionSettings::default()
        },
    )?;
    let text = match settings.format {
        Format::QgcPlan => mission::qgc_plan::write_plan(&mission)?,
        Format::Waypoints => mission::wpl::write_wpl(&mission)?,
        Format::GeoJson => {
            let footprints: Vec<mission::geojson::Footprint> = sc
                .field()
                .obstacles()
                .iter()
                .map(mission::geojson::Footprint::from_obstacle)
                .collect();
            mission::geojson::write_geojson(&geo.frame, &simplified.points, &footprints)?
        }
    };
    let report = ExportReport {
        scenario: sc.name.clone(),
        format: settings.format.as_str().into(),
        plan_points: points.len(),
        waypoints: simplified.points.len(),
        tolerance_m: settings.tolerance,
        margin_m: settings.margin,
        max_deviation_m: segs.iter().map(|s| s.max_deviation).fold(0.0, f64::max),
        min_clearance_m: segs
            .iter()
            .filter(|s| s.clears_margin)
            .filter_map(|s| s.min_clearance)
            .reduce(f64::min),
        segments_below_margin: lead + trail,
        home: [
            mission.home.lat_deg,
            mission.home.lon_deg,
            mission.home.alt_m,
        ],
        warnings: crate::report::warnings(sc),
    };
    Ok(Export { text, report })
}

impl ExportReport {
    /// Pretty JSON with a final newline.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).unwrap_or_else(|e| {
            // Serialising plain numbers and strings cannot fail; keep a valid document anyway.
            format!("{{\"error\": \"{e}\"}}")
        });
        s.push('\n');
        s
    }

    /// The report for a person (stderr).
    pub fn to_text(&self) -> String {
        let clearance = self
            .min_clearance_m
            .map_or_else(|| "unbounded".to_owned(), |c| format!("{c:.2} m"));
        let mut s = format!(
            "scenario {}: {} plan samples -> {} waypoints (largest deviation {:.3} m, tolerance \
             {} m); smallest clearance of the segments keeping the margin of {} m: {clearance}",
            self.scenario,
            self.plan_points,
            self.waypoints,
            self.max_deviation_m,
            self.tolerance_m,
            self.margin_m
        );
        if self.segments_below_margin > 0 {
            // Writing into a String cannot fail.
            let _ = write!(
                s,
                "\nnote: {} plan segment(s) at the start or target come closer than the margin \
                 (a take-off from the ground, a target beside an obstacle); the waypoints follow \
                 the plan point for point there",
                self.segments_below_margin
            );
        }
        s
    }
}
