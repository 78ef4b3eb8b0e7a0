//! The obstacles a mission is checked against (module doc of [`super`], "Moving obstacles"):
//! the scenario's field when nothing moves; otherwise the field in which each obstacle that
//! moves, appears or vanishes is the box its shape sweeps from `t = 0` on
//! ([`crate::timed::swept_field`] over `[0, Motion::TIME_LIMIT]`), clipped to a box beyond
//! everything the mission flies by more than the margin.

use std::borrow::Cow;

use apf_field::{Bounds, Field, FieldError, Motion, Source};
use nalgebra::Vector3;

use crate::scenario::Scenario;

/// How far beyond the margin the swept boxes are kept around what the mission flies, m.
const CLIP_SLACK: f64 = 1.0;

/// The field a mission is checked against and which scenario obstacle each of its obstacles
/// stands for.
pub(super) struct Checked<'s> {
    /// The field.
    pub(super) field: Cow<'s, Field>,
    /// For a swept field: each obstacle's scenario index and whether it is a mover's box;
    /// `None` for the scenario's own field.
    swept: Option<(Vec<usize>, Vec<bool>)>,
}

impl<'s> Checked<'s> {
    /// The field that checks the mission of the plan through `points` of `sc` with `margin`:
    /// the scenario's own without moving obstacles; otherwise the swept one, clipped to the box
    /// of the space, the points, the ground below the start and the target and the take-off
    /// climb (`takeoff` m above home), grown by the margin and [`CLIP_SLACK`].
    ///
    /// # Errors
    /// [`FieldError`] when the fields cannot be built.
    pub(super) fn new(
        sc: &'s Scenario,
        points: &[Vector3<f64>],
        margin: f64,
        takeoff: Option<f64>,
    ) -> Result<Self, FieldError> {
        if crate::timed::movers(sc).is_empty() {
            return Ok(Checked {
                field: Cow::Borrowed(sc.field()),
                swept: None,
            });
        }
        let mut clip = Bounds {
            min: sc.space.min,
            max: sc.space.max,
        };
        let mut grow = |p: Vector3<f64>| {
            clip.min = clip.min.inf(&p);
            clip.max = clip.max.sup(&p);
        };
        points.iter().copied().for_each(&mut grow);
        for p in [points.first(), points.last()].into_iter().flatten() {
            let ground = sc.field().ground_height(p.x, p.y);
            if let Some(h) = ground {
                grow(Vector3::new(p.x, p.y, h));
            }
            if let Some(climb) = takeoff {
                grow(Vector3::new(
                    p.x,
                    p.y,
                    ground.unwrap_or(p.z).min(p.z) + climb,
                ));
            }
        }
        let clip = clip.inflated(margin + CLIP_SLACK);
        let swept = crate::timed::swept_field(sc, 0.0, Motion::TIME_LIMIT, Some(&clip))?;
        Ok(Checked {
            field: Cow::Owned(swept.field),
            swept: Some((swept.index, swept.swept)),
        })
    }

    /// The scenario index of the field's obstacle `j`.
    pub(super) fn index(&self, j: usize) -> usize {
        self.swept.as_ref().map_or(j, |(index, _)| index[j])
    }

    /// Whether the field's obstacle `j` is a mover's swept box.
    pub(super) fn is_swept(&self, j: usize) -> bool {
        self.swept.as_ref().is_some_and(|(_, swept)| swept[j])
    }

    /// How many movers' boxes the field holds; `None` for the scenario's own field.
    pub(super) fn swept_count(&self) -> Option<usize> {
        self.swept
            .as_ref()
            .map(|(_, swept)| swept.iter().filter(|&&s| s).count())
    }

    /// The scenario index of the mover whose swept box is the nearest obstacle of the leg
    /// `a`-`b` (at its closest point), if it is one.
    pub(super) fn mover_nearest(&self, a: &Vector3<f64>, b: &Vector3<f64>) -> Option<usize> {
        self.swept.as_ref()?;
        let found = self.field.segment_clearance(a, b, 1e-3, 256).ok()??;
        match found.clearance.source {
            Source::Obstacle(j) if self.is_swept(j) => Some(self.index(j)),
            _ => None,
        }
    }
}
