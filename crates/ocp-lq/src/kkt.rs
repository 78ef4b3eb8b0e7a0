//! The KKT residuals and the cost of an iterate.

use nalgebra::{DVector, DefaultAllocator, Dim, U1};

use crate::linalg::{gemv_n, gemv_t};
use crate::memory::grow;
use crate::solver::{Mat, Vect};
use crate::{LqAllocator, Problem, Residuals, sets};

/// Which multipliers of the input constraint enter the residuals.
pub(crate) enum InputMultipliers<'a, NU: Dim>
where
    DefaultAllocator: nalgebra::allocator::Allocator<NU>,
{
    /// None: an exact or a clipped solve (zero multipliers, no complementarity).
    Zero,
    /// The interior point's slacks `s` and multipliers `z` (`m` per stage); the stationarity
    /// residuals `r_d(k)` are written to `rd`.
    InteriorPoint {
        /// Slacks, at least `N m`.
        s: &'a [f64],
        /// Multipliers, at least `N m`.
        z: &'a [f64],
        /// `r_d(k)`, `N` entries.
        rd: &'a mut [Vect<NU>],
    },
}

/// The KKT residuals and the scale of the stationarity residual (its largest term).
pub(crate) struct Kkt {
    /// The residuals.
    pub(crate) residuals: Residuals,
    /// The largest term of the stationarity residual, for a relative test.
    pub(crate) stationarity_scale: f64,
}

/// The costates and temporaries of the residuals.
#[derive(Debug, Clone)]
pub(crate) struct KktWorkspace<NX: Dim, NU: Dim>
where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    /// Costates `lambda(k)`, `k = 0..=N` (a scratch list of `N + 1` state vectors between
    /// evaluations).
    pub(crate) lam: Vec<Vect<NX>>,
    tu: Vect<NU>,
    tu2: Vect<NU>,
}

impl<NX: Dim, NU: Dim> KktWorkspace<NX, NU>
where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    /// Empty costates and sized temporaries.
    pub(crate) fn new(nu: NU) -> Self {
        Self {
            lam: Vec::new(),
            tu: Vect::zeros_generic(nu, U1),
            tu2: Vect::zeros_generic(nu, U1),
        }
    }

    /// Grows the costates to `n` stages.
    pub(crate) fn reserve(&mut self, nx: NX, n: usize) {
        grow(&mut self.lam, n + 1, || Vect::zeros_generic(nx, U1));
    }

    /// The heap bytes the buffers hold.
    #[cfg(test)]
    pub(crate) fn held_bytes(&self) -> usize {
        use crate::memory::{heap_bytes, list_bytes};
        list_bytes(&self.lam, self.lam.capacity()) + heap_bytes(&self.tu) + heap_bytes(&self.tu2)
    }

    /// KKT residuals of `(x, u)` with terminal multiplier `nu` and the input multipliers
    /// `inputs`.
    pub(crate) fn residuals(
        &mut self,
        problem: &Problem<NX, NU>,
        (x, u): (&[Vect<NX>], &[Vect<NU>]),
        nu: &DVector<f64>,
        mut inputs: InputMultipliers<'_, NU>,
    ) -> Kkt {
        let n = problem.horizon;
        // lambda(N) = Q_N x(N) + q_N + C' nu
        let lam = &mut self.lam;
        lam[n].copy_from(&problem.terminal.q_lin);
        gemv_n(&mut lam[n], &problem.terminal.q, &x[n], true);
        let mut terminal = 0.0_f64;
        if let Some(eq) = &problem.terminal.equality {
            lam[n].gemv_tr(1.0, &eq.c, nu, 1.0);
            for i in 0..eq.c.nrows() {
                let v = eq.c.row(i).tr_dot(&x[n]) - eq.d[i];
                terminal = nan_max(terminal, v.abs());
            }
        }
        let mut stationarity = 0.0_f64;
        let mut scale = 0.0_f64;
        let set = sets::of(&problem.input_constraint);
        let m = set
            .as_ref()
            .map_or(0, |s| s.rows(u.first().map_or(0, Vect::nrows)));
        for k in (0..n).rev() {
            let st = problem.stage(k);
            // r_d = R u + S'x + r + B' lambda(k+1) (+ G'z)
            let t = &mut self.tu;
            t.copy_from(&st.r_lin);
            gemv_n(t, &st.r, &u[k], true);
            gemv_t(t, &st.s, &x[k], true);
            scale = scale.max(t.amax());
            gemv_t(&mut self.tu2, &st.b, &lam[k + 1], false);
            scale = scale.max(self.tu2.amax());
            *t += &self.tu2;
            if let (InputMultipliers::InteriorPoint { z, .. }, Some(set)) = (&inputs, &set) {
                set.add_gradient(&u[k], &z[k * m..(k + 1) * m], t);
            }
            stationarity = t.iter().fold(stationarity, |m, v| nan_max(m, v.abs()));
            if let InputMultipliers::InteriorPoint { rd, .. } = &mut inputs {
                rd[k].copy_from(t);
            }
            // lambda(k) = Q x + S u + q + A' lambda(k+1)
            let (head, tail) = lam.split_at_mut(k + 1);
            let lk = &mut head[k];
            lk.copy_from(&st.q_lin);
            gemv_n(lk, &st.q, &x[k], true);
            gemv_n(lk, &st.s, &u[k], true);
            gemv_t(lk, &st.a, &tail[0], true);
        }
        let input_violation = sets::violation(&problem.input_constraint, u);
        let complementarity = match inputs {
            InputMultipliers::InteriorPoint { s, z, .. } => s[..n * m]
                .iter()
                .zip(&z[..n * m])
                .fold(0.0_f64, |a, (s, z)| nan_max(a, (s * z).abs())),
            InputMultipliers::Zero => 0.0,
        };
        Kkt {
            residuals: Residuals {
                stationarity,
                terminal,
                input_violation,
                complementarity,
            },
            stationarity_scale: scale,
        }
    }
}

/// `max(a, b)` that keeps a NaN (`f64::max` drops it), so that a residual of a non-finite
/// iterate is NaN and never passes a tolerance test.
pub(crate) fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// The cost `J(x, u)` of the problem.
pub(crate) fn cost<NX: Dim, NU: Dim>(
    problem: &Problem<NX, NU>,
    x: &[Vect<NX>],
    u: &[Vect<NU>],
) -> f64
where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    let n = problem.horizon;
    let mut j = 0.0;
    for k in 0..n {
        let st = problem.stage(k);
        let (xk, uk) = (&x[k], &u[k]);
        j += 0.5 * bilinear(xk, &st.q, xk)
            + bilinear(xk, &st.s, uk)
            + 0.5 * bilinear(uk, &st.r, uk)
            + st.q_lin.dot(xk)
            + st.r_lin.dot(uk);
    }
    let t = &problem.terminal;
    j + 0.5 * bilinear(&x[n], &t.q, &x[n]) + t.q_lin.dot(&x[n])
}

/// `a' M b` without temporaries.
fn bilinear<R: Dim, C: Dim>(a: &Vect<R>, m: &Mat<R, C>, b: &Vect<C>) -> f64
where
    DefaultAllocator: nalgebra::allocator::Allocator<R, C>
        + nalgebra::allocator::Allocator<R>
        + nalgebra::allocator::Allocator<C>,
{
    let nr = m.nrows();
    let a = a.as_slice();
    m.as_slice()
        .chunks_exact(nr)
        .zip(b.as_slice())
        .map(|(col, bj)| col.iter().zip(a).map(|(x, y)| x * y).sum::<f64>() * bj)
        .sum()
}
