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
//! 3. the take-off replaces the plan's lift-off: the waypoints of the run of segments below
//!    `margin` that begins at the start (a take-off from the ground has clearance 0) are
//!    dropped, and the mission climbs vertically above the start to the first waypoint that
//!    keeps the margin (or to [`MissionOptions::takeoff_altitude`]), then flies to it;
//! 4. the waypoints become a [`mission::Mission`] (home on the ground below the start when the
//!    scenario has a ground there, take-off 22, waypoints 16, land 21 at the target, frame 3),
//!    and its flown path is checked as flown: every leg from the top of the climb to the target
//!    must be proven clear of every obstacle and the ground by `margin`; the vertical climb
//!    above the start and the vertical descent at the target (down to the first surface below
//!    it) must be clear by `margin` of everything but the pad or ground they start from or
//!    land on. Otherwise the export is refused ([`Unflyable::TooClose`]) and no file is
//!    written, whatever the margin: the exemptions are the two vertical legs, never a stretch
//!    chosen by the margin;
//! 5. the mission is written as a QGroundControl `.plan`, a `QGC WPL 110` file, or GeoJSON
//!    (the flown path from home to the target as a `LineString` with altitudes, and each
//!    obstacle's true top view as `Polygon`s, [`footprints_of`]).
//!
//! # The space as the geofence
//! The `.plan` carries the scenario's `[space]` as its geofence ([`space_fence`]): one
//! inclusion polygon (`"inclusion": true`), the space's x-y rectangle with its corners
//! `(min.x, min.y)`, `(max.x, min.y)`, `(max.x, max.y)`, `(min.x, max.y)` taken to latitude
//! and longitude at the origin's height (`z = 0`). QGroundControl's `.plan` format has no
//! fence altitude (`geoFence` holds `circles`, `polygons` and `breachReturn` only), so the
//! space's ceiling is not in the file: the report gives it ([`ExportReport::ceiling_above_home_m`],
//! [`ExportReport::ceiling_amsl_m`]) for the vehicle's own fence altitude parameter. The
//! `QGC WPL 110` file and the GeoJSON carry no fence; the report has the ceiling all the same.
//!
//! # Moving obstacles
//! A mission file carries no clock: the autopilot flies it when it is started, at its own
//! speed, so the aircraft meets the world at times the plan does not know. An export is
//! therefore safe by construction only against every place an obstacle can be: in a scenario
//! whose obstacles move, appear or vanish, every check above (the simplification, the legs,
//! the vertical climb and descent) is made against the field in which each such obstacle is
//! the box its shape sweeps from `t = 0` on ([`crate::timed::swept_field`]; for a looping or
//! bouncing path, one period's box). A mission that comes closer than the margin to such a
//! box is refused ([`Unflyable::CrossesMover`], exit 3, no file written), even when the plan,
//! flown at its own times, passes the obstacle after it left: the plan is clear, its mission
//! would not be. A scenario without moving obstacles is checked exactly as before.
//!
//! The geodetic frame, the simplification and the writers are the `mission` crate's; this
//! module only chooses and checks.

mod checked;
mod outline;

pub use outline::{footprints_of, space_fence};

use std::fmt::{self, Write as _};

use mission::simplify::SimplifySettings;
use mission::{Mission, MissionError, MissionSettings, Yaw};
use nalgebra::Vector3;
use serde::Serialize;

