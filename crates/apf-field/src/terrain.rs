//! Terrain: a regular grid of heights as parry's `HeightField`, placed in the z-up world, with
//! a min/max pyramid over its cells for a best-first nearest-point search.
//!
//! parry's height field is Y-up and centred on its local origin: local `x` spans
//! `[-W/2, W/2]`, local `z` spans `[-D/2, D/2]`, heights along local `y`. It is placed by the
//! proper rotation local `(x, y, z)` to world `(x, -z, y)` plus a translation to the grid's
//! centre: world `X = cx + x`, `Y = cy - z`, `Z = y`. parry's row `i` (along local `z`) is
//! therefore the grid's row `rows - 1 - i` (rows run along world +y).

use nalgebra::{Matrix3, Vector2, Vector3};
use parry3d_f64::query::PointQueryWithLocation;
use parry3d_f64::shape::{HeightField, TrianglePointLocation};
use parry3d_f64::utils::Array2;

use crate::bounds::Bounds;
use crate::convert::{to_na, to_parry};
use crate::error::{FieldError, finite, positive};
use crate::params::{Proximity, triangle_normal_jacobian};

/// A regular grid of terrain heights.
///
/// Sample `(row, col)` is the height (m) at `x = origin.x + col * cell_size`,
/// `y = origin.y + row * cell_size`: `origin` is the south-west corner (smallest `x` and `y`),
/// rows run northwards (along +y), columns eastwards (along +x), and `heights` is row-major:
/// `heights[row * cols + col]`. An ESRI ASCII grid lists its rows from north to south, so a
/// loader reverses them. Between samples the surface is two triangles per cell (parry's
/// triangulation: the diagonal joins `(row + 1, col)` and `(row, col + 1)`).
#[derive(Debug, Clone, PartialEq)]
pub struct HeightGrid {
    /// Number of sample rows (along y), at least 2.
    pub rows: usize,
    /// Number of sample columns (along x), at least 2.
    pub cols: usize,
    /// World `(x, y)` of sample `(0, 0)`, the south-west corner (m). The whole grid
    /// (origin, far edges and heights) must lie within `1e7` m of the world origin.
    pub origin: Vector2<f64>,
    /// Spacing of the samples in x and in y (m), `> 0`.
    pub cell_size: f64,
    /// `rows * cols` finite heights (m), row-major from the south row, each within `+-1e7` m.
    pub heights: Vec<f64>,
}

/// The height field with its placement and search pyramid.
#[derive(Debug, Clone)]
pub(crate) struct Terrain {
    field: HeightField,
    /// Number of cells along local z (parry rows) and local x (parry columns).
    nz: usize,
    nx: usize,
    cell: f64,
    /// World (x, y) of the local origin (the grid's centre).
    center: Vector2<f64>,
    half_w: f64,
    half_d: f64,
    /// `levels[k - 1]`: (min, max) height over blocks of `2^k x 2^k` cells, `dims[k - 1]`
    /// blocks stored in quad order (see [`quad_index`]) so that the four children of a block
    /// share one cache line.
    levels: Vec<Vec<(f64, f64)>>,
    dims: Vec<(usize, usize)>,
    bounds: Bounds,
}

/// The local (parry) rotation as a matrix: local to world.
fn local_to_world_rot() -> Matrix3<f64> {
    Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0)
}

/// The cell holding the fractional cell coordinate `f`, clamped to `0..n` (NaN gives 0).
#[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
fn cell_index(f: f64, n: usize) -> usize {
    // `f.floor()` is clamped to [0, n - 1] first, so the cast is exact.
    f.floor().clamp(0.0, (n - 1) as f64) as usize
}

/// Where block `(i, j)` of a level `cols` blocks wide is stored: blocks are grouped by 2 x 2
/// quads (the children of one parent block), quads row-major.
fn quad_index(i: usize, j: usize, cols: usize) -> usize {
    ((i >> 1) * cols.div_ceil(2) + (j >> 1)) * 4 + ((i & 1) << 1) + (j & 1)
}

/// The largest magnitude of a terrain coordinate (m): `1e7` m, beyond the Earth's radius, so
/// every real terrain fits while every derived coordinate (edges, centre, distances, squared
/// distances of the pyramid search) stays far from overflow and keeps sub-millimetre
/// resolution.
pub(crate) const TERRAIN_LIMIT: f64 = 1e7;

