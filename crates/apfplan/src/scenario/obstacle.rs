//! The checks of `[[obstacle]]` tables and compound parts: their keys, their values, the
//! hull of a convex obstacle.

use nalgebra::Vector3;

use super::context::Ctx;
use super::raw::{ObstacleKind, RawObstacle, RawPart, ShapeKeys};
use super::spans::KeyPath;
use super::{
    ErrorKind, MAX_COORDINATE, ObstacleSpec, Repulsion, ScenarioError, Shape, Space, files, keys,
};

/// Checks one `[[obstacle]]` (`path` is `obstacle[index]`); reads its mesh file.
pub(crate) fn check_obstacle(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    index: usize,
    o: &RawObstacle,
    defaults: &Repulsion,
    space: &Space,
) -> Result<ObstacleSpec, ScenarioError> {
    let kind = o.kind;
    let given = o.shape();
    keys::reject_foreign(
        ctx,
        path,
        "obstacle",
        kind.name(),
        kind.shape_keys(),
        &given.present(),
    )?;
    let repulsion =
        super::validate::repulsion(ctx, path, o.epsilon, o.decay, o.safety_distance, defaults)?;
    let name = match &o.name {
        Some(n) if n.trim().is_empty() => {
            return Err(ctx.invalid(&path.key("name"), "must not be empty"));
        }
        Some(n) => n.clone(),
        None => format!("obstacle[{index}]"),
    };
    let shape = match o.kind {
        ObstacleKind::Compound => {
            let parts = keys::need(ctx, path, kind, "parts", o.parts.as_ref())?;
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
            let file = keys::need(ctx, path, kind, "file", o.file.as_ref())?;
            files::read_mesh(ctx, &path.key("file"), file)?
        }
        _ => convex_shape(ctx, path, kind, &given)?,
    };
    check_place(ctx, path, o.name.as_deref(), &shape, &repulsion, space)?;
    let motion = super::moving::check_motion(ctx, path, o, &shape)?;
    Ok(ObstacleSpec {
        name,
        repulsion,
        shape,
        motion,
    })
}

/// Checks one part of a compound (convex kinds only).
fn check_part(ctx: &Ctx<'_>, path: &KeyPath, p: &RawPart) -> Result<Shape, ScenarioError> {
    let kind = ObstacleKind::from(p.kind);
    let given = p.shape();
    keys::reject_foreign(
        ctx,
        path,
        "part",
        kind.name(),
        kind.shape_keys(),
        &given.present(),
    )?;
    convex_shape(ctx, path, kind, &given)
}

/// A convex shape (cuboid, ball, cylinder, convex) from the given keys.
fn convex_shape(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    kind: ObstacleKind,
    g: &ShapeKeys<'_>,
) -> Result<Shape, ScenarioError> {
    let center = || {
        let c = keys::need(ctx, path, kind, "center", g.center)?;
        ctx.vec3(&path.key("center"), c)
    };
    let length = |key: &str, v: Option<f64>| {
        let x = keys::need(ctx, path, kind, key, v)?;
        ctx.positive(&path.key(key), x)
    };
    match kind {
        ObstacleKind::Cuboid => Ok(Shape::Cuboid {
            center: center()?,
            half_extents: ctx.positive3(
                &path.key("half_extents"),
                keys::need(ctx, path, kind, "half_extents", g.half_extents)?,
            )?,
            rotation_deg: ctx.vec3(&path.key("rotation"), g.rotation.unwrap_or([0.0; 3]))?,
        }),
        ObstacleKind::Ball => Ok(Shape::Ball {
            center: center()?,
            radius: length("radius", g.radius)?,
        }),
        ObstacleKind::Cylinder => Ok(Shape::Cylinder {
            center: center()?,
            radius: length("radius", g.radius)?,
            half_height: length("half_height", g.half_height)?,
        }),
        _ => {
            let pts = keys::need(ctx, path, kind, "points", g.points)?;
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

/// The axis-aligned box holding `shape`
/// lower and upper corners, m.
pub(crate) fn bounds(shape: &Shape) -> (Vector3<f64>, Vector3<f64>) {
    let around = |c: &Vector3<f64>, h: Vector3<f64>| (c - h, c + h);
    let of_points = |points: &[Vector3<f64>]| {
        points.iter().fold(
            (
                Vector3::repeat(f64::INFINITY),
                Vector3::repeat(f64::NEG_INFINITY),
            ),
            |(lo, hi), p| (lo.inf(p), hi.sup(p)),
        )
    };
    match shape {
        Shape::Cuboid {
            center,
            half_extents,
            rotation_deg: r,
        } => {
            // R = Rz(yaw) Ry(pitch) Rx(roll); the box's half extents along the world axes are
            // |R| h.
            let rot = nalgebra::Rotation3::from_euler_angles(
                r.x.to_radians(),
                r.y.to_radians(),
                r.z.to_radians(),
            );
            around(center, rot.matrix().abs() * half_extents)
        }
        Shape::Ball { center, radius } => around(center, Vector3::repeat(*radius)),
        Shape::Cylinder {
            center,
            radius,
            half_height,
        } => around(center, Vector3::new(*radius, *radius, *half_height)),
        Shape::Convex { points } => of_points(points),
        Shape::Mesh { vertices, .. } => of_points(vertices),
        Shape::Compound { parts } => parts.iter().map(bounds).fold(
            (
                Vector3::repeat(f64::INFINITY),
                Vector3::repeat(f64::NEG_INFINITY),
            ),
            |(lo, hi), (a, b)| (lo.inf(&a), hi.sup(&b)),
        ),
    }
}

/// An obstacle must lie within the local frame's bound (`|x|, |y|, |z| <= 1e7` m, sizes
/// included), and reach into the space grown by its safety distance `d0`: one entirely
/// beyond that cannot act on any plan in the space (its repulsion is zero beyond `d0`).
fn check_place(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    name: Option<&str>,
    shape: &Shape,
    repulsion: &Repulsion,
    space: &Space,
) -> Result<(), ScenarioError> {
    let (lo, hi) = bounds(shape);
    let which = name.map_or_else(|| "the obstacle".to_owned(), |n| format!("`{n}`"));
    // Plain metres, or exponent notation for the huge values this check is about.
    let m = |v: f64| {
        if v.abs() < MAX_COORDINATE {
            v.to_string()
        } else {
            format!("{v:e}")
        }
    };
    let extent = format!(
        "x [{}, {}], y [{}, {}], z [{}, {}]",
        m(lo.x),
        m(hi.x),
        m(lo.y),
        m(hi.y),
        m(lo.z),
        m(hi.z)
    );
    let d0 = repulsion.safety_distance;
    let reaches = (0..3).all(|i| hi[i] >= space.min[i] - d0 && lo[i] <= space.max[i] + d0);
    if !reaches {
        return Err(ctx.invalid(
            path,
            format!(
                "{which} (bounding box {extent}) lies outside the space beyond its safety \
                 distance d0 = {d0} m: it cannot act on any plan; remove it or enlarge [space]"
            ),
        ));
    }
    if lo
        .iter()
        .chain(hi.iter())
        .all(|v| v.abs() <= MAX_COORDINATE)
    {
        Ok(())
    } else {
        Err(ctx.invalid(
            path,
            format!(
                "{which} (bounding box {extent}) reaches beyond the local frame's bound of \
                 {MAX_COORDINATE:e} m (coordinates and sizes)"
            ),
        ))
    }
}
