//! The clearance of a flight to every obstacle at its true pose, at every physics step and on
//! the segments between steps, with a certified lower bound.
//!
//! Within a physics step `[t_k, t_k+1]` the vehicle is taken to move on the straight segment
//! between its positions (length `L_v`) and each obstacle along its motion (length at most
//! `L_o = w h`, `w` its largest speed). The signed distance is 1-Lipschitz in the relative
//! position, and the relative position travels at most `L = L_v + L_o`, so on the step
//!
//! ```text
//! min d >= (d_k + d_k+1 - L) / 2
//! ```
//!
//! (the two ends' values, each at most `L` above the minimum in total). An obstacle far
//! from the vehicle is not queried at every step: after an exact distance `d_j` at step `j`,
//! its distance at step `k` is at least `d_j - (S_k - S_j) - (O_k - O_j)` (`S` the vehicle's
//! path length, `O` the obstacle's travel bound), and it is queried again only once that
//! bound falls to the running minimum plus a metre. An obstacle never queried again therefore
//! never came closer than the minimum reported. A motion that jumps (a loop whose last
//! waypoint is not its first) and an obstacle that appears are bounded from their first
//! exact value after the jump: `d_k+1 - L`.

use nalgebra::Vector3;

use super::world::World;

/// The lazy check's slack above the running minimum, m.
const SLACK: f64 = 1.0;

/// The first contact of the vehicle's sphere with an obstacle.
#[derive(Clone, Debug, PartialEq)]
pub struct Contact {
    /// The obstacle's index.
    pub index: usize,
    /// The time of the first physics step with the vehicle's sphere inside it, s.
    pub t: f64,
    /// The deepest overlap of the vehicle's sphere with it over the contact, m.
    pub depth: f64,
}

impl Contact {
    /// Notes what [`Monitor::step`] found at `t` (`inside`: the obstacle the vehicle's sphere
    /// is deepest inside, and the depth) in the first contact `first`: the first obstacle
    /// entered starts it, and its depth grows while it stays the deepest.
    pub fn note(first: &mut Option<Contact>, t: f64, inside: Option<(usize, f64)>) {
        match (first, inside) {
            (first @ None, Some((index, depth))) => *first = Some(Contact { index, t, depth }),
            (Some(c), Some((index, depth))) if index == c.index => c.depth = c.depth.max(depth),
            _ => {}
        }
    }
}

#[derive(Clone, Copy, Debug)]
struct Track {
    /// Exact distance (vehicle centre to surface) at the last query, or a lower bound.
    d: f64,
    /// The vehicle's path length at that query.
    s: f64,
    /// The obstacle's travel bound at that query.
    o: f64,
    /// The obstacle's travel bound now.
    travel: f64,
    /// Its displacement at the last step.
    last: Vector3<f64>,
    /// Whether it was present at the last step.
    present: bool,
    /// Whether `d` was exact at the last step.
    exact: bool,
}

/// The running clearance of a flight.
pub struct Monitor {
    radius: f64,
    tracks: Vec<Track>,
    speeds: Vec<f64>,
    path: f64,
    last_p: Vector3<f64>,
    /// The certified lower bound of the vehicle's clearance so far, m (`+inf` with no
    /// obstacle).
    pub min_clearance: f64,
    /// The obstacle of [`Monitor::min_clearance`].
    pub min_obstacle: Option<usize>,
    /// The smallest clearance at a physics step, m.
    pub min_sampled: f64,
    /// Exact distance queries made.
    pub queries: u64,
}

impl Monitor {
    /// Starts at `t0` with the vehicle at `p` (every present obstacle queried).
    pub fn new(world: &World<'_>, radius: f64, t0: f64, p: &Vector3<f64>) -> Self {
        let n = world.rest.len();
        let mut m = Monitor {
            radius,
            tracks: Vec::with_capacity(n),
            speeds: world.motions.iter().map(|mo| mo.max_speed()).collect(),
            path: 0.0,
            last_p: *p,
            min_clearance: f64::INFINITY,
            min_obstacle: None,
            min_sampled: f64::INFINITY,
            queries: 0,
        };
        for i in 0..n {
            let d = world.distance(i, t0, p);
            m.queries += 1;
            m.tracks.push(Track {
                d: d.unwrap_or(f64::INFINITY),
                s: 0.0,
                o: 0.0,
                travel: 0.0,
                last: world.motions[i].displacement(t0),
                present: d.is_some(),
                exact: d.is_some(),
            });
            if let Some(d) = d {
                m.note(i, d - radius, d - radius);
            }
        }
        m
    }

    /// The certified clearance so far and its obstacle; `None` while no obstacle was met.
    pub fn least(&self) -> Option<(f64, Option<usize>)> {
        self.min_clearance
            .is_finite()
            .then_some((self.min_clearance, self.min_obstacle))
    }

    /// The smallest clearance at a physics step so far; `None` while no obstacle was met.
    pub fn least_sampled(&self) -> Option<f64> {
        self.min_sampled.is_finite().then_some(self.min_sampled)
    }

    fn note(&mut self, i: usize, bound: f64, sampled: f64) {
        if bound < self.min_clearance {
            self.min_clearance = bound;
            self.min_obstacle = Some(i);
        }
        self.min_sampled = self.min_sampled.min(sampled);
    }

