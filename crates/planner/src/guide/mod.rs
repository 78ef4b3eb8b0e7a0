//! The global guide: a path through free space inflated by a clearance margin, for the dead
//! points no plan of the paper's method can leave (docs/method.md section 10.3).
//!
//! # The lattice
//! A regular 3-D lattice of spacing `h` over a box (the scene's bounds, see
//! [`GuideSettings::bounds`]). A lattice point is *free* when its clearance is at least
//! `margin + (sqrt(3)/2) h` and it lies at least `margin` inside the box's faces (the box is
//! the volume the guide may use, a scenario's operating space: a follower that reaches a guide
//! point with its velocity across the way has room to turn before the boundary). The clearance
//! is 1-Lipschitz, so along a lattice edge (at most `sqrt(3) h` long, every point within
//! `(sqrt(3)/2) h` of an end) it stays at least `margin`: every edge between free points is
//! proven clear by `margin` without a segment query. Every lattice point lies in the box.
//! Points are classified lazily, the first time the search reaches them.
//!
//! # The search
//! A* (the `pathfinding` crate) over the 26-neighbourhood, edge cost the Euclidean length, the
//! heuristic the 3-D octile distance (the exact lattice distance in free space, so admissible
//! and consistent). The search runs from the target to the start: when the target is
//! enclosed, it exhausts the target's small free region quickly instead of the start's.
//! The start and the target are joined to the nearest free lattice point whose straight
//! segment to them keeps the clearance `min(margin, clearance of the end)` (a start on the
//! ground has clearance 0 at take-off).
//!
//! # Shortcutting
//! Line-of-sight pruning: from each kept point, the farthest later point of the lattice path
//! whose straight segment keeps the clearance `margin` (checked with
//! [`apf_field::Field::segment_is_clear`]) is kept next; a lattice edge is always acceptable.
//! Every segment of the result is therefore clear by `margin`, but the two joins to the start
//! and the target, which are clear by the smaller margin above.
//!
//! A short leg after a turn (a point within [`GuideSettings::min_leg`] of a neighbour,
//! typically where a join meets the lattice beside the target) makes a follower arrive at the
//! next point with its velocity still across the way (it relaxes over `m/mu` = 5 s, 25 m at
//! the cruise speed, for the paper's constants), and with the constant-magnitude attraction
//! the explicit step may then circle the target for ever instead of reaching it. Such a point
//! is dropped when the segment joining its neighbours keeps half the margin (checked).
//! [`Guide::segment_margins`] records what each segment keeps.
//!
//! # The margin schedule
//! A wide margin keeps the guide where the repulsion cannot hold a follower, but a gap
//! narrower than twice the margin is then closed. The search therefore runs at
//! [`GuideSettings::margin`] (default 15 m) first, then at half of it, halving again while
//! above [`GuideSettings::min_margin`] (default 0.5 m, the vehicle's radius), and last at that
//! floor itself: 15, 7.5, 3.75, 1.875, 0.9375, 0.5 m by default. The first margin that
//! connects gives the guide ([`Guide::margin`], the margins that did not connect in
//! [`Guide::failed_margins`]). With the automatic resolution the spacing follows the margin:
//! at margin `m` the first margin's spacing is halved until it is at most `2 m`, as far as
//! `max_cells` allows; a free lattice point then needs at most `m + 0.87 h <= 2.7 m`, so a gap
//! whose clearance along its middle exceeds about `m + 1.7 h` is found.
//!
//! # No path
//! When no lattice path joins the start to the target at any margin of the schedule, the
//! answer is [`Search::NoPath`] with a sentence naming the margins and lattices tried and the
//! end that is enclosed at the floor (the one whose free region is the smaller), never a
//! loop.

use apf_field::{Bounds, Field};
use nalgebra::Vector3;
use pathfinding::prelude::{astar, bfs_reach};

use crate::PlanError;

mod lattice;

use lattice::{Lattice, points_along};

/// The base lattice spacing of the automatic resolution, m.
pub const BASE_RESOLUTION: f64 = 5.0;

