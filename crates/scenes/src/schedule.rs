//! The certificate of a generated swarm: a sequential schedule. The UAVs fly one at a time in
//! a stated order, each along its own path (up from its start to a cruise level above every
//! building, hill, start and target, across, down to its target) while every other UAV waits
//! at its start (those yet to fly) or at its target (those flown). The schedule is
//! collision-free when
//!
//! * every path keeps at least [`STATED_CLEARANCE`] (+ 1 m, so that a proof at the stated
//!   clearance has room) from every building and the ground, by the conservative bounds of
//!   `model` (a building's plan-view footprint, or the height above its top; the ground's
//!   highest sample nearby);
//! * every path keeps at least [`WAIT_CLEARANCE`] from the start of every UAV still waiting
//!   there and from the target of every UAV already there, and every waiting start keeps that
//!   from every occupied target: more than the swarm's separation, so no two UAVs ever come
//!   closer than it.
//!
//! Each conflict (a path too near another UAV's start or target, a start too near another's
//! target) orders the two UAVs; the order is a topological sort of those precedences
//! (smallest index first), and a cycle leaves the draw without a certificate.

use crate::model::{Ground, STATED_CLEARANCE, Shape, ground_bound_within, r3};

/// The least distance from a flying UAV to a waiting one, and between two waiting ones, m.
pub const WAIT_CLEARANCE: f64 = 5.0;

/// The headroom of the static clearance above the stated one, m.
const HEADROOM: f64 = 1.0;

/// A sequential schedule.
#[derive(Clone, Debug, PartialEq)]
pub struct Schedule {
    /// The cruise level, m.
    pub cruise: f64,
    /// The UAVs' indices in the order they fly.
    pub order: Vec<usize>,
    /// Each UAV's path, start first, target last.
    pub paths: Vec<Vec<[f64; 3]>>,
}

/// What a swarm flies among: the buildings and the ground.
pub struct World {
    /// The buildings.
    pub buildings: Vec<Shape>,
    /// The ground.
    pub ground: Ground,
}

impl World {
    /// A lower bound on the clearance of the segment `a -> b` from the buildings and the
    /// ground: per building the larger of its plan-view distance and the height of the
    /// segment's low end above its top.
    ///
    /// The ground: below a vertical segment, `min(r, z_low - H)` with `H` the ground's bound
    /// over the square of half side `r` (the least clearance asked for) about it, a ground
    /// point within `r` horizontally being no higher than `H`; below any other segment,
    /// `z_low` less the ground's bound over everything.
    pub fn bound(&self, a: [f64; 3], b: [f64; 3]) -> f64 {
        let low = a[2].min(b[2]);
        let ground = ground_bound_within(&self.ground, a, b, STATED_CLEARANCE + HEADROOM);
        self.buildings
            .iter()
            .map(|s| {
                s.plan_distance([a[0], a[1]], [b[0], b[1]])
                    .max(low - s.top())
            })
            .fold(ground, f64::min)
    }

    /// The highest point of the buildings and the ground, m.
    fn highest(&self) -> f64 {
        self.buildings
            .iter()
            .map(Shape::top)
            .fold(self.ground.upper(0.0, 0.0, f64::INFINITY), f64::max)
    }
}

/// The distance from `p` to the segment `a -> b`.
pub fn point_segment(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = [0, 1, 2].map(|k| b[k] - a[k]);
    let q = [0, 1, 2].map(|k| p[k] - a[k]);
    let dd: f64 = d.iter().map(|x| x * x).sum();
    let s = if dd > 0.0 {
        ((0..3).map(|k| d[k] * q[k]).sum::<f64>() / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (0..3)
        .map(|k| (q[k] - s * d[k]).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The distance from `p` to a polyline.
pub fn point_path(p: [f64; 3], path: &[[f64; 3]]) -> f64 {
    path.windows(2)
        .map(|w| point_segment(p, w[0], w[1]))
        .fold(f64::INFINITY, f64::min)
}

/// The schedule of the UAVs flying from `starts` to `targets` in `world`, the cruise level
/// at most `ceiling`; `None` when a path does not keep its clearance from the world, the
/// cruise level does not fit or the precedences have a cycle.
pub fn certify(
    starts: &[[f64; 3]],
    targets: &[[f64; 3]],
    world: &World,
    ceiling: f64,
) -> Option<Schedule> {
    let c = crate::model::CONSTRUCTION_CLEARANCE;
    let points = starts.iter().chain(targets).map(|p| p[2]);
    let cruise = r3((points.fold(world.highest(), f64::max) + c).ceil());
    if cruise > ceiling {
        return None;
    }
    let paths: Vec<Vec<[f64; 3]>> = starts
        .iter()
        .zip(targets)
        .map(|(s, t)| {
            let mut p = vec![*s, [s[0], s[1], cruise], [t[0], t[1], cruise], *t];
            p.dedup();
            p
        })
        .collect();
    let least = STATED_CLEARANCE + HEADROOM;
    let clear = |p: &Vec<[f64; 3]>| p.windows(2).all(|w| world.bound(w[0], w[1]) >= least);
    if !paths.iter().all(clear) {
        return None;
    }
    // before[i]: the UAVs that must fly before UAV i.
    let n = starts.len();
    let mut before = vec![Vec::new(); n];
    for i in 0..n {
        for j in (0..n).filter(|&j| j != i) {
            if point_path(starts[j], &paths[i]) < WAIT_CLEARANCE {
                before[i].push(j);
            }
            if point_path(targets[j], &paths[i]) < WAIT_CLEARANCE {
                before[j].push(i);
            }
            if distance(starts[j], targets[i]) < WAIT_CLEARANCE {
                before[i].push(j);
            }
        }
    }
    let order = topological(&before)?;
    Some(Schedule {
        cruise,
        order,
        paths,
    })
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}

/// An order in which every UAV comes after those it must follow, the smallest free index
/// first; `None` for a cycle.
fn topological(before: &[Vec<usize>]) -> Option<Vec<usize>> {
    let n = before.len();
    let mut done = vec![false; n];
    let mut order = Vec::with_capacity(n);
    while order.len() < n {
        let next = (0..n).find(|&i| !done[i] && before[i].iter().all(|&j| done[j]))?;
        done[next] = true;
        order.push(next);
    }
    Some(order)
}

#[cfg(test)]
mod tests {
    use super::{World, certify};
    use crate::model::{Ground, Shape};

    #[test]
    fn a_uav_waiting_above_another_flies_first_and_a_cycle_has_no_schedule() {
        let world = World {
            buildings: vec![Shape::building([50.0, 0.0], [10.0, 10.0], 0.0, 40.0, 0.0)],
            ground: Ground::Plane(0.0),
        };
        // UAV 1 waits 12 m above UAV 0's start: it must leave first.
        let starts = [[0.0, 0.0, 10.0], [0.0, 1.0, 22.0]];
        let targets = [[100.0, 0.0, 10.0], [100.0, 30.0, 10.0]];
        let s = certify(&starts, &targets, &world, 100.0).expect("a schedule");
        assert_eq!(s.order, [1, 0]);
        assert!(s.cruise >= 50.0, "{}", s.cruise);
        // And UAV 1's target 12 m above UAV 0's: 0 must land before 1 arrives, a cycle.
        let targets = [[100.0, 0.0, 10.0], [100.0, 1.0, 22.0]];
        assert!(certify(&starts, &targets, &world, 100.0).is_none());
        // A start inside the building's footprint below its top: no clear path.
        let starts = [[50.0, 0.0, 10.0], [0.0, 1.0, 22.0]];
        assert!(certify(&starts, &targets, &world, 100.0).is_none());
    }
}
