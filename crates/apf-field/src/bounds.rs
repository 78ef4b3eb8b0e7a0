//! Axis-aligned bounding boxes in the world frame.

use nalgebra::Vector3;

/// An axis-aligned bounding box in the world frame (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// The corner with the smallest coordinates.
    pub min: Vector3<f64>,
    /// The corner with the largest coordinates.
    pub max: Vector3<f64>,
}

impl Bounds {
    /// The smallest box holding both.
    #[must_use]
    pub fn union(&self, other: &Bounds) -> Bounds {
        Bounds {
            min: self.min.inf(&other.min),
            max: self.max.sup(&other.max),
        }
    }

    /// The box grown by `margin` on every side.
    #[must_use]
    pub fn inflated(&self, margin: f64) -> Bounds {
        let m = Vector3::repeat(margin);
        Bounds {
            min: self.min - m,
            max: self.max + m,
        }
    }

    /// Whether `p` lies in the closed box.
    pub fn contains(&self, p: &Vector3<f64>) -> bool {
        (0..3).all(|k| p[k] >= self.min[k] && p[k] <= self.max[k])
    }

    /// The smallest box holding every point of `points` (`None` for no points).
    pub(crate) fn of_points(points: &[Vector3<f64>]) -> Option<Bounds> {
        let first = points.first()?;
        Some(points.iter().fold(
            Bounds {
                min: *first,
                max: *first,
            },
            |b, p| b.union(&Bounds { min: *p, max: *p }),
        ))
    }
}
