//! The serde model of a scenario file, exactly as written (docs/formats.md section 2).
//!
//! Every table denies unknown keys. Obstacles, compound parts and the ground are flat tables
//! whose `kind` decides which of the optional keys are allowed and required; the table of
//! those is in `keys`, so a key of another kind (a `radius` on a cuboid) is named precisely.
//! The shape keys of an obstacle and of a part are read through one view, [`ShapeKeys`].

use serde::Deserialize;
use serde::de::{self, Deserializer, Visitor};

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawScenario {
    pub name: String,
    #[serde(default)]
    pub description: Option<String>,
    pub space: RawSpace,
    #[serde(default)]
    pub vehicle: RawVehicle,
    /// Required unless the file has `[[uav]]` tables (`swarm`).
    #[serde(default)]
    pub mission: Option<RawMission>,
    #[serde(default)]
    pub field: RawField,
    #[serde(default)]
    pub planner: RawPlanner,
    #[serde(default)]
    pub guide: RawGuide,
    #[serde(default)]
    pub geo: Option<RawGeo>,
    #[serde(default)]
    pub ground: Option<RawGround>,
    #[serde(default)]
    pub obstacle: Vec<RawObstacle>,
    #[serde(default)]
    pub sensor: Option<RawSensor>,
    #[serde(default)]
    pub fly: RawFly,
    #[serde(default)]
    pub uav: Vec<super::swarm::RawUav>,
    #[serde(default)]
    pub swarm: Option<super::swarm::RawSwarm>,
}

/// `[sensor]`: what the planner of `apfplan fly` sees of the moving obstacles.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSensor {
    pub range: Option<f64>,
    pub rate: Option<f64>,
    pub map: Option<bool>,
}

/// `[fly]`: the closed-loop simulation of `apfplan fly`.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct RawFly {
    pub replan_period: Option<f64>,
    pub physics_rate: Option<f64>,
    pub max_time: Option<f64>,
    pub window_steps: Option<i64>,
}

/// `motion = { velocity = [..] }` or `motion = { waypoints = [[t, x, y, z], ..], repeat }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawMotion {
    pub velocity: Option<[f64; 3]>,
    pub waypoints: Option<Vec<[f64; 4]>>,
    pub repeat: Option<RepeatName>,
}

/// `repeat = "stop" | "loop" | "bounce"`.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RepeatName {
    Stop,
    Loop,
    Bounce,
}

/// `[geo]`: where the local frame lies on the Earth.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawGeo {
    pub origin: RawOrigin,
}

/// `origin = { lat = .., lon = .., alt = .. }`: WGS-84 degrees and metres above mean sea level.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawOrigin {
    pub lat: f64,
    pub lon: f64,
    pub alt: f64,
}

/// `[space]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSpace {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

/// `[vehicle]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct RawVehicle {
    pub mass: f64,
    pub v_max: f64,
    pub a_max: f64,
    pub u_max: f64,
    pub control_bound: ControlBoundName,
    pub radius: Option<f64>,
}

impl Default for RawVehicle {
    fn default() -> Self {
        RawVehicle {
            mass: 1.0,
            v_max: 30.0,
            a_max: 10.0,
            u_max: 0.1,
            control_bound: ControlBoundName::Ball,
            radius: None,
        }
    }
}

/// `[guide]`: the global guide's margin schedule and lattice.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct RawGuide {
    pub margin: f64,
    pub min_margin: Option<f64>,
    pub resolution: Option<f64>,
}

impl Default for RawGuide {
    fn default() -> Self {
        RawGuide {
            margin: 15.0,
            min_margin: None,
            resolution: None,
        }
    }
}

/// `control_bound = "ball" | "box" | "paper-clip"`.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum ControlBoundName {
    Ball,
    Box,
    PaperClip,
}

/// `[mission]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawMission {
    pub start: [f64; 3],
    pub target: [f64; 3],
    #[serde(default)]
    pub start_velocity: [f64; 3],
    #[serde(default = "one")]
    pub arrive_tolerance: f64,
    #[serde(default)]
    pub terminal_velocity: TerminalVelocityName,
}

pub(crate) fn one() -> f64 {
    1.0
}

/// `terminal_velocity = "free" | "zero"`.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum TerminalVelocityName {
    #[default]
    Free,
    Zero,
}

/// `[field]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct RawField {
    pub attraction_gain: f64,
    pub damping: f64,
    pub epsilon: f64,
    pub decay: f64,
    pub safety_distance: f64,
    pub repulsion: RepulsionName,
    pub goal_power: Option<f64>,
    pub velocity_gain: f64,
}

