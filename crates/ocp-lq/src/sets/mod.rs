//! The input sets `u(k) in U` of the interior-point method, one file per set behind the
//! [`InputSet`] trait.
//!
//! A set is written as `m` smooth convex rows `g(u) <= 0`; the interior-point method, the
//! KKT residuals, the clipping heuristic and the infeasibility certificate use it only
//! through this trait. A new set is a new file implementing [`InputSet`], a variant of
//! [`InputConstraint`] and of [`AnySet`], and one arm in [`of`], in `AnySet`'s `Deref` and
//! in the solver's dispatch to the interior point (which is generic over the set, so that
//! its per-stage loops call the set's methods statically).

use std::ops::Deref;

use nalgebra::{DefaultAllocator, Dim, allocator::Allocator};

use crate::InputConstraint;
use crate::solver::{Mat, Vect};

mod ball;
mod bounds;

pub(crate) use ball::BallSet;
pub(crate) use bounds::BoxSet;

/// An input set `U = { u : g(u) <= 0 }` with `m` rows `g_i`, convex and smooth.
///
/// `G(u)` is the Jacobian of `g` (`m x nu`). Every method works on one stage; slices of
/// slacks `s`, multipliers `z` and residuals hold that stage's `m` entries.
pub(crate) trait InputSet<NU: Dim>
where
    DefaultAllocator: Allocator<NU> + Allocator<NU, NU>,
{
    /// The number `m` of rows `g_i` for `nu` inputs.
    fn rows(&self, nu: usize) -> usize;

    /// The values `g(u)` into `out` (`m` entries).
    fn values(&self, u: &Vect<NU>, out: &mut [f64]);

    /// `t += G(u)' z`.
    fn add_gradient(&self, u: &Vect<NU>, z: &[f64], t: &mut Vect<NU>);

    /// `(G(u) du)_j`, row `j` of the Jacobian applied to `du`.
    fn jacobian_row_dot(&self, u: &Vect<NU>, du: &Vect<NU>, j: usize) -> f64;

    /// `H_b = sum_i z_i grad^2 g_i + G' diag(z/s) G` into `h`.
    fn barrier_hessian(&self, u: &Vect<NU>, s: &[f64], z: &[f64], h: &mut Mat<NU, NU>);

    /// `rb += G(u)' w` with `w = (r_c + z o r_p) / s`, the barrier's part of the linear term
    /// of the Newton system, from `(s, z)` and `(r_c, r_p)`.
    fn add_newton_term(
        &self,
        u: &Vect<NU>,
        slack_multiplier: (&[f64], &[f64]),
        complementarity_primal: (&[f64], &[f64]),
        rb: &mut Vect<NU>,
    );

    /// The larger of `acc` and the violation `max_i g_i(u)` measured in the units of `u`
    /// (`max(lower - u, u - upper)` for a box, `|u| - radius` for a ball).
    fn violation(&self, acc: f64, u: &Vect<NU>) -> f64;

    /// The scale of the values `g(u)` (zero where they are in the units of `u`), for the
    /// convergence test of the primal residual.
    fn value_scale(&self) -> f64;

    /// Projects `u` on the set.
    fn project(&self, u: &mut Vect<NU>);

    /// Pulls a guess `u` into the set shrunk about its centre by the factor `shrink < 1`.
    fn pull_inside(&self, u: &mut Vect<NU>, shrink: f64);

    /// The centre of the set into `u`.
    fn centre(&self, u: &mut Vect<NU>);

    /// `(min, max)` of `a'u` over the set (its support function at `-a` and `a`).
    fn support(&self, a: &Vect<NU>) -> (f64, f64);
}

/// The input set of an [`InputConstraint`], borrowed from it.
pub(crate) enum AnySet<'a, NU: Dim>
where
    DefaultAllocator: Allocator<NU>,
{
    /// `lower <= u <= upper`.
    Box(BoxSet<'a, NU>),
    /// `|u| <= radius`.
    Ball(BallSet),
}

/// The set of `c`, `None` without a constraint.
pub(crate) fn of<NU: Dim>(c: &InputConstraint<NU>) -> Option<AnySet<'_, NU>>
where
    DefaultAllocator: Allocator<NU>,
{
    match c {
        InputConstraint::None => None,
        InputConstraint::Box { lower, upper } => Some(AnySet::Box(BoxSet { lower, upper })),
        InputConstraint::Ball { radius } => Some(AnySet::Ball(BallSet { radius: *radius })),
    }
}

impl<'a, NU: Dim> Deref for AnySet<'a, NU>
where
    DefaultAllocator: Allocator<NU> + Allocator<NU, NU>,
{
    type Target = dyn InputSet<NU> + 'a;

    fn deref(&self) -> &Self::Target {
        match self {
            AnySet::Box(b) => b,
            AnySet::Ball(b) => b,
        }
    }
}

/// Rows of the input constraint per stage: `2 nu` for a box, 1 for a ball, 0 for none.
pub(crate) fn rows<NU: Dim>(c: &InputConstraint<NU>, nu: usize) -> usize
where
    DefaultAllocator: Allocator<NU> + Allocator<NU, NU>,
{
    of(c).map_or(0, |s| s.rows(nu))
}

/// Largest violation of the input constraint over all stages (zero without one).
pub(crate) fn violation<NU: Dim>(c: &InputConstraint<NU>, u: &[Vect<NU>]) -> f64
where
    DefaultAllocator: Allocator<NU> + Allocator<NU, NU>,
{
    of(c).map_or(0.0, |s| u.iter().fold(0.0_f64, |a, uk| s.violation(a, uk)))
}
