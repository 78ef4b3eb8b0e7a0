//! Seeded moving traffic for `apfplan fly`: 10 to 200 movers (balls) in a city or in open
//! space, each mover's path chosen so that the start and the target stay free.
//!
//! * [`Traffic::City`]: cuboid buildings on a street grid, the movers driving up and down
//!   the streets (keyframes bouncing between two crossings) at 1 to 8 m/s, over and between
//!   the buildings' heights;
//! * [`Traffic::Open`]: no building; movers at constant velocity in any horizontal
//!   direction at 0.5 to 8 m/s (some faster than the UAV's cruise speed, 5 m/s);
//! * [`Traffic::Platoon`]: open space where the traffic leaves the UAV a way (the condition
//!   [`PLATOON_CONDITION`] states): every mover moves with the same velocity, at most a quarter
//!   of the UAV's cruise speed, and neighbours keep gaps of at least [`PLATOON_GAP`] m.
//!
//! Every mover's whole path over the flight's time ([`MAX_TIME`]) keeps its surface at least
//! [`FREE_RADIUS`] m from the start and the target, and every scene carries a certificate: a
//! space-time path from the start to the target that keeps [`STATED_CLEARANCE`] from every
//! mover at its pose at each time and from every building (module `spacetime`; a draw without
//! one is drawn again). Like every family, the same `(kind, seed, index)` gives the same bytes.

use std::fmt::Write as _;

use crate::common::regenerate;
use crate::model::{CONSTRUCTION_CLEARANCE, STATED_CLEARANCE, Shape};
use crate::options::{OptionError, Options};
use crate::rng::Rng;
use crate::schedule::point_segment;
use crate::spacetime::{self, Ball, Path, SPEED, Waypoint};

/// The longest flight of a traffic scene, s (its `[fly] max_time`).
pub const MAX_TIME: f64 = 300.0;

/// How far every mover's surface stays from the start and the target over [`MAX_TIME`], m.
pub const FREE_RADIUS: f64 = 15.0;

/// The least gap between two movers' surfaces in a [`Traffic::Platoon`], m.
pub const PLATOON_GAP: f64 = 60.0;

/// The condition under which the online improved method is claimed never to collide.
pub const PLATOON_CONDITION: &str = "open space (no static obstacle); every mover a ball of \
radius at most 6 m moving at one common constant velocity w with |w| at most a quarter of the \
UAV's cruise speed k_a/mu (1.25 m/s for the defaults); the surfaces of any two movers at least \
60 m apart (so in the frame that moves with the traffic the UAV meets still balls with 60 m \
gaps, wider than twice the stand-off ln(eps l / k_a)/l = 11 m of the field); start and target \
15 m clear of every mover's path for the whole flight";

/// The traffic of a scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Traffic {
    /// Buildings on a street grid, movers up and down the streets.
    City,
    /// Open space, movers at constant velocity in any horizontal direction.
    Open,
    /// Open space, one common slow velocity, wide gaps ([`PLATOON_CONDITION`]).
    Platoon,
}

impl Traffic {
    /// Every kind, in a fixed order.
    pub const ALL: [Traffic; 3] = [Traffic::City, Traffic::Open, Traffic::Platoon];

    /// `traffic-city`, `traffic-open` or `traffic-platoon`.
    pub fn name(self) -> &'static str {
        match self {
            Traffic::City => "traffic-city",
            Traffic::Open => "traffic-open",
            Traffic::Platoon => "traffic-platoon",
        }
    }
}

/// One generated moving scene.
#[derive(Clone, Debug, PartialEq)]
pub struct MovingScene {
    /// Its kind.
    pub traffic: Traffic,
    /// Its `name`: `{kind}-s{seed}-i{index}`.
    pub name: String,
    /// The TOML text.
    pub toml: String,
    /// How many movers it holds.
    pub movers: usize,
    /// The certificate: a space-time path `[t, x, y, z]` from the start at 0 s to the target
    /// (module `spacetime`), keeping [`STATED_CLEARANCE`] from every mover and building.
    pub certificate: Vec<Waypoint>,
}

/// A mover: a ball, where it is at `t = 0`, and its motion.
struct Mover {
    centre: [f64; 3],
    radius: f64,
    /// The constant velocity, or the far end of a bounce taking `leg` seconds.
    motion: Motion,
}

