//! Checks every value of a parsed scenario and turns the raw model into the validated one.

use std::ops::Range;
use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use toml::Spanned;
use toml::de::DeTable;

use super::raw::{
    ControlBoundName, GroundKind, LinearisationName, ObstacleKind, PartKind, RawGeo, RawGround,
    RawHorizon, RawObstacle, RawPart, RawScenario, RawVoids, TerminalVelocityName,
};
use super::spans::{self, KeyPath, Position};
use super::{
    ErrorKind, FieldDefaults, Geo, GroundShape, GroundSpec, HeightGrid, MAX_OBSTACLES, Mission,
    ObstacleSpec, PlannerKeys, Repulsion, ScenarioError, Shape, Source, Space, TerrainSource,
    Vehicle, asc, obj,
};

/// What the checks need to write an error: the source and its spanned document.
pub(crate) struct Ctx<'a> {
    pub source: &'a Source,
    pub doc: &'a Spanned<DeTable<'a>>,
}

impl Ctx<'_> {
    /// An error at `path` (its span in the file, when the document has it).
    pub fn error(
        &self,
        kind: ErrorKind,
        path: &KeyPath,
        message: impl Into<String>,
    ) -> ScenarioError {
        let position =
            spans::span_of(self.doc, path).map(|s| Box::new(Position::of(&self.source.text, &s)));
        ScenarioError {
            file: self.source.file.clone(),
            key: (!path.is_root()).then(|| path.to_string()),
            position,
            message: message.into(),
            kind,
        }
    }

    /// An [`ErrorKind::Invalid`] error at `path`.
    pub fn invalid(&self, path: &KeyPath, message: impl Into<String>) -> ScenarioError {
        self.error(ErrorKind::Invalid, path, message)
    }
}

/// A TOML syntax error (no `doc`) or a schema error from deserialising (`doc` given), with the
/// key path found from the error's span.
pub(crate) fn toml_error(
    source: &Source,
    doc: Option<&Spanned<DeTable<'_>>>,
    e: &toml::de::Error,
) -> ScenarioError {
    let span: Option<Range<usize>> = e.span();
    let key = match (doc, &span) {
        (Some(d), Some(s)) => {
            let p = spans::path_of_span(d, s);
            (!p.is_root()).then(|| p.to_string())
        }
        _ => None,
    };
    let message = e.message().trim().replace('\n', "; ");
    let message = if source.text.trim().is_empty() {
        format!(
            "the file is empty; a scenario needs at least `name`, `[space]` and `[mission]` ({message})"
        )
    } else {
        message
    };
    ScenarioError {
        file: source.file.clone(),
        key,
        position: span.map(|s| Box::new(Position::of(&source.text, &s))),
        message,
        kind: if doc.is_some() {
            ErrorKind::Schema
        } else {
            ErrorKind::Syntax
        },
    }
}

/// Rejects a file with more than [`MAX_OBSTACLES`] `[[obstacle]]` tables by a line scan,
/// before the (much slower) TOML parse. Inline obstacle arrays are counted after parsing.
pub(crate) fn obstacle_count_prescan(source: &Source) -> Result<(), ScenarioError> {
    let mut count = 0usize;
    let mut offset = 0usize;
    for line in source.text.split_inclusive('\n') {
        let trimmed = line.trim_start();
        if trimmed.starts_with("[[obstacle]]") {
            if count == MAX_OBSTACLES {
                let start = offset + (line.len() - trimmed.len());
                return Err(ScenarioError {
                    file: source.file.clone(),
                    key: Some(format!("obstacle[{count}]")),
                    position: Some(Box::new(Position::of(&source.text, &(start..start + 12)))),
                    message: format!(
                        "more than {MAX_OBSTACLES} obstacles (the limit); merge small obstacles \
                         into compounds or meshes"
                    ),
                    kind: ErrorKind::Limit,
                });
            }
            count += 1;
        }
        offset += line.len();
    }
    Ok(())
}

