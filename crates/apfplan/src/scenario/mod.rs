//! The scenario loader: TOML scenario files (docs/formats.md section 2) read, checked and turned
//! into the planner's inputs.
//!
//! [`load`] reads a file, [`from_source`] a string; both return a validated [`Scenario`] or a
//! [`ScenarioError`] that names the file, the key path and the line and column. Nothing is
//! patched silently: every value out of range is an error.
//!
//! Defaults for absent keys (docs/formats.md section 2 shows them): `[vehicle]` mass 1 kg,
//! `v_max` 30 m/s, `a_max` 10 m/s^2, `u_max` 0.1 m/s^2, `control_bound = "ball"`,
//! `radius` 0.5 m;
//! `[mission]` `start_velocity` 0, `arrive_tolerance` 1 m, `terminal_velocity = "free"`;
//! `[field]` `attraction_gain` 1 N, `damping` 0.2 N s/m, `epsilon` 30, `decay` 0.1 1/m,
//! `safety_distance` 30 m, `repulsion = "paper"` (or `"goal-aware"`, `goal_power` 2);
//! `[planner]` the defaults of [`planner::Settings`].
//!
//! Additions to the contract (documented in the README): `[vehicle] control_bound =
//! "paper-clip"` (the paper's per-component clip, for comparison); `[planner]`
//! `linearisation = "jacobian" | "sdc"`, `stuck_window_s`, `max_iterations`,
//! `convergence_tolerance` (the planner's settings of the same names); `[geo] origin = { lat,
//! lon, alt }` (the WGS-84 position of the local origin, used by `apfplan export` and by an
//! SRTM ground); `[ground] kind = "srtm"` (`tiles`, `resolution`, `voids`); `[vehicle]
//! radius` (m, default 0.5) and `[guide]` `margin` (m, default 15), `min_margin` (m, default
//! the vehicle's radius, at most `margin`) and `resolution` (m, default automatic): the
//! guide of `guided` and `auto` planning searches margins from `margin` halving down to
//! `min_margin` ([`planner::guide`]).
//!
//! Limits, checked before any geometry is built so that a huge file is rejected fast:
//! the file size (`MAX_FILE_BYTES`, 128 MiB), the obstacle count (`MAX_OBSTACLES`, 10 000), the
//! terrain samples (2048 x 2048) and the triangles of a mesh (1 000 000).

mod asc;
mod build;
mod context;
mod error;
mod files;
mod keys;
mod moving;
mod obj;
mod obstacle;
mod raw;
mod spans;
mod swarm;
mod terrain;
mod validate;

use std::path::{Path, PathBuf};

use nalgebra::Vector3;

pub use error::{ErrorKind, ScenarioError};
pub use moving::{ATTITUDE_RATE_HZ, FlyKeys, SensorKeys, shape_centre, steps_of};
pub use spans::Position;
pub use swarm::{Comms, Coordination, MAX_UAVS, SwarmKeys, Uav};

/// The largest scenario file read, bytes (128 MiB).
const MAX_FILE_BYTES: u64 = 128 * 1024 * 1024;

/// The largest magnitude of a coordinate in the local frame, m: every corner of the space,
/// of a grid and of an obstacle lies within `|x|, |y|, |z| <= 1e7` m of the origin (beyond
/// the Earth's radius nothing is planned; the bound keeps every derived value finite).
const MAX_COORDINATE: f64 = 1e7;

/// The largest magnitude of a terrain height, m (`|z| <= 1e5`, far beyond any mountain).
const MAX_HEIGHT: f64 = 1e5;

/// The most obstacles a scenario may hold. A file with more is rejected by a line scan before
/// it is parsed, naming the line of the first obstacle over the limit.
const MAX_OBSTACLES: usize = 10_000;

/// The built-in default scenario: the paper's example 1 from start B.
const DEFAULT_SCENARIO: &str = include_str!("../../../../scenarios/paper-example1-b.toml");

/// The name under which the built-in default appears in messages.
const DEFAULT_SCENARIO_FILE: &str = "<built-in paper-example1-b>";

/// Repulsion parameters of one obstacle or the ground (docs/method.md section 1, eq. 3-4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Repulsion {
    /// `eps`, the repulsion's scale (potential `eps exp(-l d)`), N m.
    pub epsilon: f64,
    /// `l`, the decay rate, 1/m.
    pub decay: f64,
    /// `d0`, the range beyond which the repulsion is zero, m.
    pub safety_distance: f64,
}

/// The axis-aligned planning volume.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Space {
    /// Lower corner, m.
    pub min: Vector3<f64>,
    /// Upper corner, m (`max > min` in every component).
    pub max: Vector3<f64>,
}

impl Space {
    /// True if `p` lies in the closed box.
    pub fn contains(&self, p: &Vector3<f64>) -> bool {
        (0..3).all(|i| p[i] >= self.min[i] && p[i] <= self.max[i])
    }
}

