//! The window replanner's way out of a trap the sensor showed too late.
//!
//! A window of the improved method sees a limited time ahead and attracts to the target: a
//! concave obstacle seen only once the vehicle is near it (a U open towards the vehicle, with
//! a sensor range shorter than the U's approach) is a local minimum of the window's cost that
//! no window leaves. Two things get it out, both with what the vehicle knows, never with the
//! true world:
//!
//! * **memory**: an obstacle that does not move, once seen, stays known at its last look (a
//!   sensor that has seen a building knows it is still there when it turns away);
//! * **the escape**: when a static obstacle is seen for the first time, and when the
//!   distance to the target has not fallen by [`PROGRESS_M`] (or 1 % of itself) for
//!   [`ESCAPE_AFTER`] of the scenario's `stuck_window_s`, a guide
//!   ([`planner::guide::build`], the `[guide]` settings) is searched over the known world
//!   frozen at the replan's time, from the vehicle's position; from then on each window
//!   attracts to the guide's next vertex beyond the vehicle's nearest point on it (the one
//!   after, once within [`SWITCH_M`]), the window's own optimisation unchanged, until the
//!   guide's end, the target; a guide that is the straight line is not adopted. (A window
//!   attracts to a point it can reach within the window, so a vertex, not a point a fixed
//!   distance ahead: that one would be reached at the window's end, slowly, or cut a
//!   corner.) A new stall searches a new guide (the known world may have grown). Where no
//!   static obstacle is newly seen (a scenario without `[sensor]`, or with its map) and no
//!   window stalls, nothing changes: the windows attract to the target.

use anyhow::{Context as _, Result};
use nalgebra::Vector3;

use super::world::{Seen, World};
use crate::engine;

/// The least fall of the distance to the target that counts as progress, m (or 1 % of the
/// distance, the larger).
pub const PROGRESS_M: f64 = 1.0;

/// The share of `stuck_window_s` without progress after which a guide is searched (the flight
/// is declared stuck after the whole window).
pub const ESCAPE_AFTER: f64 = 1.0 / 3.0;

/// How near a guide's vertex the vehicle must come for its window to attract to the next
/// one, m.
pub const SWITCH_M: f64 = 15.0;

/// The memory of seen static obstacles, the progress and the escape guide of one flight.
pub struct Escape {
    target: Vector3<f64>,
    after_s: f64,
    best: f64,
    best_t: f64,
    guide: Option<Vec<Vector3<f64>>>,
    /// How many guides were adopted: the measure of progress changes with each.
    generation: usize,
    remembered: Vec<Seen>,
    /// How many static obstacles were remembered at the last guide search.
    searched_with: usize,
}

impl Escape {
    /// The escape of a flight to `target` that is stuck after `stuck_window_s` seconds
    /// without progress.
    pub fn new(target: Vector3<f64>, stuck_window_s: f64) -> Self {
        Escape {
            target,
            after_s: ESCAPE_AFTER * stuck_window_s,
            best: f64::INFINITY,
            best_t: 0.0,
            guide: None,
            generation: 0,
            remembered: Vec::new(),
            searched_with: 0,
        }
    }

    /// What the vehicle knows of the obstacles off the map: `seen` (its latest look) and
    /// every obstacle that does not move seen at an earlier look, at that look; in index
    /// order, as [`World::look`] gives them.
    pub fn known(&mut self, world: &World<'_>, seen: &[Seen]) -> Vec<Seen> {
        for s in seen {
            if world.moving[s.index] {
                continue;
            }
            match self.remembered.binary_search_by_key(&s.index, |r| r.index) {
                Ok(i) => self.remembered[i] = s.clone(),
                Err(i) => self.remembered.insert(i, s.clone()),
            }
        }
        let mut known: Vec<Seen> = seen.to_vec();
        for r in &self.remembered {
            if let Err(i) = known.binary_search_by_key(&r.index, |s| s.index) {
                known.insert(i, r.clone());
            }
        }
        known
    }

    /// The point the window at `t0` from `p` attracts to: the target, or after a stall the
    /// escape guide's subgoal (searching the guide over the world `known` frozen at `t0`).
    /// `Some` with a sentence when a guide was adopted at this replan.
    ///
    /// # Errors
    /// The known world cannot be frozen or the guide's settings are refused.
    pub fn goal(
        &mut self,
        world: &World<'_>,
        t0: f64,
        p: Vector3<f64>,
        known: &[Seen],
    ) -> Result<(Vector3<f64>, Option<String>)> {
        let d = (p - self.target).norm();
        let mut adopted = None;
        let learnt = self.remembered.len() != self.searched_with;
        let stalled = if d < self.best - PROGRESS_M.max(0.01 * d) {
            self.best = d;
            self.best_t = t0;
            false
        } else {
            t0 - self.best_t >= self.after_s
        };
        if learnt || stalled {
            self.searched_with = self.remembered.len();
            if stalled {
                // Restart the clock: the next stall (if any) searches again.
                self.best_t = t0;
            }
            let frozen = world.frozen_field(t0, known)?;
            let search = planner::guide::build(&frozen, p, &engine::guide_settings(world.sc))
                .context("the escape's guide")?;
            // A guide that is the straight line adds nothing: the windows attract to the
            // target (after a stall too, the window is then stuck on something moving).
            if let planner::guide::Search::Found(g) = search
                && g.points.len() > 2
            {
                adopted = Some(format!(
                    "{}: a guide over the known world from ({:.1}, {:.1}, {:.1}), {} points, \
                     {:.0} m, margin {} m",
                    if stalled {
                        format!("no progress for {:.0} s", self.after_s)
                    } else {
                        "a static obstacle seen".to_string()
                    },
                    p.x,
                    p.y,
                    p.z,
                    g.points.len(),
                    planner::guide::polyline_length(&g.points),
                    g.margin,
                ));
                self.guide = Some(g.points);
                self.generation += 1;
            }
        }
        let goal = self
            .guide
            .as_deref()
            .and_then(|points| next_vertex(points, &p))
            .unwrap_or(self.target);
        Ok((goal, adopted))
    }

