//! `trap`: a compound building that opens away from the target, the start in its courtyard or
//! its corner (U-, C- and L-shaped), or a long wall across the way with a gap; a few plain
//! buildings around. The certificate leaves through the opening (or the gap) and goes round.

use crate::common::{Parts, flat_ground, keeps_clear, lift, single};
use crate::model::{
    CONSTRUCTION_CLEARANCE as C, Ground, Obstacle, Scene, Shape, certificate_bound, r3,
};
use crate::options::{OptionError, Options};
use crate::rng::Rng;

/// The kinds of trap, chosen by the scene's index.
const KINDS: [&str; 4] = [
    "U-shaped courtyard",
    "C-shaped courtyard",
    "L-shaped corner",
    "wall with a gap",
];

/// The top of a trap scene's space: 200 m, or 50 m above the tallest wall the options allow.
fn space_top(o: &Options) -> f64 {
    200.0_f64.max(r3(o.range("wall-height").1 + 50.0))
}

/// The frame of the trap: the start `s`, the unit vector `u` towards the target and `n`
/// across; local `(a, b)` is the world point `s + a u + b n`. Walls are `height` tall and
/// `th` thick; `side` (+-1) picks the side the certificate goes round.
struct Frame {
    /// The range of a courtyard's (or an L's side wall's) depth, m.
    depth: (f64, f64),
    s: [f64; 2],
    u: [f64; 2],
    yaw: f64,
    side: f64,
    height: f64,
    th: f64,
}

/// The walls of a trap and the certificate's plan-view waypoints in the trap's frame.
type Layout = (Vec<Shape>, Vec<[f64; 2]>);

impl Frame {
    fn at(&self, a: f64, b: f64) -> [f64; 2] {
        let (u, s) = (self.u, self.s);
        [s[0] + a * u[0] - b * u[1], s[1] + a * u[1] + b * u[0]]
    }

    /// A wall: the box with local centre `(a, b)` and half extents `(ha, hb)`.
    fn wall(&self, a: f64, b: f64, ha: f64, hb: f64) -> Shape {
        Shape::building(self.at(a, b), [ha, hb], 0.0, self.height, self.yaw)
    }

    /// A U (or, with `lips`, a C): a back wall between the start and the target, two side
    /// walls reaching back past the start; the certificate leaves backwards and goes round.
    fn courtyard(&self, rng: &mut Rng, lips: bool) -> Layout {
        let th = self.th;
        let w = rng.uniform(70.0, 140.0);
        let depth = rng.uniform_in(self.depth);
        let a = rng.uniform(C + 5.0, (0.6 * depth).max(C + 6.0));
        let back = a - depth;
        let mut walls = vec![self.wall(a + th / 2.0, 0.0, th / 2.0, w / 2.0 + th)];
        for sgn in [-1.0, 1.0] {
            let mid = f64::midpoint(a + th, back);
            walls.push(self.wall(
                mid,
                sgn * f64::midpoint(w, th),
                f64::midpoint(depth, th),
                th / 2.0,
            ));
            if lips {
                let lip = rng.uniform(0.2, 0.3) * w;
                let b = sgn * (w - lip) / 2.0;
                walls.push(self.wall(back + th / 2.0, b, th / 2.0, lip / 2.0));
            }
        }
        let out = back - th - C - 10.0;
        let wide = self.side * (w / 2.0 + th + C + 10.0);
        let plan = vec![
            [0.0, 0.0],
            [out, 0.0],
            [out, wide],
            [a + th + C + 10.0, wide],
        ];
        (walls, plan)
    }

    /// An L: a wall ahead of the start and one beside it reaching back; the certificate goes
    /// out on the open side and round the front wall's end.
    fn corner(&self, rng: &mut Rng) -> Layout {
        let th = self.th;
        let w = rng.uniform(30.0, 80.0);
        let ahead = rng.uniform(C + 5.0, 40.0);
        let reach = rng.uniform(30.0, 80.0);
        let depth = rng.uniform_in(self.depth);
        let (lo, hi) = (-reach, w + th);
        let walls = vec![
            self.wall(
                ahead + th / 2.0,
                self.side * f64::midpoint(lo, hi),
                th / 2.0,
                (hi - lo) / 2.0,
            ),
            self.wall(
                ahead - depth / 2.0,
                self.side * (w + th / 2.0),
                depth / 2.0,
                th / 2.0,
            ),
        ];
        let away = -self.side * (reach + C + 10.0);
        (
            walls,
            vec![[0.0, 0.0], [0.0, away], [ahead + th + C + 10.0, away]],
        )
    }

    /// A long thin wall across the way, `dist` being the distance to the target, with a gap
    /// off the straight line; the certificate goes through the gap.
    fn gapped_wall(&self, rng: &mut Rng, dist: f64) -> Layout {
        let at = rng.uniform(0.3, 0.6) * dist;
        let half = rng.uniform(150.0, 400.0);
        let gap = rng.uniform(2.0 * C + 20.0, 2.0 * C + 60.0);
        let g0 = self.side * rng.uniform(gap / 2.0 + C + 10.0, 0.6 * half);
        let thin = self.th / 2.0;
        let (l1, l2) = (g0 - gap / 2.0 + half, half - g0 - gap / 2.0);
        let walls = vec![
            self.wall(at, -half + l1 / 2.0, thin / 2.0, l1 / 2.0),
            self.wall(at, half - l2 / 2.0, thin / 2.0, l2 / 2.0),
        ];
        let (before, after) = (at - thin / 2.0 - C - 10.0, at + thin / 2.0 + C + 10.0);
        (walls, vec![[0.0, 0.0], [before, g0], [after, g0]])
    }
}