/// The validated parts of a scenario, before the field is built.
pub(crate) struct Checked {
    pub name: String,
    pub description: String,
    pub space: Space,
    pub vehicle: Vehicle,
    pub mission: Mission,
    pub field: FieldDefaults,
    pub planner: PlannerKeys,
    pub geo: Option<Geo>,
    pub ground: Option<GroundSpec>,
    pub obstacles: Vec<ObstacleSpec>,
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

const AXES: [&str; 3] = ["x", "y", "z"];

impl Ctx<'_> {
    fn finite(&self, path: &KeyPath, x: f64) -> Result<f64, ScenarioError> {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.invalid(path, format!("must be a finite number, got {x}")))
        }
    }

    fn positive(&self, path: &KeyPath, x: f64) -> Result<f64, ScenarioError> {
        self.finite(path, x)?;
        if x > 0.0 {
            Ok(x)
        } else {
            Err(self.invalid(path, format!("must be > 0, got {x}")))
        }
    }

    fn non_negative(&self, path: &KeyPath, x: f64) -> Result<f64, ScenarioError> {
        self.finite(path, x)?;
        if x >= 0.0 {
            Ok(x)
        } else {
            Err(self.invalid(path, format!("must be >= 0, got {x}")))
        }
    }

    fn vec3(&self, path: &KeyPath, a: [f64; 3]) -> Result<Vector3<f64>, ScenarioError> {
        for (i, x) in a.iter().enumerate() {
            self.finite(&path.index(i), *x)?;
        }
        Ok(v3(a))
    }

    fn positive3(&self, path: &KeyPath, a: [f64; 3]) -> Result<Vector3<f64>, ScenarioError> {
        for (i, x) in a.iter().enumerate() {
            self.positive(&path.index(i), *x)?;
        }
        Ok(v3(a))
    }

    fn count(&self, path: &KeyPath, n: i64, at_least: i64) -> Result<usize, ScenarioError> {
        if n < at_least {
            return Err(self.invalid(path, format!("must be >= {at_least}, got {n}")));
        }
        usize::try_from(n).map_err(|_| self.invalid(path, format!("{n} is too large")))
    }
}