    /// The flight's progress measure at `p`: `(generation, to go)`, the distance to the
    /// target `dist` before any escape, and during one the length left along its guide from
    /// the guide's point nearest to `p` (plus the distance to it). The generation changes
    /// when a guide is adopted, so that the flight's stall detector starts again with the new
    /// measure: an escape moves away from the target on purpose.
    pub fn progress(&self, p: &Vector3<f64>, dist: f64) -> (usize, f64) {
        match self.guide.as_deref() {
            Some(points) => (self.generation, length_to_go(points, p)),
            None => (0, dist),
        }
    }
}

/// The point of the segment `a`-`b` nearest to `p`.
fn closest_on_segment(a: &Vector3<f64>, b: &Vector3<f64>, p: &Vector3<f64>) -> Vector3<f64> {
    let d = b - a;
    let len2 = d.norm_squared();
    let s = if len2 > 0.0 {
        ((p - a).dot(&d) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    a + d * s
}

/// The vertex of the polyline `points` after its point nearest to `p` (the one after that
/// when `p` is within [`SWITCH_M`] of it and it is not the last).
fn next_vertex(points: &[Vector3<f64>], p: &Vector3<f64>) -> Option<Vector3<f64>> {
    let mut nearest = (0, f64::INFINITY);
    for (i, w) in points.windows(2).enumerate() {
        let dist = (p - closest_on_segment(&w[0], &w[1], p)).norm();
        if dist < nearest.1 {
            nearest = (i, dist);
        }
    }
    let mut next = nearest.0 + 1;
    if (points.get(next)? - p).norm() < SWITCH_M && next + 1 < points.len() {
        next += 1;
    }
    points.get(next).copied()
}

/// The length left along the polyline `points` from `p`: over its segments, the least sum of
/// the distance from `p` to the segment's nearest point and the length from there to the end
/// (past the end, the distance to it: the last segment's nearest point is its end).
fn length_to_go(points: &[Vector3<f64>], p: &Vector3<f64>) -> f64 {
    if points.len() < 2 {
        return points.first().map_or(0.0, |q| (p - q).norm());
    }
    let mut best = f64::INFINITY;
    let mut rest = 0.0;
    for w in points.windows(2).rev() {
        let q = closest_on_segment(&w[0], &w[1], p);
        best = best.min((p - q).norm() + (w[1] - q).norm() + rest);
        rest += (w[1] - w[0]).norm();
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_length_to_go_follows_the_polyline() {
        let pts = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(10.0, 0.0, 0.0),
            Vector3::new(10.0, 10.0, 0.0),
        ];
        // On the first leg at x = 4: 6 m to the corner, 10 m up.
        let at = |x: f64, y: f64| length_to_go(&pts, &Vector3::new(x, y, 0.0));
        assert!((at(4.0, 0.0) - 16.0).abs() < 1e-12);
        // 3 m off the first leg at x = 4: the nearest point (4, 0) is 3 m away, but the
        // second leg's (10, 3)... is 6 m away with 7 m to go: 13 < 3 + 16.
        assert!((at(4.0, 3.0) - 13.0).abs() < 1e-12);
        // Past the end: the distance to it.
        assert!((at(10.0, 14.0) - 4.0).abs() < 1e-12);
        assert!((length_to_go(&pts[..1], &Vector3::new(3.0, 4.0, 0.0)) - 5.0).abs() < 1e-12);
    }

    #[test]
    fn the_next_vertex_switches_near_a_corner() {
        let pts = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(100.0, 0.0, 0.0),
            Vector3::new(100.0, 100.0, 0.0),
        ];
        let at = |x: f64, y: f64| next_vertex(&pts, &Vector3::new(x, y, 0.0)).unwrap();
        assert_eq!(at(10.0, 5.0), pts[1]);
        assert_eq!(at(90.0, 0.0), pts[2]);
        assert_eq!(at(100.0, 95.0), pts[2]);
        assert_eq!(next_vertex(&pts[..1], &Vector3::zeros()), None);
    }
}
