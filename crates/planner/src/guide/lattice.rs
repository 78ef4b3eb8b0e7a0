//! The guide's lattice: points of spacing `h` over a box, each classified lazily as free
//! (clearance at least `margin + (sqrt(3)/2) h`, so every edge to a free neighbour keeps
//! `margin`, and at least `margin` from the box's faces, so that a follower reaching a guide
//! point has room to turn before the box's boundary: the operating space, when the box is it)
//! or blocked, and the A* search over its 26-neighbour edges.

use apf_field::{Bounds, Field};
use nalgebra::Vector3;

/// Lattice point states.
const UNKNOWN: u8 = 0;
const FREE: u8 = 1;
const BLOCKED: u8 = 2;
/// Costs are integer micro-lattice units: lengths in units of `h / COST_SCALE`.
const COST_SCALE: f64 = 10_000.0;

/// The lattice over a box with lazily classified points.
pub(super) struct Lattice<'f> {
    pub(super) field: &'f Field,
    pub(super) origin: Vector3<f64>,
    /// The box's far corner.
    pub(super) far: Vector3<f64>,
    /// The distance a free point keeps from the box's faces: the margin. (The box is convex,
    /// so an edge between two such points keeps it too.)
    pub(super) wall_margin: f64,
    pub(super) h: f64,
    pub(super) dims: [usize; 3],
    pub(super) state: Vec<u8>,
    /// The clearance a free point needs, `margin + (sqrt(3)/2) h`.
    pub(super) free_clearance: f64,
    pub(super) evaluated: usize,
    /// Edge costs by the number of non-zero offsets (1, 2, 3).
    pub(super) edge_cost: [u64; 4],
}

/// Number of lattice points along an extent: every point lies in the box (the last within
/// `h` of its far side), so a lattice over the operating space never leaves it.
pub(super) fn points_along(extent: f64, h: f64) -> usize {
    // Finite and positive after validation; the cap keeps the cast exact. The factor keeps an
    // extent that is a whole number of spacings from losing its last point to rounding.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let n = (extent / h * (1.0 + 1e-12)).floor().clamp(0.0, 1e9) as usize;
    n + 1
}

#[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
fn cost_units(x: f64) -> u64 {
    (x * COST_SCALE).round().max(0.0) as u64
}

impl<'f> Lattice<'f> {
    pub(super) fn new(field: &'f Field, bounds: &Bounds, h: f64, margin: f64) -> Self {
        let ext = bounds.max - bounds.min;
        let dims = [
            points_along(ext.x, h),
            points_along(ext.y, h),
            points_along(ext.z, h),
        ];
        let cells = dims[0] * dims[1] * dims[2];
        Lattice {
            field,
            origin: bounds.min,
            far: bounds.max,
            wall_margin: margin,
            h,
            dims,
            state: vec![UNKNOWN; cells],
            free_clearance: margin + 0.5 * 3f64.sqrt() * h,
            evaluated: 0,
            edge_cost: [
                0,
                cost_units(1.0),
                cost_units(2f64.sqrt()),
                cost_units(3f64.sqrt()),
            ],
        }
    }

    pub(super) fn cells(&self) -> usize {
        self.state.len()
    }

    pub(super) fn index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    pub(super) fn coords(&self, i: usize) -> [usize; 3] {
        let x = i % self.dims[0];
        let y = (i / self.dims[0]) % self.dims[1];
        let z = i / (self.dims[0] * self.dims[1]);
        [x, y, z]
    }

    pub(super) fn point(&self, i: usize) -> Vector3<f64> {
        let c = self.coords(i);
        self.origin + Vector3::new(c[0] as f64, c[1] as f64, c[2] as f64) * self.h
    }

