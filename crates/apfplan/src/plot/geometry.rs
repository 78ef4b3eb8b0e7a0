//! Shapes for drawing: footprints seen from above (polygons in x-y) and 3-D wireframes.

use nalgebra::{Rotation3, Vector3};

use crate::scenario::{GroundShape, HeightGrid, Shape};

/// A polygon in the x-y plane.
pub type Polygon2 = Vec<(f64, f64)>;

/// A 3-D polyline.
pub type Polyline3 = Vec<Vector3<f64>>;

/// Meshes with more triangles than this are drawn by their outline (2-D hull) or bounding box.
const MESH_DRAW_LIMIT: usize = 20_000;

/// `R = Rz(yaw) Ry(pitch) Rx(roll)` from degrees (the loader's and the field's convention).
pub fn rotation(rpy_deg: &Vector3<f64>) -> Rotation3<f64> {
    Rotation3::from_euler_angles(
        rpy_deg.x.to_radians(),
        rpy_deg.y.to_radians(),
        rpy_deg.z.to_radians(),
    )
}

/// The eight corners of a rotated box.
pub fn cuboid_corners(
    center: &Vector3<f64>,
    half: &Vector3<f64>,
    rpy_deg: &Vector3<f64>,
) -> [Vector3<f64>; 8] {
    let r = rotation(rpy_deg);
    let mut out = [Vector3::zeros(); 8];
    for (i, c) in out.iter_mut().enumerate() {
        let s = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
        *c = center + r * Vector3::new(s(1) * half.x, s(2) * half.y, s(4) * half.z);
    }
    out
}

/// The convex hull of points in the plane (Andrew's monotone chain), counter-clockwise.
pub fn hull2(points: &[(f64, f64)]) -> Polygon2 {
    let mut p: Vec<(f64, f64)> = points.to_vec();
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut lower: Vec<(f64, f64)> = Vec::new();
    for &q in &p {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], q) <= 0.0 {
            lower.pop();
        }
        lower.push(q);
    }
    let mut upper: Vec<(f64, f64)> = Vec::new();
    for &q in p.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], q) <= 0.0 {
            upper.pop();
        }
        upper.push(q);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// A circle in the x-y plane as a polygon of 64 vertices.
pub fn circle2(cx: f64, cy: f64, r: f64) -> Polygon2 {
    (0..64)
        .map(|i| {
            let a = f64::from(i) * std::f64::consts::TAU / 64.0;
            (cx + r * a.cos(), cy + r * a.sin())
        })
        .collect()
}

/// The footprint of a shape seen from above: one or more polygons whose union is the shape's
/// vertical projection (a mesh gives its projected triangles; very large meshes their hull).
pub fn footprint(shape: &Shape) -> Vec<Polygon2> {
    match shape {
        Shape::Cuboid {
            center,
            half_extents,
            rotation_deg,
        } => {
            let c = cuboid_corners(center, half_extents, rotation_deg);
            let pts: Vec<(f64, f64)> = c.iter().map(|p| (p.x, p.y)).collect();
            vec![hull2(&pts)]
        }
        Shape::Ball { center, radius } | Shape::Cylinder { center, radius, .. } => {
            vec![circle2(center.x, center.y, *radius)]
        }
        Shape::Convex { points } => {
            let pts: Vec<(f64, f64)> = points.iter().map(|p| (p.x, p.y)).collect();
            vec![hull2(&pts)]
        }
        Shape::Compound { parts } => parts.iter().flat_map(footprint).collect(),
        Shape::Mesh {
            vertices,
            triangles,
            ..
        } => {
            if triangles.len() <= MESH_DRAW_LIMIT {
                triangles
                    .iter()
                    .map(|t| {
                        t.iter()
                            .map(|&i| {
                                let v = vertices[i as usize];
                                (v.x, v.y)
                            })
                            .collect()
                    })
                    .collect()
            } else {
                let pts: Vec<(f64, f64)> = vertices.iter().map(|p| (p.x, p.y)).collect();
                vec![hull2(&pts)]
            }
        }
    }
}

/// A circle in 3-D around `c` in the plane spanned by unit vectors `a`, `b`.
fn circle3(c: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>, r: f64) -> Polyline3 {
    (0..=48)
        .map(|i| {
            let t = f64::from(i) * std::f64::consts::TAU / 48.0;
            c + a * (r * t.cos()) + b * (r * t.sin())
        })
        .collect()
}