/// `Ok(())` when `|value| <= TERRAIN_LIMIT` (`value` finite).
fn within(what: &'static str, value: f64) -> Result<(), FieldError> {
    if value.abs() <= TERRAIN_LIMIT {
        Ok(())
    } else {
        Err(FieldError::OutOfRange {
            what,
            value,
            limit: TERRAIN_LIMIT,
        })
    }
}

/// A nearest surface point: distance, local point, triangle vertices, location on it.
type Nearest = (f64, Vector3<f64>, [Vector3<f64>; 3], TrianglePointLocation);

/// A stack entry of the best-first search: level, block row, block column, lower bound.
type Entry = (usize, usize, usize, f64);

impl Terrain {
    pub(crate) fn new(grid: &HeightGrid) -> Result<Self, FieldError> {
        let bad = |reason: String| FieldError::InvalidGrid { reason };
        if grid.rows < 2 || grid.cols < 2 {
            return Err(bad(format!(
                "{} x {} samples; a surface needs at least 2 x 2",
                grid.rows, grid.cols
            )));
        }
        let n = grid
            .rows
            .checked_mul(grid.cols)
            .ok_or_else(|| bad("grid too large".to_owned()))?;
        if grid.heights.len() != n {
            return Err(bad(format!(
                "{} heights given for {} x {} = {n} samples",
                grid.heights.len(),
                grid.rows,
                grid.cols
            )));
        }
        finite("grid origin x", grid.origin.x)?;
        finite("grid origin y", grid.origin.y)?;
        positive("grid cell_size", grid.cell_size)?;
        for &h in &grid.heights {
            finite("grid height", h)?;
        }
        let (rows, cols, cell) = (grid.rows, grid.cols, grid.cell_size);
        let width = (cols - 1) as f64 * cell;
        let depth = (rows - 1) as f64 * cell;
        within("grid origin x", grid.origin.x)?;
        within("grid origin y", grid.origin.y)?;
        within(
            "grid east edge x (origin + cell_size (cols - 1))",
            grid.origin.x + width,
        )?;
        within(
            "grid north edge y (origin + cell_size (rows - 1))",
            grid.origin.y + depth,
        )?;
        for &h in &grid.heights {
            within("grid height", h)?;
        }
        let heights = Array2::from_fn(rows, cols, |i, j| grid.heights[(rows - 1 - i) * cols + j]);
        let field = HeightField::new(heights, to_parry(&Vector3::new(width, 1.0, depth)));
        let (nz, nx) = (rows - 1, cols - 1);
        let mut t = Self {
            field,
            nz,
            nx,
            cell,
            center: grid.origin + Vector2::new(width / 2.0, depth / 2.0),
            half_w: width / 2.0,
            half_d: depth / 2.0,
            levels: Vec::new(),
            dims: Vec::new(),
            bounds: Bounds {
                min: Vector3::zeros(),
                max: Vector3::zeros(),
            },
        };
        t.build_pyramid();
        let (lo, hi) = grid
            .heights
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &h| {
                (a.min(h), b.max(h))
            });
        t.bounds = Bounds {
            min: Vector3::new(grid.origin.x, grid.origin.y, lo),
            max: Vector3::new(grid.origin.x + width, grid.origin.y + depth, hi),
        };
        Ok(t)
    }

    fn h(&self, i: usize, j: usize) -> f64 {
        self.field.heights()[(i, j)]
    }

    fn cell_minmax(&self, i: usize, j: usize) -> (f64, f64) {
        let a = [
            self.h(i, j),
            self.h(i + 1, j),
            self.h(i, j + 1),
            self.h(i + 1, j + 1),
        ];
        (
            a.iter().copied().fold(f64::INFINITY, f64::min),
            a.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    }

    fn build_pyramid(&mut self) {
        let (mut pz, mut px) = (self.nz, self.nx);
        let mut prev: Option<Vec<(f64, f64)>> = None;
        while pz > 1 || px > 1 {
            let (cz, cx) = (pz.div_ceil(2), px.div_ceil(2));
            let mut level =
                vec![(f64::INFINITY, f64::NEG_INFINITY); 4 * cz.div_ceil(2) * cx.div_ceil(2)];
            for bi in 0..pz {
                for bj in 0..px {
                    let mm = match &prev {
                        None => self.cell_minmax(bi, bj),
                        Some(p) => p[quad_index(bi, bj, px)],
                    };
                    let e = &mut level[quad_index(bi / 2, bj / 2, cx)];
                    e.0 = e.0.min(mm.0);
                    e.1 = e.1.max(mm.1);
                }
            }
            self.dims.push((cz, cx));
            self.levels.push(level.clone());
            prev = Some(level);
            pz = cz;
            px = cx;
        }
    }

    pub(crate) fn bounds(&self) -> Bounds {
        self.bounds
    }

    fn to_local(&self, p: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(p.x - self.center.x, p.z, self.center.y - p.y)
    }

    fn to_world(&self, l: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(l.x + self.center.x, self.center.y - l.z, l.y)
    }

    /// The surface height at world `(x, y)`, `None` beyond the grid's extent.
    pub(crate) fn height_at(&self, x: f64, y: f64) -> Option<f64> {
        let lx = x - self.center.x;
        let lz = self.center.y - y;
        if !(lx.abs() <= self.half_w && lz.abs() <= self.half_d) {
            return None;
        }
        let fx = (lx + self.half_w) / self.cell;
        let fz = (lz + self.half_d) / self.cell;
        let j = cell_index(fx, self.nx);
        let i = cell_index(fz, self.nz);
        let u = fx - j as f64;
        let v = fz - i as f64;
        let (y00, y10, y01, y11) = (
            self.h(i, j),
            self.h(i + 1, j),
            self.h(i, j + 1),
            self.h(i + 1, j + 1),
        );
        Some(if u + v <= 1.0 {
            y00 + u * (y01 - y00) + v * (y10 - y00)
        } else {
            y11 + (1.0 - u) * (y10 - y11) + (1.0 - v) * (y01 - y11)
        })
    }

    /// Lower bound of the distance from local `q` to the cells of block `(level, bi, bj)`.
    fn block_bound(&self, q: &Vector3<f64>, level: usize, bi: usize, bj: usize) -> f64 {
        let (lo, hi) = if level == 0 {
            self.cell_minmax(bi, bj)
        } else {
            self.levels[level - 1][quad_index(bi, bj, self.dims[level - 1].1)]
        };
        let span = self.cell * (1usize << level) as f64;
        let x0 = -self.half_w + bj as f64 * span;
        let z0 = -self.half_d + bi as f64 * span;
        let dx = (x0 - q.x).max(q.x - (x0 + span)).max(0.0);
        let dz = (z0 - q.z).max(q.z - (z0 + span)).max(0.0);
        let dy = (lo - q.y).max(q.y - hi).max(0.0);
        (dx * dx + dy * dy + dz * dz).sqrt()
    }

    /// Best-first search of the nearest surface point within `max_dist` of local `q`:
    /// returns (distance, local point, triangle vertices, location).
    fn nearest_local(&self, q: &Vector3<f64>, max_dist: f64) -> Option<Nearest> {
        let mut best = max_dist;
        let mut found = None;
        let qp = to_parry(q);
        let mut test_cell = |i: usize, j: usize, best: &mut f64| {
            let (t1, t2) = self.field.triangles_at(i, j);
            for tri in [t1, t2].into_iter().flatten() {
                let (proj, loc) = tri.project_local_point_and_get_location(qp, false);
                let pt = to_na(proj.point);
                let d = (pt - q).norm();
                if d <= *best {
                    *best = d;
                    found = Some((d, pt, [to_na(tri.a), to_na(tri.b), to_na(tri.c)], loc));
                }
            }
        };
        // Seed with the cell under (or nearest to) the point.
        let fx = (q.x + self.half_w) / self.cell;
        let fz = (q.z + self.half_d) / self.cell;
        let j = cell_index(fx, self.nx);
        let i = cell_index(fz, self.nz);
        test_cell(i, j, &mut best);

        let top = self.levels.len();
        let mut stack: Vec<Entry> = Vec::with_capacity(4 * (top + 2));
        let lb = self.block_bound(q, top, 0, 0);
        if lb <= best {
            stack.push((top, 0, 0, lb));
        }
        while let Some((level, bi, bj, lb)) = stack.pop() {
            if lb > best {
                continue;
            }
            if level == 0 {
                if (bi, bj) != (i, j) {
                    test_cell(bi, bj, &mut best);
                }
                continue;
            }
            let (cz, cx) = if level == 1 {
                (self.nz, self.nx)
            } else {
                self.dims[level - 2]
            };
            let mut kids: [Entry; 4] = [(0, 0, 0, f64::INFINITY); 4];
            let mut n = 0;
            for ci in (2 * bi)..(2 * bi + 2).min(cz) {
                for cj in (2 * bj)..(2 * bj + 2).min(cx) {
                    let b = self.block_bound(q, level - 1, ci, cj);
                    if b <= best {
                        kids[n] = (level - 1, ci, cj, b);
                        n += 1;
                    }
                }
            }
            let kids = &mut kids[..n];
            // Farthest first onto the stack, so the nearest is explored next.
            kids.sort_by(|a, b| b.3.total_cmp(&a.3));
            stack.extend_from_slice(kids);
        }
        found
    }

    /// The nearest surface point of world `p` if it lies within `max_dist`, or if `p` is
    /// below the surface (then it is always found).
    pub(crate) fn proximity_within(&self, p: &Vector3<f64>, max_dist: f64) -> Option<Proximity> {
        let q = self.to_local(p);
        let surface = self.height_at(p.x, p.y);
        let inside = surface.is_some_and(|h| p.z < h);
        // The vertical foot is on the surface: an upper bound of the distance.
        // A little slack so that rounding never loses the foot itself.
        let slack = 1e-9 * self.cell;
        let bound = match surface {
            Some(h) if inside => (h - p.z) * (1.0 + 1e-12) + slack,
            Some(h) => ((p.z - h) * (1.0 + 1e-12) + slack).min(max_dist),
            None => max_dist,
        };
        let (d, pt, tri, loc) = self.nearest_local(&q, bound)?;
        let rot = local_to_world_rot();
        let [a, b, c] = tri;
        let point = self.to_world(&pt);
        if d <= 1e-12 * self.cell {
            let mut n = (b - a).cross(&(c - a)).normalize();
            if n.y < 0.0 {
                n = -n;
            }
            return Some(Proximity {
                point,
                signed_distance: 0.0,
                inside: false,
                normal: rot * n,
                normal_jacobian: Matrix3::zeros(),
            });
        }
        let m = (q - pt) / d;
        let jm = triangle_normal_jacobian(&loc, [a, b, c], &m, d);
        let s = if inside { -1.0 } else { 1.0 };
        Some(Proximity {
            point,
            signed_distance: s * d,
            inside,
            normal: rot * (m * s),
            normal_jacobian: rot * (jm * s) * rot.transpose(),
        })
    }

    /// The nearest surface point, at any distance.
    pub(crate) fn proximity(&self, p: &Vector3<f64>) -> Proximity {
        self.proximity_within(p, f64::INFINITY)
            .unwrap_or(Proximity {
                point: *p,
                signed_distance: f64::INFINITY,
                inside: false,
                normal: Vector3::z(),
                normal_jacobian: Matrix3::zeros(),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::query::PointQuery;

    fn bumpy(rows: usize, cols: usize) -> HeightGrid {
        let mut heights = Vec::new();
        for r in 0..rows {
            for c in 0..cols {
                let (x, y) = (c as f64, r as f64);
                heights.push(10.0 * (0.3 * x).sin() * (0.2 * y).cos() + 0.5 * x - 0.25 * y);
            }
        }
        HeightGrid {
            rows,
            cols,
            origin: Vector2::new(-30.0, 12.0),
            cell_size: 4.0,
            heights,
        }
    }

    /// The pyramid search equals parry's own exhaustive height-field projection.
    #[test]
    fn pyramid_search_equals_parry_projection() {
        let grid = bumpy(23, 31);
        let t = Terrain::new(&grid).unwrap();
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..300 {
            let p = Vector3::new(
                -60.0 + 200.0 * next(),
                -20.0 + 150.0 * next(),
                -30.0 + 80.0 * next(),
            );
            let q = t.to_local(&p);
            let reference = t.field.project_local_point(to_parry(&q), false);
            let d_ref = (to_na(reference.point) - q).norm();
            let prox = t.proximity(&p);
            assert!(
                (prox.signed_distance.abs() - d_ref).abs() <= 1e-9 * (1.0 + d_ref),
                "p = {p:?}: pyramid {} vs parry {d_ref}",
                prox.signed_distance
            );
        }
    }
}
