//! The certificate of a moving traffic scene: a space-time path from the start to the target
//! that keeps a clearance from every mover at its true pose at each time and from every
//! building, and its exact check.
//!
//! The construction: wait at the start (which every mover's path keeps [`FREE_RADIUS`] m plus
//! its radius from), climb the vertical column above it to a cruise level above every mover,
//! fly at that level through the plan-view waypoints (the streets of a city), wait above the
//! target, descend its column. The cruise level is at least [`CONSTRUCTION_CLEARANCE`] above
//! the highest point any mover reaches, so the cruise keeps that from every mover whatever
//! the time; only the waits are searched, departure and descent being tried at every whole
//! second until their column is clear.
//!
//! The check is exact, not a bound: on each piece of time where a mover moves linearly
//! (between the keyframes of a bounce) the relative motion of the UAV and the mover's centre
//! is linear, so their closest approach is the minimum of a quadratic. Buildings are checked
//! in plan view (their footprint bounds them).
//!
//! [`FREE_RADIUS`]: crate::traffic::FREE_RADIUS

use crate::model::{CONSTRUCTION_CLEARANCE, Shape, r3};

/// The speed the certificate flies at, m/s: below the cruise speed `k_a / mu` (5 m/s) of the
/// default vehicle and far below its `v_max`.
pub const SPEED: f64 = 4.0;

/// The longest wait tried at the start and above the target, s.
const MOST_WAIT: usize = 120;

/// A mover's centre: piecewise linear in time.
#[derive(Clone, Copy, Debug)]
pub enum Path {
    /// `c + w t`.
    Velocity {
        /// The centre at `t = 0`.
        from: [f64; 3],
        /// The velocity, m/s.
        w: [f64; 3],
    },
    /// From `from` at `t = 0` to `to` at `leg`, back at `2 leg`, and so on.
    Bounce {
        /// The centre at `t = 0`.
        from: [f64; 3],
        /// The far end.
        to: [f64; 3],
        /// The time of one way, s.
        leg: f64,
    },
}

/// A ball mover.
#[derive(Clone, Copy, Debug)]
pub struct Ball {
    /// Its centre over time.
    pub path: Path,
    /// Its radius, m.
    pub radius: f64,
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn lerp(a: [f64; 3], b: [f64; 3], s: f64) -> [f64; 3] {
    [0, 1, 2].map(|i| a[i] + (b[i] - a[i]) * s)
}

/// The least distance between two points moving linearly over `[0, span]`: `d + r t`.
fn closest(d: [f64; 3], r: [f64; 3], span: f64) -> f64 {
    let rr = dot(r, r);
    let t = if rr > 0.0 {
        (-dot(d, r) / rr).clamp(0.0, span)
    } else {
        0.0
    };
    dot(
        [0, 1, 2].map(|i| d[i] + r[i] * t),
        [0, 1, 2].map(|i| d[i] + r[i] * t),
    )
    .sqrt()
}

impl Ball {
    /// The pieces of linear motion over `[t0, t1]`: `(ta, tb, centre at ta, velocity)`.
    fn pieces(&self, t0: f64, t1: f64) -> Vec<(f64, f64, [f64; 3], [f64; 3])> {
        match self.path {
            Path::Velocity { from, w } => {
                vec![(t0, t1, [0, 1, 2].map(|i| from[i] + w[i] * t0), w)]
            }
            Path::Bounce { from, to, leg } => {
                let mut out = Vec::new();
                let w = [0, 1, 2].map(|i| (to[i] - from[i]) / leg);
                let first = (t0 / leg).floor();
                let mut k = first;
                while k * leg < t1 {
                    let (ka, kb) = (k * leg, (k + 1.0) * leg);
                    let (ta, tb) = (ka.max(t0), kb.min(t1));
                    if tb > ta {
                        // Even legs run from -> to, odd ones back.
                        let forward = (k.rem_euclid(2.0)) == 0.0;
                        let s = (ta - ka) / leg;
                        let (p, v) = if forward {
                            (lerp(from, to, s), w)
                        } else {
                            (lerp(to, from, s), w.map(|x| -x))
                        };
                        out.push((ta, tb, p, v));
                    }
                    k += 1.0;
                }
                out
            }
        }
    }

    /// The least distance from the surface of the ball to a UAV flying linearly from `a` at
    /// `t0` to `b` at `t1` (`t0 < t1`), exact.
    pub fn clearance(&self, a: [f64; 3], t0: f64, b: [f64; 3], t1: f64) -> f64 {
        let u = [0, 1, 2].map(|i| (b[i] - a[i]) / (t1 - t0));
        self.pieces(t0, t1)
            .into_iter()
            .map(|(ta, tb, c, w)| {
                let p = [0, 1, 2].map(|i| a[i] + u[i] * (ta - t0));
                closest(sub(p, c), sub(u, w), tb - ta)
            })
            .fold(f64::INFINITY, f64::min)
            - self.radius
    }

