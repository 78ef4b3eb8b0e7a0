//! Field parameters and the repulsion law of one obstacle (docs/method.md section 1, eq. 3-4).

use nalgebra::{Matrix3, Vector3};

use crate::error::{FieldError, non_negative, positive};

/// Repulsion parameters of one obstacle or of the ground: `eps`, `l`, `d0` of eq. 3-4.
///
/// Potential `U = eps * exp(-l d)` for `0 <= d <= d0` (else 0), force
/// `F_c = eps * l * exp(-l d) * n` with `n` the unit vector from the nearest point of the
/// obstacle to the UAV (pointing away from the obstacle), `d` the distance to that point.
/// Inside the obstacle the force is `eps * l` towards the nearest boundary point (the
/// maximal magnitude), and the potential is continued as `eps * (1 + l * depth)` so that the
/// force stays minus its gradient there. The force jumps from `eps l exp(-l d0)` to 0 at `d0`:
/// that is the paper's field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Repulsion {
    /// `eps`, the potential at the obstacle's surface (J, i.e. N m). Default 30, the scenario
    /// files' default. Must be finite and `>= 0`.
    pub epsilon: f64,
    /// `l`, the decay rate of the potential (1/m). Default 0.1. Must be finite and `>= 0`.
    pub decay: f64,
    /// `d0`, the safety distance beyond which the obstacle exerts no force (m). Default 30.
    /// Must be finite and `> 0`.
    pub safety_distance: f64,
}

impl Default for Repulsion {
    /// `eps = 30`, `l = 0.1 1/m`, `d0 = 30 m`: the defaults of the scenario files (the paper
    /// gives no values). The maximal force is then `eps l = 3 N`, three times the paper's unit
    /// attraction, and `eps l exp(-l d0) = 0.15 N` at the edge of the zone.
    fn default() -> Self {
        Self {
            epsilon: 30.0,
            decay: 0.1,
            safety_distance: 30.0,
        }
    }
}

impl Repulsion {
    /// Validated parameters.
    ///
    /// # Errors
    /// [`FieldError`] when a value is non-finite, `epsilon` or `decay` is negative, or
    /// `safety_distance <= 0`.
    pub fn new(epsilon: f64, decay: f64, safety_distance: f64) -> Result<Self, FieldError> {
        let r = Self {
            epsilon,
            decay,
            safety_distance,
        };
        r.validate()?;
        Ok(r)
    }

    /// Checks the invariants listed on the fields.
    ///
    /// # Errors
    /// As [`Repulsion::new`].
    pub fn validate(&self) -> Result<(), FieldError> {
        non_negative("repulsion epsilon", self.epsilon)?;
        non_negative("repulsion decay", self.decay)?;
        positive("repulsion safety_distance", self.safety_distance)
    }

    /// `eps * l`: the largest magnitude this repulsion can reach (the appendix bound term).
    pub fn max_force(&self) -> f64 {
        self.epsilon * self.decay
    }

    /// The magnitude `|F_c|` at a nearest-point relation: `eps l` inside or on the surface,
    /// `eps l exp(-l d)` for `0 < d <= d0`, 0 beyond `d0`.
    pub fn magnitude(&self, prox: &Proximity) -> f64 {
        let d = prox.signed_distance;
        if prox.inside || d <= 0.0 {
            self.max_force()
        } else if d <= self.safety_distance {
            self.max_force() * (-self.decay * d).exp()
        } else {
            0.0
        }
    }

    /// The repulsive force `F_c` (N), eq. 4 with the sign of the gradient: `magnitude * n`.
    pub fn force(&self, prox: &Proximity) -> Vector3<f64> {
        prox.normal * self.magnitude(prox)
    }

    /// The repulsive potential (J): `eps (1 + l depth)` inside, `eps exp(-l d)` for
    /// `0 <= d <= d0`, 0 beyond.
    pub fn potential(&self, prox: &Proximity) -> f64 {
        let d = prox.signed_distance;
        if prox.inside || d <= 0.0 {
            self.epsilon * (1.0 + self.decay * (-d).max(0.0))
        } else if d <= self.safety_distance {
            self.epsilon * (-self.decay * d).exp()
        } else {
            0.0
        }
    }

