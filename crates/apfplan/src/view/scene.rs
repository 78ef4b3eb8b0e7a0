//! The static scene of `view.html`: each obstacle as a solid, the ground (a plane, or the
//! terrain decimated for display to at most [`TERRAIN_SIDE`] samples a side).

use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

use crate::scenario::{GroundShape, GroundSpec, HeightGrid, ObstacleSpec, Shape, Space};

/// The most terrain samples drawn along each side: a larger grid is decimated for display
/// (the legend says so); the planner always uses the whole grid.
pub const TERRAIN_SIDE: usize = 256;

/// The most triangles a mesh is drawn with; a larger mesh is drawn as its bounding box (the
/// legend says so).
pub const MESH_TRIANGLES: usize = 200_000;

/// One obstacle as drawn.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ObstacleView {
    /// Its name.
    pub name: String,
    /// Its shape.
    pub shape: ShapeView,
}

/// A shape as the page draws it, in the scenario's frame (m). Tagged by `kind`.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum ShapeView {
    /// A rotated box.
    Cuboid {
        /// Centre.
        center: [f64; 3],
        /// Half extents along the box's own axes.
        half_extents: [f64; 3],
        /// The rotation `Rz(yaw) Ry(pitch) Rx(roll)` as a unit quaternion `[x, y, z, w]`.
        quaternion: [f64; 4],
    },
    /// A ball.
    Ball {
        /// Centre.
        center: [f64; 3],
        /// Radius.
        radius: f64,
    },
    /// A cylinder with a vertical axis.
    Cylinder {
        /// Centre.
        center: [f64; 3],
        /// Radius.
        radius: f64,
        /// Half its height.
        half_height: f64,
    },
    /// A closed triangle surface: a convex hull (triangulated here) or a mesh.
    Triangles {
        /// `convex` or `mesh`.
        source: &'static str,
        /// Vertices.
        vertices: Vec<[f64; 3]>,
        /// Triangles, 0-based indices into `vertices`.
        triangles: Vec<[u32; 3]>,
        /// True when a mesh over [`MESH_TRIANGLES`] triangles is drawn as its bounding box.
        simplified: bool,
    },
    /// Parts drawn together as one obstacle.
    Compound {
        /// The parts.
        parts: Vec<ShapeView>,
    },
}

impl ShapeView {
    /// The shape moved by `d`.
    #[must_use]
    pub fn translated(&self, d: [f64; 3]) -> ShapeView {
        let m = |p: &[f64; 3]| [p[0] + d[0], p[1] + d[1], p[2] + d[2]];
        match self {
            ShapeView::Cuboid {
                center,
                half_extents,
                quaternion,
            } => ShapeView::Cuboid {
                center: m(center),
                half_extents: *half_extents,
                quaternion: *quaternion,
            },
            ShapeView::Ball { center, radius } => ShapeView::Ball {
                center: m(center),
                radius: *radius,
            },
            ShapeView::Cylinder {
                center,
                radius,
                half_height,
            } => ShapeView::Cylinder {
                center: m(center),
                radius: *radius,
                half_height: *half_height,
            },
            ShapeView::Triangles {
                source,
                vertices,
                triangles,
                simplified,
            } => ShapeView::Triangles {
                source,
                vertices: vertices.iter().map(m).collect(),
                triangles: triangles.clone(),
                simplified: *simplified,
            },
            ShapeView::Compound { parts } => ShapeView::Compound {
                parts: parts.iter().map(|p| p.translated(d)).collect(),
            },
        }
    }
}

/// The ground as drawn. Tagged by `kind`.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum GroundView {
    /// The plane `z = height`.
    Plane {
        /// m.
        height: f64,
    },
    /// A terrain height grid.
    Terrain(TerrainView),
}

/// A terrain as drawn: the samples inside the planning space, at most [`TERRAIN_SIDE`] a side.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TerrainView {
    /// x of each drawn column, m, increasing.
    pub xs: Vec<f64>,
    /// y of each drawn row, m, increasing (row 0 the south row).
    pub ys: Vec<f64>,
    /// Heights, row-major from the south row (`heights[r * xs.len() + c]`), m, to 1 cm.
    pub heights: Vec<f64>,
    /// The lowest and highest height of the drawn samples, m.
    pub range: [f64; 2],
    /// Rows and columns of the grid inside the space, before decimation.
    pub source_size: [usize; 2],
}

