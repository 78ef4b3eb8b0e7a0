//! The ground: the half-space `z >= h` or a terrain height field, with its own repulsion.

use nalgebra::{Matrix3, Vector3};

use crate::bounds::Bounds;
use crate::error::{FieldError, finite};
use crate::params::{Proximity, Repulsion};
use crate::terrain::{HeightGrid, Terrain};

#[derive(Debug, Clone)]
enum Surface {
    Plane(f64),
    Terrain(Box<Terrain>),
}

/// The ground: the half-space `z >= h` or a terrain height field, with its own repulsion.
/// No planned point may go below it.
#[derive(Debug, Clone)]
pub struct Ground {
    surface: Surface,
    repulsion: Repulsion,
}

impl Ground {
    /// The half-space `z >= height`: the nearest point of `p` is `(p.x, p.y, height)`, the
    /// force is vertical, and a point below `height` is inside.
    ///
    /// # Errors
    /// [`FieldError::NonFinite`] for a non-finite height.
    pub fn plane(height: f64) -> Result<Self, FieldError> {
        finite("ground height", height)?;
        Ok(Self {
            surface: Surface::Plane(height),
            repulsion: Repulsion::default(),
        })
    }

    /// Terrain from a regular grid of heights (see [`HeightGrid`] for the layout).
    ///
    /// The nearest point is the true nearest point of the triangulated surface (so the force
    /// follows the surface normal, not a vertical drop), found best-first over a min/max
    /// pyramid of the cells. A point is inside when it lies over the grid and below the
    /// surface.
    ///
    /// Beyond the grid's extent there is no ground: [`Ground::height_at`] answers `None`, a
    /// point there is never inside, and its nearest point is the nearest point of the finite
    /// surface (on or near its border), so the repulsion fades out within `d0` of the border.
    /// A scenario's planning space should lie over the grid.
    ///
    /// # Errors
    /// [`FieldError::InvalidGrid`] for fewer than 2 x 2 samples (an empty grid included) or a
    /// height list of the wrong length; [`FieldError::NonFinite`] / [`FieldError::NotPositive`]
    /// for a non-finite value or a cell size that is not `> 0`; [`FieldError::OutOfRange`]
    /// for an origin, a far edge (`origin + cell_size (count - 1)`) or a height beyond
    /// `1e7` m in magnitude (refused, never clamped).
    pub fn height_field(grid: &HeightGrid) -> Result<Self, FieldError> {
        Ok(Self {
            surface: Surface::Terrain(Box::new(Terrain::new(grid)?)),
            repulsion: Repulsion::default(),
        })
    }

    /// The same ground with other repulsion parameters (validated by [`crate::Field::new`]).
    #[must_use]
    pub fn with_repulsion(mut self, repulsion: Repulsion) -> Self {
        self.repulsion = repulsion;
        self
    }

    /// The repulsion parameters.
    pub fn repulsion(&self) -> &Repulsion {
        &self.repulsion
    }

    /// Whether this is a height field (else a plane).
    pub fn is_terrain(&self) -> bool {
        matches!(self.surface, Surface::Terrain(_))
    }

    /// The bounding box of a terrain's surface (`None` for a plane, which is unbounded).
    pub fn bounds(&self) -> Option<Bounds> {
        match &self.surface {
            Surface::Plane(_) => None,
            Surface::Terrain(t) => Some(t.bounds()),
        }
    }

    /// The ground's height at `(x, y)`: the plane's height everywhere, the terrain's height
    /// over the grid and `None` beyond it.
    pub fn height_at(&self, x: f64, y: f64) -> Option<f64> {
        match &self.surface {
            Surface::Plane(h) => Some(*h),
            Surface::Terrain(t) => t.height_at(x, y),
        }
    }

    /// The nearest-point relation of `p` to the ground.
    pub fn proximity(&self, p: &Vector3<f64>) -> Proximity {
        match &self.surface {
            Surface::Plane(h) => plane_proximity(*h, p),
            Surface::Terrain(t) => t.proximity(p),
        }
    }

    /// The nearest-point relation if `p` is within `max_dist` of the ground or below it.
    pub(crate) fn proximity_within(&self, p: &Vector3<f64>, max_dist: f64) -> Option<Proximity> {
        match &self.surface {
            Surface::Plane(h) => {
                let prox = plane_proximity(*h, p);
                (prox.signed_distance <= max_dist).then_some(prox)
            }
            Surface::Terrain(t) => t.proximity_within(p, max_dist),
        }
    }
}

fn plane_proximity(h: f64, p: &Vector3<f64>) -> Proximity {
    let sd = p.z - h;
    Proximity {
        point: Vector3::new(p.x, p.y, h),
        signed_distance: sd,
        inside: sd < 0.0,
        normal: Vector3::z(),
        normal_jacobian: Matrix3::zeros(),
    }
}
