//! Checks every value of a parsed scenario and turns the raw model into the validated one.
//!
//! No file is opened here: the mesh, grid and tile files a scenario names are read through
//! `files`, terrains are sampled in `terrain`, obstacles checked in `obstacle`, and which keys
//! each kind takes is the table of `keys`.

use super::context::{AXES, Ctx};
use super::obstacle::check_obstacle;
use super::raw::{
    ControlBoundName, GroundKind, LinearisationName, RawGeo, RawGround, RawGuide, RawHorizon,
    RawMission, RawScenario, RawVoids, RepulsionName, TerminalVelocityName,
};
use super::spans::{KeyPath, Position};
use super::{
    ErrorKind, FieldDefaults, Geo, GroundShape, GroundSpec, GuideKeys, HeightGrid, MAX_COORDINATE,
    MAX_HEIGHT, MAX_OBSTACLES, Mission, ObstacleSpec, PlannerKeys, Repulsion, ScenarioError,
    Source, Space, TerrainSource, Vehicle, files, keys, terrain,
};

/// The largest start speed a scenario may give (m/s): about three times the speed of sound,
/// far above any rotary-wing UAV, and far below where a step's arithmetic loses its meaning.
const MAX_START_SPEED: f64 = 1e3;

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
    pub guide: GuideKeys,
    pub geo: Option<Geo>,
    pub ground: Option<GroundSpec>,
    pub obstacles: Vec<ObstacleSpec>,
    pub sensor: Option<super::SensorKeys>,
    pub fly: super::FlyKeys,
    pub swarm: Option<super::SwarmKeys>,
}

/// Checks every section, in file order; the ground's and the obstacles' files are read as
/// their turn comes.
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
    for (key, corner) in [("min", &min), ("max", &max)] {
        for i in 0..3 {
            ctx.within(
                &sp.key(key).index(i),
                corner[i],
                MAX_COORDINATE,
                "the local frame's",
            )?;
        }
    }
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
        radius: ctx.positive(&vp.key("radius"), rv.radius.unwrap_or(DEFAULT_RADIUS))?,
    };
    let guide = check_guide(ctx, &raw.guide, vehicle.radius, rv.radius.is_some())?;

    let (mp, rm) = super::swarm::mission_source(ctx, &raw)?;
    let mission = check_mission(ctx, &mp, &rm, &space)?;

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
        repulsion_law: repulsion_law(ctx, &fp, rf)?,
        velocity_repulsion: velocity_repulsion(ctx, &fp, rf.velocity_gain)?,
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
        Some(g) => Some({
            super::moving::refuse_ground_motion(ctx, g)?;
            check_ground(ctx, g, &space, geo.as_ref(), &field.repulsion)?
        }),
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
            &space,
        )?);
    }

    let swarm = super::swarm::check_swarm(ctx, &raw, &space, &vehicle, &field)?;
    let sensor = super::moving::check_sensor(ctx, raw.sensor.as_ref())?;
    let cruise = field.attraction_gain / field.damping;
    let straight_s = if cruise > 0.0 {
        (mission.target - mission.start).norm() / cruise
    } else {
        0.0
    };
    let fly =
        super::moving::check_fly(ctx, &raw.fly, sensor.as_ref(), planner_keys.dt, straight_s)?;
    let swarm = super::swarm::check_comms(ctx, &raw, swarm, &fly, cruise)?;

    Ok(Checked {
        name,
        description: raw.description.unwrap_or_default(),
        space,
        vehicle,
        mission,
        field,
        planner: planner_keys,
        guide,
        geo,
        ground,
        obstacles,
        sensor,
        fly,
        swarm,
    })
}

/// `[mission]` (or one `[[uav]]` read as a mission) at `mp`: start and target in the space,
/// the start speed bounded, the arrival radius positive.
pub(crate) fn check_mission(
    ctx: &Ctx<'_>,
    mp: &KeyPath,
    rm: &RawMission,
    space: &Space,
) -> Result<Mission, ScenarioError> {
    let (min, max) = (space.min, space.max);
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
    let start_velocity = ctx.vec3(&mp.key("start_velocity"), rm.start_velocity)?;
    if start_velocity.norm() > MAX_START_SPEED {
        return Err(ctx.invalid(
            &mp.key("start_velocity"),
            format!(
                "|start_velocity| = {:e} m/s is beyond {MAX_START_SPEED:e} m/s, far above any \
                 rotary-wing UAV",
                start_velocity.norm()
            ),
        ));
    }
    Ok(Mission {
        start,
        target,
        start_velocity,
        arrive_tolerance: ctx.positive(&mp.key("arrive_tolerance"), rm.arrive_tolerance)?,
        terminal_velocity: match rm.terminal_velocity {
            TerminalVelocityName::Free => planner::TerminalVelocity::Free,
            TerminalVelocityName::Zero => planner::TerminalVelocity::Zero,
        },
    })
}