    /// The highest point the ball reaches over `[0, until]`, m.
    pub fn top(&self, until: f64) -> f64 {
        let z = match self.path {
            Path::Velocity { from, w } => from[2].max(from[2] + w[2] * until),
            Path::Bounce { from, to, .. } => from[2].max(to[2]),
        };
        z + self.radius
    }
}

/// One waypoint of a space-time path: `[t, x, y, z]`, s and m.
pub type Waypoint = [f64; 4];

fn at(w: Waypoint) -> [f64; 3] {
    [w[1], w[2], w[3]]
}

/// The least clearance of the linear flight between two waypoints from the movers and the
/// buildings (their plan-view footprints), m.
pub fn leg_clearance(a: Waypoint, b: Waypoint, movers: &[Ball], buildings: &[Shape]) -> f64 {
    let moving = movers
        .iter()
        .map(|m| m.clearance(at(a), a[0], at(b), b[0]))
        .fold(f64::INFINITY, f64::min);
    buildings
        .iter()
        .map(|s| s.plan_distance([a[1], a[2]], [b[1], b[2]]))
        .fold(moving, f64::min)
}

/// The least clearance of a whole space-time path, m.
#[cfg(test)]
pub fn path_clearance(path: &[Waypoint], movers: &[Ball], buildings: &[Shape]) -> f64 {
    path.windows(2)
        .map(|w| leg_clearance(w[0], w[1], movers, buildings))
        .fold(f64::INFINITY, f64::min)
}

/// The time to fly from `a` to `b` at [`SPEED`], rounded up to the millisecond.
fn flight_time(a: [f64; 3], b: [f64; 3]) -> f64 {
    (dot(sub(b, a), sub(b, a)).sqrt() / SPEED * 1000.0).ceil() / 1000.0
}

/// The waypoint at `p` reached `dt` after `from`.
fn after(from: Waypoint, dt: f64, p: [f64; 3]) -> Waypoint {
    [r3(from[0] + dt), p[0], p[1], p[2]]
}

/// The certificate: from `start` up to `cruise`, through the plan-view `route` (its first
/// point above the start, its last above the target), down to `target`, waiting at the start
/// and above the target as long as a column is not clear by [`CONSTRUCTION_CLEARANCE`]; the
/// path, or `None` when no wait up to [`MOST_WAIT`] s clears a column or the flight would end
/// after `until`.
pub fn construct(
    start: [f64; 3],
    target: [f64; 3],
    route: &[[f64; 2]],
    cruise: f64,
    movers: &[Ball],
    buildings: &[Shape],
    until: f64,
) -> Option<Vec<Waypoint>> {
    let c = CONSTRUCTION_CLEARANCE;
    let clear = |a: Waypoint, b: Waypoint| leg_clearance(a, b, movers, buildings) >= c;
    let origin = [0.0, start[0], start[1], start[2]];
    let top = [route[0][0], route[0][1], cruise];
    // Depart at the first whole second whose climb is clear (and the wait before it).
    let (wait, climbed) = (0..=MOST_WAIT).find_map(|s| {
        let wait = after(origin, s as f64, start);
        let climbed = after(wait, flight_time(start, top), top);
        let waited = s == 0 || clear(origin, wait);
        (waited && clear(wait, climbed)).then_some((wait, climbed))
    })?;
    let mut path = vec![origin];
    if wait[0] > 0.0 {
        path.push(wait);
    }
    path.push(climbed);
    for p in &route[1..] {
        let last = path[path.len() - 1];
        let q = [p[0], p[1], cruise];
        let next = after(last, flight_time(at(last), q), q);
        if !clear(last, next) {
            return None;
        }
        path.push(next);
    }
    let above = path[path.len() - 1];
    let (hover, landed) = (0..=MOST_WAIT).find_map(|s| {
        let hover = after(above, s as f64, at(above));
        let landed = after(hover, flight_time(at(above), target), target);
        let waited = s == 0 || clear(above, hover);
        (waited && clear(hover, landed)).then_some((hover, landed))
    })?;
    if hover[0] > above[0] {
        path.push(hover);
    }
    path.push(landed);
    (landed[0] <= until).then_some(path)
}

#[cfg(test)]
mod tests {
    use super::{Ball, Path, construct, path_clearance};

    #[test]
    fn the_closest_approach_of_a_bouncing_ball_is_found_on_its_way_back() {
        // A ball bouncing along x between 0 and 100 over 10 s legs, at y = 0; the UAV hovers
        // at (20, 5, 0) from t = 12 to 19: the ball passes x = 20 going back at t = 18 (until
        // t = 15 it comes no nearer than x = 50).
        let b = Ball {
            path: Path::Bounce {
                from: [0.0, 0.0, 0.0],
                to: [100.0, 0.0, 0.0],
                leg: 10.0,
            },
            radius: 1.0,
        };
        let c = b.clearance([20.0, 5.0, 0.0], 12.0, [20.0, 5.0, 0.0], 19.0);
        assert!((c - 4.0).abs() < 1e-9, "{c}");
        let early = b.clearance([20.0, 5.0, 0.0], 12.0, [20.0, 5.0, 0.0], 15.0);
        assert!(
            (early - (30.0_f64.hypot(5.0) - 1.0)).abs() < 1e-9,
            "{early}"
        );
        let v = Ball {
            path: Path::Velocity {
                from: [0.0, 0.0, 0.0],
                w: [1.0, 0.0, 0.0],
            },
            radius: 2.0,
        };
        // Flying towards it along x from 50 at 1 m/s: they meet at t = 25.
        let hit = v.clearance([50.0, 0.0, 0.0], 0.0, [0.0, 0.0, 0.0], 50.0);
        assert!((hit + 2.0).abs() < 1e-9, "{hit}");
    }

    #[test]
    fn the_construction_waits_for_a_mover_to_pass_the_column() {
        // A ball crossing the start's column at 20 m height at t = 5.
        let m = Ball {
            path: Path::Velocity {
                from: [-50.0, 0.0, 20.0],
                w: [10.0, 0.0, 0.0],
            },
            radius: 2.0,
        };
        let path = construct(
            [0.0, 0.0, 0.0],
            [100.0, 0.0, 0.0],
            &[[0.0, 0.0], [100.0, 0.0]],
            40.0,
            &[m],
            &[],
            300.0,
        )
        .expect("a path");
        assert!(path[1][0] > 0.0, "it waits: {path:?}");
        assert!(path_clearance(&path, &[m], &[]) >= 10.0);
    }
}