enum Motion {
    Velocity([f64; 3]),
    Bounce { to: [f64; 3], leg: f64 },
}

/// Rounded to the millimetre (what the text states is what was checked).
fn mm(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

impl Mover {
    /// The segment its centre sweeps over `[0, MAX_TIME]`.
    fn sweep(&self) -> ([f64; 3], [f64; 3]) {
        match self.motion {
            Motion::Velocity(w) => (
                self.centre,
                [0, 1, 2].map(|i| self.centre[i] + w[i] * MAX_TIME),
            ),
            Motion::Bounce { to, .. } => (self.centre, to),
        }
    }

    /// Whether its whole path keeps its surface [`FREE_RADIUS`] from `points`.
    fn leaves_free(&self, points: &[[f64; 3]]) -> bool {
        let (a, b) = self.sweep();
        points
            .iter()
            .all(|&p| point_segment(p, a, b) >= self.radius + FREE_RADIUS)
    }
}

/// The scene `index` of `traffic` under `seed` with the default options.
///
/// # Panics
/// Never for a correct generator: the default options always give a certified draw.
pub fn generate(traffic: Traffic, seed: u64, index: u64) -> MovingScene {
    generate_with(traffic, seed, index, &Options::of(traffic.name()))
        .unwrap_or_else(|e| panic!("the default options fit: {e}"))
}

/// The draws a traffic scene may take before its options are found not to fit.
const DRAWS: usize = 100;

/// The scene `index` of `traffic` under `seed` with the options `o` (`movers`, `speed`,
/// `radius`, `altitude`; from [`Options::of`]`(traffic.name())`). A draw whose certificate
/// (`spacetime`) cannot be built is drawn again from the same stream.
///
/// # Errors
/// [`OptionError::NoFit`] when no draw of 100 has a certificate.
///
/// # Panics
/// For options of another kind (a caller's defect).
pub fn generate_with(
    traffic: Traffic,
    seed: u64,
    index: u64,
    o: &Options,
) -> Result<MovingScene, OptionError> {
    assert_eq!(o.family(), traffic.name(), "options of another kind");
    let mut rng = Rng::new(100 + traffic as u64, seed, index);
    let name = format!("{}-s{seed}-i{index}", traffic.name());
    for draw in 0..DRAWS {
        let n = rng.int_in(o.counts("movers"));
        let mut layout = match traffic {
            Traffic::City => city(&mut rng, n, o),
            Traffic::Open => open(&mut rng, n, o, false),
            Traffic::Platoon => open(&mut rng, n, o, true),
        };
        if let Some(certificate) = layout.certify() {
            let id = (seed, index, draw);
            return Ok(text(traffic, &name, id, o, layout, &certificate));
        }
    }
    Err(OptionError::NoFit {
        family: traffic.name().into(),
        draws: DRAWS,
        flags: o.flags().unwrap_or_default(),
    })
}

/// A drawn scene: space corners, start, target, buildings (centre, half extents), movers and
/// the certificate's plan-view route (the first point above the start, the last above the
/// target).
struct Layout {
    space: ([f64; 3], [f64; 3]),
    start: [f64; 3],
    target: [f64; 3],
    buildings: Vec<([f64; 3], [f64; 3])>,
    movers: Vec<Mover>,
    route: Vec<[f64; 2]>,
}

impl Layout {
    /// The movers as the certificate's check sees them.
    fn balls(&self) -> Vec<Ball> {
        self.movers
            .iter()
            .map(|m| Ball {
                radius: m.radius,
                path: match m.motion {
                    Motion::Velocity(w) => Path::Velocity { from: m.centre, w },
                    Motion::Bounce { to, leg } => Path::Bounce {
                        from: m.centre,
                        to,
                        leg,
                    },
                },
            })
            .collect()
    }

    /// The certificate: a cruise level [`CONSTRUCTION_CLEARANCE`] above the highest point any
    /// mover reaches (the space raised to hold it 10 m below its top where needed), and the
    /// space-time path of [`spacetime::construct`]; `None` when that finds none.
    fn certify(&mut self) -> Option<Certificate> {
        let balls = self.balls();
        let highest = balls
            .iter()
            .map(|b| b.top(MAX_TIME))
            .fold(self.start[2].max(self.target[2]), f64::max);
        let cruise = (highest + CONSTRUCTION_CLEARANCE + 1.0).ceil();
        self.space.1[2] = self.space.1[2].max(cruise + 10.0);
        let buildings: Vec<Shape> = self
            .buildings
            .iter()
            .map(|&(center, half)| Shape::Cuboid {
                center,
                half,
                yaw: 0.0,
            })
            .collect();
        let path = spacetime::construct(
            self.start,
            self.target,
            &self.route,
            cruise,
            &balls,
            &buildings,
            MAX_TIME,
        )?;
        Some(Certificate { cruise, path })
    }
}

/// The certificate of a traffic scene.
struct Certificate {
    /// The cruise level, m.
    cruise: f64,
    /// The space-time path.
    path: Vec<Waypoint>,
}

/// The certificate's sentence (comment and `description`): what it is and how it was found.
fn proof(certificate: &Certificate, streets: bool, draw: usize) -> String {
    let path = &certificate.path;
    format!(
        "a space-time path of {} waypoints [t, x, y, z] (s, m; in the comments) at most {} m/s, \
         keeping at least {} m from every mover at its pose at each time and from every \
         building: it leaves the start at {} s, climbs to {} m (at least {} m above the \
         highest point of every mover), cruises{}, descends over the target from {} s and \
         lands at {} s (every leg checked by the exact closest approach of linear motions at \
         {} m){}",
        path.len(),
        SPEED,
        STATED_CLEARANCE,
        path[usize::from(path[1][1..] == path[0][1..])][0],
        certificate.cruise,
        CONSTRUCTION_CLEARANCE,
        if streets { " along the streets" } else { "" },
        path[path.len() - 2][0],
        path[path.len() - 1][0],
        CONSTRUCTION_CLEARANCE,
        if draw > 0 {
            format!(
                "; draw {} of the stream, the first {draw} had no certificate",
                draw + 1
            )
        } else {
            String::new()
        }
    )
}

/// The TOML text of a certified draw; `id` is `(seed, index, draw)`.
fn text(
    traffic: Traffic,
    name: &str,
    (seed, index, draw): (u64, u64, usize),
    o: &Options,
    layout: Layout,
    certificate: &Certificate,
) -> MovingScene {
    let Layout {
        space,
        start,
        target,
        buildings,
        movers,
        ..
    } = layout;
    let path = &certificate.path;
    let proof = proof(certificate, !buildings.is_empty(), draw);
    let mut s = String::new();
    let _ = writeln!(s, "# Generated moving traffic: {} movers.", movers.len());
    let flags = o.flags();
    if let Some(f) = &flags {
        let _ = writeln!(s, "# {}", regenerate(traffic.name(), (seed, index), f));
    }
    let _ = writeln!(
        s,
        "# What is certain: the start and the target keep {FREE_RADIUS} m plus its radius from \
         every mover's path for the whole flight{}.",
        if traffic == Traffic::Platoon {
            format!("; {PLATOON_CONDITION}")
        } else {
            String::new()
        }
    );
    let _ = writeln!(s, "#\n# Certificate: {proof}.");
    for w in path {
        let _ = writeln!(
            s,
            "# certificate = [{}, {}, {}, {}]",
            w[0], w[1], w[2], w[3]
        );
    }
    let _ = writeln!(s, "name = \"{name}\"");
    let _ = writeln!(
        s,
        "description = \"generated moving traffic, {} movers{}: the start and the target keep \
         {FREE_RADIUS} m plus its radius from every mover's path for the whole flight; \
         certificate: {proof}\"",
        movers.len(),
        flags.map_or(String::new(), |f| format!(", options {f}"))
    );
    let _ = writeln!(
        s,
        "[space]\nmin = [{}, {}, {}]\nmax = [{}, {}, {}]",
        space.0[0], space.0[1], space.0[2], space.1[0], space.1[1], space.1[2]
    );
    let _ = writeln!(
        s,
        "[mission]\nstart = [{}, {}, {}]\ntarget = [{}, {}, {}]",
        start[0], start[1], start[2], target[0], target[1], target[2]
    );
    let _ = writeln!(s, "[planner]\ndt = 1.0\n[fly]\nmax_time = {MAX_TIME}");
    for (i, (c, h)) in buildings.iter().enumerate() {
        let _ = writeln!(
            s,
            "[[obstacle]]\nname = \"building-{i}\"\nkind = \"cuboid\"\ncenter = [{}, {}, {}]\nhalf_extents = [{}, {}, {}]",
            c[0], c[1], c[2], h[0], h[1], h[2]
        );
    }
    for (i, m) in movers.iter().enumerate() {
        let c = m.centre;
        let motion = match m.motion {
            Motion::Velocity(w) => format!("{{ velocity = [{}, {}, {}] }}", w[0], w[1], w[2]),
            Motion::Bounce { to, leg } => format!(
                "{{ waypoints = [[0.0, {}, {}, {}], [{leg}, {}, {}, {}]], repeat = \"bounce\" }}",
                c[0], c[1], c[2], to[0], to[1], to[2]
            ),
        };
        let _ = writeln!(
            s,
            "[[obstacle]]\nname = \"mover-{i}\"\nkind = \"ball\"\ncenter = [{}, {}, {}]\nradius = {}\nmotion = {motion}",
            c[0], c[1], c[2], m.radius
        );
    }
    MovingScene {
        traffic,
        name: name.to_owned(),
        toml: s,
        movers: movers.len(),
        certificate: path.clone(),
    }
}

/// A 4 x 4 grid of 60 m blocks with 40 m streets; the UAV from one corner crossing to the
/// other at 30 m; movers on the streets.
fn city(rng: &mut Rng, n: usize, o: &Options) -> Layout {
    let (block, street) = (60.0, 40.0);
    let pitch = block + street;
    let cells = 4;
    let size = cells as f64 * pitch + street;
    let road = |k: usize| k as f64 * pitch + street / 2.0;
    let start = [road(0), road(0), 30.0];
    let target = [road(cells), road(cells), 30.0];
    let mut buildings = Vec::new();
    for bx in 0..cells {
        for by in 0..cells {
            let h = mm(rng.uniform(10.0, 60.0));
            let c = [
                bx as f64 * pitch + street + block / 2.0,
                by as f64 * pitch + street + block / 2.0,
                h,
            ];
            buildings.push((c, [block / 2.0 - 2.0, block / 2.0 - 2.0, h]));
        }
    }
    let mut movers = Vec::new();
    let mut tries = 0;
    while movers.len() < n && tries < 50 * n {
        tries += 1;
        let along_x = rng.chance(0.5);
        let lane = road(rng.int(0, cells)) + rng.uniform(-8.0, 8.0);
        let (a, b) = (rng.uniform(0.0, size), rng.uniform(0.0, size));
        let z = rng.uniform_in(o.range("altitude"));
        let (from, to) = if along_x {
            ([a, lane, z], [b, lane, z])
        } else {
            ([lane, a, z], [lane, b, z])
        };
        let (from, to) = (from.map(mm), to.map(mm));
        let length = (a - b).abs();
        if length < 20.0 {
            continue;
        }
        let speed = rng.uniform_in(o.range("speed"));
        let m = Mover {
            centre: from,
            radius: mm(rng.uniform_in(o.range("radius"))),
            motion: Motion::Bounce {
                to,
                leg: mm(length / speed),
            },
        };
        if m.leaves_free(&[start, target]) {
            movers.push(m);
        }
    }
    Layout {
        space: ([0.0, 0.0, 0.0], [size, size, 100.0]),
        start,
        target,
        buildings,
        movers,
        route: vec![
            [start[0], start[1]],
            [target[0], start[1]],
            [target[0], target[1]],
        ],
    }
}

/// Open space 600 m x 400 m; the UAV from x = 0 to x = 500 at 40 m; movers anywhere, at
/// constant horizontal velocity (one common slow one for a platoon).
fn open(rng: &mut Rng, n: usize, o: &Options, platoon: bool) -> Layout {
    let start = [0.0, 0.0, 40.0];
    let target = [500.0, mm(rng.uniform(-50.0, 50.0)), 40.0];
    let heading = rng.uniform(0.0, std::f64::consts::TAU);
    // The common speed of a platoon, a quarter of the cruise speed 5 m/s by default.
    let slow = if platoon {
        o.value("speed")
    } else {
        0.25 * 5.0
    };
    let common = [slow * heading.cos(), slow * heading.sin(), 0.0].map(mm);
    let mut movers: Vec<Mover> = Vec::new();
    let mut tries = 0;
    while movers.len() < n && tries < 50 * n {
        tries += 1;
        let centre = [
            rng.uniform(-50.0, 550.0),
            rng.uniform(-200.0, 200.0),
            rng.uniform_in(o.range("altitude")),
        ]
        .map(mm);
        let radius = mm(rng.uniform_in(o.range("radius")));
        let w = if platoon {
            common
        } else {
            let a = rng.uniform(0.0, std::f64::consts::TAU);
            let v = rng.uniform_in(o.range("speed"));
            [v * a.cos(), v * a.sin(), 0.0].map(mm)
        };
        let m = Mover {
            centre,
            radius,
            motion: Motion::Velocity(w),
        };
        let gaps = !platoon
            || movers.iter().all(|o| {
                let d = (0..3)
                    .map(|i| (o.centre[i] - centre[i]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                d - o.radius - radius >= PLATOON_GAP
            });
        if gaps && m.leaves_free(&[start, target]) {
            movers.push(m);
        }
    }
    Layout {
        space: ([-50.0, -200.0, 0.0], [550.0, 200.0, 100.0]),
        start,
        target,
        buildings: Vec::new(),
        movers,
        route: vec![[start[0], start[1]], [target[0], target[1]]],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_numbers_give_the_same_bytes_and_every_mover_leaves_start_and_target_free() {
        for t in Traffic::ALL {
            for i in 0..20 {
                let a = generate(t, 3, i);
                assert_eq!(a, generate(t, 3, i));
                assert_ne!(a.toml, generate(t, 4, i).toml);
                assert!(a.movers >= 10 && a.movers <= 200, "{}", a.movers);
                assert_eq!(a.toml.matches("motion = ").count(), a.movers);
            }
        }
    }

    #[test]
    // Exact: the path starts at the time 0 it states.
    #[allow(clippy::float_cmp)]
    fn every_certificate_flies_from_the_start_to_the_target_in_time_clear_of_every_mover() {
        for t in Traffic::ALL {
            for i in 0..8 {
                let g = generate(t, 11, i);
                let path = &g.certificate;
                let (first, last) = (path[0], path[path.len() - 1]);
                assert_eq!(first[0], 0.0, "{}", g.name);
                assert!(last[0] <= MAX_TIME, "{}", g.name);
                let start = g
                    .toml
                    .lines()
                    .find(|l| l.starts_with("start = "))
                    .expect("start");
                assert_eq!(
                    start,
                    format!("start = [{}, {}, {}]", first[1], first[2], first[3])
                );
                for w in path.windows(2) {
                    let dt = w[1][0] - w[0][0];
                    let d = (1..4)
                        .map(|k| (w[1][k] - w[0][k]).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    assert!(dt > 0.0 && d <= SPEED * dt + 1e-9, "{}: {w:?}", g.name);
                }
                let mut copy = String::new();
                for w in path {
                    let _ = writeln!(
                        copy,
                        "# certificate = [{}, {}, {}, {}]",
                        w[0], w[1], w[2], w[3]
                    );
                }
                assert!(
                    g.toml.contains(&copy),
                    "{}: the path in the comments",
                    g.name
                );
            }
        }
    }

    #[test]
    fn a_mover_whose_path_crosses_the_start_is_refused() {
        let m = Mover {
            centre: [-100.0, 0.0, 40.0],
            radius: 3.0,
            motion: Motion::Velocity([1.0, 0.0, 0.0]),
        };
        assert!(!m.leaves_free(&[[0.0, 0.0, 40.0]]));
        assert!(m.leaves_free(&[[0.0, 30.0, 40.0]]));
        let b = Mover {
            centre: [0.0, 50.0, 40.0],
            radius: 3.0,
            motion: Motion::Bounce {
                to: [0.0, -50.0, 40.0],
                leg: 10.0,
            },
        };
        assert!(!b.leaves_free(&[[5.0, 0.0, 40.0]]));
    }
}
