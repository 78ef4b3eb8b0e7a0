//! The problem data: stages, terminal cost and equality, input constraint.

use nalgebra::allocator::Allocator;
use nalgebra::{
    DVector, DefaultAllocator, Dim, Dyn, IsContiguous, Matrix, OMatrix, OVector, RawStorage,
};

use crate::{Location, LqError};

/// The allocator bounds every size pair `(NX, NU)` of the solver needs.
///
/// It is implemented for [`DefaultAllocator`] with any dimensions, static
/// (`Const<N>`, e.g. `U6`) or runtime ([`Dyn`]); write
/// `where DefaultAllocator: LqAllocator<NX, NU>` in generic code.
pub trait LqAllocator<NX: Dim, NU: Dim>:
    Allocator<NX, NX>
    + Allocator<NX, NU>
    + Allocator<NU, NX>
    + Allocator<NU, NU>
    + Allocator<NX>
    + Allocator<NU>
    + Allocator<Dyn, NX>
{
}

impl<NX: Dim, NU: Dim, T> LqAllocator<NX, NU> for T where
    T: Allocator<NX, NX>
        + Allocator<NX, NU>
        + Allocator<NU, NX>
        + Allocator<NU, NU>
        + Allocator<NX>
        + Allocator<NU>
        + Allocator<Dyn, NX>
{
}

/// One stage `k` of the problem: dynamics and stage cost.
///
/// ```text
/// x(k+1) = A x(k) + B u(k) + c
/// l(x, u) = 1/2 x'Qx + x'Su + 1/2 u'Ru + q'x + r'u
/// ```
///
/// `Q` and `R` must be symmetric (within `1e-12` relative); `S` is `nx x nu`.
#[derive(Debug, Clone, PartialEq)]
pub struct Stage<NX: Dim, NU: Dim>
where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    /// State matrix `A(k)`, `nx x nx`.
    pub a: OMatrix<f64, NX, NX>,
    /// Input matrix `B(k)`, `nx x nu`.
    pub b: OMatrix<f64, NX, NU>,
    /// Affine dynamics term `c(k)`, `nx`.
    pub c: OVector<f64, NX>,
    /// State weight `Q(k)`, `nx x nx`, symmetric.
    pub q: OMatrix<f64, NX, NX>,
    /// Cross weight `S(k)`, `nx x nu` (the cost has `x'Su`).
    pub s: OMatrix<f64, NX, NU>,
    /// Input weight `R(k)`, `nu x nu`, symmetric.
    pub r: OMatrix<f64, NU, NU>,
    /// Linear state cost `q(k)`, `nx`.
    pub q_lin: OVector<f64, NX>,
    /// Linear input cost `r(k)`, `nu`.
    pub r_lin: OVector<f64, NU>,
}

impl<NX: Dim, NU: Dim> Stage<NX, NU>
where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    /// A stage with dynamics `x(k+1) = A x + B u` and cost `1/2 x'Qx + 1/2 u'Ru`
    /// (`c`, `S`, `q`, `r` zero).
    pub fn new(
        a: OMatrix<f64, NX, NX>,
        b: OMatrix<f64, NX, NU>,
        q: OMatrix<f64, NX, NX>,
        r: OMatrix<f64, NU, NU>,
    ) -> Self {
        let (nx, nu) = b.shape_generic();
        Self {
            a,
            b,
            c: OVector::zeros_generic(nx, nalgebra::U1),
            q,
            s: OMatrix::zeros_generic(nx, nu),
            r,
            q_lin: OVector::zeros_generic(nx, nalgebra::U1),
            r_lin: OVector::zeros_generic(nu, nalgebra::U1),
        }
    }
}

/// The terminal equality `C x(N) = d`, with `1 <= rows(C) <= nx` linearly independent rows.
#[derive(Debug, Clone, PartialEq)]
pub struct TerminalEquality<NX: Dim>
where
    DefaultAllocator: Allocator<Dyn, NX>,
{
    /// `C`, `nc x nx`.
    pub c: OMatrix<f64, Dyn, NX>,
    /// `d`, `nc`.
    pub d: DVector<f64>,
}

/// The terminal cost `1/2 x(N)'Q_N x(N) + q_N'x(N)` and an optional terminal equality.
#[derive(Debug, Clone, PartialEq)]
pub struct Terminal<NX: Dim>
where
    DefaultAllocator: Allocator<NX, NX> + Allocator<NX> + Allocator<Dyn, NX>,
{
    /// `Q_N`, `nx x nx`, symmetric.
    pub q: OMatrix<f64, NX, NX>,
    /// `q_N`, `nx`.
    pub q_lin: OVector<f64, NX>,
    /// `C x(N) = d`, if any.
    pub equality: Option<TerminalEquality<NX>>,
}