fn box_edges(c: &[Vector3<f64>; 8]) -> Vec<Polyline3> {
    let mut out = Vec::with_capacity(12);
    for i in 0..8usize {
        for bit in [1usize, 2, 4] {
            if i & bit == 0 {
                out.push(vec![c[i], c[i | bit]]);
            }
        }
    }
    out
}

fn bounding_box_edges(points: &[Vector3<f64>]) -> Vec<Polyline3> {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for p in points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let center = (lo + hi) / 2.0;
    let half = (hi - lo) / 2.0;
    box_edges(&cuboid_corners(&center, &half, &Vector3::zeros()))
}

/// The edges of the convex hull of a small point set (brute force over triples; more than
/// 32 points are drawn by their bounding box).
fn hull_edges(points: &[Vector3<f64>]) -> Vec<Polyline3> {
    let n = points.len();
    if n > 32 {
        return bounding_box_edges(points);
    }
    let scale = points
        .iter()
        .map(|p| (p - points[0]).norm())
        .fold(0.0, f64::max)
        .max(1e-12);
    let mut edges: Vec<(usize, usize)> = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                let nrm = (points[j] - points[i]).cross(&(points[k] - points[i]));
                if nrm.norm() < 1e-9 * scale * scale {
                    continue;
                }
                let nrm = nrm.normalize();
                let tol = 1e-9 * scale;
                let (mut pos, mut neg) = (false, false);
                for p in points {
                    let d = nrm.dot(&(p - points[i]));
                    pos |= d > tol;
                    neg |= d < -tol;
                }
                if !(pos && neg) {
                    for e in [(i, j), (j, k), (i, k)] {
                        if !edges.contains(&e) {
                            edges.push(e);
                        }
                    }
                }
            }
        }
    }
    edges
        .into_iter()
        .map(|(a, b)| vec![points[a], points[b]])
        .collect()
}

/// The wireframe of a shape for the 3-D view.
pub fn wireframe(shape: &Shape) -> Vec<Polyline3> {
    let (ex, ey, ez) = (Vector3::x(), Vector3::y(), Vector3::z());
    match shape {
        Shape::Cuboid {
            center,
            half_extents,
            rotation_deg,
        } => box_edges(&cuboid_corners(center, half_extents, rotation_deg)),
        Shape::Ball { center, radius } => {
            let mut v = vec![
                circle3(center, &ex, &ey, *radius),
                circle3(center, &ex, &ez, *radius),
                circle3(center, &ey, &ez, *radius),
            ];
            for f in [-0.6f64, 0.6] {
                let c = center + ez * (f * radius);
                v.push(circle3(&c, &ex, &ey, radius * (1.0 - f * f).sqrt()));
            }
            v
        }
        Shape::Cylinder {
            center,
            radius,
            half_height,
        } => {
            let top = center + ez * *half_height;
            let bottom = center - ez * *half_height;
            let mut v = vec![
                circle3(&top, &ex, &ey, *radius),
                circle3(&bottom, &ex, &ey, *radius),
            ];
            for k in 0..4 {
                let a = f64::from(k) * std::f64::consts::FRAC_PI_2;
                let d = Vector3::new(a.cos(), a.sin(), 0.0) * *radius;
                v.push(vec![bottom + d, top + d]);
            }
            v
        }
        Shape::Convex { points } => hull_edges(points),
        Shape::Compound { parts } => parts.iter().flat_map(wireframe).collect(),
        Shape::Mesh {
            vertices,
            triangles,
            ..
        } => {
            if triangles.len() * 3 > MESH_DRAW_LIMIT / 4 {
                return bounding_box_edges(vertices);
            }
            let mut edges: Vec<(u32, u32)> = Vec::new();
            for t in triangles {
                for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                    let e = (a.min(b), a.max(b));
                    if !edges.contains(&e) {
                        edges.push(e);
                    }
                }
            }
            edges
                .into_iter()
                .map(|(a, b)| vec![vertices[a as usize], vertices[b as usize]])
                .collect()
        }
    }
}

/// Grid lines over a terrain for the 3-D view: about `lines` lines each way.
pub fn terrain_wireframe(grid: &HeightGrid, lines: usize) -> Vec<Polyline3> {
    let step_r = (grid.rows / lines.max(1)).max(1);
    let step_c = (grid.cols / lines.max(1)).max(1);
    let at = |r: usize, c: usize| {
        Vector3::new(
            grid.x0 + c as f64 * grid.cell,
            grid.y0 + r as f64 * grid.cell,
            grid.at(r, c),
        )
    };
    let mut out = Vec::new();
    for r in (0..grid.rows).step_by(step_r) {
        out.push(
            (0..grid.cols)
                .step_by(step_c.max(1) / 2 + 1)
                .map(|c| at(r, c))
                .collect(),
        );
    }
    for c in (0..grid.cols).step_by(step_c) {
        out.push(
            (0..grid.rows)
                .step_by(step_r.max(1) / 2 + 1)
                .map(|r| at(r, c))
                .collect(),
        );
    }
    out
}

