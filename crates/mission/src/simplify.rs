//! From a plan's points to waypoints: 3-D Douglas–Peucker with an obstacle-clearance check.
//!
//! A candidate segment `p_i -> p_j` (`j > i + 1`) replaces the plan points `p_{i+1} ..
//! p_{j-1}`. It is accepted when
//!
//! 1. every replaced point is within `tolerance` of it:
//!    `max_{i<k<j} dist(p_k, [p_i, p_j]) <= tolerance` (the distance to the closed segment,
//!    not to its line), and
//! 2. it is clear of every obstacle and the ground by `margin`:
//!    [`apf_field::Field::segment_is_clear`] with margin `margin + clearance_tolerance` and
//!    step `clearance_tolerance`. Sphere tracing with that step proves a clearance of at least
//!    `margin` on the *whole* segment (the clearance is 1-Lipschitz, so between two samples it
//!    falls by at most the step).
//!
//! Otherwise the segment is split at the replaced point of largest deviation (the middle one
//! when all deviate by exactly zero) and both halves are examined the same way. Recursion ends
//! at the plan's own segments (`j = i + 1`), which are kept as they are: where the plan itself
//! comes closer than `margin` (a take-off from the ground has clearance 0 at its first point)
//! the waypoints follow the plan point by point, and the [`SegmentCheck`] of that segment says
//! so. The simplified path therefore never comes closer to an obstacle than `margin`, except
//! along plan segments that already do.
//!
//! Because the distance to a segment is a convex function, the plan's own segments between
//! two replaced points are within `tolerance` too: the whole replaced stretch of the plan
//! lies within `tolerance` of the waypoint segment.

use apf_field::Field;
use nalgebra::Vector3;

use crate::error::{MissionError, finite_vec, non_negative, positive};

/// Settings of [`simplify`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimplifySettings {
    /// Largest distance (m) of a replaced plan point from its waypoint segment. `> 0`;
    /// default 1 m.
    pub tolerance: f64,
    /// Clearance (m) every new segment keeps from every obstacle and the ground. `>= 0`;
    /// default 2 m.
    pub margin: f64,
    /// Step (m) of the clearance check, and the slack added to `margin` so that the check is
    /// a proof (see the module documentation). `> 0`; default 0.01 m.
    pub clearance_tolerance: f64,
}

impl Default for SimplifySettings {
    fn default() -> Self {
        Self {
            tolerance: 1.0,
            margin: 2.0,
            clearance_tolerance: 0.01,
        }
    }
}

impl SimplifySettings {
    /// Checks the invariants listed on the fields.
    ///
    /// # Errors
    /// [`MissionError`] for a non-finite value or one out of its range.
    pub fn validate(&self) -> Result<(), MissionError> {
        positive("tolerance", self.tolerance)?;
        non_negative("margin", self.margin)?;
        positive("clearance_tolerance", self.clearance_tolerance)?;
        Ok(())
    }
}

/// What was checked on one segment of the simplified path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentCheck {
    /// Index in the plan of the segment's first point.
    pub from: usize,
    /// Index in the plan of the segment's last point.
    pub to: usize,
    /// Largest distance (m) of a replaced plan point from the segment (0 for a plan segment).
    pub max_deviation: f64,
    /// Whether the segment is proven clear by `margin` (always true for a replacing segment;
    /// for a plan segment kept as it is, whether the plan itself keeps the margin there).
    pub clears_margin: bool,
    /// A proven lower bound (m) of the segment's clearance from obstacles and the ground
    /// ([`apf_field::SegmentClearance::lower_bound`]); `None` when the field has neither.
    pub min_clearance: Option<f64>,
}

/// The waypoints chosen from a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Simplified {
    /// Indices into the plan of the kept points, increasing, first and last always kept.
    pub indices: Vec<usize>,
    /// The kept points themselves (local frame, m).
    pub points: Vec<Vector3<f64>>,
    /// One check per segment between consecutive kept points.
    pub segments: Vec<SegmentCheck>,
}

impl Simplified {
    /// Whether every segment keeps the margin.
    pub fn all_clear(&self) -> bool {
        self.segments.iter().all(|s| s.clears_margin)
    }
}

/// The distance from `p` to the closed segment `[a, b]`.
pub fn point_segment_distance(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let d = b - a;
    let len2 = d.norm_squared();
    if len2 > 0.0 {
        let t = ((p - a).dot(&d) / len2).clamp(0.0, 1.0);
        (p - (a + d * t)).norm()
    } else {
        (p - a).norm()
    }
}

