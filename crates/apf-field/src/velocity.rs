//! The velocity-aware repulsion, after Ge & Cui, "Dynamic motion planning for mobile robots
//! using potential field method", Autonomous Robots 13, 2002 (docs/method.md, "A world that
//! moves").
//!
//! Ge & Cui add to the repulsion of a moving obstacle a term in the relative velocity of the
//! robot towards it, so that an obstacle closing in pushes harder than one moving away. Here,
//! with `n` the unit direction of the paper's repulsion (from the obstacle's nearest point to
//! the UAV), `w` the obstacle's velocity and `v` the UAV's, the approach speed is
//! `s = (w - v)' n` (positive when the gap closes) and the term is
//!
//! ```text
//! F_v = k_v max(0, s) g(d) n,     g(d) = |F_c| = eps l exp(-l d) (d <= d0; eps l inside)
//! ```
//!
//! the paper's force scaled by `k_v s`: zero beyond `d0`, when the gap opens or stays, and for
//! a UAV at rest beside a static obstacle. It is continuous (its derivatives jump where
//! `s = 0`, like those of the paper's term at `d0`). Its derivatives, where `s > 0`:
//!
//! ```text
//! dF_v/dv = -k_v g n n'
//! dF_v/dp = k_v (s dF_c/dp + F_c (dn/dp (w - v))')     (dn/dp symmetric)
//! ```
//!
//! `k_v` (s/m) is the term's gain: at an approach speed of `1/k_v` the term equals the
//! paper's force.

use nalgebra::{Matrix3, Vector3};

use crate::error::{FieldError, non_negative};
use crate::params::{Proximity, Repulsion};

/// The velocity-aware repulsion `F_v = k_v max(0, (w - v)' n) |F_c| n` (module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityRepulsion {
    /// `k_v` (s/m): finite and `>= 0`; at an approach speed of `1/k_v` the term equals the
    /// paper's repulsion.
    pub gain: f64,
}

/// The velocity-aware repulsion's acceleration at one state and its derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityTerm {
    /// `sum F_v / m` (m/s^2).
    pub acceleration: Vector3<f64>,
    /// Its derivative in the position (1/s^2).
    pub d_position: Matrix3<f64>,
    /// Its derivative in the UAV's velocity (1/s).
    pub d_velocity: Matrix3<f64>,
}

impl VelocityTerm {
    /// No term.
    pub fn zero() -> Self {
        Self {
            acceleration: Vector3::zeros(),
            d_position: Matrix3::zeros(),
            d_velocity: Matrix3::zeros(),
        }
    }
}

impl VelocityRepulsion {
    /// The term with gain `k_v` (s/m).
    ///
    /// # Errors
    /// A gain that is not finite and `>= 0`.
    pub fn new(gain: f64) -> Result<Self, FieldError> {
        let vr = Self { gain };
        vr.validate()?;
        Ok(vr)
    }

    /// Checks the gain.
    ///
    /// # Errors
    /// As [`VelocityRepulsion::new`].
    pub fn validate(&self) -> Result<(), FieldError> {
        non_negative("velocity repulsion gain", self.gain)
    }

    /// The approach speed `s = (w - v)' n` and the paper's magnitude `g`.
    fn parts(rep: &Repulsion, prox: &Proximity, v: &Vector3<f64>, w: &Vector3<f64>) -> (f64, f64) {
        ((w - v).dot(&prox.normal), rep.magnitude(prox))
    }

    /// `F_v` (N) of one obstacle of repulsion `rep` at the relation `prox`, the UAV moving at
    /// `v` and the obstacle at `w`.
    pub(crate) fn force(
        self,
        rep: &Repulsion,
        prox: &Proximity,
        v: &Vector3<f64>,
        w: &Vector3<f64>,
    ) -> Vector3<f64> {
        let (s, g) = Self::parts(rep, prox, v, w);
        if s > 0.0 && g > 0.0 {
            prox.normal * (self.gain * s * g)
        } else {
            Vector3::zeros()
        }
    }

    /// `F_v` (N) and its derivatives in `p` and `v` (module doc); `prox` must carry its
    /// `normal_jacobian`.
    pub(crate) fn term(
        self,
        rep: &Repulsion,
        prox: &Proximity,
        v: &Vector3<f64>,
        w: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3<f64>, Matrix3<f64>) {
        let (s, g) = Self::parts(rep, prox, v, w);
        if !(s > 0.0 && g > 0.0) {
            return (Vector3::zeros(), Matrix3::zeros(), Matrix3::zeros());
        }
        let n = prox.normal;
        let fc = n * g;
        let grad_s = prox.normal_jacobian * (w - v);
        let d_p = (rep.force_jacobian(prox) * s + fc * grad_s.transpose()) * self.gain;
        let d_v = n * n.transpose() * (-self.gain * g);
        (fc * (self.gain * s), d_p, d_v)
    }
}
