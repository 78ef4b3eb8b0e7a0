//! The box `lower <= u <= upper`: `2 nu` rows `g = [lower - u; u - upper]`.

use nalgebra::{DefaultAllocator, Dim, allocator::Allocator};

use super::InputSet;
use crate::solver::{Mat, Vect};

/// `lower <= u <= upper` componentwise; rows `i` (lower bounds) then `nu + i` (upper bounds).
pub(crate) struct BoxSet<'a, NU: Dim>
where
    DefaultAllocator: Allocator<NU>,
{
    /// Lower bounds.
    pub(crate) lower: &'a Vect<NU>,
    /// Upper bounds.
    pub(crate) upper: &'a Vect<NU>,
}

impl<NU: Dim> InputSet<NU> for BoxSet<'_, NU>
where
    DefaultAllocator: Allocator<NU> + Allocator<NU, NU>,
{
    fn rows(&self, nu: usize) -> usize {
        2 * nu
    }

    fn values(&self, u: &Vect<NU>, out: &mut [f64]) {
        let nu = u.nrows();
        for i in 0..nu {
            out[i] = self.lower[i] - u[i];
            out[nu + i] = u[i] - self.upper[i];
        }
    }

    fn add_gradient(&self, u: &Vect<NU>, z: &[f64], t: &mut Vect<NU>) {
        let nu = u.nrows();
        for i in 0..nu {
            t[i] += z[nu + i] - z[i];
        }
    }

    fn jacobian_row_dot(&self, u: &Vect<NU>, du: &Vect<NU>, j: usize) -> f64 {
        let nu = u.nrows();
        if j < nu { -du[j] } else { du[j - nu] }
    }

    fn barrier_hessian(&self, u: &Vect<NU>, s: &[f64], z: &[f64], h: &mut Mat<NU, NU>) {
        h.fill(0.0);
        let nu = u.nrows();
        for i in 0..nu {
            h[(i, i)] = z[i] / s[i] + z[nu + i] / s[nu + i];
        }
    }

    fn add_newton_term(
        &self,
        u: &Vect<NU>,
        (s, z): (&[f64], &[f64]),
        (rc, rp): (&[f64], &[f64]),
        rb: &mut Vect<NU>,
    ) {
        let nu = u.nrows();
        for i in 0..nu {
            let (il, iu) = (i, nu + i);
            let wl = (rc[il] + z[il] * rp[il]) / s[il];
            let wu = (rc[iu] + z[iu] * rp[iu]) / s[iu];
            rb[i] += wu - wl;
        }
    }

    fn violation(&self, acc: f64, u: &Vect<NU>) -> f64 {
        let mut v = acc;
        for i in 0..u.nrows() {
            v = v.max(self.lower[i] - u[i]).max(u[i] - self.upper[i]);
        }
        v
    }

    fn value_scale(&self) -> f64 {
        0.0
    }

    fn project(&self, u: &mut Vect<NU>) {
        for i in 0..u.nrows() {
            u[i] = u[i].clamp(self.lower[i], self.upper[i]);
        }
    }

    fn pull_inside(&self, u: &mut Vect<NU>, shrink: f64) {
        for i in 0..u.nrows() {
            let c = 0.5 * (self.lower[i] + self.upper[i]);
            let h = 0.5 * (self.upper[i] - self.lower[i]) * shrink;
            u[i] = u[i].clamp(c - h, c + h);
        }
    }

    fn centre(&self, u: &mut Vect<NU>) {
        u.copy_from(self.lower);
        *u += self.upper;
        *u *= 0.5;
    }

    fn support(&self, a: &Vect<NU>) -> (f64, f64) {
        let (mut lo, mut hi) = (0.0, 0.0);
        for i in 0..a.nrows() {
            let (p, q) = (a[i] * self.lower[i], a[i] * self.upper[i]);
            lo += p.min(q);
            hi += p.max(q);
        }
        (lo, hi)
    }
}