    pub(super) fn is_free(&mut self, i: usize) -> bool {
        if self.state[i] == UNKNOWN {
            let p = self.point(i);
            let inside = (p - self.origin).min().min((self.far - p).min());
            let free = inside >= self.wall_margin
                && self
                    .field
                    .clearance(&p)
                    .is_none_or(|c| c.distance >= self.free_clearance);
            self.evaluated += 1;
            self.state[i] = if free { FREE } else { BLOCKED };
        }
        self.state[i] == FREE
    }

    /// The free neighbours of `i` with their edge costs.
    pub(super) fn successors(&mut self, i: usize) -> Vec<(usize, u64)> {
        let c = self.coords(i);
        let mut out = Vec::with_capacity(26);
        for dz in -1i64..=1 {
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    let nonzero =
                        usize::from(dx != 0) + usize::from(dy != 0) + usize::from(dz != 0);
                    if nonzero == 0 {
                        continue;
                    }
                    let Some(n) = self.offset(c, [dx, dy, dz]) else {
                        continue;
                    };
                    if self.is_free(n) {
                        out.push((n, self.edge_cost[nonzero]));
                    }
                }
            }
        }
        out
    }

    pub(super) fn offset(&self, c: [usize; 3], d: [i64; 3]) -> Option<usize> {
        let mut out = [0usize; 3];
        for k in 0..3 {
            let v = c[k].checked_add_signed(isize::try_from(d[k]).ok()?)?;
            if v >= self.dims[k] {
                return None;
            }
            out[k] = v;
        }
        Some(self.index(out))
    }

    /// The 3-D octile distance between two lattice points, in cost units.
    pub(super) fn octile(&self, a: usize, b: usize) -> u64 {
        let (ca, cb) = (self.coords(a), self.coords(b));
        let mut d = [
            ca[0].abs_diff(cb[0]) as f64,
            ca[1].abs_diff(cb[1]) as f64,
            ca[2].abs_diff(cb[2]) as f64,
        ];
        d.sort_by(f64::total_cmp);
        let [lo, mid, hi] = d;
        // Floor keeps the heuristic below the sum of the rounded edge costs.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let h = ((3f64.sqrt() * lo + 2f64.sqrt() * (mid - lo) + (hi - mid)) * COST_SCALE).floor()
            as u64;
        h.saturating_sub(3)
    }

    /// The nearest free lattice point whose segment to `p` keeps the clearance
    /// `min(margin, clearance(p))`, searching a cube of cells around `p`.
    pub(super) fn join(&mut self, p: &Vector3<f64>, margin: f64) -> Option<usize> {
        let own = self
            .field
            .clearance(p)
            .map_or(f64::INFINITY, |c| c.distance);
        let join_margin = margin.min(own.max(0.0));
        #[allow(clippy::cast_possible_truncation)]
        let reach = ((self.free_clearance / self.h).ceil() as i64 + 2).clamp(2, 64);
        let rel = (p - self.origin) / self.h;
        #[allow(clippy::cast_possible_truncation)]
        let centre = [
            rel.x.round() as i64,
            rel.y.round() as i64,
            rel.z.round() as i64,
        ];
        let mut candidates: Vec<(f64, usize)> = Vec::new();
        for dz in -reach..=reach {
            for dy in -reach..=reach {
                for dx in -reach..=reach {
                    let c = [centre[0] + dx, centre[1] + dy, centre[2] + dz];
                    let inside = (0..3).all(|k| {
                        c[k] >= 0 && usize::try_from(c[k]).is_ok_and(|v| v < self.dims[k])
                    });
                    if !inside {
                        continue;
                    }
                    let cu = c.map(|v| usize::try_from(v).unwrap_or(0));
                    let i = self.index(cu);
                    candidates.push(((self.point(i) - p).norm(), i));
                }
            }
        }
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let tolerance = (0.02 * self.h).max(1e-3);
        for (_, i) in candidates {
            if !self.is_free(i) {
                continue;
            }
            let q = self.point(i);
            if self
                .field
                .segment_is_clear(p, &q, join_margin, tolerance)
                .unwrap_or(false)
            {
                return Some(i);
            }
        }
        None
    }
}
