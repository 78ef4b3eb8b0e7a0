//! The repulsion law: the paper's, or the goal-aware repulsion of Ge & Cui (docs/method.md 1.1).

use nalgebra::{Matrix3, Vector3};

use crate::error::{FieldError, finite};
use crate::params::{Proximity, Repulsion};

/// How each obstacle's repulsion is formed from its [`Repulsion`] parameters.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum RepulsionLaw {
    /// The paper's repulsion (eq. 3-4): potential `U(d)`, force `F_c = -grad U`. The default.
    #[default]
    Paper,
    /// The goal-aware repulsion of Ge & Cui, "New potential functions for mobile robot path
    /// planning", IEEE T-RA 16(5), 2000: the potential `s U` with the goal factor
    /// `s = min(1, rho / d0)^n`, `rho = |p - p_t|` the distance to the target and `d0` the
    /// obstacle's safety distance. The factor is 1 farther than `d0` from the target (the
    /// paper's field there) and 0 at the target, so the target is an equilibrium with zero
    /// repulsion even beside an obstacle. Force `-grad (s U) = s F_c - U grad s`: the paper's
    /// force scaled, plus a term along the target direction.
    GoalAware {
        /// `n`, the power of the goal factor. Must be finite and `>= 1`; 2 by default
        /// ([`RepulsionLaw::GOAL_POWER`]).
        power: f64,
    },
}

impl RepulsionLaw {
    /// The default power `n = 2` of the goal-aware law: the factor is smooth at the target
    /// (its Hessian `2 I / d0^2` is finite there), so the Jacobian is bounded near it.
    pub const GOAL_POWER: f64 = 2.0;

    /// The goal-aware law with power `n`.
    ///
    /// # Errors
    /// [`FieldError`] unless `n` is finite and `>= 1` (below 1 the repulsion's pull
    /// towards the target grows without bound near it).
    pub fn goal_aware(power: f64) -> Result<Self, FieldError> {
        let law = RepulsionLaw::GoalAware { power };
        law.validate()?;
        Ok(law)
    }

    /// Checks the power of a goal-aware law.
    ///
    /// # Errors
    /// As [`RepulsionLaw::goal_aware`].
    pub fn validate(&self) -> Result<(), FieldError> {
        match *self {
            RepulsionLaw::Paper => Ok(()),
            RepulsionLaw::GoalAware { power } => {
                finite("goal_power", power)?;
                if power >= 1.0 {
                    Ok(())
                } else {
                    Err(FieldError::BelowMinimum {
                        what: "goal_power",
                        value: power,
                        minimum: 1.0,
                    })
                }
            }
        }
    }

    /// This law if it is goal-aware, else the goal-aware law with the default power.
    #[must_use]
    pub fn to_goal_aware(self) -> Self {
        match self {
            RepulsionLaw::Paper => RepulsionLaw::GoalAware {
                power: Self::GOAL_POWER,
            },
            law @ RepulsionLaw::GoalAware { .. } => law,
        }
    }

    /// A short description: `paper` or `goal-aware (n = 2)`.
    pub fn describe(&self) -> String {
        match self {
            RepulsionLaw::Paper => "paper".to_owned(),
            RepulsionLaw::GoalAware { power } => format!("goal-aware (n = {power})"),
        }
    }
}

/// The goal factor `s = min(1, rho/R)^n` at `e = p - p_t`, its gradient and Hessian:
/// `grad s = (n s / rho^2) e`, `H = (n s / rho^2) (I + (n - 2) u u')` with `u = e/rho`,
/// for `rho < R`; 1, 0, 0 beyond. At the target `s = 0`, `grad s = 0` and `H = 2 I / R^2` for
/// `n = 2`, 0 for `n > 2` (the limits), 0 for `1 <= n < 2` (where it is unbounded).
struct GoalFactor {
    s: f64,
    grad: Vector3<f64>,
    hessian: Matrix3<f64>,
}

fn goal_factor(power: f64, radius: f64, e: &Vector3<f64>) -> GoalFactor {
    let rho = e.norm();
    if rho >= radius {
        return GoalFactor {
            s: 1.0,
            grad: Vector3::zeros(),
            hessian: Matrix3::zeros(),
        };
    }
    if rho == 0.0 {
        // The limit of `n rho^(n-2) / R^n`: exactly `n = 2` has a finite non-zero one.
        #[allow(clippy::float_cmp)]
        let h = if power == 2.0 {
            2.0 / (radius * radius)
        } else {
            0.0
        };
        return GoalFactor {
            s: 0.0,
            grad: Vector3::zeros(),
            hessian: Matrix3::identity() * h,
        };
    }
    let s = (rho / radius).powf(power);
    let c = power * s / (rho * rho);
    let u = e / rho;
    GoalFactor {
        s,
        grad: e * c,
        hessian: (Matrix3::identity() + u * u.transpose() * (power - 2.0)) * c,
    }
}

/// One obstacle's force (N) and, when `jacobian`, its Jacobian (N/m) at `p` under `law`.
///
/// Goal-aware: `F = s F_c - U grad s` and
/// `dF/dp = s dF_c/dp + F_c grad s' + grad s F_c' - U H` (from `grad U = -F_c`).
pub(crate) fn repulsion_term(
    law: RepulsionLaw,
    target: &Vector3<f64>,
    p: &Vector3<f64>,
    rep: &Repulsion,
    prox: &Proximity,
    jacobian: bool,
) -> (Vector3<f64>, Matrix3<f64>) {
    let f = rep.force(prox);
    let j = if jacobian {
        rep.force_jacobian(prox)
    } else {
        Matrix3::zeros()
    };
    match law {
        RepulsionLaw::Paper => (f, j),
        RepulsionLaw::GoalAware { power } => {
            let g = goal_factor(power, rep.safety_distance, &(p - target));
            let u = rep.potential(prox);
            let force = f * g.s - g.grad * u;
            let jac = if jacobian {
                j * g.s + f * g.grad.transpose() + g.grad * f.transpose() - g.hessian * u
            } else {
                Matrix3::zeros()
            };
            (force, jac)
        }
    }
}

/// One obstacle's potential (J) at `p` under `law`: `U`, or `s U` goal-aware.
pub(crate) fn repulsion_potential(
    law: RepulsionLaw,
    target: &Vector3<f64>,
    p: &Vector3<f64>,
    rep: &Repulsion,
    prox: &Proximity,
) -> f64 {
    let u = rep.potential(prox);
    match law {
        RepulsionLaw::Paper => u,
        RepulsionLaw::GoalAware { power } => {
            goal_factor(power, rep.safety_distance, &(p - target)).s * u
        }
    }
}
