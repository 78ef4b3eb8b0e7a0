//! Builds the validated scenario into the field of `apf-field` and checks the start and the
//! target against it (inside an obstacle, below the ground).

use apf_field::{Field, FieldError, FieldParams, Ground, Obstacle, Part, Source};
use nalgebra::{Vector2, Vector3};

use super::context::Ctx;
use super::spans::KeyPath;
use super::validate::Checked;
use super::{GroundShape, Repulsion, ScenarioError, Shape};

/// What building produced.
#[derive(Debug)]
pub(crate) struct Built {
    /// The field over the scenario's obstacles and ground.
    pub field: Field,
}

fn repulsion(r: &Repulsion) -> apf_field::Repulsion {
    apf_field::Repulsion {
        epsilon: r.epsilon,
        decay: r.decay,
        safety_distance: r.safety_distance,
    }
}

/// Where a field error about a shape belongs in the file.
fn shape_key(path: &KeyPath, shape: &Shape) -> KeyPath {
    match shape {
        Shape::Convex { .. } => path.key("points"),
        Shape::Mesh { .. } => path.key("file"),
        _ => path.clone(),
    }
}

fn part(shape: &Shape) -> Result<Part, FieldError> {
    match shape {
        Shape::Cuboid {
            center,
            half_extents,
            rotation_deg,
        } => Part::cuboid(
            *center,
            *half_extents,
            apf_field::rotation_from_rpy_degrees(rotation_deg.x, rotation_deg.y, rotation_deg.z)?,
        ),
        Shape::Ball { center, radius } => Part::ball(*center, *radius),
        Shape::Cylinder {
            center,
            radius,
            half_height,
        } => Part::cylinder(*center, *radius, *half_height),
        Shape::Convex { points } => Part::convex_hull(points),
        // The loader only admits convex parts in a compound.
        Shape::Compound { .. } | Shape::Mesh { .. } => Err(FieldError::DegenerateHull {
            reason: "a compound part must be convex".into(),
        }),
    }
}

fn obstacle(ctx: &Ctx<'_>, path: &KeyPath, shape: &Shape) -> Result<Obstacle, ScenarioError> {
    let invalid = |key: &KeyPath, e: FieldError| ctx.invalid(key, e.to_string());
    match shape {
        Shape::Cuboid {
            center,
            half_extents,
            rotation_deg,
        } => apf_field::rotation_from_rpy_degrees(rotation_deg.x, rotation_deg.y, rotation_deg.z)
            .and_then(|r| Obstacle::cuboid(*center, *half_extents, r)),
        Shape::Ball { center, radius } => Obstacle::ball(*center, *radius),
        Shape::Cylinder {
            center,
            radius,
            half_height,
        } => Obstacle::cylinder(*center, *radius, *half_height),
        Shape::Convex { points } => Obstacle::convex_hull(points),
        Shape::Compound { parts } => {
            let mut built = Vec::with_capacity(parts.len());
            for (j, p) in parts.iter().enumerate() {
                let key = path.key("parts").index(j);
                built.push(part(p).map_err(|e| invalid(&shape_key(&key, p), e))?);
            }
            Obstacle::compound(built)
        }
        Shape::Mesh {
            file,
            vertices,
            triangles,
        } => Obstacle::mesh(vertices, triangles.clone()).map_err(|e| return_mesh_error(e, file)),
    }
    .map_err(|e| invalid(&shape_key(path, shape), e))
}

fn return_mesh_error(e: FieldError, file: &std::path::Path) -> FieldError {
    match e {
        FieldError::InvalidMesh { reason } => FieldError::InvalidMesh {
            reason: format!("{reason} (in `{}`)", file.display()),
        },
        other => other,
    }
}