/// The obstacle as drawn.
pub fn obstacle_view(o: &ObstacleSpec) -> ObstacleView {
    ObstacleView {
        name: o.name.clone(),
        shape: shape_view(&o.shape),
    }
}

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// A scenario shape as drawn: a hull is triangulated, a mesh too large is drawn as its box.
pub fn shape_view(shape: &Shape) -> ShapeView {
    match shape {
        Shape::Cuboid {
            center,
            half_extents,
            rotation_deg,
        } => {
            // `R = Rz(yaw) Ry(pitch) Rx(roll)`, the loader's and the field's convention.
            let r = rotation_deg.map(f64::to_radians);
            let q = UnitQuaternion::from_euler_angles(r.x, r.y, r.z);
            ShapeView::Cuboid {
                center: arr(center),
                half_extents: arr(half_extents),
                quaternion: [q.i, q.j, q.k, q.w],
            }
        }
        Shape::Ball { center, radius } => ShapeView::Ball {
            center: arr(center),
            radius: *radius,
        },
        Shape::Cylinder {
            center,
            radius,
            half_height,
        } => ShapeView::Cylinder {
            center: arr(center),
            radius: *radius,
            half_height: *half_height,
        },
        Shape::Convex { points } => hull_view(points),
        Shape::Compound { parts } => ShapeView::Compound {
            parts: parts.iter().map(shape_view).collect(),
        },
        Shape::Mesh {
            vertices,
            triangles,
            ..
        } if triangles.len() <= MESH_TRIANGLES => ShapeView::Triangles {
            source: "mesh",
            vertices: vertices.iter().map(arr).collect(),
            triangles: triangles.clone(),
            simplified: false,
        },
        Shape::Mesh { vertices, .. } => {
            let (lo, hi) = bounds(vertices);
            let corners: Vec<Vector3<f64>> = (0..8)
                .map(|i| {
                    let pick = |bit: usize, k: usize| if i & bit == 0 { lo[k] } else { hi[k] };
                    Vector3::new(pick(1, 0), pick(2, 1), pick(4, 2))
                })
                .collect();
            match hull_view(&corners) {
                ShapeView::Triangles {
                    vertices,
                    triangles,
                    ..
                } => ShapeView::Triangles {
                    source: "mesh",
                    vertices,
                    triangles,
                    simplified: true,
                },
                other => other,
            }
        }
    }
}

/// The corners of the axis-aligned box round `points`.
fn bounds(points: &[Vector3<f64>]) -> (Vector3<f64>, Vector3<f64>) {
    points.iter().fold(
        (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        ),
        |(lo, hi), p| (lo.inf(p), hi.sup(p)),
    )
}

/// The convex hull of `points`, triangulated (the loader has checked that they span a solid;
/// should the triangulation still fail, the points' bounding box is drawn instead).
fn hull_view(points: &[Vector3<f64>]) -> ShapeView {
    use parry3d_f64::math::Vector;
    let pts: Vec<Vector> = points.iter().map(|p| Vector::new(p.x, p.y, p.z)).collect();
    if let Ok((vertices, triangles)) = parry3d_f64::transformation::try_convex_hull(&pts) {
        ShapeView::Triangles {
            source: "convex",
            vertices: vertices.iter().map(|v| [v.x, v.y, v.z]).collect(),
            triangles,
            simplified: false,
        }
    } else {
        let (lo, hi) = bounds(points);
        ShapeView::Cuboid {
            center: arr(&((lo + hi) / 2.0)),
            half_extents: arr(&((hi - lo) / 2.0)),
            quaternion: [0.0, 0.0, 0.0, 1.0],
        }
    }
}

/// The ground as drawn: a terrain cut to the planning space's x-y extent (one sample beyond
/// each side where the grid has it) and decimated to at most [`TERRAIN_SIDE`] a side.
pub fn ground_view(g: &GroundSpec, space: &Space) -> GroundView {
    match &g.shape {
        GroundShape::Plane { height } => GroundView::Plane { height: *height },
        GroundShape::Terrain { grid, .. } => GroundView::Terrain(terrain_view(grid, space)),
    }
}