/// `[vehicle]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vehicle {
    /// Mass `m`, kg.
    pub mass: f64,
    /// Speed bound `v_m` the theorem is checked against, m/s.
    pub v_max: f64,
    /// Acceleration bound `a_m`, m/s^2.
    pub a_max: f64,
    /// Additional-control bound `u_m`, m/s^2.
    pub u_max: f64,
    /// How the bound is read.
    pub control_bound: planner::ControlBound,
    /// The vehicle's radius, m: the floor of the guide's margins unless `[guide] min_margin`
    /// says otherwise.
    pub radius: f64,
}

/// `[guide]`: the global guide of `guided` and `auto` planning ([`planner::guide`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuideKeys {
    /// The first, widest clearance margin searched, m.
    pub margin: f64,
    /// The floor of the margin schedule, m (`<= margin`).
    pub min_margin: f64,
    /// The lattice spacing, m; `None` for the automatic choice.
    pub resolution: Option<f64>,
}

/// `[mission]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mission {
    /// Start position `p_s`, m.
    pub start: Vector3<f64>,
    /// Target `p_t`, m.
    pub target: Vector3<f64>,
    /// Initial velocity `v(0)`, m/s.
    pub start_velocity: Vector3<f64>,
    /// Arrival radius, m.
    pub arrive_tolerance: f64,
    /// Terminal condition on the velocity.
    pub terminal_velocity: planner::TerminalVelocity,
}

/// `[field]`: the gains and the default repulsion of every obstacle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldDefaults {
    /// `k_a`, N.
    pub attraction_gain: f64,
    /// `mu`, N s/m.
    pub damping: f64,
    /// Default repulsion of obstacles and ground.
    pub repulsion: Repulsion,
    /// `repulsion` and `goal_power`: the paper's law (default) or the goal-aware one.
    pub repulsion_law: apf_field::RepulsionLaw,
    /// `velocity_gain` `k_v` (s/m): the velocity-aware repulsion of docs/method.md 13.5, `None`
    /// for `0` (the default: the paper's position-only repulsion).
    pub velocity_repulsion: Option<apf_field::VelocityRepulsion>,
}

/// A convex shape or an obstacle shape, in world coordinates (m, degrees for rotations).
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A box centred at `center` with the given half extents, rotated by roll, pitch, yaw
    /// degrees about the x, y, z axes: `R = Rz(yaw) Ry(pitch) Rx(roll)`.
    Cuboid {
        /// Centre, m.
        center: Vector3<f64>,
        /// Half extents along the box's own axes, m.
        half_extents: Vector3<f64>,
        /// Roll, pitch, yaw, degrees.
        rotation_deg: Vector3<f64>,
    },
    /// A ball.
    Ball {
        /// Centre, m.
        center: Vector3<f64>,
        /// Radius, m.
        radius: f64,
    },
    /// A cylinder with a vertical axis.
    Cylinder {
        /// Centre, m.
        center: Vector3<f64>,
        /// Radius, m.
        radius: f64,
        /// Half the height, m.
        half_height: f64,
    },
    /// The convex hull of the points.
    Convex {
        /// Points, m (at least four, not coplanar).
        points: Vec<Vector3<f64>>,
    },
    /// One non-convex obstacle made of convex parts (one force from its nearest point).
    Compound {
        /// The parts (cuboid, ball, cylinder or convex only).
        parts: Vec<Shape>,
    },
    /// A closed triangle mesh read from a Wavefront OBJ file.
    Mesh {
        /// The file, resolved against the scenario's folder.
        file: PathBuf,
        /// Vertices, m.
        vertices: Vec<Vector3<f64>>,
        /// Triangles, 0-based vertex indices.
        triangles: Vec<[u32; 3]>,
    },
}

impl Shape {
    /// The kind as written in the file.
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Cuboid { .. } => "cuboid",
            Shape::Ball { .. } => "ball",
            Shape::Cylinder { .. } => "cylinder",
            Shape::Convex { .. } => "convex",
            Shape::Compound { .. } => "compound",
            Shape::Mesh { .. } => "mesh",
        }
    }
}

/// One `[[obstacle]]`.
#[derive(Clone, Debug, PartialEq)]
pub struct ObstacleSpec {
    /// Its name: the `name` key, or `obstacle[i]`.
    pub name: String,
    /// Its repulsion (the `[field]` defaults unless overridden).
    pub repulsion: Repulsion,
    /// Its shape, as written (at rest).
    pub shape: Shape,
    /// How it moves and when it exists (`motion`, `appear`, `vanish`; still and permanent
    /// without them): the obstacle at time `t` is its shape moved by
    /// `motion.displacement(t)`, present while `motion.present(t)`, for every command alike:
    /// `plan` plans step `k` against it at `t = k dt`, `track` checks the flight against it at
    /// each physics step, `check` bounds the theorem's `C1` over the zone it sweeps, `export`
    /// keeps a mission clear of the box it sweeps from `t = 0` on, `fly` moves it in the
    /// simulation ([`crate::timed`], docs/method.md 13.8).
    pub motion: apf_field::Motion,
}

