//! Segment queries of the field: whether a straight segment keeps a clearance (conservative
//! advancement on a bounded number of clearance queries) and its smallest clearance.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use nalgebra::Vector3;

use super::{Clearance, Field, SegmentClearance};
use crate::error::{FieldError, finite, finite_vec};

impl Field {
    /// Whether every point of the segment `a -> b` is proven to have a clearance of at least
    /// `margin - tolerance` (m): conservative advancement (sphere tracing) along the segment,
    /// `false` when a point below `margin` is found or when the proof does not fit the budget.
    ///
    /// From a point of clearance `c >= margin` the march advances by `c - margin + tolerance`,
    /// safe because the clearance is 1-Lipschitz: every point passed is within that step of
    /// the query point, so its clearance is at least `margin - tolerance`. The march makes at
    /// most [`Field::SEGMENT_QUERIES`] `= 4096` clearance queries: a segment that would need
    /// more (one sliding along a surface, at steps of `c - margin + tolerance`, for 4096 such
    /// steps or more) is answered `false`, "not proven clear", never `true`. So `true` is
    /// always a proof; `false` is either a point found below `margin` or a proof that did not
    /// fit (use [`Field::segment_clearance`] to tell them apart, or split the segment).
    /// Leaving a surface at an angle `theta` costs about `ln(|b - a| / tolerance) / sin(theta)`
    /// queries. Without obstacles and ground every segment is clear.
    ///
    /// The one place the clearance is not 1-Lipschitz is the vertical wall above the border
    /// of a terrain grid, below the border's height: just inside the grid a point is below
    /// the ground, just outside it is not (there is no ground beyond the grid). Keep
    /// segments over the grid.
    ///
    /// # Errors
    /// [`FieldError`] for non-finite input, ends so far apart that the length overflows, or a
    /// `tolerance` that is not `> 0`.
    pub fn segment_is_clear(
        &self,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
        margin: f64,
        tolerance: f64,
    ) -> Result<bool, FieldError> {
        march(a, b, margin, tolerance, |x| self.clearance(x))
    }

    /// The most clearance queries [`Field::segment_is_clear`] makes for one segment.
    pub const SEGMENT_QUERIES: usize = 4096;

    /// The minimum clearance along the segment `a -> b`, to within `tolerance` (m): a
    /// branch-and-bound over sub-intervals with the Lipschitz bound
    /// `min over [t0, t1] >= (c(t0) + c(t1) - |b - a| (t1 - t0)) / 2`, at most
    /// `max_evaluations` clearance evaluations (at least the two ends): the cost is bounded by
    /// the caller's budget, and `lower_bound` stays a proof when the budget runs out. `None`
    /// without obstacles and ground. The bound
    /// needs the clearance to be 1-Lipschitz: see [`Field::segment_is_clear`] for the one
    /// exception (beside a terrain grid's border).
    ///
    /// # Errors
    /// [`FieldError`] for non-finite input, ends so far apart that the length overflows, or a
    /// `tolerance` that is not `> 0`.
    pub fn segment_clearance(
        &self,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
        tolerance: f64,
        max_evaluations: usize,
    ) -> Result<Option<SegmentClearance>, FieldError> {
        finite_vec("segment start", a)?;
        finite_vec("segment end", b)?;
        crate::error::positive("tolerance", tolerance)?;
        let len = (b - a).norm();
        finite("segment length", len)?;
        let at = |t: f64| a + (b - a) * t;
        let Some(found) = branch_and_bound(0.0, 1.0, len, tolerance, max_evaluations, |t| {
            self.clearance(&at(t))
        }) else {
            return Ok(None);
        };
        Ok(Some(SegmentClearance {
            clearance: found.clearance,
            t: found.s,
            position: at(found.s),
            lower_bound: found.lower_bound,
        }))
    }
}

