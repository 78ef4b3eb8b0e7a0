//! The ball `|u| <= radius`: one smooth row `g = 1/2 (|u|^2 - radius^2)` (equivalent to the
//! second-order cone `(radius, u) in SOC`).

use nalgebra::{DefaultAllocator, Dim, allocator::Allocator};

use super::InputSet;
use crate::solver::{Mat, Vect};

/// `|u| <= radius` (Euclidean norm).
pub(crate) struct BallSet {
    /// The radius, positive.
    pub(crate) radius: f64,
}

impl<NU: Dim> InputSet<NU> for BallSet
where
    DefaultAllocator: Allocator<NU> + Allocator<NU, NU>,
{
    fn rows(&self, _nu: usize) -> usize {
        1
    }

    fn values(&self, u: &Vect<NU>, out: &mut [f64]) {
        out[0] = 0.5 * (u.norm_squared() - self.radius * self.radius);
    }

    fn add_gradient(&self, u: &Vect<NU>, z: &[f64], t: &mut Vect<NU>) {
        t.axpy(z[0], u, 1.0);
    }

    fn jacobian_row_dot(&self, u: &Vect<NU>, du: &Vect<NU>, _j: usize) -> f64 {
        let mut d = 0.0;
        for i in 0..u.nrows() {
            d += u[i] * du[i];
        }
        d
    }

    /// `H_b = z I + (z/s) u u'`.
    fn barrier_hessian(&self, u: &Vect<NU>, s: &[f64], z: &[f64], h: &mut Mat<NU, NU>) {
        h.fill(0.0);
        let nu = u.nrows();
        let w = z[0] / s[0];
        for j in 0..nu {
            for i in 0..nu {
                h[(i, j)] = w * u[i] * u[j];
            }
            h[(j, j)] += z[0];
        }
    }

    fn add_newton_term(
        &self,
        u: &Vect<NU>,
        (s, z): (&[f64], &[f64]),
        (rc, rp): (&[f64], &[f64]),
        rb: &mut Vect<NU>,
    ) {
        let w = (rc[0] + z[0] * rp[0]) / s[0];
        rb.axpy(w, u, 1.0);
    }

    fn violation(&self, acc: f64, u: &Vect<NU>) -> f64 {
        acc.max(u.norm() - self.radius)
    }

    fn value_scale(&self) -> f64 {
        self.radius * self.radius
    }

    fn project(&self, u: &mut Vect<NU>) {
        let nrm = u.norm();
        if nrm > self.radius {
            *u *= self.radius / nrm;
        }
    }

    fn pull_inside(&self, u: &mut Vect<NU>, shrink: f64) {
        let nrm = u.norm();
        if nrm > shrink * self.radius {
            *u *= shrink * self.radius / nrm;
        }
    }

    fn centre(&self, u: &mut Vect<NU>) {
        u.fill(0.0);
    }

    fn support(&self, a: &Vect<NU>) -> (f64, f64) {
        let v = self.radius * a.norm();
        (-v, v)
    }
}
