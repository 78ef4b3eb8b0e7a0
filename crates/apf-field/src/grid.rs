//! A uniform grid of buckets over the obstacles' grown boxes: the default broad phase.
//!
//! Each obstacle is listed in every cell its box (grown by its `d0`) overlaps, with a copy of
//! its zone (grown box and grown bounding sphere) so that a query sweeps contiguous memory; a
//! query looks up the one cell holding the point and tests the zones listed there.
//!
//! Bounded for any finite input: the grid has at most `8 M + 64` cells and at most
//! `32 M + 4096` bucket entries for `M` obstacles, whatever their sizes and positions.
//!
//! * The grid spans the *core* of the obstacles: per axis, from the `M/32`-th smallest box
//!   minimum to the `M/32`-th largest box maximum, so that a few far-away obstacles do not
//!   stretch it. Cells are boxes with one size per axis: about the median box extent, coarser
//!   along an axis (by halving that axis' cell count) until the cell count is within budget.
//! * Every coordinate is mapped to a cell by a clamped, monotone map (half-scaled, so no
//!   subtraction overflows; the float is clamped to the cell range before it becomes an
//!   index): points and boxes beyond the core land in the border cells, and a zone holding a
//!   point is always listed in the point's cell.
//! * A box covering more than [`LARGE`] cells, or one that would take the bucket entries past
//!   their budget, is kept in an overflow list that every query scans.
//!
//! A query reports the zones holding the point in increasing obstacle index, the order of a
//! linear scan, so that every broad phase sums the same terms in the same order.

use nalgebra::Vector3;

use crate::bounds::Bounds;

/// Boxes covering more cells than this are tested by every query instead of being bucketed.
const LARGE: usize = 512;

#[derive(Debug, Clone, Default)]
pub(crate) struct Grid {
    /// Half of the core's smallest corner.
    half_origin: Vector3<f64>,
    /// Cells per half-scaled metre, per axis.
    inv_cell: Vector3<f64>,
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

/// The number of cells (at least 1, at most `cap`) of size `cell` along an extent `e`.
#[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
fn cells_along(e: f64, cell: f64, cap: usize) -> usize {
    let n = (e / cell).ceil();
    // NaN fails both comparisons and gives 1.
    if n >= cap as f64 {
        cap
    } else if n >= 1.0 {
        n as usize
    } else {
        1
    }
}

impl Grid {
    pub(crate) fn new(zones: &[Zone]) -> Self {
        let Some(first) = zones.first() else {
            return Self::default();
        };
        let m = zones.len();
        let all = zones.iter().fold(first.bounds, |a, z| a.union(&z.bounds));
        let cell_budget = 8 * m + 64;
        let entry_budget = 32 * m + 4096;
        // Half-scaled coordinates: `x/2 - y/2` never overflows for finite `x`, `y`.
        let mut sizes: Vec<f64> = zones
            .iter()
            .map(|z| (z.bounds.max / 2.0 - z.bounds.min / 2.0).max())
            .collect();
        sizes.sort_by(f64::total_cmp);
        let median = sizes[m / 2].max(1e-9);
        let trim = m / 32;
        let mut lo = Vector3::zeros();
        let mut extent = Vector3::zeros();
        for k in 0..3 {
            let mut mins: Vec<f64> = zones.iter().map(|z| z.bounds.min[k] / 2.0).collect();
            let mut maxs: Vec<f64> = zones.iter().map(|z| z.bounds.max[k] / 2.0).collect();
            mins.sort_by(f64::total_cmp);
            maxs.sort_by(f64::total_cmp);
            lo[k] = mins[trim];
            extent[k] = (maxs[m - 1 - trim] - lo[k]).max(0.0);
        }
        let mut dims = [0, 1, 2].map(|k| cells_along(extent[k], median, cell_budget));
        while dims.iter().map(|&d| d as u128).product::<u128>() > cell_budget as u128 {
            let k = (0..3).max_by_key(|&k| dims[k]).unwrap_or(0);
            dims[k] = dims[k].div_ceil(2);
        }
        let inv_cell = Vector3::from_fn(|k, _| {
            if extent[k] > 0.0 {
                dims[k] as f64 / extent[k]
            } else {
                0.0
            }
        });
        let cell = |x: f64, k: usize| cell_of((x / 2.0 - lo[k]) * inv_cell[k], dims[k]);
        let range = |b: &Bounds, k: usize| (cell(b.min[k], k), cell(b.max[k], k));
        let ncells = dims[0] * dims[1] * dims[2];
        let mut counts = vec![0u32; ncells + 1];
        let mut large = Vec::new();
        let mut bucketed = Vec::with_capacity(m);
        let mut total = 0usize;
        for (i, z) in zones.iter().enumerate() {
            let r = [
                range(&z.bounds, 0),
                range(&z.bounds, 1),
                range(&z.bounds, 2),
            ];
            let covered: usize = r.iter().map(|(lo, hi)| hi - lo + 1).product();
            if covered > LARGE || total + covered > entry_budget {
                large.push(Entry {
                    zone: *z,
                    index: index_u32(i),
                });
                continue;
            }
            total += covered;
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
            half_origin: lo,
            inv_cell,
            dims,
            bounds: Some(all),
            starts,
            entries,
            large,
        }
    }