    /// The Jacobian `dF_c/dp` (N/m).
    ///
    /// Outside, within `d0`: with `g(d) = eps l exp(-l d)`, `grad d = n`,
    /// `dF_c/dp = g'(d) n n' + g(d) dn/dp = g(d) (dn/dp - l n n')`.
    /// Inside: `eps l dn/dp`. Beyond `d0`: 0. The jump at `d0` (a Dirac in the exact
    /// derivative) is not represented.
    pub fn force_jacobian(&self, prox: &Proximity) -> Matrix3<f64> {
        let d = prox.signed_distance;
        if prox.inside || d <= 0.0 {
            prox.normal_jacobian * self.max_force()
        } else if d <= self.safety_distance {
            let g = self.max_force() * (-self.decay * d).exp();
            (prox.normal_jacobian - prox.normal * prox.normal.transpose() * self.decay) * g
        } else {
            Matrix3::zeros()
        }
    }
}

/// The parameters of the field that are not per obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldParams {
    /// `k_a`, the attraction gain (N): `|F_y| = k_a` everywhere but at the target. The paper
    /// uses 1. Must be finite and `>= 0`.
    pub attraction_gain: f64,
    /// `mu`, the damping coefficient (N s/m) of `F_z = -mu v`. Must be finite and `>= 0`.
    pub damping: f64,
    /// `m`, the mass of the UAV (kg). The paper uses 1. Must be finite and `> 0`.
    pub mass: f64,
}

impl Default for FieldParams {
    /// `k_a = 1 N`, `mu = 0.2 N s/m`, `m = 1 kg` (the scenario files' defaults).
    fn default() -> Self {
        Self {
            attraction_gain: 1.0,
            damping: 0.2,
            mass: 1.0,
        }
    }
}

impl FieldParams {
    /// Checks the invariants listed on the fields.
    ///
    /// # Errors
    /// [`FieldError`] when a value is non-finite, a gain negative or the mass not positive.
    pub fn validate(&self) -> Result<(), FieldError> {
        non_negative("attraction_gain", self.attraction_gain)?;
        non_negative("damping", self.damping)?;
        positive("mass", self.mass)
    }
}

/// The nearest-point relation between a position and one obstacle (or the ground).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Proximity {
    /// The nearest point of the obstacle's boundary (world frame, m).
    pub point: Vector3<f64>,
    /// The distance to `point`, negative inside the obstacle (m).
    pub signed_distance: f64,
    /// Whether the position is strictly inside the solid (a point on the surface is not).
    pub inside: bool,
    /// The unit direction of the repulsive force: from `point` to the position outside, from
    /// the position to `point` inside (the way out). On the surface, the outward normal there.
    pub normal: Vector3<f64>,
    /// `dn/dp`, the derivative of `normal` with respect to the position (1/m): 0 on a flat
    /// face, `(I - n n' - t t')/d` beside an edge of tangent `t`, `(I - n n')/d` beside a
    /// vertex, `(I - n n')/|p - c|` around a ball of centre `c`, and so on. It is the Hessian
    /// of the distance function outside.
    pub normal_jacobian: Matrix3<f64>,
}

/// `a a'`.
pub(crate) fn outer(a: &Vector3<f64>) -> Matrix3<f64> {
    a * a.transpose()
}

/// `dm/dp` for the unit vector `m = (p - p~)/d` from the nearest point `p~` of a triangle
/// `(a, b, c)` at distance `d`, by the feature `p~` lies on: 0 on the face, `(I - m m' - t t')/d`
/// on an edge of tangent `t`, `(I - m m')/d` at a vertex.
pub(crate) fn triangle_normal_jacobian(
    location: &parry3d_f64::shape::TrianglePointLocation,
    [a, b, c]: [Vector3<f64>; 3],
    m: &Vector3<f64>,
    d: f64,
) -> Matrix3<f64> {
    use parry3d_f64::shape::TrianglePointLocation as Loc;
    match location {
        Loc::OnFace(..) | Loc::OnSolid => Matrix3::zeros(),
        Loc::OnEdge(i, _) => {
            let t = match i {
                0 => b - a,
                1 => c - b,
                _ => c - a,
            }
            .normalize();
            (Matrix3::identity() - outer(m) - outer(&t)) / d
        }
        Loc::OnVertex(_) => (Matrix3::identity() - outer(m)) / d,
    }
}