/// Whether the certificate keeps the construction clearance from the obstacles and ground.
fn certified(certificate: &[[f64; 3]], obstacles: &[Obstacle], ground: &Ground) -> bool {
    let probe = Scene {
        name: String::new(),
        description: String::new(),
        comment: Vec::new(),
        min: [0.0; 3],
        max: [0.0; 3],
        start: certificate[0],
        target: certificate[certificate.len() - 1],
        tables: Vec::new(),
        ground: ground.clone(),
        obstacles: obstacles.to_vec(),
        certificate: certificate.to_vec(),
    };
    certificate_bound(&probe) >= C
}

/// Up to 40 plain buildings (`most`, the option `buildings`) over `lx x ly` m, each kept
/// clear of the certificate.
fn fillers(
    rng: &mut Rng,
    most: (usize, usize),
    certificate: &[[f64; 3]],
    lx: f64,
    ly: f64,
    obstacles: &mut Vec<Obstacle>,
) {
    for _ in 0..rng.int_in(most) {
        let u = rng.unit();
        let shape = Shape::building(
            [rng.uniform(20.0, lx - 20.0), rng.uniform(20.0, ly - 20.0)],
            [rng.uniform(8.0, 30.0), rng.uniform(8.0, 30.0)],
            0.0,
            10.0 + 110.0 * u * u,
            rng.uniform(-90.0, 90.0),
        );
        if keeps_clear(certificate, &shape) {
            let name = format!("building-{}", obstacles.len());
            obstacles.push(single(name, shape));
        }
    }
}

/// The draws a trap scene may take before its options are found not to fit.
const TRAP_DRAWS: usize = 1000;

/// One trap scene of 0.5 to 1.5 km (the defaults of `options`: `length`, `width`, `depth`,
/// `wall-height`, `buildings`, `ground`); the kind is `index % 4` (the option `kind`).
///
/// # Errors
/// [`OptionError::NoFit`] if no draw of [`TRAP_DRAWS`] fits the space (with the default
/// options a draw fits within a few).
pub fn parts(rng: &mut Rng, id: (u64, u64), o: &Options) -> Result<Parts, OptionError> {
    // The kinds `lo..=hi` in turn by index (all four, `index % 4`, by default).
    let (lo, hi) = o.counts("kind");
    let kind = lo + usize::try_from(id.1 % (hi - lo + 1) as u64).unwrap_or(0);
    let top = space_top(o);
    // Redrawn until the certificate and the trap fit the space (a few draws at most).
    for _ in 0..TRAP_DRAWS {
        let lx = r3(rng.uniform_in(o.range("length")));
        let ly = r3(rng.uniform_in(o.range("width")));
        let s = [r3(0.3 * lx), r3(rng.uniform(0.3, 0.7) * ly)];
        let t = [
            r3(rng.uniform(0.75, 0.92) * lx),
            r3(rng.uniform(0.1, 0.9) * ly),
        ];
        let d = [t[0] - s[0], t[1] - s[1]];
        let yaw = r3(d[1].atan2(d[0]).to_degrees());
        let (sin, cos) = yaw.to_radians().sin_cos();
        let f = Frame {
            depth: o.range("depth"),
            s,
            u: [cos, sin],
            yaw,
            side: if rng.chance(0.5) { 1.0 } else { -1.0 },
            height: rng.uniform_in(o.range("wall-height")),
            th: rng.uniform(6.0, 15.0),
        };
        let (walls, local) = match kind {
            0 | 1 => f.courtyard(rng, kind == 1),
            2 => f.corner(rng),
            _ => f.gapped_wall(rng, d[0].hypot(d[1])),
        };
        let mut plan: Vec<[f64; 2]> = local.iter().map(|p| f.at(p[0], p[1])).collect();
        plan.push(t);
        let start_z = rng.uniform(12.0, 25.0);
        let certificate = lift(
            &plan,
            start_z,
            rng.uniform(12.0, 40.0),
            rng.uniform(15.0, 28.0),
        );
        let inside =
            |p: &[f64; 3]| (5.0..lx - 5.0).contains(&p[0]) && (5.0..ly - 5.0).contains(&p[1]);
        let mut obstacles = vec![Obstacle {
            name: "trap".into(),
            parts: walls,
            epsilon: None,
        }];
        let ground = flat_ground(rng, o.value("ground"));
        if !certificate.iter().all(inside) || !certified(&certificate, &obstacles, &ground) {
            continue;
        }
        fillers(
            rng,
            o.counts("buildings"),
            &certificate,
            lx,
            ly,
            &mut obstacles,
        );
        return Ok(Parts {
            family: "trap",
            id,
            layout: format!(
                "a {} opening away from the target, {} other buildings, over {lx:.0} x {ly:.0} m",
                KINDS[kind],
                obstacles.len() - 1
            ),
            space: ([0.0, 0.0, 0.0], [lx, ly, top]),
            ground,
            obstacles,
            certificate,
        });
    }
    Err(OptionError::NoFit {
        family: "trap".into(),
        draws: TRAP_DRAWS,
        flags: o.flags().unwrap_or_default(),
    })
}