/// Checks every section; reads mesh and grid files.
#[allow(
    clippy::too_many_lines,
    reason = "one flat sequence of checks, in file order"
)]
pub(crate) fn check(ctx: &Ctx<'_>, raw: RawScenario) -> Result<Checked, ScenarioError> {
    let root = KeyPath::root();
    let name = check_name(ctx, &raw.name)?;

    let sp = root.key("space");
    let min = ctx.vec3(&sp.key("min"), raw.space.min)?;
    let max = ctx.vec3(&sp.key("max"), raw.space.max)?;
    for i in 0..3 {
        if min[i] >= max[i] {
            return Err(ctx.invalid(
                &sp.key("max").index(i),
                format!(
                    "space.max {} = {} must be greater than space.min {} = {}",
                    AXES[i], max[i], AXES[i], min[i]
                ),
            ));
        }
    }
    let space = Space { min, max };
    let geo = match &raw.geo {
        None => None,
        Some(g) => Some(check_geo(ctx, g)?),
    };

    let vp = root.key("vehicle");
    let rv = &raw.vehicle;
    let vehicle = Vehicle {
        mass: ctx.positive(&vp.key("mass"), rv.mass)?,
        v_max: ctx.positive(&vp.key("v_max"), rv.v_max)?,
        a_max: ctx.positive(&vp.key("a_max"), rv.a_max)?,
        u_max: ctx.non_negative(&vp.key("u_max"), rv.u_max)?,
        control_bound: match rv.control_bound {
            ControlBoundName::Ball => planner::ControlBound::Ball,
            ControlBoundName::Box => planner::ControlBound::Box,
            ControlBoundName::PaperClip => planner::ControlBound::PaperClip,
        },
    };

    let mp = root.key("mission");
    let rm = &raw.mission;
    let start = ctx.vec3(&mp.key("start"), rm.start)?;
    let target = ctx.vec3(&mp.key("target"), rm.target)?;
    for (key, p) in [("start", start), ("target", target)] {
        if !space.contains(&p) {
            return Err(ctx.invalid(
                &mp.key(key),
                format!(
                    "{} ({}, {}, {}) is outside the space [{}, {}] x [{}, {}] x [{}, {}]",
                    key, p.x, p.y, p.z, min.x, max.x, min.y, max.y, min.z, max.z
                ),
            ));
        }
    }
    let mission = Mission {
        start,
        target,
        start_velocity: ctx.vec3(&mp.key("start_velocity"), rm.start_velocity)?,
        arrive_tolerance: ctx.positive(&mp.key("arrive_tolerance"), rm.arrive_tolerance)?,
        terminal_velocity: match rm.terminal_velocity {
            TerminalVelocityName::Free => planner::TerminalVelocity::Free,
            TerminalVelocityName::Zero => planner::TerminalVelocity::Zero,
        },
    };

    let fp = root.key("field");
    let rf = &raw.field;
    let field = FieldDefaults {
        attraction_gain: ctx.non_negative(&fp.key("attraction_gain"), rf.attraction_gain)?,
        damping: ctx.positive(&fp.key("damping"), rf.damping)?,
        repulsion: Repulsion {
            epsilon: ctx.non_negative(&fp.key("epsilon"), rf.epsilon)?,
            decay: ctx.non_negative(&fp.key("decay"), rf.decay)?,
            safety_distance: ctx.positive(&fp.key("safety_distance"), rf.safety_distance)?,
        },
    };

    let pp = root.key("planner");
    let rp = &raw.planner;
    let max_steps = ctx.count(&pp.key("max_steps"), rp.max_steps, 1)?;
    let alpha = ctx.non_negative(&pp.key("alpha"), rp.alpha)?;
    let beta = ctx.non_negative(&pp.key("beta"), rp.beta)?;
    if alpha + beta <= 0.0 {
        return Err(ctx.invalid(&pp.key("beta"), "alpha and beta must not both be 0"));
    }
    let horizon = match rp.horizon {
        RawHorizon::Auto => planner::Horizon::Auto,
        RawHorizon::Steps(n) => {
            let n = ctx.count(&pp.key("horizon"), n, 1)?;
            if n > max_steps {
                return Err(ctx.invalid(
                    &pp.key("horizon"),
                    format!("must be at most max_steps = {max_steps}, got {n}"),
                ));
            }
            planner::Horizon::Fixed(n)
        }
    };
    let planner_keys = PlannerKeys {
        dt: ctx.positive(&pp.key("dt"), rp.dt)?,
        alpha,
        beta,
        max_steps,
        horizon,
        linearisation: match rp.linearisation {
            LinearisationName::Jacobian => planner::Linearisation::Jacobian,
            LinearisationName::Sdc => planner::Linearisation::Sdc,
        },
        stuck_window_s: ctx.positive(&pp.key("stuck_window_s"), rp.stuck_window_s)?,
        max_iterations: ctx.count(&pp.key("max_iterations"), rp.max_iterations, 1)?,
        convergence_tolerance: ctx
            .positive(&pp.key("convergence_tolerance"), rp.convergence_tolerance)?,
    };

    let ground = match &raw.ground {
        None => None,
        Some(g) => Some(check_ground(
            ctx,
            g,
            &space,
            geo.as_ref(),
            &field.repulsion,
        )?),
    };

    if raw.obstacle.len() > MAX_OBSTACLES {
        return Err(ctx.error(
            ErrorKind::Limit,
            &root.key("obstacle").index(MAX_OBSTACLES),
            format!("more than {MAX_OBSTACLES} obstacles (the limit)"),
        ));
    }
    let mut obstacles = Vec::with_capacity(raw.obstacle.len());
    for (i, o) in raw.obstacle.iter().enumerate() {
        obstacles.push(check_obstacle(
            ctx,
            &root.key("obstacle").index(i),
            i,
            o,
            &field.repulsion,
        )?);
    }

    Ok(Checked {
        name,
        description: raw.description.unwrap_or_default(),
        space,
        vehicle,
        mission,
        field,
        planner: planner_keys,
        geo,
        ground,
        obstacles,
    })
}

/// `[geo] origin`: finite, latitude in [-90, 90], longitude in [-180, 180] degrees.
fn check_geo(ctx: &Ctx<'_>, g: &RawGeo) -> Result<Geo, ScenarioError> {
    let op = KeyPath::root().key("geo").key("origin");
    let lat = ctx.finite(&op.key("lat"), g.origin.lat)?;
    let lon = ctx.finite(&op.key("lon"), g.origin.lon)?;
    let alt = ctx.finite(&op.key("alt"), g.origin.alt)?;
    if !(-90.0..=90.0).contains(&lat) {
        return Err(ctx.invalid(
            &op.key("lat"),
            format!("a latitude must lie in [-90, 90] degrees, got {lat}"),
        ));
    }
    if !(-180.0..=180.0).contains(&lon) {
        return Err(ctx.invalid(
            &op.key("lon"),
            format!("a longitude must lie in [-180, 180] degrees, got {lon}"),
        ));
    }
    let origin =
        mission::geo::Geodetic::new(lat, lon, alt).map_err(|e| ctx.invalid(&op, e.to_string()))?;
    let frame =
        mission::geo::LocalFrame::new(origin).map_err(|e| ctx.invalid(&op, e.to_string()))?;
    Ok(Geo { origin, frame })
}