    /// The number of cells and of bucket entries (the memory the grid holds).
    #[cfg(test)]
    fn size(&self) -> (usize, usize) {
        (self.starts.len() - 1, self.entries.len() + self.large.len())
    }

    /// Calls `f` with the index of every zone that holds `p`, in increasing index order.
    pub(crate) fn for_each_containing(&self, p: &Vector3<f64>, mut f: impl FnMut(usize)) {
        let Some(all) = &self.bounds else {
            return;
        };
        if !all.contains(p) {
            return;
        }
        let cell = |k: usize| {
            cell_of(
                (p[k] / 2.0 - self.half_origin[k]) * self.inv_cell[k],
                self.dims[k],
            )
        };
        let c = (cell(2) * self.dims[1] + cell(1)) * self.dims[0] + cell(0);
        let bucket = &self.entries[self.starts[c] as usize..self.starts[c + 1] as usize];
        // Both lists are in increasing index order: merge them.
        let (mut a, mut b) = (bucket.iter().peekable(), self.large.iter().peekable());
        loop {
            let e = match (a.peek(), b.peek()) {
                (Some(x), Some(y)) if x.index < y.index => a.next(),
                (_, Some(_)) => b.next(),
                (Some(_), None) => a.next(),
                (None, None) => break,
            };
            if let Some(e) = e
                && e.zone.holds(p)
            {
                f(e.index as usize);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn zone(c: Vector3<f64>, h: f64) -> Zone {
        Zone {
            bounds: Bounds {
                min: c - Vector3::repeat(h),
                max: c + Vector3::repeat(h),
            },
            center: c,
            radius: h * 3f64.sqrt(),
        }
    }

    /// Far-away, huge and crowded boxes keep the grid within its cell and entry budgets.
    #[test]
    fn cells_and_entries_stay_within_budget() {
        for far in [1e14, 1e18, 1e30, 1e300] {
            let zones = [
                zone(Vector3::repeat(50.0), 35.0),
                zone(Vector3::new(far, 50.0, 50.0), 35.0),
            ];
            let g = Grid::new(&zones);
            let (cells, entries) = g.size();
            assert!(
                cells <= 8 * 2 + 64 && entries <= 32 * 2 + 4096,
                "{far}: {cells} {entries}"
            );
            let mut seen = Vec::new();
            g.for_each_containing(&Vector3::new(far, 50.0, 50.0), |i| seen.push(i));
            assert_eq!(seen, [1]);
        }
        // 1000 boxes each spanning the whole core: all beyond LARGE or the entry budget.
        let zones: Vec<Zone> = (0..1000)
            .map(|i| zone(Vector3::repeat(f64::from(i)), 1e13))
            .collect();
        let g = Grid::new(&zones);
        let (cells, entries) = g.size();
        assert!(
            cells <= 8 * 1000 + 64 && entries <= 32 * 1000 + 4096,
            "{cells} {entries}"
        );
        let mut seen = Vec::new();
        g.for_each_containing(&Vector3::repeat(3.0), |i| seen.push(i));
        assert_eq!(seen, (0..1000).collect::<Vec<_>>());
    }
}