impl<NX: Dim> Terminal<NX>
where
    DefaultAllocator: Allocator<NX, NX> + Allocator<NX> + Allocator<Dyn, NX>,
{
    /// The terminal cost `1/2 x'Q_N x` with no linear term and no equality.
    pub fn new(q: OMatrix<f64, NX, NX>) -> Self {
        let nx = q.shape_generic().0;
        Self {
            q,
            q_lin: OVector::zeros_generic(nx, nalgebra::U1),
            equality: None,
        }
    }
}

/// The constraint on every input `u(k)`, the same at every stage.
#[derive(Debug, Clone, PartialEq)]
pub enum InputConstraint<NU: Dim>
where
    DefaultAllocator: Allocator<NU>,
{
    /// No constraint.
    None,
    /// `lower <= u(k) <= upper` componentwise, with `lower < upper` finite.
    Box {
        /// Lower bounds, `nu`.
        lower: OVector<f64, NU>,
        /// Upper bounds, `nu`.
        upper: OVector<f64, NU>,
    },
    /// `|u(k)| <= radius` (Euclidean norm), `radius > 0` finite.
    Ball {
        /// The radius.
        radius: f64,
    },
}

/// A discrete-time LQ optimal-control problem over `N` stages:
///
/// ```text
/// minimise   sum_{k<N} [ 1/2 x'Q x + x'S u + 1/2 u'R u + q'x + r'u ](k)
///            + 1/2 x(N)'Q_N x(N) + q_N'x(N)
/// subject to x(k+1) = A(k) x(k) + B(k) u(k) + c(k),  x(0) = x0,
///            C x(N) = d            (if terminal.equality is set),
///            u(k) in U             (box or ball, if input_constraint is set).
/// ```
///
/// `stages` holds either `N` stages (time-varying) or a single stage used at every step.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem<NX: Dim, NU: Dim>
where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    /// The horizon `N >= 1`.
    pub horizon: usize,
    /// The initial state `x0`.
    pub x0: OVector<f64, NX>,
    /// `N` stages, or one stage used at every step.
    pub stages: Vec<Stage<NX, NU>>,
    /// Terminal cost and equality.
    pub terminal: Terminal<NX>,
    /// The input constraint.
    pub input_constraint: InputConstraint<NU>,
}

impl<NX: Dim, NU: Dim> Problem<NX, NU>
where
    DefaultAllocator: LqAllocator<NX, NU>,
{
    /// The stage used at step `k` (`stages[k]`, or `stages[0]` for a single-stage list).
    ///
    /// # Panics
    /// If `stages` is empty or `k` is out of range (a validated problem never is).
    #[inline]
    pub fn stage(&self, k: usize) -> &Stage<NX, NU> {
        if self.stages.len() == 1 {
            &self.stages[0]
        } else {
            &self.stages[k]
        }
    }

    /// The state dimension `nx` (rows of the first stage's `A`; the length of `x0` without
    /// stages).
    pub fn nx(&self) -> usize {
        self.stages.first().map_or(self.x0.nrows(), |s| s.a.nrows())
    }

    /// The input dimension `nu` (columns of the first stage's `B`; 0 without stages).
    pub fn nu(&self) -> usize {
        self.stages.first().map_or(0, |s| s.b.ncols())
    }

    /// The number `nc` of terminal-equality rows (0 without one).
    pub(crate) fn terminal_rows(&self) -> usize {
        self.terminal.equality.as_ref().map_or(0, |e| e.c.nrows())
    }

    /// Checks shapes, finiteness, symmetry of `Q`, `R`, `Q_N`, the shape and rank of `C`, and
    /// the input constraint. [`Solver::solve`](crate::Solver::solve) calls it on every solve.
    ///
    /// # Errors
    /// The first problem found: [`LqError::ZeroHorizon`], [`LqError::StageCount`],
    /// [`LqError::Dimension`], [`LqError::NonFinite`], [`LqError::NotSymmetric`],
    /// [`LqError::ConstraintRows`], [`LqError::RankDeficientConstraint`],
    /// [`LqError::InvalidInputConstraint`].
    pub fn validate(&self) -> Result<(), LqError> {
        self.validate_with(&mut nalgebra::DMatrix::zeros(0, 0))
    }

    /// [`Problem::validate`] with a caller-owned buffer for the Gram matrix `C C'` (resized
    /// only when the number of terminal rows changes), so that a solver's repeated validation
    /// does not allocate.
    pub(crate) fn validate_with(&self, gram: &mut nalgebra::DMatrix<f64>) -> Result<(), LqError> {
        if self.horizon == 0 {
            return Err(LqError::ZeroHorizon);
        }
        if self.horizon > crate::MAX_HORIZON {
            return Err(LqError::HorizonTooLong {
                horizon: self.horizon,
                max: crate::MAX_HORIZON,
            });
        }
        if self.stages.len() != 1 && self.stages.len() != self.horizon {
            return Err(LqError::StageCount {
                horizon: self.horizon,
                found: self.stages.len(),
            });
        }
        let nx = self.nx();
        let nu = self.nu();
        check(&self.x0, Location::InitialState, "x0", (nx, 1))?;
        for (k, st) in self.stages.iter().enumerate() {
            let at = Location::Stage(k);
            check(&st.a, at, "A", (nx, nx))?;
            check(&st.b, at, "B", (nx, nu))?;
            check(&st.c, at, "c", (nx, 1))?;
            check(&st.q, at, "Q", (nx, nx))?;
            check(&st.s, at, "S", (nx, nu))?;
            check(&st.r, at, "R", (nu, nu))?;
            check(&st.q_lin, at, "q", (nx, 1))?;
            check(&st.r_lin, at, "r", (nu, 1))?;
            symmetric(&st.q, at, "Q")?;
            symmetric(&st.r, at, "R")?;
        }
        let t = &self.terminal;
        check(&t.q, Location::Terminal, "Q_N", (nx, nx))?;
        check(&t.q_lin, Location::Terminal, "q_N", (nx, 1))?;
        symmetric(&t.q, Location::Terminal, "Q_N")?;
        if let Some(eq) = &t.equality {
            let nc = eq.c.nrows();
            if nc == 0 || nc > nx {
                return Err(LqError::ConstraintRows { rows: nc, nx });
            }
            check(&eq.c, Location::TerminalEquality, "C", (nc, nx))?;
            check(&eq.d, Location::TerminalEquality, "d", (nc, 1))?;
            if !full_row_rank(&eq.c, gram) {
                return Err(LqError::RankDeficientConstraint);
            }
        }
        match &self.input_constraint {
            InputConstraint::None => {}
            InputConstraint::Box { lower, upper } => {
                check(lower, Location::InputConstraint, "lower", (nu, 1))?;
                check(upper, Location::InputConstraint, "upper", (nu, 1))?;
                if lower.iter().zip(upper.iter()).any(|(l, u)| l >= u) {
                    return Err(LqError::InvalidInputConstraint {
                        reason: "every lower bound must be below its upper bound",
                    });
                }
            }
            InputConstraint::Ball { radius } => {
                if !radius.is_finite() {
                    return Err(LqError::NonFinite {
                        location: Location::InputConstraint,
                        matrix: "radius",
                        row: 0,
                        col: 0,
                    });
                }
                if *radius <= 0.0 {
                    return Err(LqError::InvalidInputConstraint {
                        reason: "the ball radius must be positive",
                    });
                }
            }
        }
        Ok(())
    }
}

