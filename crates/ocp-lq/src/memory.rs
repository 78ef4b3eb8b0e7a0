//! What a [`Solver`] allocates: the documented estimate [`Solver::workspace_bytes`] and the
//! exact growth of its per-stage buffers.

use std::mem::size_of;

use nalgebra::{DefaultAllocator, Dim};

use crate::solver::Mat;
use crate::{LqAllocator, Solver};

impl<NX: Dim, NU: Dim> Solver<NX, NU>
where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    /// An upper bound on the bytes a solver for `nx`, `nu` holds once it has solved problems of
    /// up to `horizon` stages with `terminal_rows` terminal-equality rows, with any input
    /// constraint (counted as a box, the largest: `2 nu` rows per stage).
    ///
    /// Per stage the solver keeps the Riccati factors (`P`, `K`, `K_g`, the Cholesky factor of
    /// `H_uu`, `p`, `k0`), the costates, the interior point's barrier Hessians, step targets,
    /// slacks and multipliers, and the [`Solution`](crate::Solution) (`x`, `u`, gains,
    /// offsets, input multipliers); about `8 (nx^2 + 3 nx nu + 2 nu^2 + 4 nx + 22 nu)` bytes
    /// plus, for runtime ([`Dyn`](nalgebra::Dyn)) sizes, the bookkeeping of one heap
    /// allocation per matrix and vector (about 16 of them). The estimate counts the buffers
    /// exactly (they are grown to the horizon, never doubled) and adds the size of the
    /// solver itself; neither the allocator's own overhead per allocation nor the problem's
    /// stages are included. Saturates at `usize::MAX`.
    ///
    /// ```
    /// use ocp_lq::{Solver, nalgebra::{U3, U6}};
    /// // The planner's sizes for 10^5 stages: 8 (36 + 54 + 18 + 24 + 66) bytes a stage.
    /// let bytes = Solver::<U6, U3>::workspace_bytes(U6, U3, 100_000, 6);
    /// assert!(bytes > 158_000_000 && bytes < 159_000_000);
    /// ```
    pub fn workspace_bytes(nx: NX, nu: NU, horizon: usize, terminal_rows: usize) -> usize {
        let u = nu.value();
        let vx = vect_bytes(nx);
        let vu = vect_bytes(nu);
        let (mxx, mux, muu) = (mat_bytes(nx, nx), mat_bytes(nu, nx), mat_bytes(nu, nu));
        let f64s = size_of::<f64>();
        let m = 2 * u;
        let nc = terminal_rows;
        let n = horizon;
        let n1 = horizon.saturating_add(1);
        // p_mat; p_vec, costates, step targets dx, x.
        let states = [mul(n1, mxx), mul(mul(n1, vx), 4)];
        // K, K_g, the solution's gains; chol, H_b; k0, rb, rd, du, u, offsets; s, z, ds, dz,
        // their affine parts, r_p and the solution's input multipliers.
        let stages = [
            mul(mul(n, mux), 3),
            mul(mul(n, muu), 2),
            mul(mul(n, vu), 6),
            mul(mul(mul(n, m), f64s), 8),
        ];
        // Temporaries (PA, A_cl, Gamma twice; PB; H_ux, B'Gamma; t_x, g, C dx(N); four of
        // nu) and the terminal factors (M and C C', nu, its step, the solution's copy).
        let fixed = [
            4 * mxx + mat_bytes(nx, nu) + 2 * mux + 3 * vx + 4 * vu,
            mul(f64s, mul(2 * nc, nc).saturating_add(3 * nc)),
            size_of::<Self>(),
        ];
        states
            .iter()
            .chain(&stages)
            .chain(&fixed)
            .fold(0_usize, |a, b| a.saturating_add(*b))
    }
}

/// `a b`, saturating.
fn mul(a: usize, b: usize) -> usize {
    a.saturating_mul(b)
}

/// Whether `d` is a runtime size (its data on the heap).
fn dynamic<D: Dim>() -> bool {
    D::try_to_usize().is_none()
}

/// The bytes of one `r x c` matrix: its value, plus its heap data for runtime sizes.
fn mat_bytes<R: Dim, C: Dim>(r: R, c: C) -> usize
where
    DefaultAllocator: nalgebra::allocator::Allocator<R, C>,
{
    let heap = if dynamic::<R>() || dynamic::<C>() {
        mul(mul(r.value(), c.value()), size_of::<f64>())
    } else {
        0
    };
    size_of::<Mat<R, C>>() + heap
}

/// The bytes of one vector of `d` entries.
fn vect_bytes<D: Dim>(d: D) -> usize
where
    DefaultAllocator: nalgebra::allocator::Allocator<D>,
{
    mat_bytes(d, nalgebra::U1)
}

/// Grows `v` to `len` entries made by `make`, allocating exactly `len` (never doubling the
/// capacity, so that [`Solver::workspace_bytes`] bounds it); shorter targets leave it alone.
pub(crate) fn grow<T>(v: &mut Vec<T>, len: usize, make: impl FnMut() -> T) {
    if v.len() < len {
        v.reserve_exact(len - v.len());
        v.resize_with(len, make);
    }
}