/// The default `[vehicle] radius`, m.
const DEFAULT_RADIUS: f64 = 0.5;

/// `[guide]`: `margin`, `min_margin` (default `radius`) and `resolution` finite and `> 0`,
/// `min_margin <= margin`.
fn check_guide(
    ctx: &Ctx<'_>,
    g: &RawGuide,
    radius: f64,
    radius_written: bool,
) -> Result<GuideKeys, ScenarioError> {
    let gp = KeyPath::root().key("guide");
    let margin = ctx.positive(&gp.key("margin"), g.margin)?;
    let min_margin = match g.min_margin {
        Some(m) => ctx.positive(&gp.key("min_margin"), m)?,
        None => radius,
    };
    if min_margin > margin {
        // Point at the floor when it is written, else at the radius it defaults to when that
        // was changed, else at the margin set below the default radius.
        let default_floor = "the vehicle's radius (the default guide.min_margin)";
        let (path, what) = if g.min_margin.is_some() {
            (gp.key("min_margin"), "guide.min_margin")
        } else if radius_written {
            (KeyPath::root().key("vehicle").key("radius"), default_floor)
        } else {
            (gp.key("margin"), default_floor)
        };
        return Err(ctx.invalid(
            &path,
            format!("guide.margin = {margin} must be at least {what} = {min_margin}"),
        ));
    }
    let resolution = match g.resolution {
        Some(h) => Some(ctx.positive(&gp.key("resolution"), h)?),
        None => None,
    };
    Ok(GuideKeys {
        margin,
        min_margin,
        resolution,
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

/// True for a name usable as a folder name: 1 to 100 of `A-Z a-z 0-9 - _ .`, not `.`/`..`.
pub(crate) fn is_usable_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 100
        && name != "."
        && name != ".."
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
}

/// A name is used as a folder name (`out/<name>`): letters, digits, `-`, `_`, `.`, not `.`/`..`.
fn check_name(ctx: &Ctx<'_>, name: &str) -> Result<String, ScenarioError> {
    if is_usable_name(name) {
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

/// The repulsion of an obstacle or the ground: its overrides checked, else `defaults`.
pub(crate) fn repulsion(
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

/// Checks `[ground]`; reads its grid file or SRTM tiles and samples a terrain.
fn check_ground(
    ctx: &Ctx<'_>,
    g: &RawGround,
    space: &Space,
    geo: Option<&Geo>,
    defaults: &Repulsion,
) -> Result<GroundSpec, ScenarioError> {
    let path = KeyPath::root().key("ground");
    keys::reject_foreign(
        ctx,
        &path,
        "ground",
        g.kind.name(),
        g.kind.shape_keys(),
        &g.present(),
    )?;
    let repulsion = repulsion(ctx, &path, g.epsilon, g.decay, g.safety_distance, defaults)?;
    let shape = match g.kind {
        GroundKind::Plane => GroundShape::Plane {
            height: ctx.finite(&path.key("height"), g.height.unwrap_or(0.0))?,
        },
        GroundKind::Peaks => GroundShape::Terrain {
            grid: peaks_ground(ctx, &path, g, space)?,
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
            let (resolved, grid) = files::read_grid(ctx, &fp, file)?;
            grid_covers_space(ctx, &fp, &resolved, &grid, space)?;
            GroundShape::Terrain {
                grid,
                source: TerrainSource::Grid(resolved),
            }
        }
        GroundKind::Srtm => srtm_ground(ctx, &path, g, space, geo)?,
    };
    Ok(GroundSpec { shape, repulsion })
}

/// A grid ground must cover the space's x/y extent with its cells (each value's cell, its
/// centre +- half a cell): beyond the grid there is no ground at all, and a plan over a hole
/// in the ground is not a plan over the terrain the file describes.
fn grid_covers_space(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    resolved: &std::path::Path,
    grid: &HeightGrid,
    space: &Space,
) -> Result<(), ScenarioError> {
    let half = 0.5 * grid.cell;
    let x = (
        grid.x0 - half,
        grid.x0 + (grid.cols - 1) as f64 * grid.cell + half,
    );
    let y = (
        grid.y0 - half,
        grid.y0 + (grid.rows - 1) as f64 * grid.cell + half,
    );
    if x.0 <= space.min.x && space.max.x <= x.1 && y.0 <= space.min.y && space.max.y <= y.1 {
        return Ok(());
    }
    Err(ctx.invalid(
        path,
        format!(
            "the grid file `{}` covers x [{}, {}], y [{}, {}], less than the space's x [{}, {}], \
             y [{}, {}]; beyond the grid there is no ground: extend the grid or shrink [space]",
            resolved.display(),
            x.0,
            x.1,
            y.0,
            y.1,
            space.min.x,
            space.max.x,
            space.min.y,
            space.max.y
        ),
    ))
}

/// `kind = "peaks"`: `base`, the sampling grid and every peak checked, then sampled.
fn peaks_ground(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    g: &RawGround,
    space: &Space,
) -> Result<HeightGrid, ScenarioError> {
    let base = ctx.finite(&path.key("base"), g.base.unwrap_or(0.0))?;
    ctx.within(&path.key("base"), base, MAX_HEIGHT, "a terrain height's")?;
    let sampling = terrain::sampling(ctx, path, g.resolution, space)?;
    let mut peaks = Vec::new();
    let pp = path.key("peaks");
    for (i, p) in g.peaks.iter().flatten().enumerate() {
        let q = pp.index(i);
        peaks.push(terrain::Peak {
            x: ctx.finite(&q.key("center").index(0), p.center[0])?,
            y: ctx.finite(&q.key("center").index(1), p.center[1])?,
            height: ctx.within(
                &q.key("height"),
                ctx.finite(&q.key("height"), p.height)?,
                MAX_HEIGHT,
                "a terrain height's",
            )?,
            sigma_x: ctx.positive(&q.key("sigma").index(0), p.sigma[0])?,
            sigma_y: ctx.positive(&q.key("sigma").index(1), p.sigma[1])?,
        });
    }
    Ok(terrain::sample_peaks(base, &peaks, space, sampling))
}

/// `kind = "srtm"`: needs `[geo]` and at least one tile; reads every tile of `tiles` (paths
/// relative to the scenario), then samples the terrain on the local grid.
fn srtm_ground(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    g: &RawGround,
    space: &Space,
    geo: Option<&Geo>,
) -> Result<GroundShape, ScenarioError> {
    use mission::srtm::VoidPolicy;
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
    let sampling = terrain::sampling(ctx, path, g.resolution, space)?;
    let (tiles, files) = files::read_srtm_tiles(ctx, &tp, names)?;
    let grid = terrain::sample_srtm(ctx, path, &tiles, geo, space, sampling.res, policy)?;
    Ok(GroundShape::Terrain {
        grid,
        source: TerrainSource::Srtm(files),
    })
}

/// The largest `[field] velocity_gain` (s/m): at an approach speed of `1/k_v` the term equals
/// the paper's force, so beyond this it would be that force at 1 mm/s.
const MAX_VELOCITY_GAIN: f64 = 1000.0;

/// `[field] velocity_gain`: `k_v` in `[0, 1000]` s/m; `0` (the default) is no term.
fn velocity_repulsion(
    ctx: &Ctx<'_>,
    fp: &KeyPath,
    gain: f64,
) -> Result<Option<apf_field::VelocityRepulsion>, ScenarioError> {
    let key = fp.key("velocity_gain");
    let gain = ctx.non_negative(&key, gain)?;
    if gain > MAX_VELOCITY_GAIN {
        return Err(ctx.invalid(
            &key,
            format!("must be at most {MAX_VELOCITY_GAIN} s/m, got {gain}"),
        ));
    }
    if gain == 0.0 {
        return Ok(None);
    }
    apf_field::VelocityRepulsion::new(gain)
        .map(Some)
        .map_err(|e| ctx.invalid(&key, e.to_string()))
}

/// `[field] repulsion` and `goal_power`: the paper's law, or the goal-aware one with power
/// `goal_power` (default 2, `>= 1`); `goal_power` with the paper's law is an error.
fn repulsion_law(
    ctx: &Ctx<'_>,
    fp: &KeyPath,
    rf: &super::raw::RawField,
) -> Result<apf_field::RepulsionLaw, ScenarioError> {
    let key = fp.key("goal_power");
    match (rf.repulsion, rf.goal_power) {
        (RepulsionName::Paper, None) => Ok(apf_field::RepulsionLaw::Paper),
        (RepulsionName::Paper, Some(_)) => {
            Err(ctx.invalid(&key, "applies to repulsion = \"goal-aware\" only"))
        }
        (RepulsionName::GoalAware, power) => {
            let power = ctx.finite(&key, power.unwrap_or(apf_field::RepulsionLaw::GOAL_POWER))?;
            apf_field::RepulsionLaw::goal_aware(power)
                .map_err(|_| ctx.invalid(&key, format!("must be >= 1, got {power}")))
        }
    }
}