/// Shape and finiteness of one matrix.
fn check<R: Dim, C: Dim, S: RawStorage<f64, R, C> + IsContiguous>(
    m: &Matrix<f64, R, C, S>,
    location: Location,
    matrix: &'static str,
    expected: (usize, usize),
) -> Result<(), LqError> {
    if m.shape() != expected {
        return Err(LqError::Dimension {
            location,
            matrix,
            expected,
            found: m.shape(),
        });
    }
    // Fast path: everything finite (the common case) in one pass over the storage.
    if m.as_slice().iter().all(|v| v.is_finite()) {
        return Ok(());
    }
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if !m[(i, j)].is_finite() {
                return Err(LqError::NonFinite {
                    location,
                    matrix,
                    row: i,
                    col: j,
                });
            }
        }
    }
    Ok(())
}

/// Symmetry within `1e-12 * (1 + max |entry|)`.
fn symmetric<D: Dim, S: RawStorage<f64, D, D>>(
    m: &Matrix<f64, D, D, S>,
    location: Location,
    matrix: &'static str,
) -> Result<(), LqError> {
    let n = m.nrows();
    let mut scale = 1.0_f64;
    let mut asym = 0.0_f64;
    for j in 0..n {
        for i in j..n {
            let (a, b) = (m[(i, j)], m[(j, i)]);
            scale = scale.max(a.abs());
            asym = asym.max((a - b).abs());
        }
    }
    if asym > 1e-12 * scale {
        return Err(LqError::NotSymmetric { location, matrix });
    }
    Ok(())
}

/// Whether the rows of `C` are linearly independent: Cholesky of `C C'` (in `gram`) with a
/// relative pivot threshold of `1e-12`.
fn full_row_rank<NX: Dim>(c: &OMatrix<f64, Dyn, NX>, gram: &mut nalgebra::DMatrix<f64>) -> bool
where
    DefaultAllocator: Allocator<Dyn, NX>,
{
    let nc = c.nrows();
    if gram.shape() != (nc, nc) {
        *gram = nalgebra::DMatrix::zeros(nc, nc);
    }
    for i in 0..nc {
        for j in 0..nc {
            gram[(i, j)] = c.row(i).dot(&c.row(j));
        }
    }
    crate::linalg::cholesky_in_place(gram, 1e-12)
}
