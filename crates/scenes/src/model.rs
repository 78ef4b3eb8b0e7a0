//! The scene as the generator builds it (shapes, ground, certificate) and the conservative
//! bounds that prove the certificate free.
//!
//! Every obstacle is checked in plan view: a cuboid turned about the vertical only, a vertical
//! cylinder and a ball each lie inside the vertical prism over their footprint (a rotated
//! rectangle or a disc), so the 3-D distance from a point to the shape is at least the
//! horizontal distance from the point to the footprint. The ground is checked by heights: a
//! terrain of triangles between its samples is nowhere higher than its highest sample, so a
//! bound on the samples bounds the surface.

/// Rounds to the millimetre: every number the generator writes is rounded first, so that the
/// geometry it checks is the geometry the text states.
pub fn r3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

/// A non-negative, integral-valued count held in an `f64` (a `floor`, `ceil` or a clamp
/// of one) as a `usize`; a negative value gives 0.
#[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
pub fn count(x: f64) -> usize {
    x.max(0.0) as usize
}

/// One solid shape.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A box turned by `yaw` degrees about the vertical.
    Cuboid {
        /// Centre, m.
        center: [f64; 3],
        /// Half extents, m.
        half: [f64; 3],
        /// Yaw, degrees.
        yaw: f64,
    },
    /// A ball.
    Ball {
        /// Centre, m.
        center: [f64; 3],
        /// Radius, m.
        radius: f64,
    },
    /// A vertical cylinder.
    Cylinder {
        /// Centre, m.
        center: [f64; 3],
        /// Radius, m.
        radius: f64,
        /// Half height, m.
        half_height: f64,
    },
}

impl Shape {
    /// A cuboid standing on `bottom` (its base at that height), every number rounded.
    pub fn building(center: [f64; 2], half: [f64; 2], bottom: f64, top: f64, yaw: f64) -> Shape {
        let hz = r3((top - bottom) / 2.0);
        Shape::Cuboid {
            center: [r3(center[0]), r3(center[1]), r3(bottom) + hz],
            half: [r3(half[0]), r3(half[1]), hz],
            yaw: r3(yaw),
        }
    }

    /// The horizontal distance from the plan-view segment `a -> b` to this shape's footprint,
    /// m (0 when they meet): a lower bound on the 3-D distance from the segment to the shape.
    pub fn plan_distance(&self, a: [f64; 2], b: [f64; 2]) -> f64 {
        match self {
            Shape::Ball { center, radius } | Shape::Cylinder { center, radius, .. } => {
                (point_segment([center[0], center[1]], a, b) - radius).max(0.0)
            }
            Shape::Cuboid { center, half, yaw } => {
                let (s, c) = yaw.to_radians().sin_cos();
                let corner = |sx: f64, sy: f64| {
                    let (x, y) = (sx * half[0], sy * half[1]);
                    [center[0] + c * x - s * y, center[1] + s * x + c * y]
                };
                let poly = [
                    corner(-1.0, -1.0),
                    corner(1.0, -1.0),
                    corner(1.0, 1.0),
                    corner(-1.0, 1.0),
                ];
                polygon_segment(&poly, a, b)
            }
        }
    }

    /// The highest point of the shape, m.
    pub fn top(&self) -> f64 {
        match self {
            Shape::Cuboid { center, half, .. } => center[2] + half[2],
            Shape::Ball { center, radius } => center[2] + radius,
            Shape::Cylinder {
                center,
                half_height,
                ..
            } => center[2] + half_height,
        }
    }
}

/// An obstacle of the scenario: one shape or a compound of several (one force).
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// Its `name`.
    pub name: String,
    /// Its parts (one part: a plain obstacle; more: a `compound`).
    pub parts: Vec<Shape>,
    /// An `epsilon` override, if any.
    pub epsilon: Option<f64>,
}

/// One Gaussian of a `peaks` terrain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peak {
    /// Centre x, y, m.
    pub center: [f64; 2],
    /// Height, m (negative: a valley or basin).
    pub height: f64,
    /// `sigma` x, y, m.
    pub sigma: [f64; 2],
}

/// The `[ground]`.
#[derive(Clone, Debug, PartialEq)]
pub enum Ground {
    /// No ground.
    None,
    /// `kind = "plane"` at this height.
    Plane(f64),
    /// `kind = "peaks"` over the space, sampled every `resolution` from `min`.
    Peaks {
        /// `base`, m.
        base: f64,
        /// The Gaussians.
        peaks: Vec<Peak>,
        /// `resolution`, m.
        resolution: f64,
        /// The space's south-west corner (x, y), where the sampling starts.
        min: [f64; 2],
        /// The number of samples along x and y.
        samples: [usize; 2],
    },
}