/// A terrain height grid: `heights[r * cols + c]` is the height at
/// `(x0 + c cell, y0 + r cell)`; row 0 is the **south** row (smallest y).
#[derive(Clone, Debug, PartialEq)]
pub struct HeightGrid {
    /// x of the south-west sample, m.
    pub x0: f64,
    /// y of the south-west sample, m.
    pub y0: f64,
    /// Sample spacing, m.
    pub cell: f64,
    /// Number of rows (along y).
    pub rows: usize,
    /// Number of columns (along x).
    pub cols: usize,
    /// Heights, m, row-major from the south row.
    pub heights: Vec<f64>,
}

impl HeightGrid {
    /// The height at sample `(row, col)`.
    pub fn at(&self, row: usize, col: usize) -> f64 {
        self.heights[row * self.cols + col]
    }

    /// The largest height of the grid.
    pub fn max_height(&self) -> f64 {
        self.heights
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Where a terrain came from.
#[derive(Clone, Debug, PartialEq)]
pub enum TerrainSource {
    /// `kind = "peaks"`: the sum of Gaussian peaks, sampled.
    Peaks,
    /// `kind = "grid"`: an ESRI ASCII grid file.
    Grid(PathBuf),
    /// `kind = "srtm"`: SRTM `.hgt` tiles, sampled on the local grid through the `[geo]`
    /// origin.
    Srtm(Vec<PathBuf>),
}

/// The ground's shape.
#[derive(Clone, Debug, PartialEq)]
pub enum GroundShape {
    /// The half-space `z >= height` is free.
    Plane {
        /// Height of the plane, m.
        height: f64,
    },
    /// A terrain height field.
    Terrain {
        /// The heights.
        grid: HeightGrid,
        /// Peaks or a grid file.
        source: TerrainSource,
    },
}

/// `[ground]`.
#[derive(Clone, Debug, PartialEq)]
pub struct GroundSpec {
    /// Its shape.
    pub shape: GroundShape,
    /// Its repulsion (the `[field]` defaults unless overridden).
    pub repulsion: Repulsion,
}

/// `[geo]`: the WGS-84 position of the local origin; the local frame is east-north-up about
/// it (x east, y north, z up, m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geo {
    /// `origin = { lat, lon, alt }`: degrees and metres above mean sea level, the local point
    /// `(0, 0, 0)`.
    pub origin: mission::geo::Geodetic,
    /// The east-north-up frame about `origin`.
    pub frame: mission::geo::LocalFrame,
}

/// `[planner]`, with the horizon and linearisation already in the planner's types.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlannerKeys {
    /// `dt`, s.
    pub dt: f64,
    /// `alpha`.
    pub alpha: f64,
    /// `beta`.
    pub beta: f64,
    /// Step budget.
    pub max_steps: usize,
    /// `horizon`.
    pub horizon: planner::Horizon,
    /// `linearisation` (an addition).
    pub linearisation: planner::Linearisation,
    /// `stuck_window_s`, s (an addition).
    pub stuck_window_s: f64,
    /// `max_iterations` (an addition).
    pub max_iterations: usize,
    /// `convergence_tolerance`, m (an addition).
    pub convergence_tolerance: f64,
}

/// Where a scenario was read from, kept for messages and relative paths.
#[derive(Clone, Debug, PartialEq)]
pub struct Source {
    /// The file as the user named it, for messages.
    pub file: String,
    /// The folder relative paths (meshes, grids) are resolved against.
    pub dir: PathBuf,
    /// The text.
    pub text: String,
}

/// A validated scenario, with its field built.
#[derive(Debug)]
pub struct Scenario {
    /// `name`.
    pub name: String,
    /// `description` (empty when absent).
    pub description: String,
    /// `[space]`.
    pub space: Space,
    /// `[vehicle]`.
    pub vehicle: Vehicle,
    /// `[mission]`.
    pub mission: Mission,
    /// `[field]`.
    pub field: FieldDefaults,
    /// `[planner]`.
    pub planner: PlannerKeys,
    /// `[guide]` (an addition).
    pub guide: GuideKeys,
    /// `[geo]` (an addition): where the local frame lies on the Earth; `None` without it.
    pub geo: Option<Geo>,
    /// `[ground]`.
    pub ground: Option<GroundSpec>,
    /// The obstacles in file order.
    pub obstacles: Vec<ObstacleSpec>,
    /// `[sensor]`: `None` without the table (every obstacle is seen).
    pub sensor: Option<SensorKeys>,
    /// `[fly]`, at its defaults without the table.
    pub fly: FlyKeys,
    /// `[[uav]]` and `[swarm]`: `None` for a one-UAV scenario (`[mission]`); for a swarm,
    /// `mission` is its first UAV's.
    pub swarm: Option<SwarmKeys>,
    /// Where it came from.
    pub source: Source,
    built: build::Built,
}