/// The smallest clearance found on a parameter interval and a proven lower bound over it.
pub(super) struct Found {
    /// The smallest clearance found.
    pub(super) clearance: Clearance,
    /// The parameter where it was found.
    pub(super) s: f64,
    /// A lower bound of the clearance over the whole interval.
    pub(super) lower_bound: f64,
}

/// The branch-and-bound of [`Field::segment_clearance`] over the parameter interval
/// `[s0, s1]` of a clearance function `clearance(s)` that is `lipschitz`-Lipschitz in `s`:
/// `min over [u0, u1] >= (c(u0) + c(u1) - lipschitz (u1 - u0)) / 2`, at most
/// `max_evaluations` evaluations (at least the two ends). `None` when `clearance` is.
pub(super) fn branch_and_bound(
    s0: f64,
    s1: f64,
    lipschitz: f64,
    tolerance: f64,
    max_evaluations: usize,
    mut clearance: impl FnMut(f64) -> Option<Clearance>,
) -> Option<Found> {
    let len = lipschitz;
    let (Some(c0), Some(c1)) = (clearance(s0), clearance(s1)) else {
        return None;
    };
    let mut best = if c1.distance < c0.distance {
        (c1, s1)
    } else {
        (c0, s0)
    };
    let mut heap = BinaryHeap::new();
    let bound = |d0: f64, d1: f64, dt: f64| 0.5 * (d0 + d1 - len * dt);
    heap.push(Interval {
        lb: bound(c0.distance, c1.distance, s1 - s0),
        t0: s0,
        t1: s1,
        d0: c0.distance,
        d1: c1.distance,
    });
    let mut evaluations = 2;
    let mut lower = best.0.distance;
    while let Some(iv) = heap.pop() {
        if iv.lb >= best.0.distance - tolerance {
            lower = lower.min(iv.lb);
            break;
        }
        if evaluations >= max_evaluations {
            lower = lower.min(iv.lb);
            break;
        }
        let tm = 0.5 * (iv.t0 + iv.t1);
        let cm = clearance(tm)?;
        evaluations += 1;
        if cm.distance < best.0.distance {
            best = (cm, tm);
        }
        let half = 0.5 * (iv.t1 - iv.t0);
        heap.push(Interval {
            lb: bound(iv.d0, cm.distance, half),
            t0: iv.t0,
            t1: tm,
            d0: iv.d0,
            d1: cm.distance,
        });
        heap.push(Interval {
            lb: bound(cm.distance, iv.d1, half),
            t0: tm,
            t1: iv.t1,
            d0: cm.distance,
            d1: iv.d1,
        });
    }
    if heap.is_empty() {
        lower = lower.min(best.0.distance);
    }
    Some(Found {
        clearance: best.0,
        s: best.1,
        lower_bound: lower.min(best.0.distance),
    })
}

/// The march of [`Field::segment_is_clear`] over any clearance function.
fn march(
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    margin: f64,
    tolerance: f64,
    mut clearance: impl FnMut(&Vector3<f64>) -> Option<Clearance>,
) -> Result<bool, FieldError> {
    finite_vec("segment start", a)?;
    finite_vec("segment end", b)?;
    finite("margin", margin)?;
    crate::error::positive("tolerance", tolerance)?;
    let len = (b - a).norm();
    // Finite ends can still be too far apart for a finite length.
    finite("segment length", len)?;
    let mut s = 0.0;
    for _ in 0..Field::SEGMENT_QUERIES {
        let x = if len > 0.0 {
            a + (b - a) * (s / len)
        } else {
            *a
        };
        let Some(c) = clearance(&x) else {
            return Ok(true);
        };
        if c.distance < margin {
            return Ok(false);
        }
        if s >= len {
            return Ok(true);
        }
        s = (s + (c.distance - margin + tolerance)).min(len);
    }
    // Not provable within the budget.
    Ok(false)
}

/// A sub-interval of a segment in the branch-and-bound, ordered by smallest lower bound first.
#[derive(Debug, Clone, Copy)]
struct Interval {
    lb: f64,
    t0: f64,
    t1: f64,
    d0: f64,
    d1: f64,
}

