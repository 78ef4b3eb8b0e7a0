//! A shortest-path reference for a scene: string-pulled A* at a clearance, then tautened, every
//! segment proven clear by the field's `segment_is_clear`.
//!
//! 1. The planner's own guide ([`planner::guide::build`]) at the one margin `clearance`: A* on
//!    a 26-neighbour lattice over the space (lattice points keep `clearance + (sqrt 3 / 2) h`,
//!    so every lattice edge keeps `clearance`), then line-of-sight pruning with every segment
//!    checked at `clearance` ("string pulling"); no kink merging (`min_leg = 0`).
//! 2. Tautening (an elastic band): the path is cut into pieces of at most the lattice spacing,
//!    then each interior point is dropped where its neighbours see each other, or moved half,
//!    a quarter, ... down to 1/64 of the way to its neighbours' midpoint where both new segments
//!    are proven clear and the path gets shorter, or else slid as far along one of its two
//!    segments; rounds until a round gains less than 1e-5 of the
//!    length (at most [`ROUNDS`]). The points slide along the obstacles as their neighbours
//!    move, so the path wraps them at about `clearance` instead of at the lattice's
//!    `clearance + 0.87 h`, and its corners move off the lattice's. The band is a greedy local
//!    method whose end depends on its moves, so it is run three ways (midpoint moves of 1/2 to
//!    1/8 only, of 1/2 to 1/64, and those with slides), the shortest kept, then cut into halves and quarters of the spacing and
//!    tautened again, each result kept where shorter.
//! 3. Proof: every segment is checked again with `segment_is_clear` at `clearance`, the first
//!    and last at `min(clearance, clearance of the start or target)` (a start on a take-off pad
//!    has clearance 0); a failure is an error, never a shorter number. `segment_is_clear`
//!    proves `margin - tolerance`: the reference keeps `clearance - 0.01 m`.
//!
//! The result is a free path at the clearance, so the true shortest one is at most as long:
//! a method's length over it can fall below 1 only by a path that comes closer than the
//! clearance to an obstacle. It is the shortest in the lattice path's homotopy class up to the
//! tautening's convergence, not a certified global optimum.

use apf_field::{Bounds, Field};
use nalgebra::Vector3;
use planner::guide::{self, GuideSettings, Search};

/// The most tautening rounds.
pub const ROUNDS: usize = 200;

/// The fractions of the way to the neighbours' midpoint a point is moved, the first that is
/// proven clear and shorter taken.
const STEPS: [f64; 6] = [0.5, 0.25, 0.125, 1.0 / 16.0, 1.0 / 32.0, 1.0 / 64.0];

/// The tolerance of each segment proof, m.
const TOLERANCE: f64 = 0.01;

/// A free path from the start to the target at a clearance.
pub struct Reference {
    /// The polyline, from the start to the target.
    pub points: Vec<Vector3<f64>>,
    /// Its length, m.
    pub length_m: f64,
    /// The length of the string-pulled lattice path before tautening, m.
    pub lattice_length_m: f64,
    /// The lattice spacing, m.
    pub resolution: f64,
}

