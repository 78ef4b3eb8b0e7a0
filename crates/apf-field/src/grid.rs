//! A uniform grid of buckets over the obstacles' grown boxes: the default broad phase.
//!
//! Each obstacle is listed in every cell its box (grown by its `d0`) overlaps, with a copy of
//! its zone (grown box and grown bounding sphere) so that a query sweeps contiguous memory; a
//! query looks up the one cell holding the point and tests the zones listed there. The cell size is the
//! median box extent (at least the size that keeps the grid within `8 M + 64` cells), so a
//! typical box overlaps at most 2 x 2 x 2 cells and a query touches a bounded number of
//! candidates whatever `M`. A box that would cover more than [`LARGE`] cells is kept in a
//! separate list tested by every query instead.

use nalgebra::Vector3;

use crate::bounds::Bounds;

/// Boxes covering more cells than this are tested by every query instead of being bucketed.
const LARGE: usize = 512;

#[derive(Debug, Clone, Default)]
pub(crate) struct Grid {
    origin: Vector3<f64>,
    inv_cell: f64,
    dims: [usize; 3],
    bounds: Option<Bounds>,
    /// CSR layout: the boxes of cell `c` are `entries[starts[c]..starts[c + 1]]`, each
    /// stored with its box so that a query sweeps contiguous memory.
    starts: Vec<u32>,
    entries: Vec<Entry>,
    large: Vec<Entry>,
}

/// The zone of one obstacle: its box and its bounding sphere, both grown by its `d0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Zone {
    /// The grown box.
    pub(crate) bounds: Bounds,
    /// The bounding sphere's centre.
    pub(crate) center: Vector3<f64>,
    /// The bounding sphere's radius plus `d0`.
    pub(crate) radius: f64,
}

impl Zone {
    /// Whether `p` may be within `d0` of the obstacle (in its box and in its sphere).
    #[inline]
    pub(crate) fn holds(&self, p: &Vector3<f64>) -> bool {
        self.bounds.contains(p) && (p - self.center).norm_squared() <= self.radius * self.radius
    }
}

/// A zone and the index of its obstacle.
#[derive(Debug, Clone, Copy)]
struct Entry {
    zone: Zone,
    index: u32,
}

/// The cell holding the fractional coordinate `f`, clamped to `0..n` (NaN gives 0).
#[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
fn cell_of(f: f64, n: usize) -> usize {
    // Clamped to [0, n - 1] before the cast, so the cast is exact.
    f.floor().clamp(0.0, (n - 1) as f64) as usize
}

fn index_u32(i: usize) -> u32 {
    u32::try_from(i).unwrap_or(u32::MAX)
}

impl Grid {
    pub(crate) fn new(zones: &[Zone]) -> Self {
        let boxes: Vec<Bounds> = zones.iter().map(|z| z.bounds).collect();
        let Some(first) = boxes.first() else {
            return Self::default();
        };
        let all = boxes.iter().fold(*first, |a, b| a.union(b));
        let extent = all.max - all.min;
        let mut sizes: Vec<f64> = boxes.iter().map(|b| (b.max - b.min).max()).collect();
        sizes.sort_by(f64::total_cmp);
        let median = sizes[sizes.len() / 2];
        let volume = extent.x.max(1e-9) * extent.y.max(1e-9) * extent.z.max(1e-9);
        let budget = (8 * boxes.len() + 64) as f64;
        let cell = median.max((volume / budget).cbrt()).max(1e-9);
        let inv_cell = 1.0 / cell;
        let dims = [0, 1, 2].map(|k| cell_of(extent[k] * inv_cell, usize::MAX / 4) + 1);
        let range = |b: &Bounds, k: usize| {
            (
                cell_of((b.min[k] - all.min[k]) * inv_cell, dims[k]),
                cell_of((b.max[k] - all.min[k]) * inv_cell, dims[k]),
            )
        };
        let ncells = dims[0] * dims[1] * dims[2];
        let mut counts = vec![0u32; ncells + 1];
        let mut large = Vec::new();
        let mut bucketed = Vec::with_capacity(boxes.len());
        for (i, b) in boxes.iter().enumerate() {
            let r = [range(b, 0), range(b, 1), range(b, 2)];
            let covered: usize = r.iter().map(|(lo, hi)| hi - lo + 1).product();
            if covered > LARGE {
                large.push(Entry {
                    zone: zones[i],
                    index: index_u32(i),
                });
                continue;
            }
            bucketed.push((i, r));
            for z in r[2].0..=r[2].1 {
                for y in r[1].0..=r[1].1 {
                    for x in r[0].0..=r[0].1 {
                        counts[(z * dims[1] + y) * dims[0] + x + 1] += 1;
                    }
                }
            }
        }
        for c in 0..ncells {
            counts[c + 1] += counts[c];
        }
        let starts = counts;
        let mut fill: Vec<u32> = starts[..ncells].to_vec();
        let placeholder = Entry {
            zone: zones[0],
            index: 0,
        };
        let mut entries = vec![placeholder; starts[ncells] as usize];
        for (i, r) in bucketed {
            for z in r[2].0..=r[2].1 {
                for y in r[1].0..=r[1].1 {
                    for x in r[0].0..=r[0].1 {
                        let c = (z * dims[1] + y) * dims[0] + x;
                        entries[fill[c] as usize] = Entry {
                            zone: zones[i],
                            index: index_u32(i),
                        };
                        fill[c] += 1;
                    }
                }
            }
        }
        Self {
            origin: all.min,
            inv_cell,
            dims,
            bounds: Some(all),
            starts,
            entries,
            large,
        }
    }

    /// Calls `f` with the index of every zone that holds `p`: bucketed ones in increasing
    /// index order, then the large ones.
    pub(crate) fn for_each_containing(&self, p: &Vector3<f64>, mut f: impl FnMut(usize)) {
        let Some(all) = &self.bounds else {
            return;
        };
        if !all.contains(p) {
            return;
        }
        let x = cell_of((p.x - self.origin.x) * self.inv_cell, self.dims[0]);
        let y = cell_of((p.y - self.origin.y) * self.inv_cell, self.dims[1]);
        let z = cell_of((p.z - self.origin.z) * self.inv_cell, self.dims[2]);
        let c = (z * self.dims[1] + y) * self.dims[0] + x;
        let cell = &self.entries[self.starts[c] as usize..self.starts[c + 1] as usize];
        for e in cell.iter().chain(&self.large) {
            if e.zone.holds(p) {
                f(e.index as usize);
            }
        }
    }
}