impl PartialEq for Interval {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Interval {}

impl PartialOrd for Interval {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Interval {
    fn cmp(&self, other: &Self) -> Ordering {
        // BinaryHeap is a max-heap: the smallest lower bound must compare greatest.
        other
            .lb
            .total_cmp(&self.lb)
            .then(other.t0.total_cmp(&self.t0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ground::Ground;
    use crate::obstacle::Obstacle;
    use crate::params::FieldParams;

    fn ball_field() -> Field {
        let ball = Obstacle::ball(Vector3::new(100.0, 0.0, 0.0), 10.0).unwrap();
        Field::new(FieldParams::default(), Vector3::zeros(), vec![ball], None).unwrap()
    }

    /// Counts the clearance queries of one march.
    fn count(
        field: &Field,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
        margin: f64,
        tol: f64,
    ) -> (bool, usize) {
        let mut n = 0;
        let clear = march(a, b, margin, tol, |x| {
            n += 1;
            field.clearance(x)
        })
        .unwrap();
        (clear, n)
    }

    /// A segment sliding along the ground at a constant height `h` over 1 km: the march
    /// counts its queries. At steps of `h + tolerance` above 1000 m / 4096 = 0.244 m the
    /// proof takes about 4000 queries, within the budget; below (the old march needed 1e9
    /// queries at `h = 1e-7`, tolerance 1e-6) the answer is "not proven", never "clear".
    /// Leaving the ground, the steps grow geometrically.
    #[test]
    fn queries_per_segment_are_bounded_on_a_sliding_segment() {
        let field = Field::new(
            FieldParams::default(),
            Vector3::zeros(),
            vec![],
            Some(Ground::plane(0.0).unwrap()),
        )
        .unwrap();
        let at = |h: f64| (Vector3::new(-500.0, 3.0, h), Vector3::new(500.0, 3.0, h));
        let budget = Field::SEGMENT_QUERIES;
        let (a, b) = at(0.25);
        let (clear, n) = count(&field, &a, &b, 0.0, 1e-6);
        assert!(
            clear && n <= budget && n >= Field::SEGMENT_QUERIES / 2,
            "{clear} {n}"
        );
        for (h, tol) in [(1e-7, 1e-6), (0.2, 1e-3), (0.24, 1e-3)] {
            let (a, b) = at(h);
            let (clear, n) = count(&field, &a, &b, 0.0, tol);
            assert!(!clear && n <= budget, "h = {h}: {clear} {n}");
        }
        // From the ground up at 2 degrees, with a tolerance of 1e-6: a few hundred queries.
        let up = Vector3::new(1000.0, 0.0, 1000.0 * 2f64.to_radians().tan());
        let (clear, n) = count(&field, &Vector3::zeros(), &up, 0.0, 1e-6);
        assert!(clear && n <= 1000, "{clear} {n}");
        // Steps of at least 0.5 m always fit.
        let (a, b) = at(1e-7);
        let (clear, n) = count(&field, &a, &b, 0.0, 0.5);
        assert!(clear && n <= budget, "{n}");
        // A point below the margin: not clear, found by the first query.
        let (clear, n) = count(&field, &a, &b, 1.0, 1e-6);
        assert!(!clear && n == 1, "{n}");
        // Clear of a ball in a few queries, and never clear through it.
        let field = ball_field();
        let (clear, n) = count(
            &field,
            &Vector3::new(0.0, 50.0, 0.0),
            &Vector3::new(200.0, 50.0, 0.0),
            1.0,
            1e-6,
        );
        assert!(clear && n <= 8, "{n}");
        let (clear, n) = count(
            &field,
            &Vector3::new(0.0, 5.0, 0.0),
            &Vector3::new(200.0, 5.0, 0.0),
            0.0,
            1e-6,
        );
        assert!(!clear && n <= budget, "{n}");
    }
}