/// Builds the field and checks the start and the target against it.
pub(crate) fn build(ctx: &Ctx<'_>, c: &Checked) -> Result<Built, ScenarioError> {
    let root = KeyPath::root();
    let mut obstacles = Vec::with_capacity(c.obstacles.len());
    for (i, o) in c.obstacles.iter().enumerate() {
        let path = root.key("obstacle").index(i);
        obstacles.push(
            obstacle(ctx, &path, &o.shape)?
                .with_repulsion(repulsion(&o.repulsion))
                .with_name(o.name.clone()),
        );
    }
    let gp = root.key("ground");
    let ground = match &c.ground {
        None => None,
        Some(g) => {
            let built = match &g.shape {
                GroundShape::Plane { height } => Ground::plane(*height),
                GroundShape::Terrain { grid, .. } => Ground::height_field(&apf_field::HeightGrid {
                    rows: grid.rows,
                    cols: grid.cols,
                    origin: Vector2::new(grid.x0, grid.y0),
                    cell_size: grid.cell,
                    heights: grid.heights.clone(),
                }),
            }
            .map_err(|e| ctx.invalid(&gp, e.to_string()))?;
            Some(built.with_repulsion(repulsion(&g.repulsion)))
        }
    };
    let params = FieldParams {
        attraction_gain: c.field.attraction_gain,
        damping: c.field.damping,
        mass: c.vehicle.mass,
    };
    let field = Field::new(params, c.mission.target, obstacles, ground)
        .and_then(|f| f.with_repulsion_law(c.field.repulsion_law))
        .and_then(|f| f.with_velocity_repulsion(c.field.velocity_repulsion))
        .map_err(|e| ctx.invalid(&root.key("field"), e.to_string()))?;
    // The planner's own check of its settings, as a second line behind the loader's.
    let settings = super::settings_of(&c.vehicle, &c.mission, &c.planner);
    if let Err(planner::PlanError::InvalidSetting { name, reason }) = settings.validate() {
        let section = match name {
            "u_max" | "v_max" | "a_max" | "control_bound" => "vehicle",
            "start_velocity" | "arrive_tolerance" | "terminal_velocity" => "mission",
            _ => "planner",
        };
        return Err(ctx.invalid(&root.key(section).key(name), reason));
    }
    match &c.swarm {
        None => {
            let mp = root.key("mission");
            for (key, p) in [("start", c.mission.start), ("target", c.mission.target)] {
                check_point(ctx, &mp.key(key), key, &p, &field, c)?;
            }
        }
        Some(s) => super::swarm::check_points(ctx, s, &field, c)?,
    }
    Ok(Built { field })
}

/// A start or target may touch an obstacle or the ground (a take-off pad, a landing spot) but
/// not lie inside one or below the ground.
pub(crate) fn check_point(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    what: &str,
    p: &Vector3<f64>,
    field: &Field,
    c: &Checked,
) -> Result<(), ScenarioError> {
    // 1 micrometre: a start placed on the ground up to rounding counts as on it.
    const TOUCH: f64 = 1e-6;
    let at = format!("({}, {}, {})", p.x, p.y, p.z);
    if let Some(h) = field.ground_height(p.x, p.y)
        && p.z < h - TOUCH
    {
        return Err(ctx.invalid(
            path,
            format!("the {what} {at} is below the ground (its height there is {h:.3} m)"),
        ));
    }
    if let Some(cl) = field.clearance(p)
        && cl.distance < -TOUCH
    {
        let msg = match cl.source {
            Source::Obstacle(i) => {
                // An obstacle without a `name` is called `obstacle[i]`: not repeated.
                let name = &c.obstacles[i].name;
                let named = if *name == format!("obstacle[{i}]") {
                    String::new()
                } else {
                    format!(" `{name}`")
                };
                format!(
                    "the {what} {at} is inside obstacle[{i}]{named} ({:.3} m deep)",
                    -cl.distance
                )
            }
            Source::Ground => format!("the {what} {at} is below the ground"),
        };
        return Err(ctx.invalid(path, msg));
    }
    Ok(())
}

impl super::Scenario {
    /// The field built from the scenario (`apf-field`).
    pub fn field(&self) -> &Field {
        &self.built.field
    }
}