impl Scenario {
    /// The planner's settings: `[vehicle]`, `[mission]` and `[planner]` mapped onto
    /// [`planner::Settings`], and `[space]` as [`planner::Settings::space`], the box no plan
    /// returned as arrived leaves (the rest at its defaults).
    pub fn settings(&self) -> planner::Settings {
        planner::Settings {
            space: Some(apf_field::Bounds {
                min: self.space.min,
                max: self.space.max,
            }),
            ..settings_of(&self.vehicle, &self.mission, &self.planner)
        }
    }
}

/// `[vehicle]`, `[mission]` and `[planner]` mapped onto [`planner::Settings`].
pub(crate) fn settings_of(
    vehicle: &Vehicle,
    mission: &Mission,
    keys: &PlannerKeys,
) -> planner::Settings {
    planner::Settings {
        dt: keys.dt,
        alpha: keys.alpha,
        beta: keys.beta,
        max_steps: keys.max_steps,
        horizon: keys.horizon,
        u_max: vehicle.u_max,
        control_bound: vehicle.control_bound,
        v_max: vehicle.v_max,
        a_max: vehicle.a_max,
        start_velocity: mission.start_velocity,
        // A plan starts at the world's time 0.
        start_time: 0.0,
        arrive_tolerance: mission.arrive_tolerance,
        terminal_velocity: mission.terminal_velocity,
        stop_tolerance: planner::Settings::default().stop_tolerance,
        linearisation: keys.linearisation,
        stuck_window_s: keys.stuck_window_s,
        max_iterations: keys.max_iterations,
        convergence_tolerance: keys.convergence_tolerance,
        // Not a scenario key: the plan is the same on one thread or two.
        parallel: true,
        // Not a scenario key: a command-line limit.
        memory_budget: planner::DEFAULT_MEMORY_BUDGET,
        // Mapped by [`Scenario::settings`] from `[space]`.
        space: None,
    }
}

/// Reads and validates a scenario file.
///
/// # Errors
/// A [`ScenarioError`] if the file cannot be read, is larger than 128 MiB, is not
/// UTF-8 TOML, does not fit the schema, or holds an invalid value (see [`from_source`]).
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    from_source(files::read_scenario(path)?)
}

/// The built-in default scenario (the paper's example 1 from start B).
///
/// # Errors
/// Only if the compiled-in file were invalid (a test pins that it is not).
pub fn builtin_default() -> Result<Scenario, ScenarioError> {
    from_source(Source {
        file: DEFAULT_SCENARIO_FILE.into(),
        dir: PathBuf::from("."),
        text: DEFAULT_SCENARIO.into(),
    })
}

/// Parses, validates and builds a scenario from its text.
///
/// # Errors
/// A [`ScenarioError`]: TOML syntax (line and column), schema (unknown key, wrong type,
/// missing key), an invalid value (non-finite number, `dt <= 0`, a negative radius, extent or
/// gain, `min >= max`, a start or target outside the space, inside an obstacle or below the
/// ground, a degenerate hull, an unreadable or malformed mesh or grid, a grid that does not
/// cover the space, a coordinate beyond 1e7 m or a terrain height beyond 1e5 m, an obstacle
/// outside the space by more than its safety distance), or a limit exceeded.
pub fn from_source(source: Source) -> Result<Scenario, ScenarioError> {
    validate::obstacle_count_prescan(&source)?;
    let doc = toml::de::DeTable::parse(&source.text)
        .map_err(|e| context::toml_error(&source, None, &e))?;
    let raw: raw::RawScenario =
        serde::Deserialize::deserialize(toml::de::Deserializer::from(doc.clone()))
            .map_err(|e| context::toml_error(&source, Some(&doc), &e))?;
    let ctx = context::Ctx {
        source: &source,
        doc: &doc,
    };
    let checked = validate::check(&ctx, raw)?;
    let built = build::build(&ctx, &checked)?;
    let validate::Checked {
        name,
        description,
        space,
        vehicle,
        mission,
        field,
        planner,
        guide,
        geo,
        ground,
        obstacles,
        sensor,
        fly,
        swarm,
    } = checked;
    drop(doc);
    Ok(Scenario {
        name,
        description,
        space,
        vehicle,
        mission,
        field,
        planner,
        guide,
        geo,
        ground,
        obstacles,
        sensor,
        fly,
        swarm,
        source,
        built,
    })
}