/// `repulsion = "paper" | "goal-aware"`.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RepulsionName {
    #[default]
    Paper,
    GoalAware,
}

impl Default for RawField {
    fn default() -> Self {
        RawField {
            attraction_gain: 1.0,
            damping: 0.2,
            epsilon: 30.0,
            decay: 0.1,
            safety_distance: 30.0,
            repulsion: RepulsionName::Paper,
            goal_power: None,
            velocity_gain: 0.0,
        }
    }
}

/// `[planner]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct RawPlanner {
    pub dt: f64,
    pub alpha: f64,
    pub beta: f64,
    pub max_steps: i64,
    pub horizon: RawHorizon,
    pub linearisation: LinearisationName,
    pub stuck_window_s: f64,
    pub max_iterations: i64,
    pub convergence_tolerance: f64,
}

impl Default for RawPlanner {
    fn default() -> Self {
        let s = planner::Settings::default();
        RawPlanner {
            dt: s.dt,
            alpha: s.alpha,
            beta: s.beta,
            max_steps: i64::try_from(s.max_steps).unwrap_or(i64::MAX),
            horizon: RawHorizon::Auto,
            linearisation: LinearisationName::Jacobian,
            stuck_window_s: s.stuck_window_s,
            max_iterations: i64::try_from(s.max_iterations).unwrap_or(i64::MAX),
            convergence_tolerance: s.convergence_tolerance,
        }
    }
}

/// `linearisation = "jacobian" | "sdc"`.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum LinearisationName {
    Jacobian,
    Sdc,
}

/// `horizon = "auto"` or a step count (checked to be >= 1 in `validate`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum RawHorizon {
    Auto,
    Steps(i64),
}

impl<'de> Deserialize<'de> for RawHorizon {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct HorizonVisitor;
        impl Visitor<'_> for HorizonVisitor {
            type Value = RawHorizon;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(r#""auto" or a step count"#)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<RawHorizon, E> {
                if v == "auto" {
                    Ok(RawHorizon::Auto)
                } else {
                    Err(E::invalid_value(de::Unexpected::Str(v), &self))
                }
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawHorizon, E> {
                Ok(RawHorizon::Steps(v))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawHorizon, E> {
                Ok(RawHorizon::Steps(i64::try_from(v).unwrap_or(i64::MAX)))
            }
        }
        deserializer.deserialize_any(HorizonVisitor)
    }
}

/// `[ground]`: one flat table; `kind` decides which keys apply.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawGround {
    pub kind: GroundKind,
    pub height: Option<f64>,
    pub base: Option<f64>,
    pub peaks: Option<Vec<RawPeak>>,
    pub resolution: Option<f64>,
    pub file: Option<String>,
    pub tiles: Option<Vec<String>>,
    pub voids: Option<RawVoids>,
    pub epsilon: Option<f64>,
    pub decay: Option<f64>,
    pub safety_distance: Option<f64>,
    /// Read only to refuse it: the ground does not move.
    pub motion: Option<toml::Value>,
}

impl RawGround {
    /// The shape keys given, in a fixed order.
    pub fn present(&self) -> Vec<&'static str> {
        given([
            ("height", self.height.is_some()),
            ("base", self.base.is_some()),
            ("peaks", self.peaks.is_some()),
            ("resolution", self.resolution.is_some()),
            ("file", self.file.is_some()),
            ("tiles", self.tiles.is_some()),
            ("voids", self.voids.is_some()),
        ])
    }
}

/// The names of the keys marked given, in order.
fn given<const N: usize>(keys: [(&'static str, bool); N]) -> Vec<&'static str> {
    keys.into_iter()
        .filter_map(|(k, p)| p.then_some(k))
        .collect()
}

/// `kind = "plane" | "peaks" | "grid" | "srtm"`.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum GroundKind {
    Plane,
    Peaks,
    Grid,
    Srtm,
}

/// `voids = "error"` or `voids = { fill = h }` of an SRTM ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum RawVoids {
    Error,
    Fill(f64),
}

impl<'de> Deserialize<'de> for RawVoids {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct VoidsVisitor;
        impl<'de> Visitor<'de> for VoidsVisitor {
            type Value = RawVoids;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(r#""error" or { fill = height }"#)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<RawVoids, E> {
                if v == "error" {
                    Ok(RawVoids::Error)
                } else {
                    Err(E::invalid_value(de::Unexpected::Str(v), &self))
                }
            }
            fn visit_map<A: de::MapAccess<'de>>(self, mut map: A) -> Result<RawVoids, A::Error> {
                let mut fill = None;
                while let Some(key) = map.next_key::<String>()? {
                    if key == "fill" {
                        if fill.is_some() {
                            return Err(de::Error::duplicate_field("fill"));
                        }
                        fill = Some(map.next_value::<f64>()?);
                    } else {
                        return Err(de::Error::unknown_field(&key, &["fill"]));
                    }
                }
                fill.map(RawVoids::Fill)
                    .ok_or_else(|| de::Error::missing_field("fill"))
            }
        }
        deserializer.deserialize_any(VoidsVisitor)
    }
}