/// Sets the length of `v` to `len` (zeros when growing), allocating exactly `len` when it
/// grows beyond its capacity.
pub(crate) fn resize_exact(v: &mut Vec<f64>, len: usize) {
    if v.capacity() < len {
        v.reserve_exact(len - v.len());
    }
    v.resize(len, 0.0);
}

/// The heap bytes of a list of matrices: its capacity and each matrix's heap data.
#[cfg(test)]
pub(crate) fn list_bytes<R: Dim, C: Dim>(v: &[Mat<R, C>], capacity: usize) -> usize
where
    DefaultAllocator: nalgebra::allocator::Allocator<R, C>,
{
    let heap: usize = if dynamic::<R>() || dynamic::<C>() {
        v.iter().map(|m| m.len() * size_of::<f64>()).sum()
    } else {
        0
    };
    capacity * size_of::<Mat<R, C>>() + heap
}

/// The heap bytes of one matrix (its data for runtime sizes).
#[cfg(test)]
pub(crate) fn heap_bytes<R: Dim, C: Dim>(m: &Mat<R, C>) -> usize
where
    DefaultAllocator: nalgebra::allocator::Allocator<R, C>,
{
    if dynamic::<R>() || dynamic::<C>() {
        m.len() * size_of::<f64>()
    } else {
        0
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{DMatrix, DVector, Dyn, U3, U6};

    use crate::{
        InputConstraint, Problem, Settings, Solver, Stage, Status, Terminal, TerminalEquality,
    };

    /// A Dyn point mass in 3-D with a box on the input and a terminal equality of 6 rows.
    fn problem(n: usize) -> Problem<Dyn, Dyn> {
        let mut a = DMatrix::identity(6, 6);
        let mut b = DMatrix::zeros(6, 3);
        for i in 0..3 {
            a[(i, i + 3)] = 1.0;
            b[(i, i)] = 0.5;
            b[(i + 3, i)] = 1.0;
        }
        let mut terminal = Terminal::new(DMatrix::zeros(6, 6));
        terminal.equality = Some(TerminalEquality {
            c: DMatrix::identity(6, 6),
            d: DVector::zeros(6),
        });
        Problem {
            horizon: n,
            x0: DVector::from_vec(vec![-5.0, 2.0, 1.0, 0.0, 0.0, 0.0]),
            stages: vec![Stage::new(
                a,
                b,
                DMatrix::zeros(6, 6),
                DMatrix::identity(3, 3),
            )],
            terminal,
            input_constraint: InputConstraint::Box {
                lower: DVector::repeat(3, -1.0),
                upper: DVector::repeat(3, 1.0),
            },
        }
    }

    /// The estimate bounds the bytes the solver's buffers hold (their capacities and every
    /// matrix's heap data) after a box-constrained solve with a terminal equality, within a
    /// factor 1.1, at two horizons, for a solver grown from a short horizon to a long one.
    #[test]
    fn the_estimate_bounds_the_buffers_within_ten_percent() {
        let mut solver = Solver::new(Dyn(6), Dyn(3), 10, Settings::default()).unwrap();
        for n in [200, 2000] {
            assert_eq!(solver.solve(&problem(n)).unwrap().status, Status::Solved);
            let held = solver.held_bytes();
            let estimate = Solver::workspace_bytes(Dyn(6), Dyn(3), n, 6);
            assert!(
                held <= estimate && estimate as f64 <= 1.1 * held as f64,
                "N = {n}: held {held} B, estimate {estimate} B"
            );
        }
    }

    /// Static sizes: the estimate is the same count without heap data per matrix.
    #[test]
    fn the_estimate_bounds_static_buffers() {
        let n = 500;
        let mut solver = Solver::new(U6, U3, n, Settings::default()).unwrap();
        let dynamic = problem(n);
        let p = Problem {
            horizon: n,
            x0: dynamic.x0.fixed_rows::<6>(0).into_owned(),
            stages: vec![Stage::new(
                dynamic.stages[0].a.fixed_view::<6, 6>(0, 0).into_owned(),
                dynamic.stages[0].b.fixed_view::<6, 3>(0, 0).into_owned(),
                nalgebra::SMatrix::zeros(),
                nalgebra::SMatrix::identity(),
            )],
            terminal: {
                let mut t = Terminal::new(nalgebra::SMatrix::zeros());
                t.equality = Some(TerminalEquality {
                    c: nalgebra::OMatrix::<f64, Dyn, U6>::identity(6),
                    d: DVector::zeros(6),
                });
                t
            },
            input_constraint: InputConstraint::Box {
                lower: nalgebra::SVector::repeat(-1.0),
                upper: nalgebra::SVector::repeat(1.0),
            },
        };
        assert_eq!(solver.solve(&p).unwrap().status, Status::Solved);
        let held = solver.held_bytes();
        let estimate = Solver::workspace_bytes(U6, U3, n, 6);
        assert!(
            held <= estimate && estimate as f64 <= 1.1 * held as f64,
            "held {held} B, estimate {estimate} B"
        );
    }
}