/// A name is used as a folder name (`out/<name>`): letters, digits, `-`, `_`, `.`, not `.`/`..`.
fn check_name(ctx: &Ctx<'_>, name: &str) -> Result<String, ScenarioError> {
    let ok = !name.is_empty()
        && name.len() <= 100
        && name != "."
        && name != ".."
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if ok {
        Ok(name.to_owned())
    } else {
        Err(ctx.invalid(
            &KeyPath::root().key("name"),
            format!(
                "`{name}` is not a usable name: 1 to 100 of the characters A-Z a-z 0-9 - _ . \
                 (it names the output folder)"
            ),
        ))
    }
}

fn repulsion(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    epsilon: Option<f64>,
    decay: Option<f64>,
    safety_distance: Option<f64>,
    defaults: &Repulsion,
) -> Result<Repulsion, ScenarioError> {
    Ok(Repulsion {
        epsilon: match epsilon {
            Some(x) => ctx.non_negative(&path.key("epsilon"), x)?,
            None => defaults.epsilon,
        },
        decay: match decay {
            Some(x) => ctx.non_negative(&path.key("decay"), x)?,
            None => defaults.decay,
        },
        safety_distance: match safety_distance {
            Some(x) => ctx.positive(&path.key("safety_distance"), x)?,
            None => defaults.safety_distance,
        },
    })
}

/// The keys given in a flat obstacle or part table, by name.
struct Given<'r> {
    center: Option<[f64; 3]>,
    half_extents: Option<[f64; 3]>,
    rotation: Option<[f64; 3]>,
    radius: Option<f64>,
    half_height: Option<f64>,
    points: Option<&'r Vec<[f64; 3]>>,
    extra: Vec<(&'static str, bool)>,
}

impl Given<'_> {
    fn present(&self) -> Vec<&'static str> {
        let mut v = Vec::new();
        let pairs = [
            ("center", self.center.is_some()),
            ("half_extents", self.half_extents.is_some()),
            ("rotation", self.rotation.is_some()),
            ("radius", self.radius.is_some()),
            ("half_height", self.half_height.is_some()),
            ("points", self.points.is_some()),
        ];
        for (k, p) in pairs.into_iter().chain(self.extra.iter().copied()) {
            if p {
                v.push(k);
            }
        }
        v
    }
}

fn allowed_keys(kind: &str) -> &'static [&'static str] {
    match kind {
        "cuboid" => &["center", "half_extents", "rotation"],
        "ball" => &["center", "radius"],
        "cylinder" => &["center", "radius", "half_height"],
        "convex" => &["points"],
        "compound" => &["parts"],
        "mesh" => &["file"],
        _ => &[],
    }
}

