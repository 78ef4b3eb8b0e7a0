//! Small dense kernels that work in place (no allocation).

use nalgebra::{Dim, Matrix, Storage, StorageMut};

/// In-place Cholesky factorisation `M = L L'` of a symmetric matrix; on success the lower
/// triangle (with the diagonal) holds `L` and the strict upper triangle is set to zero.
///
/// Returns `false` (leaving `m` partly overwritten) when a pivot `d_j` (the diagonal of the
/// Schur complement) is not above `rel_tol * M_jj`, i.e. when `M` is not (numerically)
/// positive definite, or when an entry is not finite. The test is per row, so it is
/// invariant to a diagonal scaling of `M` (interior-point barrier terms scale rows very
/// differently).
pub(crate) fn cholesky_in_place<D: Dim, S: StorageMut<f64, D, D>>(
    m: &mut Matrix<f64, D, D, S>,
    rel_tol: f64,
) -> bool {
    let n = m.nrows();
    for j in 0..n {
        let mut d = m[(j, j)];
        let floor = rel_tol * d.abs();
        for k in 0..j {
            d -= m[(j, k)] * m[(j, k)];
        }
        if d.is_nan() || d <= floor || !d.is_finite() {
            return false;
        }
        let ljj = d.sqrt();
        m[(j, j)] = ljj;
        let inv = 1.0 / ljj;
        for i in (j + 1)..n {
            let mut v = m[(i, j)];
            for k in 0..j {
                v -= m[(i, k)] * m[(j, k)];
            }
            m[(i, j)] = v * inv;
            m[(j, i)] = 0.0;
        }
    }
    true
}

/// Solves `L L' X = B` in place for `X`, with `L` the lower triangle of `l`.
pub(crate) fn cholesky_solve<D: Dim, S: Storage<f64, D, D>, C: Dim, S2: StorageMut<f64, D, C>>(
    l: &Matrix<f64, D, D, S>,
    b: &mut Matrix<f64, D, C, S2>,
) {
    let n = l.nrows();
    for col in 0..b.ncols() {
        // forward: L y = b
        for i in 0..n {
            let mut v = b[(i, col)];
            for k in 0..i {
                v -= l[(i, k)] * b[(k, col)];
            }
            b[(i, col)] = v / l[(i, i)];
        }
        // backward: L' x = y
        for i in (0..n).rev() {
            let mut v = b[(i, col)];
            for k in (i + 1)..n {
                v -= l[(k, i)] * b[(k, col)];
            }
            b[(i, col)] = v / l[(i, i)];
        }
    }
}

/// Solves `L Y = B` in place for `Y` (forward substitution), `L` the lower triangle of `l`.
pub(crate) fn lower_solve<D: Dim, S: Storage<f64, D, D>, C: Dim, S2: StorageMut<f64, D, C>>(
    l: &Matrix<f64, D, D, S>,
    b: &mut Matrix<f64, D, C, S2>,
) {
    let n = l.nrows();
    for col in 0..b.ncols() {
        for i in 0..n {
            let mut v = b[(i, col)];
            for k in 0..i {
                v -= l[(i, k)] * b[(k, col)];
            }
            b[(i, col)] = v / l[(i, i)];
        }
    }
}

/// Solves `L' X = Y` in place for `X` (backward substitution), `L` the lower triangle of `l`.
pub(crate) fn lower_tr_solve<D: Dim, S: Storage<f64, D, D>, C: Dim, S2: StorageMut<f64, D, C>>(
    l: &Matrix<f64, D, D, S>,
    b: &mut Matrix<f64, D, C, S2>,
) {
    let n = l.nrows();
    for col in 0..b.ncols() {
        for i in (0..n).rev() {
            let mut v = b[(i, col)];
            for k in (i + 1)..n {
                v -= l[(k, i)] * b[(k, col)];
            }
            b[(i, col)] = v / l[(i, i)];
        }
    }
}

/// Replaces a square matrix by its symmetric part `(M + M')/2`.
pub(crate) fn symmetrize<D: Dim, S: StorageMut<f64, D, D>>(m: &mut Matrix<f64, D, D, S>) {
    let n = m.nrows();
    for j in 0..n {
        for i in (j + 1)..n {
            let v = 0.5 * (m[(i, j)] + m[(j, i)]);
            m[(i, j)] = v;
            m[(j, i)] = v;
        }
    }
}
