//! What a vehicle knows of a world that moves: the map, and the movers its sensor sees, each
//! predicted at constant velocity (docs/method.md, "A world that moves").

use nalgebra::Vector3;

use super::Field;
use super::moving::{Movers, proximity_moved};
use crate::error::{FieldError, finite, finite_vec, positive};
use crate::motion::Motion;

impl Field {
    /// The map: the same field without the obstacles that move, appear or vanish (each
    /// [`Motion::absent`], keeping its index), what a vehicle knows before it senses
    /// anything.
    #[must_use]
    pub fn map(&self) -> Field {
        let mut field = self.clone();
        for i in self.movers.list_indices() {
            field.motions[i] = Motion::absent();
        }
        field.movers = Movers::default();
        field
    }

    /// The world a vehicle at `p` knows at time `t`: every static obstacle (the map) and the
    /// ground, and of the obstacles that move, appear or vanish only those present at `t`
    /// whose surface is within `range` (m) of `p` (all present ones for `None`), each at its
    /// current pose with the constant-velocity prediction `Motion::linear(t, d(t), d'(t))`:
    /// no knowledge of its later keyframes or of its vanishing. The others get
    /// [`Motion::absent`]: they keep their index (so a [`super::Source`] means the same obstacle
    /// in both fields) and have no effect on any query. A field without motions is returned
    /// as it is. Any time window ([`Field::with_time_window`]) is dropped.
    ///
    /// # Errors
    /// A non-finite `t` or `p`, or a `range` that is not `> 0`.
    pub fn sensed(
        &self,
        t: f64,
        p: &Vector3<f64>,
        range: Option<f64>,
    ) -> Result<Field, FieldError> {
        finite("sensing time", t)?;
        finite_vec("sensing position", p)?;
        if let Some(r) = range {
            positive("sensor range", r)?;
        }
        let mut field = self.clone();
        if !self.has_motion() {
            return Ok(field);
        }
        for i in self.movers.list_indices() {
            let motion = &self.motions[i];
            let seen = motion.present(t) && {
                let d = motion.displacement(t);
                range.is_none_or(|r| {
                    proximity_moved(&self.obstacles[i], p, &d, false).signed_distance <= r
                })
            };
            field.motions[i] = if seen {
                let (d, w) = motion.state(t);
                Motion::linear(t, d, w)?
            } else {
                Motion::absent()
            };
        }
        field.movers = Movers::new(&field.obstacles, &field.motions, self.movers.list_indices())?;
        Ok(field)
    }
}