    /// Advances to the step ending at `t` with the vehicle at `p`, `h` the step; returns the
    /// obstacle the vehicle's sphere is deepest inside at `t` and the depth, if any.
    pub fn step(
        &mut self,
        world: &World<'_>,
        t: f64,
        h: f64,
        p: &Vector3<f64>,
    ) -> Option<(usize, f64)> {
        let lv = (p - self.last_p).norm();
        self.path += lv;
        self.last_p = *p;
        let mut inside: Option<(usize, f64)> = None;
        for i in 0..self.tracks.len() {
            let motion = world.motions[i];
            let present = motion.present(t);
            let tr = self.tracks[i];
            if !present {
                self.tracks[i].present = false;
                self.tracks[i].exact = false;
                continue;
            }
            let d_now = motion.displacement(t);
            let w = self.speeds[i];
            let moved = (d_now - tr.last).norm();
            let lo_step = w * h;
            // A jump: the motion moved farther than its speed allows in one step.
            let jumped = moved > lo_step * (1.0 + 1e-9) + 1e-9;
            let travel = tr.travel + if jumped { 0.0 } else { lo_step };
            let fresh = !tr.present || jumped;
            let bound_now = tr.d - (self.path - tr.s) - (travel - tr.o);
            let query = fresh || bound_now - self.radius <= self.min_clearance + SLACK;
            let track = &mut self.tracks[i];
            track.travel = travel;
            track.last = d_now;
            track.present = true;
            if !query {
                track.exact = false;
                continue;
            }
            let d = world.rest[i].proximity(&(p - d_now)).signed_distance;
            self.queries += 1;
            let l = lv + lo_step;
            // The previous end: the exact value, or the lazy lower bound carried to the last
            // step (the step's own travel is in `l`).
            let before = if tr.exact {
                tr.d
            } else {
                tr.d - (self.path - lv - tr.s) - (tr.travel - tr.o)
            };
            let segment = if fresh { d - l } else { (before + d - l) / 2.0 };
            *track = Track {
                d,
                s: self.path,
                o: travel,
                travel,
                last: d_now,
                present: true,
                exact: true,
            };
            let c = d - self.radius;
            self.note(i, segment.min(d) - self.radius, c);
            if c < 0.0 && inside.is_none_or(|(_, depth)| -c > depth) {
                inside = Some((i, -c));
            }
        }
        inside
    }

    /// The nearest present obstacle to `p` at `t` and its clearance (m, the vehicle's
    /// radius taken off), by exact queries of every obstacle.
    pub fn nearest(&self, world: &World<'_>, t: f64, p: &Vector3<f64>) -> Option<(usize, f64)> {
        (0..self.tracks.len())
            .filter_map(|i| world.distance(i, t, p).map(|d| (i, d - self.radius)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scene with a still tower and a ball crossing the straight line of the flight.
    const SCENE: &str = r#"name = "cross"
[space]
min = [-20.0, -80.0, 0.0]
max = [220.0, 80.0, 60.0]
[mission]
start = [0.0, 0.0, 20.0]
target = [200.0, 0.0, 20.0]
[[obstacle]]
name = "tower"
kind = "cuboid"
center = [60.0, 14.0, 20.0]
half_extents = [5.0, 5.0, 20.0]
[[obstacle]]
name = "car"
kind = "ball"
center = [100.0, -60.0, 22.0]
radius = 4.0
motion = { velocity = [0.0, 6.0, 0.0] }
"#;

    /// The monitor's bound against the moving segment query of `apf-field` on every step of
    /// a straight flight at 10 m/s: never above what the query finds (it is a lower bound),
    /// and within one step's relative travel of it (it is tight).
    #[test]
    fn the_bound_is_below_the_moving_segment_minimum_and_within_a_step_of_it() {
        let sc = apfplan::scenario::from_source(apfplan::scenario::Source {
            file: "cross.toml".into(),
            dir: ".".into(),
            text: SCENE.into(),
        })
        .expect("the scene loads");
        let world = World::new(&sc);
        let moving = sc
            .field()
            .clone()
            .with_motions(world.motions.iter().map(|m| (*m).clone()).collect())
            .expect("the moving field");
        let (h, radius, speed) = (0.01, 0.5, 10.0);
        let at = |t: f64| Vector3::new(speed * t, 0.0, 20.0);
        let mut m = Monitor::new(&world, radius, 0.0, &at(0.0));
        let mut found = f64::INFINITY;
        for k in 0..2000 {
            let (t0, t1) = (f64::from(k) * h, f64::from(k + 1) * h);
            m.step(&world, t1, h, &at(t1));
            let seg = moving
                .segment_clearance_moving(&at(t0), &at(t1), t0, t1, 1e-4, 200)
                .expect("a query")
                .expect("obstacles");
            found = found.min(seg.clearance.distance);
        }
        let step = (speed + 6.0) * h;
        assert!(
            m.min_clearance <= found - radius + 1e-9,
            "{} {found}",
            m.min_clearance
        );
        assert!(
            m.min_clearance >= found - radius - step,
            "{} {found}",
            m.min_clearance
        );
        // The car crosses the line where the vehicle is: the minimum is its, and the tower
        // (14 m aside) is not queried at every step.
        assert_eq!(m.min_obstacle, Some(1));
        assert!(m.queries < 2 * 2001, "{} queries", m.queries);
    }
}