/// Settings of the global guide. Units are SI.
#[derive(Clone, Debug, PartialEq)]
pub struct GuideSettings {
    /// The clearance every guide segment keeps from obstacles and the ground, m. Default
    /// 15.0: for the paper's repulsion (`eps l = 3 N`, `l = 0.1 1/m`) the repulsion at 15 m is
    /// `3 e^-1.5 = 0.67 N`, two thirds of the attraction `k_a = 1 N`, so a particle on the
    /// guide is never held by one obstacle.
    pub margin: f64,
    /// The smallest clearance the guide may keep, m: the floor of the margin schedule (see the
    /// module doc), typically the vehicle's own radius. Default 0.5; at most `margin`.
    pub min_margin: f64,
    /// The lattice spacing `h`, m; `None` (the default) chooses, at the first margin, the
    /// finest of `5 m * 2^j` that keeps the lattice within `max_cells` points, and at each
    /// smaller margin `m` the coarser of that divided by powers of two down to `2 m` and the
    /// finest that still fits `max_cells`. An explicit spacing is used at every margin. The
    /// spacing used is reported in [`Guide::resolution`].
    pub resolution: Option<f64>,
    /// The most lattice points the guide may use. Default 1 000 000 (about 1 MB of state).
    pub max_cells: usize,
    /// The box the lattice covers; `None` (the default) takes the scene's bounds: the box
    /// holding the start, the target and every obstacle, grown by `margin + 3 h` on every side,
    /// over a terrain its grid's extent in x and y (the ground is not defined beyond it) and
    /// from the terrain's lowest point, over a plane ground from its height.
    pub bounds: Option<Bounds>,
    /// Guided planning switches to the next subgoal on the guide when the plan passes within
    /// this distance of the current one, m. Default 5.0 (one step at the cruise speed
    /// `k_a/mu = 5 m/s` and `dt = 1 s`).
    pub switch_radius: f64,
    /// An interior guide point closer than this to a neighbour is dropped when the segment
    /// joining its neighbours keeps half the margin, m (see the module doc). Default 30.0:
    /// a little more than the distance `k_a m / mu^2 = 25 m` over which the velocity of the
    /// paper's particle turns to a new heading.
    pub min_leg: f64,
}

impl Default for GuideSettings {
    fn default() -> Self {
        GuideSettings {
            margin: 15.0,
            min_margin: 0.5,
            resolution: None,
            max_cells: 1_000_000,
            bounds: None,
            switch_radius: 5.0,
            min_leg: 30.0,
        }
    }
}