fn length(points: &[Vector3<f64>]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// The reference path of `field` from `start` in `space` at `clearance` (see the module
/// doc), on a lattice of at most `max_cells` points. `Ok(None)` when the lattice has no path.
///
/// # Errors
/// A sentence when the guide refuses its settings or a segment fails its proof.
pub fn shortest(
    field: &Field,
    start: Vector3<f64>,
    space: &Bounds,
    clearance: f64,
    max_cells: usize,
) -> Result<Option<Reference>, String> {
    let settings = GuideSettings {
        margin: clearance,
        min_margin: clearance,
        resolution: None,
        max_cells,
        bounds: Some(*space),
        min_leg: 0.0,
        ..GuideSettings::default()
    };
    let g = match guide::build(field, start, &settings).map_err(|e| e.to_string())? {
        Search::Found(g) => g,
        Search::NoPath(_) => return Ok(None),
    };
    let own = |p: &Vector3<f64>| field.clearance(p).map_or(f64::INFINITY, |c| c.distance);
    let band = Band {
        field,
        clearance,
        end_margin: [
            clearance.min(own(&start).max(0.0)),
            clearance.min(own(&field.target()).max(0.0)),
        ],
    };
    // Midpoint moves alone, and with slides; then the shorter, cut finer and tautened again.
    let mut points = Vec::new();
    for (slide, steps) in [
        (false, &STEPS[..3]),
        (false, &STEPS[..]),
        (true, &STEPS[..]),
    ] {
        let mut band_points = subdivide(&g.points, g.resolution);
        band.tauten(&mut band_points, slide, steps)?;
        if points.is_empty() || length(&band_points) < length(&points) {
            points = band_points;
        }
    }
    for refine in [2.0, 4.0] {
        let mut band_points = subdivide(&points, g.resolution / refine);
        band.tauten(&mut band_points, true, &STEPS)?;
        if length(&band_points) < length(&points) {
            points = band_points;
        }
    }
    let len = length(&points);
    let n = points.len();
    for (i, w) in points.windows(2).enumerate() {
        if !band.clear(&w[0], &w[1], band.margin_of(i, i + 1, n))? {
            return Err(format!(
                "segment {i} of the reference is not proven clear at its margin"
            ));
        }
    }
    Ok(Some(Reference {
        length_m: len,
        lattice_length_m: g.length_m,
        resolution: g.resolution,
        points,
    }))
}

/// `points` with every segment cut into equal pieces of at most `piece` m.
fn subdivide(points: &[Vector3<f64>], piece: f64) -> Vec<Vector3<f64>> {
    let mut out = vec![points[0]];
    for w in points.windows(2) {
        let pieces = (w[1] - w[0]).norm() / piece;
        // At least one piece; the cast is exact for any scene within the loader's limits.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let n = pieces.ceil().clamp(1.0, 1e6) as usize;
        out.extend((1..=n).map(|k| w[0] + (w[1] - w[0]) * (k as f64 / n as f64)));
    }
    out
}

/// The elastic band's proofs: the field, the clearance and what the two ends keep.
struct Band<'f> {
    field: &'f Field,
    clearance: f64,
    /// `min(clearance, clearance of the start)` and the same of the target.
    end_margin: [f64; 2],
}

impl Band<'_> {
    /// The margin a segment from point `i` to point `j` of `n` must keep: the joins to the
    /// ends keep less.
    fn margin_of(&self, i: usize, j: usize, n: usize) -> f64 {
        let mut m = self.clearance;
        if i == 0 {
            m = m.min(self.end_margin[0]);
        }
        if j + 1 == n {
            m = m.min(self.end_margin[1]);
        }
        m
    }

    fn clear(&self, a: &Vector3<f64>, b: &Vector3<f64>, m: f64) -> Result<bool, String> {
        self.field
            .segment_is_clear(a, b, m, TOLERANCE)
            .map_err(|e| e.to_string())
    }

    /// Tautens `points` (see the module doc), with slides along the segments or without, by
    /// the fractions `steps` of each move.
    fn tauten(
        &self,
        points: &mut Vec<Vector3<f64>>,
        slide: bool,
        steps: &[f64],
    ) -> Result<(), String> {
        let mut len = length(points);
        for _ in 0..ROUNDS {
            let before = len;
            let mut i = 1;
            while i + 1 < points.len() {
                let n = points.len();
                let (a, p, c) = (points[i - 1], points[i], points[i + 1]);
                if self.clear(&a, &c, self.margin_of(i - 1, i + 1, n))? {
                    points.remove(i);
                    continue;
                }
                let old = (p - a).norm() + (c - p).norm();
                // Towards the neighbours' midpoint, then (for a point held against an
                // obstacle) sliding along either segment.
                let goals = if slide {
                    &[0.5 * (a + c), a, c][..]
                } else {
                    &[0.5 * (a + c)][..]
                };
                'moves: for goal in goals {
                    for &t in steps {
                        let q = p + t * (goal - p);
                        if (q - a).norm() + (c - q).norm() < old * (1.0 - 1e-12)
                            && self.clear(&a, &q, self.margin_of(i - 1, i, n))?
                            && self.clear(&q, &c, self.margin_of(i, i + 1, n))?
                        {
                            points[i] = q;
                            break 'moves;
                        }
                    }
                }
                i += 1;
            }
            len = length(points);
            if before - len < 1e-5 * before {
                break;
            }
        }
        Ok(())
    }
}