impl Ground {
    /// A `peaks` terrain over `[min, max]`, sampled every `resolution`.
    pub fn peaks(
        base: f64,
        peaks: Vec<Peak>,
        min: [f64; 2],
        max: [f64; 2],
        resolution: f64,
    ) -> Self {
        let n = |k: usize| count(((max[k] - min[k]) / resolution).ceil()) + 2;
        Ground::Peaks {
            base,
            peaks,
            resolution,
            min,
            samples: [n(0), n(1)],
        }
    }

    /// The terrain's analytic height at `(x, y)`: `base + sum h exp(-(dx/sx)^2 - (dy/sy)^2)`.
    fn peaks_height(base: f64, peaks: &[Peak], x: f64, y: f64) -> f64 {
        base + peaks
            .iter()
            .map(|p| {
                let u = (x - p.center[0]) / p.sigma[0];
                let v = (y - p.center[1]) / p.sigma[1];
                p.height * (-(u * u) - v * v).exp()
            })
            .sum::<f64>()
    }

    /// An upper bound on the ground's height over the square of half side `r` about `(x, y)`
    /// (every `r` for `f64::INFINITY`), m; `-inf` without ground. For a terrain: the highest
    /// sample of every cell meeting the square, plus 1 m for the loader's own rounding.
    pub fn upper(&self, x: f64, y: f64, r: f64) -> f64 {
        match self {
            Ground::None => f64::NEG_INFINITY,
            Ground::Plane(h) => *h,
            Ground::Peaks {
                base,
                peaks,
                resolution,
                min,
                samples,
            } => {
                let range = |c: f64, m: f64, n: usize| {
                    let lo = ((c - r - m) / resolution).floor() - 1.0;
                    let hi = ((c + r - m) / resolution).ceil() + 1.0;
                    let clamp = |v: f64| count(v.clamp(0.0, (n - 1) as f64));
                    clamp(lo)..=clamp(hi)
                };
                let mut best = f64::NEG_INFINITY;
                for i in range(x, min[0], samples[0]) {
                    for j in range(y, min[1], samples[1]) {
                        let px = min[0] + i as f64 * resolution;
                        let py = min[1] + j as f64 * resolution;
                        best = best.max(Self::peaks_height(*base, peaks, px, py));
                    }
                }
                best + 1.0
            }
        }
    }
}

/// A scene as built: what the TOML states, in the generator's terms.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// `name`.
    pub name: String,
    /// `description`.
    pub description: String,
    /// Comment lines written at the top of the file.
    pub comment: Vec<String>,
    /// `[space] min`.
    pub min: [f64; 3],
    /// `[space] max`.
    pub max: [f64; 3],
    /// `[mission] start`.
    pub start: [f64; 3],
    /// `[mission] target`.
    pub target: [f64; 3],
    /// Extra `key = value` lines of `[vehicle]`, `[field]`, `[planner]`.
    pub tables: Vec<(&'static str, Vec<(&'static str, String)>)>,
    /// The ground.
    pub ground: Ground,
    /// The obstacles.
    pub obstacles: Vec<Obstacle>,
    /// The certificate polyline, start to target.
    pub certificate: Vec<[f64; 3]>,
}

/// The clearance every family builds its certificate with, m: twice the stated one, so that a
/// proof by conservative advancement takes steps of at least the difference.
pub const CONSTRUCTION_CLEARANCE: f64 = 10.0;

/// The clearance a certificate states and a test proves, m.
pub const STATED_CLEARANCE: f64 = 5.0;

/// A lower bound on the clearance of the segment `a -> b` from the ground: for a vertical
/// segment, `min(R, z_low - H)` with `H` the ground's bound over the square of half side `R`
/// (`R` the construction clearance) about it — a ground point within `R` horizontally is no
/// higher than `H`; for any other segment, `z_low` less the ground's bound over everything.
pub fn ground_bound(ground: &Ground, a: [f64; 3], b: [f64; 3]) -> f64 {
    ground_bound_within(ground, a, b, CONSTRUCTION_CLEARANCE)
}