fn reject_foreign_keys(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    what: &str,
    kind: &str,
    given: &Given<'_>,
) -> Result<(), ScenarioError> {
    let allowed = allowed_keys(kind);
    for k in given.present() {
        if !allowed.contains(&k) {
            return Err(ctx.error(
                ErrorKind::Schema,
                &path.key(k),
                format!(
                    "`{k}` is not a key of a {kind} {what} (its shape keys: {})",
                    allowed.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

fn need<T>(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    kind: &str,
    key: &str,
    v: Option<T>,
) -> Result<T, ScenarioError> {
    v.ok_or_else(|| {
        ctx.error(
            ErrorKind::Schema,
            path,
            format!(
                "a {kind} needs `{key}` (its shape keys: {})",
                allowed_keys(kind).join(", ")
            ),
        )
    })
}

/// A convex shape (cuboid, ball, cylinder, convex) from the given keys.
fn convex_shape(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    kind: &str,
    g: &Given<'_>,
) -> Result<Shape, ScenarioError> {
    match kind {
        "cuboid" => Ok(Shape::Cuboid {
            center: ctx.vec3(
                &path.key("center"),
                need(ctx, path, kind, "center", g.center)?,
            )?,
            half_extents: ctx.positive3(
                &path.key("half_extents"),
                need(ctx, path, kind, "half_extents", g.half_extents)?,
            )?,
            rotation_deg: ctx.vec3(&path.key("rotation"), g.rotation.unwrap_or([0.0; 3]))?,
        }),
        "ball" => Ok(Shape::Ball {
            center: ctx.vec3(
                &path.key("center"),
                need(ctx, path, kind, "center", g.center)?,
            )?,
            radius: ctx.positive(
                &path.key("radius"),
                need(ctx, path, kind, "radius", g.radius)?,
            )?,
        }),
        "cylinder" => Ok(Shape::Cylinder {
            center: ctx.vec3(
                &path.key("center"),
                need(ctx, path, kind, "center", g.center)?,
            )?,
            radius: ctx.positive(
                &path.key("radius"),
                need(ctx, path, kind, "radius", g.radius)?,
            )?,
            half_height: ctx.positive(
                &path.key("half_height"),
                need(ctx, path, kind, "half_height", g.half_height)?,
            )?,
        }),
        _ => {
            let pts = need(ctx, path, kind, "points", g.points)?;
            let pp = path.key("points");
            let mut points = Vec::with_capacity(pts.len());
            for (i, p) in pts.iter().enumerate() {
                points.push(ctx.vec3(&pp.index(i), *p)?);
            }
            check_hull(ctx, &pp, &points)?;
            Ok(Shape::Convex { points })
        }
    }
}

/// A hull needs four points that span a volume: the largest tetrahedron on the points must have
/// a volume above `1e-9 * extent^3`.
fn check_hull(ctx: &Ctx<'_>, path: &KeyPath, points: &[Vector3<f64>]) -> Result<(), ScenarioError> {
    if points.len() < 4 {
        return Err(ctx.invalid(
            path,
            format!(
                "a convex hull needs at least 4 points that are not coplanar, got {}",
                points.len()
            ),
        ));
    }
    if points.len() > 10_000 {
        return Err(ctx.error(
            ErrorKind::Limit,
            path,
            "more than 10000 points in one hull (the limit)",
        ));
    }
    // Greedy: farthest pair, farthest from their line, farthest from their plane.
    let a = points[0];
    let b = *points
        .iter()
        .max_by(|p, q| (*p - a).norm().total_cmp(&(*q - a).norm()))
        .unwrap_or(&a);
    let extent = (b - a).norm();
    let ab = b - a;
    let c = *points
        .iter()
        .max_by(|p, q| {
            ab.cross(&(*p - a))
                .norm()
                .total_cmp(&ab.cross(&(*q - a)).norm())
        })
        .unwrap_or(&a);
    let n = ab.cross(&(c - a));
    let d = points
        .iter()
        .map(|p| n.dot(&(p - a)).abs())
        .fold(0.0, f64::max);
    // d = |(ab x ac) . ad| = 6 * tetrahedron volume.
    if !(extent > 0.0 && d > 1e-9 * extent.powi(3)) {
        return Err(ctx.invalid(
            path,
            "the points are degenerate (all coincident, collinear or coplanar): their convex hull \
             has no volume",
        ));
    }
    Ok(())
}

fn check_obstacle(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    index: usize,
    o: &RawObstacle,
    defaults: &Repulsion,
) -> Result<ObstacleSpec, ScenarioError> {
    let kind = match o.kind {
        ObstacleKind::Cuboid => "cuboid",
        ObstacleKind::Ball => "ball",
        ObstacleKind::Cylinder => "cylinder",
        ObstacleKind::Convex => "convex",
        ObstacleKind::Compound => "compound",
        ObstacleKind::Mesh => "mesh",
    };
    let given = Given {
        center: o.center,
        half_extents: o.half_extents,
        rotation: o.rotation,
        radius: o.radius,
        half_height: o.half_height,
        points: o.points.as_ref(),
        extra: vec![("parts", o.parts.is_some()), ("file", o.file.is_some())],
    };
    reject_foreign_keys(ctx, path, "obstacle", kind, &given)?;
    let repulsion = repulsion(ctx, path, o.epsilon, o.decay, o.safety_distance, defaults)?;
    let name = match &o.name {
        Some(n) if n.trim().is_empty() => {
            return Err(ctx.invalid(&path.key("name"), "must not be empty"));
        }
        Some(n) => n.clone(),
        None => format!("obstacle[{index}]"),
    };
    let shape = match o.kind {
        ObstacleKind::Compound => {
            let parts = need(ctx, path, kind, "parts", o.parts.as_ref())?;
            let pp = path.key("parts");
            if parts.is_empty() {
                return Err(ctx.invalid(&pp, "a compound needs at least one part"));
            }
            if parts.len() > 1000 {
                return Err(ctx.error(ErrorKind::Limit, &pp, "more than 1000 parts (the limit)"));
            }
            let mut shapes = Vec::with_capacity(parts.len());
            for (j, part) in parts.iter().enumerate() {
                shapes.push(check_part(ctx, &pp.index(j), part)?);
            }
            Shape::Compound { parts: shapes }
        }
        ObstacleKind::Mesh => {
            let file = need(ctx, path, kind, "file", o.file.as_ref())?;
            read_mesh(ctx, &path.key("file"), file)?
        }
        _ => convex_shape(ctx, path, kind, &given)?,
    };
    Ok(ObstacleSpec {
        name,
        repulsion,
        shape,
    })
}

fn check_part(ctx: &Ctx<'_>, path: &KeyPath, p: &RawPart) -> Result<Shape, ScenarioError> {
    let kind = match p.kind {
        PartKind::Cuboid => "cuboid",
        PartKind::Ball => "ball",
        PartKind::Cylinder => "cylinder",
        PartKind::Convex => "convex",
    };
    let given = Given {
        center: p.center,
        half_extents: p.half_extents,
        rotation: p.rotation,
        radius: p.radius,
        half_height: p.half_height,
        points: p.points.as_ref(),
        extra: Vec::new(),
    };
    reject_foreign_keys(ctx, path, "part", kind, &given)?;
    convex_shape(ctx, path, kind, &given)
}

/// `file` resolved against the scenario's folder.
fn resolve(ctx: &Ctx<'_>, file: &str) -> PathBuf {
    let p = Path::new(file);
    if p.is_absolute() || ctx.source.dir == Path::new(".") {
        p.to_path_buf()
    } else {
        ctx.source.dir.join(p)
    }
}

fn read_text(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    what: &str,
    file: &str,
) -> Result<(PathBuf, String), ScenarioError> {
    let resolved = resolve(ctx, file);
    let io = |m: String| ctx.error(ErrorKind::Io, path, m);
    let meta = std::fs::metadata(&resolved).map_err(|e| {
        io(format!(
            "cannot read the {what} `{}`: {e}",
            resolved.display()
        ))
    })?;
    if meta.len() > super::MAX_FILE_BYTES {
        return Err(ctx.error(
            ErrorKind::Limit,
            path,
            format!(
                "the {what} `{}` is larger than {} bytes",
                resolved.display(),
                super::MAX_FILE_BYTES
            ),
        ));
    }
    let bytes = std::fs::read(&resolved).map_err(|e| {
        io(format!(
            "cannot read the {what} `{}`: {e}",
            resolved.display()
        ))
    })?;
    let text = String::from_utf8(bytes).map_err(|_| {
        ctx.invalid(
            path,
            format!("the {what} `{}` is not UTF-8 text", resolved.display()),
        )
    })?;
    Ok((resolved, text))
}

fn read_mesh(ctx: &Ctx<'_>, path: &KeyPath, file: &str) -> Result<Shape, ScenarioError> {
    let (resolved, text) = read_text(ctx, path, "mesh file", file)?;
    let mesh = obj::parse(&text).map_err(|e| {
        let at = if e.line > 0 {
            format!("{}:{}", resolved.display(), e.line)
        } else {
            resolved.display().to_string()
        };
        ctx.invalid(path, format!("bad mesh file {at}: {}", e.message))
    })?;
    Ok(Shape::Mesh {
        file: resolved,
        vertices: mesh.vertices.iter().map(|&a| v3(a)).collect(),
        triangles: mesh.triangles,
    })
}

fn check_ground(
    ctx: &Ctx<'_>,
    g: &RawGround,
    space: &Space,
    geo: Option<&Geo>,
    defaults: &Repulsion,
) -> Result<GroundSpec, ScenarioError> {
    let path = KeyPath::root().key("ground");
    let kind = match g.kind {
        GroundKind::Plane => "plane",
        GroundKind::Peaks => "peaks",
        GroundKind::Grid => "grid",
        GroundKind::Srtm => "srtm",
    };
    let allowed: &[&str] = match g.kind {
        GroundKind::Plane => &["height"],
        GroundKind::Peaks => &["base", "peaks", "resolution"],
        GroundKind::Grid => &["file"],
        GroundKind::Srtm => &["tiles", "resolution", "voids"],
    };
    let present = [
        ("height", g.height.is_some()),
        ("base", g.base.is_some()),
        ("peaks", g.peaks.is_some()),
        ("resolution", g.resolution.is_some()),
        ("file", g.file.is_some()),
        ("tiles", g.tiles.is_some()),
        ("voids", g.voids.is_some()),
    ];
    for (k, p) in present {
        if p && !allowed.contains(&k) {
            return Err(ctx.error(
                ErrorKind::Schema,
                &path.key(k),
                format!(
                    "`{k}` is not a key of a {kind} ground (its keys: {})",
                    allowed.join(", ")
                ),
            ));
        }
    }
    let repulsion = repulsion(ctx, &path, g.epsilon, g.decay, g.safety_distance, defaults)?;
    let shape = match g.kind {
        GroundKind::Plane => GroundShape::Plane {
            height: ctx.finite(&path.key("height"), g.height.unwrap_or(0.0))?,
        },
        GroundKind::Peaks => GroundShape::Terrain {
            grid: sample_peaks(ctx, &path, g, space)?,
            source: TerrainSource::Peaks,
        },
        GroundKind::Grid => {
            let file = g.file.as_ref().ok_or_else(|| {
                ctx.error(
                    ErrorKind::Schema,
                    &path,
                    "a grid ground needs `file` (an ESRI ASCII grid)",
                )
            })?;
            let fp = path.key("file");
            let (resolved, text) = read_text(ctx, &fp, "grid file", file)?;
            let grid = asc::parse(&text).map_err(|e| {
                let at = if e.line > 0 {
                    format!("{}:{}", resolved.display(), e.line)
                } else {
                    resolved.display().to_string()
                };
                ctx.invalid(&fp, format!("bad grid file {at}: {}", e.message))
            })?;
            GroundShape::Terrain {
                grid,
                source: TerrainSource::Grid(resolved),
            }
        }
        GroundKind::Srtm => srtm_ground(ctx, &path, g, space, geo)?,
    };
    Ok(GroundSpec { shape, repulsion })
}

/// Samples `z(x, y) = base + sum_i h_i exp(-((x - x_i)/sx_i)^2 - ((y - y_i)/sy_i)^2)` at
/// `(min.x + c res, min.y + r res)` for `c, r = 0, 1, ...` until the grid covers the space's
/// x/y extent.
fn sample_peaks(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    g: &RawGround,
    space: &Space,
) -> Result<HeightGrid, ScenarioError> {
    let base = ctx.finite(&path.key("base"), g.base.unwrap_or(0.0))?;
    let (res, cols, rows) = terrain_resolution(ctx, path, g.resolution, space)?;
    let mut peaks = Vec::new();
    let pp = path.key("peaks");
    for (i, p) in g.peaks.iter().flatten().enumerate() {
        let q = pp.index(i);
        let cx = ctx.finite(&q.key("center").index(0), p.center[0])?;
        let cy = ctx.finite(&q.key("center").index(1), p.center[1])?;
        let h = ctx.finite(&q.key("height"), p.height)?;
        let sx = ctx.positive(&q.key("sigma").index(0), p.sigma[0])?;
        let sy = ctx.positive(&q.key("sigma").index(1), p.sigma[1])?;
        peaks.push((cx, cy, h, sx, sy));
    }
    let mut heights = Vec::with_capacity(cols * rows);
    for r in 0..rows {
        let y = space.min.y + r as f64 * res;
        for c in 0..cols {
            let x = space.min.x + c as f64 * res;
            let z = base
                + peaks
                    .iter()
                    .map(|&(cx, cy, h, sx, sy)| {
                        h * (-((x - cx) / sx).powi(2) - ((y - cy) / sy).powi(2)).exp()
                    })
                    .sum::<f64>();
            heights.push(z);
        }
    }
    Ok(HeightGrid {
        x0: space.min.x,
        y0: space.min.y,
        cell: res,
        rows,
        cols,
        heights,
    })
}

/// The sample spacing of a sampled terrain (`resolution`, default 1/100 of the space's larger
/// horizontal side) and its column and row counts, checked against
/// [`asc::MAX_TERRAIN_SAMPLES`] before anything is sampled.
fn terrain_resolution(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    resolution: Option<f64>,
    space: &Space,
) -> Result<(f64, usize, usize), ScenarioError> {
    let width = space.max.x - space.min.x;
    let depth = space.max.y - space.min.y;
    let default_res = (width.max(depth) / 100.0).max(f64::MIN_POSITIVE);
    let rp = path.key("resolution");
    let res = ctx.positive(&rp, resolution.unwrap_or(default_res))?;
    let cols_f = (width / res).ceil() + 1.0;
    let rows_f = (depth / res).ceil() + 1.0;
    if cols_f * rows_f > asc::MAX_TERRAIN_SAMPLES as f64 {
        return Err(ctx.error(
            ErrorKind::Limit,
            &rp,
            format!(
                "{cols_f} x {rows_f} samples is more than the limit of {}",
                asc::MAX_TERRAIN_SAMPLES
            ),
        ));
    }
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "bounded above"
    )]
    Ok((res, cols_f as usize, rows_f as usize))
}

/// The largest SRTM tile file read: a 1 arc-second tile, 3601 x 3601 big-endian `i16`.
const MAX_TILE_BYTES: u64 = 2 * 3601 * 3601;

/// `kind = "srtm"`: reads every tile of `tiles` (paths relative to the scenario), then samples
/// the terrain on the local grid of [`terrain_resolution`] through the `[geo]` origin
/// ([`mission::srtm::height_grid`]: each node is the terrain point whose local `(x, y)` is the
/// node, so the grid carries the Earth's curvature), with the `voids` rule.
fn srtm_ground(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    g: &RawGround,
    space: &Space,
    geo: Option<&Geo>,
) -> Result<GroundShape, ScenarioError> {
    use mission::MissionError;
    use mission::srtm::{SrtmTile, VoidPolicy};
    let Some(geo) = geo else {
        return Err(ctx.error(
            ErrorKind::Schema,
            &path.key("kind"),
            "an srtm ground needs the scenario's `[geo]` table (`origin = { lat, lon, alt }`) \
             to place its tiles",
        ));
    };
    let tp = path.key("tiles");
    let names = g.tiles.as_ref().ok_or_else(|| {
        ctx.error(
            ErrorKind::Schema,
            path,
            "an srtm ground needs `tiles` (SRTM .hgt files, such as [\"N45E006.hgt\"])",
        )
    })?;
    if names.is_empty() {
        return Err(ctx.invalid(&tp, "needs at least one SRTM tile"));
    }
    let policy = match g.voids {
        None | Some(RawVoids::Error) => VoidPolicy::Error,
        Some(RawVoids::Fill(h)) => VoidPolicy::Fill(ctx.finite(&path.key("voids").key("fill"), h)?),
    };
    let (res, _, _) = terrain_resolution(ctx, path, g.resolution, space)?;
    let mut tiles = Vec::with_capacity(names.len());
    let mut files = Vec::with_capacity(names.len());
    for (i, name) in names.iter().enumerate() {
        let key = tp.index(i);
        let resolved = resolve(ctx, name);
        let io = |e: std::io::Error| {
            ctx.error(
                ErrorKind::Io,
                &key,
                format!("cannot read the SRTM tile `{}`: {e}", resolved.display()),
            )
        };
        let meta = std::fs::metadata(&resolved).map_err(io)?;
        if meta.len() > MAX_TILE_BYTES {
            return Err(ctx.invalid(
                &key,
                format!(
                    "the SRTM tile `{}` has {} bytes; expected 2884802 (1201 x 1201) or \
                     25934402 (3601 x 3601)",
                    resolved.display(),
                    meta.len()
                ),
            ));
        }
        let bytes = std::fs::read(&resolved).map_err(io)?;
        let file_name = resolved
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let tile = SrtmTile::from_bytes(&file_name, &bytes).map_err(|e| {
            ctx.invalid(&key, format!("bad SRTM tile `{}`: {e}", resolved.display()))
        })?;
        tiles.push(tile);
        files.push(resolved);
    }
    let grid = mission::srtm::height_grid(
        &tiles,
        &geo.frame,
        nalgebra::Vector2::new(space.min.x, space.min.y),
        nalgebra::Vector2::new(space.max.x, space.max.y),
        res,
        policy,
    )
    .map_err(|e| match &e {
        MissionError::NoTile { .. } => ctx.invalid(
            &tp,
            format!("the tiles do not cover the space's x/y extent: {e}"),
        ),
        MissionError::Void { .. } => ctx.invalid(
            &tp,
            format!(
                "{e}; apfplan does not guess terrain: set `voids = {{ fill = HEIGHT }}` to \
                 use one stated height for every void"
            ),
        ),
        _ => ctx.invalid(&path.key("resolution"), e.to_string()),
    })?;
    Ok(GroundShape::Terrain {
        grid: HeightGrid {
            x0: grid.origin.x,
            y0: grid.origin.y,
            cell: grid.cell_size,
            rows: grid.rows,
            cols: grid.cols,
            heights: grid.heights,
        },
        source: TerrainSource::Srtm(files),
    })
}