impl GuideSettings {
    /// Checks every field: `margin`, `min_margin`, `resolution` and `switch_radius` finite
    /// and `> 0`, `min_margin <= margin`, `min_leg` finite and `>= 0`,
    /// `max_cells >= 8`, `bounds` finite with `min < max` on every axis.
    ///
    /// # Errors
    /// [`PlanError::InvalidSetting`] naming the first offending field.
    pub fn validate(&self) -> Result<(), PlanError> {
        let invalid =
            |name: &'static str, reason: String| PlanError::InvalidSetting { name, reason };
        let positive = |name: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(invalid(
                    name,
                    format!("must be finite and > 0, got {value}"),
                ))
            }
        };
        positive("guide.margin", self.margin)?;
        positive("guide.min_margin", self.min_margin)?;
        if self.min_margin > self.margin {
            return Err(invalid(
                "guide.min_margin",
                format!(
                    "must be at most guide.margin = {}, got {}",
                    self.margin, self.min_margin
                ),
            ));
        }
        positive("guide.switch_radius", self.switch_radius)?;
        if !(self.min_leg.is_finite() && self.min_leg >= 0.0) {
            return Err(invalid(
                "guide.min_leg",
                format!("must be finite and >= 0, got {}", self.min_leg),
            ));
        }
        if let Some(h) = self.resolution {
            positive("guide.resolution", h)?;
        }
        if self.max_cells < 8 {
            return Err(invalid(
                "guide.max_cells",
                format!("must be at least 8, got {}", self.max_cells),
            ));
        }
        if let Some(b) = &self.bounds {
            if b.min.iter().chain(b.max.iter()).any(|c| !c.is_finite()) {
                return Err(invalid("guide.bounds", "must be finite".into()));
            }
            if (0..3).any(|i| b.min[i] >= b.max[i]) {
                return Err(invalid(
                    "guide.bounds",
                    format!(
                        "min must be below max on every axis, got {:?} and {:?}",
                        b.min, b.max
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// A guide path from the start to the target.
#[derive(Clone, Debug, PartialEq)]
pub struct Guide {
    /// The shortcut polyline, from the start to the target (at least two points).
    pub points: Vec<Vector3<f64>>,
    /// The clearance each segment `points[i] -> points[i + 1]` is proven to keep, m:
    /// `margin`, but `min(margin, clearance of the end)` for a join to the start or the
    /// target, and half of that where a kink was merged.
    pub segment_margins: Vec<f64>,
    /// The number of points of the lattice path before shortcutting (joins included).
    pub lattice_points: usize,
    /// The lattice spacing used, m.
    pub resolution: f64,
    /// The clearance margin the guide connected at, m (the first of the schedule that did).
    pub margin: f64,
    /// The margins tried before it, m, largest first (empty when the first one connected).
    pub failed_margins: Vec<f64>,
    /// The number of points of the lattice.
    pub cells: usize,
    /// The number of lattice points whose clearance the search evaluated.
    pub evaluated: usize,
    /// The length of `points`, m.
    pub length_m: f64,
}

/// Why no guide was found.
#[derive(Clone, Debug, PartialEq)]
pub struct NoPath {
    /// A sentence for a person: the margins tried and which end is enclosed at the floor.
    pub reason: String,
    /// The lattice spacing used, m.
    pub resolution: f64,
    /// The number of lattice points whose clearance the search evaluated.
    pub evaluated: usize,
}

/// The outcome of a guide search: a value, not an error.
#[derive(Clone, Debug, PartialEq)]
pub enum Search {
    /// A guide joins the start to the target.
    Found(Guide),
    /// No path at any margin down to the floor (the target or the start is enclosed).
    NoPath(NoPath),
}

/// The box the lattice covers when [`GuideSettings::bounds`] is `None` (see there).
fn scene_bounds(field: &Field, start: &Vector3<f64>, pad: f64) -> Bounds {
    let target = field.target();
    let mut b = Bounds {
        min: start.inf(&target),
        max: start.sup(&target),
    };
    for o in field.obstacles() {
        b = b.union(&o.bounds());
    }
    let mut b = b.inflated(pad);
    if let Some(g) = field.ground() {
        match g.bounds() {
            Some(t) => {
                b.min.x = t.min.x;
                b.min.y = t.min.y;
                b.max.x = t.max.x;
                b.max.y = t.max.y;
                b.min.z = t.min.z;
                b.max.z = b.max.z.max(t.max.z + pad);
            }
            None => {
                if let Some(h) = field.ground_height(start.x, start.y) {
                    b.min.z = b.min.z.max(h);
                    b.max.z = b.max.z.max(h + pad);
                }
            }
        }
    }
    b
}

/// The length of a polyline, m.
pub fn polyline_length(points: &[Vector3<f64>]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// Searches the guide from `start` to the field's target (see the module doc): at each margin
/// of the schedule in turn, stopping at the first that connects.
///
/// # Errors
/// [`PlanError`] for invalid settings, a non-finite start, or a lattice that would exceed
/// `max_cells` at an explicit `resolution`.
pub fn build(
    field: &Field,
    start: Vector3<f64>,
    settings: &GuideSettings,
) -> Result<Search, PlanError> {
    settings.validate()?;
    if start.iter().any(|c| !c.is_finite()) {
        return Err(PlanError::InvalidStart("the start is not finite".into()));
    }
    let (bounds, h0) = choose_lattice(field, &start, settings)?;
    let mut tried: Vec<(f64, f64)> = Vec::new();
    let mut evaluated = 0;
    let mut last_reason = String::new();
    for margin in margin_schedule(settings.margin, settings.min_margin) {
        let h = if settings.resolution.is_some() {
            h0
        } else {
            resolution_at(&bounds, h0, margin, settings.max_cells)
        };
        match search_at(field, start, &bounds, h, margin, settings.min_leg) {
            Attempt::Found(mut g) => {
                g.failed_margins = tried.iter().map(|t| t.0).collect();
                g.evaluated += evaluated;
                return Ok(Search::Found(g));
            }
            Attempt::NoPath { what, evaluated: e } => {
                evaluated += e;
                tried.push((margin, h));
                last_reason = what;
            }
        }
    }
    let (m0, h_first) = tried[0];
    let rest = if tried.len() > 1 {
        let list = |f: fn(&(f64, f64)) -> f64| {
            tried[1..]
                .iter()
                .map(|t| format!("{}", f(t)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        format!(" nor at {} m (lattices {} m)", list(|t| t.0), list(|t| t.1))
    } else {
        String::new()
    };
    let h_last = tried[tried.len() - 1].1;
    Ok(Search::NoPath(NoPath {
        reason: format!("no path at margin {m0} m (lattice {h_first} m){rest}: {last_reason}"),
        resolution: h_last,
        evaluated,
    }))
}

/// The margins searched, m: `margin`, halved while above `floor`, then `floor` itself.
pub fn margin_schedule(margin: f64, floor: f64) -> Vec<f64> {
    let mut out = vec![margin];
    let mut m = margin;
    while m > floor && out.len() < 64 {
        m = (0.5 * m).max(floor);
        out.push(m);
    }
    out
}

/// The automatic lattice spacing at `margin`: `h0` halved until it is at most `2 margin`,
/// but no finer than fits `max_cells` over `bounds` (and never coarser than `h0`).
fn resolution_at(bounds: &Bounds, h0: f64, margin: f64, max_cells: usize) -> f64 {
    let mut h = h0;
    while h > 2.0 * margin && lattice_size(bounds, 0.5 * h) <= max_cells {
        h *= 0.5;
    }
    h
}

/// The number of points of a lattice of spacing `h` over `b`.
fn lattice_size(b: &Bounds, h: f64) -> usize {
    let e = b.max - b.min;
    points_along(e.x, h)
        .saturating_mul(points_along(e.y, h))
        .saturating_mul(points_along(e.z, h))
}

/// The outcome of the search at one margin.
enum Attempt {
    Found(Guide),
    /// Which end is enclosed, and the points evaluated.
    NoPath {
        what: String,
        evaluated: usize,
    },
}

/// The search at one margin and lattice spacing (see the module doc).
fn search_at(
    field: &Field,
    start: Vector3<f64>,
    bounds: &Bounds,
    h: f64,
    margin: f64,
    min_leg: f64,
) -> Attempt {
    let target = field.target();
    let mut lattice = Lattice::new(field, bounds, h, margin);
    let no_path = |lattice: &Lattice<'_>, what: String| Attempt::NoPath {
        what,
        evaluated: lattice.evaluated,
    };
    let Some(goal_node) = lattice.join(&target, margin) else {
        return no_path(
            &lattice,
            "the target is enclosed: no free lattice point can be reached from it".into(),
        );
    };
    let Some(start_node) = lattice.join(&start, margin) else {
        return no_path(
            &lattice,
            "the start is enclosed: no free lattice point can be reached from it".into(),
        );
    };
    let mut expanded = 0usize;
    let found = {
        let lat = std::cell::RefCell::new(&mut lattice);
        astar(
            &goal_node,
            |&n| {
                expanded += 1;
                lat.borrow_mut().successors(n)
            },
            |&n| lat.borrow().octile(n, start_node),
            |&n| n == start_node,
        )
    };
    let Some((nodes, _)) = found else {
        // Which end is enclosed: the one with the smaller free region. The target's region
        // has just been exhausted; count the start's, stopping once it is larger.
        let target_region = expanded;
        let start_region = {
            let lat = std::cell::RefCell::new(&mut lattice);
            bfs_reach(start_node, |&n| {
                lat.borrow_mut()
                    .successors(n)
                    .into_iter()
                    .map(|(m, _)| m)
                    .collect::<Vec<_>>()
            })
            .take(target_region + 1)
            .count()
        };
        let what = if start_region > target_region {
            format!(
                "the target is enclosed (its free region holds {target_region} lattice points \
                 and does not reach the start)"
            )
        } else {
            format!(
                "the start is enclosed (its free region holds {start_region} lattice points \
                 and does not reach the target)"
            )
        };
        return no_path(&lattice, what);
    };
    // The search ran from the target: reverse, then add the exact ends.
    let mut raw: Vec<Vector3<f64>> = Vec::with_capacity(nodes.len() + 2);
    raw.push(start);
    raw.extend(nodes.iter().rev().map(|&n| lattice.point(n)));
    raw.push(target);
    raw.dedup_by(|a, b| (*a - *b).norm() < 1e-9);
    let (points, segment_margins) = shortcut(field, &raw, margin, h, min_leg);
    Attempt::Found(Guide {
        length_m: polyline_length(&points),
        lattice_points: raw.len(),
        points,
        segment_margins,
        resolution: h,
        margin,
        failed_margins: Vec::new(),
        cells: lattice.cells(),
        evaluated: lattice.evaluated,
    })
}

/// The lattice box and spacing: explicit, or the finest `5 m * 2^j` within `max_cells`.
fn choose_lattice(
    field: &Field,
    start: &Vector3<f64>,
    settings: &GuideSettings,
) -> Result<(Bounds, f64), PlanError> {
    let cells = lattice_size;
    let bounds_for = |h: f64| {
        settings
            .bounds
            .unwrap_or_else(|| scene_bounds(field, start, settings.margin + 3.0 * h))
    };
    if let Some(h) = settings.resolution {
        let b = bounds_for(h);
        let n = cells(&b, h);
        if n > settings.max_cells {
            return Err(PlanError::InvalidSetting {
                name: "guide.resolution",
                reason: format!(
                    "a {h} m lattice over this scene has {n} points, more than max_cells = {}",
                    settings.max_cells
                ),
            });
        }
        return Ok((b, h));
    }
    let mut h = BASE_RESOLUTION;
    for _ in 0..40 {
        let b = bounds_for(h);
        if cells(&b, h) <= settings.max_cells {
            return Ok((b, h));
        }
        h *= 2.0;
    }
    Err(PlanError::InvalidSetting {
        name: "guide.max_cells",
        reason: "no lattice spacing fits the scene".into(),
    })
}

/// Line-of-sight pruning of a lattice path, then merging of short kinks (see the module
/// doc). Returns the points and, per segment, the clearance it was proven to keep.
fn shortcut(
    field: &Field,
    raw: &[Vector3<f64>],
    margin: f64,
    h: f64,
    kink: f64,
) -> (Vec<Vector3<f64>>, Vec<f64>) {
    let n = raw.len();
    let clearance = |p: &Vector3<f64>| field.clearance(p).map_or(f64::INFINITY, |c| c.distance);
    let start_margin = margin.min(clearance(&raw[0]).max(0.0));
    let end_margin = margin.min(clearance(&raw[n - 1]).max(0.0));
    // The clearance a segment from point i to point j (of n) is checked at, out of `base`.
    let need = |i: usize, j: usize, n: usize, base: f64| {
        let mut m = base;
        if i == 0 {
            m = m.min(start_margin);
        }
        if j == n - 1 {
            m = m.min(end_margin);
        }
        m
    };
    let tolerance = (0.02 * h).max(1e-3);
    let clear = |a: &Vector3<f64>, b: &Vector3<f64>, m: f64| {
        field.segment_is_clear(a, b, m, tolerance).unwrap_or(false)
    };
    let mut out = vec![raw[0]];
    let mut margins = Vec::new();
    let mut i = 0;
    while i + 1 < n {
        // The far end if it is in sight, else the last point of the run of visible points
        // after `i` (the next lattice point is always acceptable: a lattice edge is proven
        // clear by `margin`, a join by its own margin, the same `need`).
        let mut j = i + 1;
        if clear(&raw[i], &raw[n - 1], need(i, n - 1, n, margin)) {
            j = n - 1;
        } else {
            while j + 1 < n && clear(&raw[i], &raw[j + 1], need(i, j + 1, n, margin)) {
                j += 1;
            }
        }
        out.push(raw[j]);
        margins.push(need(i, j, n, margin));
        i = j;
    }
    // Merge kinks: drop an interior point within `kink` of a neighbour when the segment
    // joining its neighbours keeps half the margin.
    let mut k = 1;
    while k + 1 < out.len() {
        let short = (out[k] - out[k - 1])
            .norm()
            .min((out[k + 1] - out[k]).norm())
            < kink;
        let m = need(k - 1, k + 1, out.len(), 0.5 * margin);
        if short && clear(&out[k - 1], &out[k + 1], m) {
            out.remove(k);
            margins.remove(k);
            margins[k - 1] = m;
        } else {
            k += 1;
        }
    }
    (out, margins)
}
