//! Segment queries in a world that moves: a UAV flying linearly from `a` at `t0` to `b` at
//! `t1`, against every obstacle at its pose at each time.
//!
//! Parametrise the flight by `s` in `[0, 1]`: `x(s) = a + s (b - a)`, `t(s) = t0 + s (t1 - t0)`.
//! Split `[t0, t1]` at every mover's kinks (keyframes, the loop's jump back) and window
//! edges: on each piece every mover exists throughout or not at all and moves linearly,
//! `d_i(t) = d_i(t_a) + w_i (t - t_a)` from the piece's start `t_a`. In each mover's own frame
//! the UAV's relative path `x(s) - d_i(t(s))` is then a straight segment traversed at the
//! rate `|b - a - (t1 - t0) w_i|` per unit `s`, so its distance to the mover is Lipschitz in
//! `s` with that constant, and the clearance (the minimum over the obstacles and the ground)
//! with `L = |b - a| + (t1 - t0) max_i |w_i|` over the movers present on the piece. The static
//! branch-and-bound and march then give the same proofs on each piece. A piece is evaluated
//! with its movers at the piece's poses also at its closed ends (at a vanish time the
//! obstacle still counts, at a jump its limit from before): that only adds points, so the
//! bound stays a lower bound of the true clearance.

use nalgebra::Vector3;

use super::moving::Poses;
use super::segment::branch_and_bound;
use super::{Clearance, Field, SegmentClearance};
use crate::error::{FieldError, finite, finite_vec, positive};

/// A linear motion from a time: `(t_a, d(t_a), w)`.
type Linear = (f64, Vector3<f64>, Vector3<f64>);

/// The movers' poses on one piece of time: a linear motion from the piece's start for every
/// mover present on it.
struct Piece {
    /// Per obstacle index: `(t_a, d(t_a), w)` for a mover present on the piece.
    poses: Vec<Option<Linear>>,
    /// The largest speed of a mover present on the piece (m/s).
    speed: f64,
}

/// A [`Piece`] evaluated at one time.
struct PieceAt<'a> {
    piece: &'a Piece,
    t: f64,
}

impl Poses for PieceAt<'_> {
    #[inline]
    fn pose(&self, index: usize) -> Option<(Vector3<f64>, Vector3<f64>)> {
        self.piece.poses[index].map(|(ta, d, w)| (d + w * (self.t - ta), w))
    }

    fn time(&self) -> f64 {
        self.t
    }
}

/// The checked input of a moving segment query and its pieces.
struct Flight<'a> {
    a: &'a Vector3<f64>,
    b: &'a Vector3<f64>,
    t0: f64,
    t1: f64,
    /// `(s_start, s_end, piece)`.
    pieces: Vec<(f64, f64, Piece)>,
}

impl Flight<'_> {
    /// The position at `s`.
    fn at(&self, s: f64) -> Vector3<f64> {
        self.a + (self.b - self.a) * s
    }

    /// The time at `s`.
    fn time(&self, s: f64) -> f64 {
        self.t0 + (self.t1 - self.t0) * s
    }

    /// The Lipschitz constant in `s` of the clearance on a piece.
    fn lipschitz(&self, piece: &Piece) -> f64 {
        (self.b - self.a).norm() + (self.t1 - self.t0) * piece.speed
    }
}