/// [`ground_bound`] with the square of half side `r` below a vertical segment: at most `r`
/// there.
pub fn ground_bound_within(ground: &Ground, a: [f64; 3], b: [f64; 3], r: f64) -> f64 {
    let low = a[2].min(b[2]);
    if (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9 {
        (low - ground.upper(a[0], a[1], r)).min(r)
    } else {
        low - ground.upper(a[0], a[1], f64::INFINITY)
    }
}

/// A lower bound on the certificate's clearance from every obstacle and the ground, m.
pub fn certificate_bound(scene: &Scene) -> f64 {
    let mut best = f64::INFINITY;
    for w in scene.certificate.windows(2) {
        let (a, b) = (w[0], w[1]);
        best = best.min(ground_bound(&scene.ground, a, b));
        let (pa, pb) = ([a[0], a[1]], [b[0], b[1]]);
        for o in &scene.obstacles {
            for s in &o.parts {
                best = best.min(s.plan_distance(pa, pb));
            }
        }
    }
    best
}

/// The smallest plan-view distance from the polyline to the shape, m.
pub fn polyline_distance(line: &[[f64; 3]], shape: &Shape) -> f64 {
    line.windows(2)
        .map(|w| shape.plan_distance([w[0][0], w[0][1]], [w[1][0], w[1][1]]))
        .fold(f64::INFINITY, f64::min)
}

/// The length of a polyline, m.
pub fn length(line: &[[f64; 3]]) -> f64 {
    line.windows(2)
        .map(|w| {
            let d = [w[1][0] - w[0][0], w[1][1] - w[0][1], w[1][2] - w[0][2]];
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
        })
        .sum()
}

fn point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1]];
    let l2 = d[0] * d[0] + d[1] * d[1];
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * d[0]).hypot(p[1] - a[1] - t * d[1])
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

fn segments_cross(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let (d1, d2) = (cross(c, d, a), cross(c, d, b));
    let (d3, d4) = (cross(a, b, c), cross(a, b, d));
    d1 * d2 <= 0.0 && d3 * d4 <= 0.0
}

/// The distance from a segment to a convex polygon (0 when they meet).
fn polygon_segment(poly: &[[f64; 2]; 4], a: [f64; 2], b: [f64; 2]) -> f64 {
    let inside = |p: [f64; 2]| (0..4).all(|i| cross(poly[i], poly[(i + 1) % 4], p) >= 0.0);
    if inside(a) || inside(b) {
        return 0.0;
    }
    let mut best = f64::INFINITY;
    for i in 0..4 {
        let (c, d) = (poly[i], poly[(i + 1) % 4]);
        if segments_cross(a, b, c, d) {
            return 0.0;
        }
        best = best
            .min(point_segment(c, a, b))
            .min(point_segment(a, c, d))
            .min(point_segment(b, c, d));
    }
    best
}

#[cfg(test)]
mod tests {
    use super::{Ground, Peak, Shape};

    #[test]
    fn plan_distance_of_a_turned_box_is_the_distance_to_its_rotated_footprint() {
        // A 20 x 10 box turned 90 degrees: its footprint spans x in [-5, 5], y in [-10, 10].
        let s = Shape::building([0.0, 0.0], [10.0, 5.0], 0.0, 30.0, 90.0);
        let d = s.plan_distance([8.0, -50.0], [8.0, 50.0]);
        assert!((d - 3.0).abs() < 1e-9, "{d}");
        assert!(s.plan_distance([-20.0, 0.0], [20.0, 0.0]) == 0.0);
        assert!(s.plan_distance([1.0, 1.0], [1.0, 1.0]) == 0.0, "inside");
        let b = Shape::Ball {
            center: [0.0, 0.0, 40.0],
            radius: 5.0,
        };
        assert!((b.plan_distance([10.0, -1.0], [10.0, 1.0]) - 5.0).abs() < 1e-9);
    }

    #[test]
    fn the_terrain_bound_is_above_the_analytic_height_nearby() {
        let g = Ground::peaks(
            10.0,
            vec![Peak {
                center: [500.0, 500.0],
                height: 300.0,
                sigma: [80.0, 200.0],
            }],
            [0.0, 0.0],
            [1000.0, 1000.0],
            10.0,
        );
        let f = |x: f64, y: f64| {
            10.0 + 300.0 * (-((x - 500.0) / 80.0).powi(2) - ((y - 500.0) / 200.0).powi(2)).exp()
        };
        for (x, y) in [(500.0, 500.0), (430.0, 610.0), (100.0, 900.0)] {
            let h = g.upper(x, y, 20.0);
            for (dx, dy) in [(0.0, 0.0), (20.0, 0.0), (-20.0, 20.0), (7.0, -13.0)] {
                assert!(h >= f(x + dx, y + dy), "{x} {y}");
            }
        }
        assert!(g.upper(0.0, 0.0, f64::INFINITY) >= 310.0);
    }
}