/// One Gaussian peak of a `peaks` terrain.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPeak {
    pub center: [f64; 2],
    pub height: f64,
    pub sigma: [f64; 2],
}

/// `[[obstacle]]`: one flat table; `kind` decides which keys apply.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawObstacle {
    pub kind: ObstacleKind,
    pub name: Option<String>,
    pub epsilon: Option<f64>,
    pub decay: Option<f64>,
    pub safety_distance: Option<f64>,
    pub center: Option<[f64; 3]>,
    pub half_extents: Option<[f64; 3]>,
    pub rotation: Option<[f64; 3]>,
    pub radius: Option<f64>,
    pub half_height: Option<f64>,
    pub points: Option<Vec<[f64; 3]>>,
    pub parts: Option<Vec<RawPart>>,
    pub file: Option<String>,
    pub motion: Option<RawMotion>,
    pub appear: Option<f64>,
    pub vanish: Option<f64>,
}

/// A part of a compound obstacle (a convex piece). Same keys as the convex obstacle kinds,
/// without the repulsion overrides (a compound is one obstacle with one force).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPart {
    pub kind: PartKind,
    pub center: Option<[f64; 3]>,
    pub half_extents: Option<[f64; 3]>,
    pub rotation: Option<[f64; 3]>,
    pub radius: Option<f64>,
    pub half_height: Option<f64>,
    pub points: Option<Vec<[f64; 3]>>,
}

/// The shape keys of an obstacle or a compound part, borrowed (a part has no `parts` or
/// `file`).
pub(crate) struct ShapeKeys<'r> {
    pub center: Option<[f64; 3]>,
    pub half_extents: Option<[f64; 3]>,
    pub rotation: Option<[f64; 3]>,
    pub radius: Option<f64>,
    pub half_height: Option<f64>,
    pub points: Option<&'r Vec<[f64; 3]>>,
    pub parts: Option<&'r Vec<RawPart>>,
    pub file: Option<&'r String>,
}

impl ShapeKeys<'_> {
    /// The keys given, in a fixed order.
    pub fn present(&self) -> Vec<&'static str> {
        given([
            ("center", self.center.is_some()),
            ("half_extents", self.half_extents.is_some()),
            ("rotation", self.rotation.is_some()),
            ("radius", self.radius.is_some()),
            ("half_height", self.half_height.is_some()),
            ("points", self.points.is_some()),
            ("parts", self.parts.is_some()),
            ("file", self.file.is_some()),
        ])
    }
}

impl RawObstacle {
    /// Its shape keys.
    pub fn shape(&self) -> ShapeKeys<'_> {
        ShapeKeys {
            center: self.center,
            half_extents: self.half_extents,
            rotation: self.rotation,
            radius: self.radius,
            half_height: self.half_height,
            points: self.points.as_ref(),
            parts: self.parts.as_ref(),
            file: self.file.as_ref(),
        }
    }
}

impl RawPart {
    /// Its shape keys.
    pub fn shape(&self) -> ShapeKeys<'_> {
        ShapeKeys {
            center: self.center,
            half_extents: self.half_extents,
            rotation: self.rotation,
            radius: self.radius,
            half_height: self.half_height,
            points: self.points.as_ref(),
            parts: None,
            file: None,
        }
    }
}

/// `kind` of an obstacle.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum ObstacleKind {
    Cuboid,
    Ball,
    Cylinder,
    Convex,
    Compound,
    Mesh,
}

/// `kind` of a compound part: the convex obstacle kinds.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum PartKind {
    Cuboid,
    Ball,
    Cylinder,
    Convex,
}

impl From<PartKind> for ObstacleKind {
    fn from(k: PartKind) -> ObstacleKind {
        match k {
            PartKind::Cuboid => ObstacleKind::Cuboid,
            PartKind::Ball => ObstacleKind::Ball,
            PartKind::Cylinder => ObstacleKind::Cylinder,
            PartKind::Convex => ObstacleKind::Convex,
        }
    }
}
