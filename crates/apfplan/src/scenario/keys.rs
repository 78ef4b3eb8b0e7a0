//! Which keys each `kind` of obstacle, compound part and ground takes: the one table the
//! loader checks flat tables against, so that a key of another kind (a `radius` on a cuboid)
//! or a missing one is named precisely.

use super::ErrorKind;
use super::ScenarioError;
use super::context::Ctx;
use super::raw::{GroundKind, ObstacleKind};
use super::spans::{self, KeyPath, Segment};

impl ObstacleKind {
    /// Every kind.
    const ALL: [ObstacleKind; 6] = [
        ObstacleKind::Cuboid,
        ObstacleKind::Ball,
        ObstacleKind::Cylinder,
        ObstacleKind::Convex,
        ObstacleKind::Compound,
        ObstacleKind::Mesh,
    ];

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
    /// Every kind.
    const ALL: [GroundKind; 4] = [
        GroundKind::Plane,
        GroundKind::Peaks,
        GroundKind::Grid,
        GroundKind::Srtm,
    ];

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

/// Every key a flat table at `key`'s parent may hold, given the `kind` it names: for
/// `obstacle[i].x`, `obstacle[i].parts[j].x` and `ground.x` (the keys every table of its
/// class takes, then the kind's shape keys). `None` elsewhere, or when the kind is missing or
/// unknown.
pub(crate) fn of_kind_at(
    doc: &toml::Spanned<toml::de::DeTable<'_>>,
    key: &KeyPath,
) -> Option<Vec<&'static str>> {
    let parent = KeyPath(key.0.split_last()?.1.to_vec());
    let kind = spans::str_at(doc, &parent.key("kind"))?;
    let is = |s: &Segment, k: &str| matches!(s, Segment::Key(x) if x == k);
    let (common, shape): (&[&str], &[&str]) = match parent.0.as_slice() {
        [o, Segment::Index(_)] if is(o, "obstacle") => (
            &["kind", "name", "epsilon", "decay", "safety_distance"],
            ObstacleKind::ALL
                .into_iter()
                .find(|k| k.name() == kind)?
                .shape_keys(),
        ),
        [o, Segment::Index(_), p, Segment::Index(_)] if is(o, "obstacle") && is(p, "parts") => (
            &["kind"],
            ObstacleKind::ALL
                .into_iter()
                .filter(|k| !matches!(k, ObstacleKind::Compound | ObstacleKind::Mesh))
                .find(|k| k.name() == kind)?
                .shape_keys(),
        ),
        [g] if is(g, "ground") => (
            &["kind"],
            GroundKind::ALL
                .into_iter()
                .find(|k| k.name() == kind)?
                .shape_keys(),
        ),
        _ => return None,
    };
    let tail: &[&str] = if matches!(parent.0.as_slice(), [_]) {
        &["epsilon", "decay", "safety_distance"]
    } else {
        &[]
    };
    Some(common.iter().chain(shape).chain(tail).copied().collect())
}