/// Contour segments of a terrain at the given heights (marching squares with linear
/// interpolation on the cell edges), on the grid thinned to at most `max_side` samples a side.
pub fn contours(grid: &HeightGrid, levels: &[f64], max_side: usize) -> Vec<[(f64, f64); 2]> {
    let step_r = grid.rows.div_ceil(max_side.max(2)).max(1);
    let step_c = grid.cols.div_ceil(max_side.max(2)).max(1);
    let rows: Vec<usize> = (0..grid.rows).step_by(step_r).collect();
    let cols: Vec<usize> = (0..grid.cols).step_by(step_c).collect();
    let xy = |r: usize, c: usize| {
        (
            grid.x0 + c as f64 * grid.cell,
            grid.y0 + r as f64 * grid.cell,
        )
    };
    let mut out = Vec::new();
    for w_r in rows.windows(2) {
        for w_c in cols.windows(2) {
            // Corners counter-clockwise from the south-west one.
            let corners = [
                (w_r[0], w_c[0]),
                (w_r[0], w_c[1]),
                (w_r[1], w_c[1]),
                (w_r[1], w_c[0]),
            ];
            let h = corners.map(|(r, c)| grid.at(r, c));
            for &level in levels {
                let mut pts: Vec<(f64, f64)> = Vec::with_capacity(4);
                for e in 0..4 {
                    let (a, b) = (e, (e + 1) % 4);
                    if (h[a] < level) != (h[b] < level) {
                        let t = (level - h[a]) / (h[b] - h[a]);
                        let (pa, pb) = (
                            xy(corners[a].0, corners[a].1),
                            xy(corners[b].0, corners[b].1),
                        );
                        pts.push((pa.0 + t * (pb.0 - pa.0), pa.1 + t * (pb.1 - pa.1)));
                    }
                }
                for pair in pts.chunks_exact(2) {
                    out.push([pair[0], pair[1]]);
                }
            }
        }
    }
    out
}

/// The ground's height range, if it is a terrain.
pub fn terrain_range(shape: &GroundShape) -> Option<(f64, f64)> {
    match shape {
        GroundShape::Plane { .. } => None,
        GroundShape::Terrain { grid, .. } => {
            let lo = grid.heights.iter().copied().fold(f64::INFINITY, f64::min);
            Some((lo, grid.max_height()))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_a_square_with_an_inner_point() {
        let h = hull2(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (0.5, 0.5)]);
        assert_eq!(h.len(), 4);
        assert!(!h.contains(&(0.5, 0.5)));
    }

    #[test]
    fn yawed_cuboid_footprint_is_rotated() {
        // A 2 x 1 box yawed by 90 degrees spans 1 in x and 2 in y.
        let f = footprint(&Shape::Cuboid {
            center: Vector3::zeros(),
            half_extents: Vector3::new(1.0, 0.5, 1.0),
            rotation_deg: Vector3::new(0.0, 0.0, 90.0),
        });
        let xs = f[0].iter().map(|p| p.0.abs()).fold(0.0, f64::max);
        let ys = f[0].iter().map(|p| p.1.abs()).fold(0.0, f64::max);
        assert!(
            (xs - 0.5).abs() < 1e-9 && (ys - 1.0).abs() < 1e-9,
            "{xs} {ys}"
        );
    }

    #[test]
    fn contours_of_a_plane_ramp_are_straight_lines() {
        // z = x on a 5 x 5 grid with unit cells: the 1.5 m contour is the line x = 1.5.
        let grid = HeightGrid {
            x0: 0.0,
            y0: 0.0,
            cell: 1.0,
            rows: 5,
            cols: 5,
            heights: (0..25).map(|i| f64::from(i % 5)).collect(),
        };
        let segs = contours(&grid, &[1.5], 100);
        assert_eq!(segs.len(), 4);
        for s in segs {
            assert!((s[0].0 - 1.5).abs() < 1e-12 && (s[1].0 - 1.5).abs() < 1e-12);
        }
    }

    #[test]
    fn tetrahedron_hull_has_six_edges() {
        let pts = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(0.0, 0.0, 1.0),
        ];
        assert_eq!(hull_edges(&pts).len(), 6);
    }
}