/// The replaced point of largest deviation from `[p_i, p_j]` and that deviation; the middle
/// point when all deviations are zero. Needs `j > i + 1`.
fn farthest(points: &[Vector3<f64>], i: usize, j: usize) -> (usize, f64) {
    let (a, b) = (&points[i], &points[j]);
    let mut best = (i + (j - i) / 2, 0.0);
    for (k, p) in points.iter().enumerate().take(j).skip(i + 1) {
        let d = point_segment_distance(p, a, b);
        if d > best.1 {
            best = (k, d);
        }
    }
    best
}

/// Evaluation budget of the clearance lower bound reported per segment.
const CLEARANCE_EVALUATIONS: usize = 4096;

/// Simplifies `points` (a plan in the local frame, m) to waypoints, as described in the
/// module documentation, checking clearance in `field` (its obstacles and ground).
///
/// # Errors
/// [`MissionError::TooFewPoints`] for fewer than 2 points, [`MissionError::NonFinite`] for a
/// non-finite point, and the errors of [`SimplifySettings::validate`].
pub fn simplify(
    points: &[Vector3<f64>],
    field: &Field,
    settings: &SimplifySettings,
) -> Result<Simplified, MissionError> {
    settings.validate()?;
    if points.len() < 2 {
        return Err(MissionError::TooFewPoints {
            what: "simplification",
            needed: 2,
            got: points.len(),
        });
    }
    for p in points {
        finite_vec("plan point", p)?;
    }
    let n = points.len();
    let check_margin = settings.margin + settings.clearance_tolerance;
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    let mut stack = vec![(0usize, n - 1)];
    while let Some((i, j)) = stack.pop() {
        if j <= i + 1 {
            continue;
        }
        let (k, dev) = farthest(points, i, j);
        let accept = dev <= settings.tolerance
            && field.segment_is_clear(
                &points[i],
                &points[j],
                check_margin,
                settings.clearance_tolerance,
            )?;
        if !accept {
            keep[k] = true;
            stack.push((k, j));
            stack.push((i, k));
        }
    }
    let indices: Vec<usize> = (0..n).filter(|&k| keep[k]).collect();
    let mut segments = Vec::with_capacity(indices.len() - 1);
    for w in indices.windows(2) {
        let (i, j) = (w[0], w[1]);
        let max_deviation = if j > i + 1 {
            farthest(points, i, j).1
        } else {
            0.0
        };
        let (clears_margin, min_clearance) = segment_check(
            field,
            &points[i],
            &points[j],
            settings.margin,
            settings.clearance_tolerance,
        )?;
        segments.push(SegmentCheck {
            from: i,
            to: j,
            max_deviation,
            clears_margin,
            min_clearance,
        });
    }
    Ok(Simplified {
        points: indices.iter().map(|&k| points[k]).collect(),
        indices,
        segments,
    })
}

/// Whether `a -> b` is proven clear by `margin` and a lower bound of its clearance.
fn segment_check(
    field: &Field,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    margin: f64,
    clearance_tolerance: f64,
) -> Result<(bool, Option<f64>), MissionError> {
    let clears = field.segment_is_clear(a, b, margin + clearance_tolerance, clearance_tolerance)?;
    let lower = field
        .segment_clearance(a, b, clearance_tolerance, CLEARANCE_EVALUATIONS)?
        .map(|c| c.lower_bound);
    Ok((clears, lower))
}

/// The same checks as [`Simplified::segments`] for every segment of any polyline, for
/// instance [`crate::Mission::flown_path_local`] (take-off climb and landing included):
/// `from`/`to` index `path`, `max_deviation` is 0.
///
/// # Errors
/// [`MissionError::NonFinite`] for a non-finite point, [`MissionError::OutOfRange`] for a
/// negative margin or a clearance tolerance that is not `> 0`.
pub fn check_segments(
    path: &[Vector3<f64>],
    field: &Field,
    margin: f64,
    clearance_tolerance: f64,
) -> Result<Vec<SegmentCheck>, MissionError> {
    non_negative("margin", margin)?;
    positive("clearance_tolerance", clearance_tolerance)?;
    for p in path {
        finite_vec("path point", p)?;
    }
    path.windows(2)
        .enumerate()
        .map(|(i, w)| {
            let (clears_margin, min_clearance) =
                segment_check(field, &w[0], &w[1], margin, clearance_tolerance)?;
            Ok(SegmentCheck {
                from: i,
                to: i + 1,
                max_deviation: 0.0,
                clears_margin,
                min_clearance,
            })
        })
        .collect()
}