impl Field {
    /// Checks the input and splits the flight into pieces.
    fn flight<'a>(
        &self,
        a: &'a Vector3<f64>,
        b: &'a Vector3<f64>,
        t0: f64,
        t1: f64,
        tolerance: f64,
    ) -> Result<Flight<'a>, FieldError> {
        finite_vec("segment start", a)?;
        finite_vec("segment end", b)?;
        finite("segment start time", t0)?;
        finite("segment end time", t1)?;
        positive("tolerance", tolerance)?;
        finite("segment length", (b - a).norm())?;
        if t1 < t0 {
            return Err(FieldError::InvalidMotion {
                what: "segment times",
                reason: format!("the end time ({t1} s) is before the start time ({t0} s)"),
            });
        }
        let movers = self.moving_obstacles();
        let mut cuts: Vec<f64> = movers
            .iter()
            .flat_map(|&i| self.motions[i].kinks(t0, t1))
            .collect();
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        let span = t1 - t0;
        let to_s = |t: f64| if span > 0.0 { (t - t0) / span } else { 0.0 };
        let mut pieces = Vec::with_capacity(cuts.len() + 1);
        let mut start = t0;
        for end in cuts.into_iter().chain([t1]) {
            let mid = 0.5 * (start + end);
            let mut poses = vec![None; self.obstacles.len()];
            let mut speed = 0.0f64;
            for &i in &movers {
                let m = &self.motions[i];
                if m.present(mid) || (end <= start && m.present(start)) {
                    let (d, w) = m.state(start);
                    poses[i] = Some((start, d, w));
                    speed = speed.max(w.norm());
                }
            }
            pieces.push((to_s(start), to_s(end), Piece { poses, speed }));
            start = end;
        }
        Ok(Flight {
            a,
            b,
            t0,
            t1,
            pieces,
        })
    }

    /// The clearance at `s` of a flight on one of its pieces.
    fn flight_clearance(&self, flight: &Flight<'_>, piece: &Piece, s: f64) -> Option<Clearance> {
        let poses = PieceAt {
            piece,
            t: flight.time(s),
        };
        self.clearance_with(&flight.at(s), &poses)
    }

    /// Whether a UAV flying linearly from `a` at time `t0` to `b` at `t1` keeps a clearance
    /// of at least `margin - tolerance` (m) from every obstacle at its pose at each time and
    /// from the ground: [`Field::segment_is_clear`]'s proof on each piece between the
    /// movers' kinks and window edges, with the Lipschitz constant of the relative motion
    /// (module doc of `segment_moving`). At most [`Field::SEGMENT_QUERIES`] clearance queries
    /// in all; `true` is always a proof, `false` a point found below `margin` or a proof that
    /// did not fit. For a field without motions this is [`Field::segment_is_clear`].
    ///
    /// # Errors
    /// [`FieldError`] for non-finite input, `t1 < t0`, or a `tolerance` that is not `> 0`.
    pub fn segment_is_clear_moving(
        &self,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
        t0: f64,
        t1: f64,
        margin: f64,
        tolerance: f64,
    ) -> Result<bool, FieldError> {
        if !self.has_motion() {
            finite("segment start time", t0)?;
            finite("segment end time", t1)?;
            return self.segment_is_clear(a, b, margin, tolerance);
        }
        finite("margin", margin)?;
        let flight = self.flight(a, b, t0, t1, tolerance)?;
        let mut queries = 0;
        for (s0, s1, piece) in &flight.pieces {
            let lipschitz = flight.lipschitz(piece);
            let mut s = *s0;
            loop {
                if queries >= Self::SEGMENT_QUERIES {
                    return Ok(false);
                }
                queries += 1;
                let Some(c) = self.flight_clearance(&flight, piece, s) else {
                    break;
                };
                if c.distance < margin {
                    return Ok(false);
                }
                if s >= *s1 {
                    break;
                }
                let step = c.distance - margin + tolerance;
                s = if lipschitz > 0.0 {
                    (s + step / lipschitz).min(*s1)
                } else {
                    *s1
                };
            }
        }
        Ok(true)
    }

    /// The minimum clearance of a UAV flying linearly from `a` at time `t0` to `b` at `t1`,
    /// every obstacle at its pose at each time: [`Field::segment_clearance`]'s
    /// branch-and-bound on each piece between the movers' kinks and window edges, with the
    /// Lipschitz constant of the relative motion (module doc of `segment_moving`), at most
    /// `max_evaluations` clearance evaluations per piece. `t` of the answer is the fraction
    /// of the flight (time `t0 + t (t1 - t0)`); `lower_bound` is a proof over the whole
    /// flight. `None` when no piece has an obstacle or ground. For a field without motions
    /// this is [`Field::segment_clearance`].
    ///
    /// # Errors
    /// [`FieldError`] for non-finite input, `t1 < t0`, or a `tolerance` that is not `> 0`.
    pub fn segment_clearance_moving(
        &self,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
        t0: f64,
        t1: f64,
        tolerance: f64,
        max_evaluations: usize,
    ) -> Result<Option<SegmentClearance>, FieldError> {
        if !self.has_motion() {
            finite("segment start time", t0)?;
            finite("segment end time", t1)?;
            return self.segment_clearance(a, b, tolerance, max_evaluations);
        }
        let flight = self.flight(a, b, t0, t1, tolerance)?;
        let mut best: Option<SegmentClearance> = None;
        for (s0, s1, piece) in &flight.pieces {
            let found = branch_and_bound(
                *s0,
                *s1,
                flight.lipschitz(piece),
                tolerance,
                max_evaluations,
                |s| self.flight_clearance(&flight, piece, s),
            );
            let Some(found) = found else {
                continue;
            };
            let lower = best.map_or(found.lower_bound, |b| b.lower_bound.min(found.lower_bound));
            if best.is_none_or(|b| found.clearance.distance < b.clearance.distance) {
                best = Some(SegmentClearance {
                    clearance: found.clearance,
                    t: found.s,
                    position: flight.at(found.s),
                    lower_bound: lower,
                });
            } else if let Some(b) = &mut best {
                b.lower_bound = lower;
            }
        }
        Ok(best)
    }
}