use crate::scenario::{ErrorKind, Geo, Scenario, ScenarioError};
use checked::Checked;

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

    /// The file name's extension: `plan`, `waypoints`, `geojson` (a swarm's files are
    /// `<uav>.<extension>`).
    pub fn extension(self) -> &'static str {
        match self {
            Format::QgcPlan => "plan",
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

/// How the mission is flown, beyond [`ExportSettings`] (`apfplan export --takeoff-alt`,
/// `--yaw`).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct MissionOptions {
    /// Take-off climb (m above home) for a start on the ground, `>= 0.5`; default `None`:
    /// the altitude of the first waypoint that keeps the margin.
    pub takeoff_altitude: Option<f64>,
    /// Param 4 of the items; default [`Yaw::Unset`] (NaN, the autopilot's own heading).
    pub yaw: Yaw,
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
    /// A leg of the mission comes closer than the margin to an obstacle or the ground: the
    /// plan itself passes too close, so no waypoint path within the tolerance keeps the
    /// margin there, or a vertical take-off climb or landing descent does.
    #[error(
        "the plan passes {clearance:.3} m from {what} between ({ax:.1}, {ay:.1}, {az:.1}) and \
         ({bx:.1}, {by:.1}, {bz:.1}), closer than the margin of {margin} m outside the vertical \
         take-off and landing; no mission file was written (a smaller --margin accepts it)",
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
    /// A leg of the mission comes closer than the margin to the box a moving obstacle sweeps
    /// (module doc, "Moving obstacles"): the mission has no clock, so it may be flown when
    /// the obstacle is there.
    #[error(
        "the mission's leg between ({ax:.1}, {ay:.1}, {az:.1}) and ({bx:.1}, {by:.1}, {bz:.1}) \
         passes {clearance:.3} m from where {what} moves (the box it sweeps from t = 0 on), \
         closer than the margin of {margin} m: a mission file carries no clock, so the \
         aircraft may fly the leg when the obstacle is there; no mission file was written",
        ax = from.x, ay = from.y, az = from.z, bx = to.x, by = to.y, bz = to.z
    )]
    CrossesMover {
        /// The leg's first point (local, m).
        from: Vector3<f64>,
        /// Its last point (local, m).
        to: Vector3<f64>,
        /// A proven lower bound of its clearance to the swept box (m).
        clearance: f64,
        /// The moving obstacle, in words.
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
    /// The planner that produced the mission's plan (`improved`, `guided`, ...; with
    /// `--method auto` the one whose plan was used).
    pub method: String,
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
    /// Smallest proven clearance (m) from obstacles and ground of the legs from the top of
    /// the take-off climb to the target, `>= margin_m`; `null` only without obstacles and
    /// ground.
    pub min_clearance_m: Option<f64>,
    /// Plan segments closer than the margin at the start, replaced by the vertical take-off
    /// climb.
    pub segments_below_margin: usize,
    /// Height (m) of the take-off climb above home.
    pub takeoff_altitude_m: f64,
    /// The home position `[lat, lon, alt]` (degrees, degrees, m above mean sea level).
    pub home: [f64; 3],
    /// The space's ceiling (`[space] max.z`) above home, m: the fence altitude to set on the
    /// vehicle (the `.plan` format has no key for it).
    pub ceiling_above_home_m: f64,
    /// The space's ceiling above mean sea level, m (above home's position).
    pub ceiling_amsl_m: f64,
    /// The moving obstacles whose swept boxes the mission was checked against (module doc,
    /// "Moving obstacles"); absent when no obstacle moves, appears or vanishes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub moving_obstacles: Option<usize>,
    /// What the export found doubtful about the scene (filled by the command: the binary's scene warnings); absent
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

/// Obstacle `i` of `sc` in words.
fn obstacle_name(sc: &Scenario, i: usize) -> String {
    sc.obstacles.get(i).map_or_else(
        || format!("obstacle[{i}]"),
        |o| format!("obstacle[{i}] `{}`", o.name),
    )
}

/// The nearest obstacle or the ground of `p` in `checked`, in words.
fn nearest_name(sc: &Scenario, checked: &Checked<'_>, p: &Vector3<f64>) -> String {
    match checked.field.clearance(p).map(|c| c.source) {
        Some(apf_field::Source::Obstacle(j)) => obstacle_name(sc, checked.index(j)),
        Some(apf_field::Source::Ground) => "the ground".into(),
        None => "nothing".into(),
    }
}

/// The mission of `plan` (a plan of `sc`) as one file, as the module documentation
/// describes, with the default [`MissionOptions`].
///
/// # Errors
/// As [`export_with`].
pub fn export(
    sc: &Scenario,
    plan: &planner::Plan,
    settings: &ExportSettings,
) -> Result<Export, ExportError> {
    export_with(sc, plan, settings, &MissionOptions::default())
}

/// The refusal of the leg `a`–`b`, which comes `clearance` m from its nearest obstacle:
/// [`Unflyable::CrossesMover`] when that is a moving obstacle's swept box.
fn too_close(
    sc: &Scenario,
    checked: &Checked<'_>,
    a: Vector3<f64>,
    b: Vector3<f64>,
    clearance: Option<f64>,
    margin: f64,
) -> ExportError {
    if let Some(i) = checked.mover_nearest(&a, &b) {
        return Unflyable::CrossesMover {
            from: a,
            to: b,
            clearance: clearance.unwrap_or(f64::INFINITY),
            what: obstacle_name(sc, i),
            margin,
        }
        .into();
    }
    Unflyable::TooClose {
        from: a,
        to: b,
        clearance: clearance.unwrap_or(f64::INFINITY),
        what: nearest_name(sc, checked, &((a + b) / 2.0)),
        margin,
    }
    .into()
}

/// The most steps of the sphere tracing that finds the surface below a vertical leg.
const TRACE_STEPS: usize = 100_000;

/// The vertical leg from `top` down to the first surface below it (an obstacle or the
/// ground, found by sphere tracing: each step goes down by the clearance, so it never passes
/// through a surface) or to `floor_z`, whichever comes first. Returns the foot.
fn foot_below(
    field: &apf_field::Field,
    top: &Vector3<f64>,
    floor_z: f64,
    tol: f64,
) -> Vector3<f64> {
    let mut p = *top;
    for _ in 0..TRACE_STEPS {
        let d = field.clearance(&p).map_or(f64::INFINITY, |c| c.distance);
        if d <= tol || p.z <= floor_z {
            break;
        }
        p.z = (p.z - d.max(tol)).max(floor_z);
    }
    p
}

/// Checks the vertical leg from `foot` to `top` against every obstacle but the pad it stands
/// on (an obstacle within `tol` of `foot` whose nearest point is not above it; never a moving
/// obstacle's swept box) and without the ground.
///
/// # Errors
/// [`Unflyable::TooClose`] when the leg comes closer than `margin` to another obstacle, and
/// the field's errors for non-finite input.
fn vertical_leg(
    sc: &Scenario,
    checked: &Checked<'_>,
    foot: Vector3<f64>,
    top: Vector3<f64>,
    margin: f64,
    tol: f64,
) -> Result<(), ExportError> {
    let field = &*checked.field;
    let others: Vec<apf_field::Obstacle> = field
        .obstacles()
        .iter()
        .enumerate()
        .filter(|(j, o)| {
            let pr = o.proximity(&foot);
            checked.is_swept(*j) || !(pr.signed_distance <= 2.0 * tol && pr.point.z <= foot.z + tol)
        })
        .map(|(_, o)| o.clone())
        .collect();
    if others.is_empty() {
        return Ok(());
    }
    let without_pad = apf_field::Field::new(*field.params(), field.target(), others, None)
        .map_err(MissionError::from)?;
    let check = mission::simplify::check_segments(&[foot, top], &without_pad, margin, tol)?;
    match check.first() {
        Some(c) if !c.clears_margin => {
            Err(too_close(sc, checked, foot, top, c.min_clearance, margin))
        }
        _ => Ok(()),
    }
}

/// Checks the flown path (home, the top of the climb, the waypoints, the land point) as the
/// module documentation describes: the legs from the top of the climb to the target against
/// everything, the vertical climb and the descent at the target against everything but
/// their pad and the ground. Returns the checks of the legs.
fn check_flown(
    sc: &Scenario,
    checked: &Checked<'_>,
    flown: &[Vector3<f64>],
    margin: f64,
    tol: f64,
) -> Result<Vec<mission::simplify::SegmentCheck>, ExportError> {
    let n = flown.len();
    let legs = mission::simplify::check_segments(&flown[1..n - 1], &checked.field, margin, tol)?;
    if let Some((k, c)) = legs.iter().enumerate().find(|(_, c)| !c.clears_margin) {
        return Err(too_close(
            sc,
            checked,
            flown[1 + k],
            flown[2 + k],
            c.min_clearance,
            margin,
        ));
    }
    vertical_leg(sc, checked, flown[0], flown[1], margin, tol)?;
    let target = flown[n - 2];
    let floor_z = sc
        .field()
        .ground_height(target.x, target.y)
        .map_or(flown[n - 1].z, |h| h.min(flown[n - 1].z));
    let foot = foot_below(&checked.field, &target, floor_z, tol);
    vertical_leg(sc, checked, foot, target, margin, tol)?;
    Ok(legs)
}

/// The mission of `plan` (a plan of `sc`) as one file, as the module documentation
/// describes; the report names the plan's method.
///
/// # Errors
/// [`ExportError::Scenario`] without `[geo]`, [`ExportError::Unflyable`] for a plan that did
/// not arrive or a mission leg closer than the margin (outside the pad and ground of the
/// vertical take-off and landing), [`ExportError::Mission`] for settings out of range (a
/// tolerance that is not `> 0`, a negative margin, a take-off altitude below 0.5 m).
pub fn export_with(
    sc: &Scenario,
    plan: &planner::Plan,
    settings: &ExportSettings,
    options: &MissionOptions,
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
    let tol = simplify_settings.clearance_tolerance;
    let checked = Checked::new(sc, &points, settings.margin, options.takeoff_altitude)
        .map_err(MissionError::from)?;
    let simplified = mission::simplify::simplify(&points, &checked.field, &simplify_settings)?;
    let segs = &simplified.segments;
    // The run of segments below the margin that begins at the start: its waypoints give way
    // to the vertical climb (checked below with everything else that is flown).
    let lead = segs.iter().take_while(|s| !s.clears_margin).count();
    if lead == segs.len() {
        let s = &segs[0];
        return Err(too_close(
            sc,
            &checked,
            points[s.from],
            points[s.to],
            s.min_clearance,
            settings.margin,
        ));
    }
    let mut waypoints = vec![simplified.points[0]];
    waypoints.extend_from_slice(&simplified.points[lead..]);
    let start = points[0];
    // Home on the ground below the start (the start lies on or above it, up to the loader's
    // 1 micrometre); without a ground there, the start itself.
    let home_z = sc
        .field()
        .ground_height(start.x, start.y)
        .map(|h| h.min(start.z));
    let mission = Mission::from_local(
        &geo.frame,
        &waypoints,
        &MissionSettings {
            home_z,
            takeoff_altitude: options.takeoff_altitude,
            yaw: options.yaw,
            ..MissionSettings::default()
        },
    )?;
    // The path as flown: home, the top of the climb, the waypoints, the land point.
    let flown = mission.flown_path_local(&geo.frame)?;
    let n = flown.len();
    let legs = check_flown(sc, &checked, &flown, settings.margin, tol)?;
    let text = match settings.format {
        Format::QgcPlan => {
            mission::qgc_plan::write_plan_fenced(&mission, &[space_fence(sc, geo)?])?
        }
        Format::Waypoints => mission::wpl::write_wpl(&mission)?,
        Format::GeoJson => {
            let mut footprints = Vec::new();
            for o in &sc.obstacles {
                footprints_of(&o.name, &o.shape, &mut footprints)?;
            }
            mission::geojson::write_geojson(&geo.frame, &flown[..n - 1], &footprints)?
        }
    };
    let ceiling_amsl_m = geo
        .frame
        .to_geodetic(&Vector3::new(start.x, start.y, sc.space.max.z))?
        .alt_m;
    let report = ExportReport {
        ceiling_above_home_m: ceiling_amsl_m - mission.home.alt_m,
        ceiling_amsl_m,
        scenario: sc.name.clone(),
        format: settings.format.as_str().into(),
        method: plan.method.as_str().into(),
        plan_points: points.len(),
        waypoints: n - 2,
        tolerance_m: settings.tolerance,
        margin_m: settings.margin,
        max_deviation_m: segs.iter().map(|s| s.max_deviation).fold(0.0, f64::max),
        min_clearance_m: legs.iter().filter_map(|s| s.min_clearance).reduce(f64::min),
        segments_below_margin: lead,
        takeoff_altitude_m: mission.items[0].rel_alt_m,
        home: [
            mission.home.lat_deg,
            mission.home.lon_deg,
            mission.home.alt_m,
        ],
        moving_obstacles: checked.swept_count(),
        warnings: Vec::new(),
    };
    Ok(Export { text, report })
}

impl ExportReport {
    /// Pretty JSON with a final newline.
    pub fn to_json(&self) -> String {
        crate::output::pretty_json(self)
    }

    /// The report for a person (stderr).
    pub fn to_text(&self) -> String {
        let clearance = self.min_clearance_m.map_or_else(
            || "none (no obstacle, no ground)".to_owned(),
            |c| format!("{c:.2} m"),
        );
        let mut s = format!(
            "scenario {}: the {} plan's {} samples -> {} waypoints (largest deviation {:.3} m, \
             tolerance {} m); take-off climb {:.2} m; smallest clearance from the top of the \
             climb to the target (margin {} m): {clearance}",
            self.scenario,
            self.method,
            self.plan_points,
            self.waypoints,
            self.max_deviation_m,
            self.tolerance_m,
            self.takeoff_altitude_m,
            self.margin_m
        );
        // Writing into a String cannot fail.
        let _ = write!(
            s,
            "\nfence: the space's ceiling is {:.2} m above home ({:.2} m above mean sea level); \
             {}",
            self.ceiling_above_home_m,
            self.ceiling_amsl_m,
            if self.format == Format::QgcPlan.as_str() {
                "the .plan holds the space's x-y rectangle as its inclusion geofence but has no \
                 fence altitude: set the vehicle's fence altitude to the ceiling"
            } else {
                "this format carries no geofence: set the vehicle's fence to the space and its \
                 altitude to the ceiling"
            }
        );
        if let Some(n) = self.moving_obstacles {
            let _ = write!(
                s,
                "\nmoving obstacles: the mission keeps the margin from the box each of the {n} \
                 near it sweeps from t = 0 on (a mission file carries no clock)"
            );
        }
        if self.segments_below_margin > 0 {
            let _ = write!(
                s,
                "\nnote: {} plan segment(s) at the start come closer than the margin (a \
                 take-off from the ground); the vertical take-off climb replaces them",
                self.segments_below_margin
            );
        }
        s
    }
}
