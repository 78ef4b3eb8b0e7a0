//! Which keys each `kind` of obstacle, compound part and ground takes: the one table the
//! loader checks flat tables against, so that a key of another kind (a `radius` on a cuboid)
//! or a missing one is named precisely.

use super::ScenarioError;
use super::context::Ctx;
use super::raw::{GroundKind, ObstacleKind};
use super::{ErrorKind, spans::KeyPath};

impl ObstacleKind {
    /// The kind as written in the file.
    pub fn name(self) -> &'static str {
        match self {
            ObstacleKind::Cuboid => "cuboid",
            ObstacleKind::Ball => "ball",
            ObstacleKind::Cylinder => "cylinder",
            ObstacleKind::Convex => "convex",
            ObstacleKind::Compound => "compound",
            ObstacleKind::Mesh => "mesh",
        }
    }

    /// The shape keys of this kind (the repulsion overrides and `name` apply to every
    /// obstacle).
    pub fn shape_keys(self) -> &'static [&'static str] {
        match self {
            ObstacleKind::Cuboid => &["center", "half_extents", "rotation"],
            ObstacleKind::Ball => &["center", "radius"],
            ObstacleKind::Cylinder => &["center", "radius", "half_height"],
            ObstacleKind::Convex => &["points"],
            ObstacleKind::Compound => &["parts"],
            ObstacleKind::Mesh => &["file"],
        }
    }
}

impl GroundKind {
    /// The kind as written in the file.
    pub fn name(self) -> &'static str {
        match self {
            GroundKind::Plane => "plane",
            GroundKind::Peaks => "peaks",
            GroundKind::Grid => "grid",
            GroundKind::Srtm => "srtm",
        }
    }

    /// The shape keys of this kind (the repulsion overrides apply to every ground).
    pub fn shape_keys(self) -> &'static [&'static str] {
        match self {
            GroundKind::Plane => &["height"],
            GroundKind::Peaks => &["base", "peaks", "resolution"],
            GroundKind::Grid => &["file"],
            GroundKind::Srtm => &["tiles", "resolution", "voids"],
        }
    }
}

/// Rejects the first key of `present` (the shape keys a table gives, in a fixed order) that
/// `allowed` does not hold: `` `radius` is not a key of a cuboid obstacle (its shape keys:
/// ...) ``.
pub(crate) fn reject_foreign(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    what: &str,
    kind: &str,
    allowed: &[&str],
    present: &[&'static str],
) -> Result<(), ScenarioError> {
    match present.iter().find(|k| !allowed.contains(k)) {
        None => Ok(()),
        Some(k) => Err(ctx.error(
            ErrorKind::Schema,
            &path.key(k),
            format!(
                "`{k}` is not a key of a {kind} {what} (its {}keys: {})",
                if what == "ground" { "" } else { "shape " },
                allowed.join(", ")
            ),
        )),
    }
}

/// The value of a required shape key, or an error at the table naming the kind's keys.
pub(crate) fn need<T>(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    kind: ObstacleKind,
    key: &str,
    v: Option<T>,
) -> Result<T, ScenarioError> {
    v.ok_or_else(|| {
        ctx.error(
            ErrorKind::Schema,
            path,
            format!(
                "a {} needs `{key}` (its shape keys: {})",
                kind.name(),
                kind.shape_keys().join(", ")
            ),
        )
    })
}