/// The sample indices `0..n` of a grid axis with origin `o` and spacing `cell` that cover
/// `[lo, hi]`, then at most `side` of them evenly spread, the first and last kept.
fn axis(o: f64, cell: f64, n: usize, lo: f64, hi: f64, side: usize) -> Vec<usize> {
    let last = n.saturating_sub(1);
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "clamped to the grid's indices"
    )]
    let index = |x: f64| (x.clamp(0.0, last as f64)) as usize;
    let a = index(((lo - o) / cell).floor());
    let b = index(((hi - o) / cell).ceil()).max(a);
    let count = b - a + 1;
    if count <= side {
        return (a..=b).collect();
    }
    let mut out: Vec<usize> = (0..side)
        .map(|i| a + (i * (count - 1) + (side - 1) / 2) / (side - 1))
        .collect();
    out.dedup();
    out
}

/// The terrain as drawn (see [`ground_view`]).
pub fn terrain_view(grid: &HeightGrid, space: &Space) -> TerrainView {
    let cols = axis(
        grid.x0,
        grid.cell,
        grid.cols,
        space.min.x,
        space.max.x,
        TERRAIN_SIDE,
    );
    let rows = axis(
        grid.y0,
        grid.cell,
        grid.rows,
        space.min.y,
        space.max.y,
        TERRAIN_SIDE,
    );
    let source_size = [
        axis(
            grid.y0,
            grid.cell,
            grid.rows,
            space.min.y,
            space.max.y,
            usize::MAX,
        )
        .len(),
        axis(
            grid.x0,
            grid.cell,
            grid.cols,
            space.min.x,
            space.max.x,
            usize::MAX,
        )
        .len(),
    ];
    let mut heights = Vec::with_capacity(rows.len() * cols.len());
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &r in &rows {
        for &c in &cols {
            let h = (grid.at(r, c) * 100.0).round() / 100.0;
            lo = lo.min(h);
            hi = hi.max(h);
            heights.push(h);
        }
    }
    TerrainView {
        xs: cols
            .iter()
            .map(|&c| grid.x0 + c as f64 * grid.cell)
            .collect(),
        ys: rows
            .iter()
            .map(|&r| grid.y0 + r as f64 * grid.cell)
            .collect(),
        heights,
        range: [lo, hi],
        source_size,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_both_ends_and_at_most_the_side() {
        let idx = axis(0.0, 1.0, 2000, 0.0, 1999.0, TERRAIN_SIDE);
        assert_eq!(idx.len(), TERRAIN_SIDE);
        assert_eq!((idx[0], idx[idx.len() - 1]), (0, 1999));
        assert!(idx.windows(2).all(|w| w[1] > w[0]));
        // Evenly spread: every gap within one sample of the mean gap.
        let mean = 1999.0 / 255.0;
        assert!(
            idx.windows(2)
                .all(|w| ((w[1] - w[0]) as f64 - mean).abs() <= 1.0)
        );
    }

    #[test]
    fn a_small_grid_is_cut_to_the_space_and_kept_whole() {
        // Samples at x = 0, 10, ..., 100; the space [25, 55] needs x = 20 ..= 60.
        assert_eq!(axis(0.0, 10.0, 11, 25.0, 55.0, 256), vec![2, 3, 4, 5, 6]);
    }

    #[test]
    fn a_cube_hull_is_twelve_triangles_on_its_eight_corners() {
        let pts: Vec<Vector3<f64>> = (0..8)
            .map(|i| {
                let b = |bit: usize| if i & bit == 0 { 0.0 } else { 2.0 };
                Vector3::new(b(1), b(2), b(4))
            })
            .chain([Vector3::new(1.0, 1.0, 1.0)])
            .collect();
        let ShapeView::Triangles {
            vertices,
            triangles,
            ..
        } = hull_view(&pts)
        else {
            panic!("a cube spans a solid");
        };
        assert_eq!((vertices.len(), triangles.len()), (8, 12));
    }

    #[test]
    fn a_yawed_cuboid_gets_the_quaternion_of_its_rotation() {
        let ShapeView::Cuboid { quaternion: q, .. } = shape_view(&Shape::Cuboid {
            center: Vector3::zeros(),
            half_extents: Vector3::new(1.0, 1.0, 1.0),
            rotation_deg: Vector3::new(0.0, 0.0, 90.0),
        }) else {
            panic!("a cuboid stays one");
        };
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let expected = [0.0, 0.0, h, h];
        assert!(
            q.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-12),
            "{q:?}"
        );
    }
}
