//! Small dense kernels that work in place (no allocation).

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector};

/// In-place Cholesky factorisation `M = L L'` of a symmetric matrix. On success the strict
/// lower triangle holds `L`, the diagonal holds the **reciprocals** `1 / L_jj` (so that the
/// solves below multiply instead of divide), and the strict upper triangle is zero.
///
/// Returns `false` (leaving `m` partly overwritten) when a pivot `d_j` (the diagonal of the
/// Schur complement) is not above `rel_tol * M_jj`, i.e. when `M` is not (numerically)
/// positive definite, or when an entry is not finite. The test is per row, so it is
/// invariant to a diagonal scaling of `M`.
pub(crate) fn cholesky_in_place<D: Dim>(m: &mut OMatrix<f64, D, D>, rel_tol: f64) -> bool
where
    DefaultAllocator: Allocator<D, D>,
{
    let n = m.nrows();
    let a = m.as_mut_slice();
    for j in 0..n {
        let mut d = a[j + j * n];
        let floor = rel_tol * d.abs();
        for k in 0..j {
            d -= a[j + k * n] * a[j + k * n];
        }
        if d.is_nan() || d <= floor || !d.is_finite() {
            return false;
        }
        let inv = 1.0 / d.sqrt();
        a[j + j * n] = inv;
        for i in (j + 1)..n {
            let mut v = a[i + j * n];
            for k in 0..j {
                v -= a[i + k * n] * a[j + k * n];
            }
            a[i + j * n] = v * inv;
            a[j + i * n] = 0.0;
        }
    }
    true
}

/// Solves `L Y = B` in place (forward substitution) with the factor of [`cholesky_in_place`].
pub(crate) fn lower_solve<D: Dim, C: Dim>(l: &OMatrix<f64, D, D>, b: &mut OMatrix<f64, D, C>)
where
    DefaultAllocator: Allocator<D, D> + Allocator<D, C>,
{
    let cols = b.ncols();
    lower_solve_cols(l, b, cols);
}

/// [`lower_solve`] on the first `cols` columns of `b` only.
pub(crate) fn lower_solve_cols<D: Dim, C: Dim>(
    l: &OMatrix<f64, D, D>,
    b: &mut OMatrix<f64, D, C>,
    cols: usize,
) where
    DefaultAllocator: Allocator<D, D> + Allocator<D, C>,
{
    let n = l.nrows();
    let ls = l.as_slice();
    for col in b.as_mut_slice().chunks_exact_mut(n).take(cols) {
        for k in 0..n {
            let lk = &ls[k * n..(k + 1) * n];
            let v = col[k] * lk[k];
            col[k] = v;
            for (ci, li) in col[k + 1..].iter_mut().zip(&lk[k + 1..]) {
                *ci -= li * v;
            }
        }
    }
}

/// Solves `L' X = Y` in place (backward substitution) with the factor of
/// [`cholesky_in_place`].
pub(crate) fn lower_tr_solve<D: Dim, C: Dim>(l: &OMatrix<f64, D, D>, b: &mut OMatrix<f64, D, C>)
where
    DefaultAllocator: Allocator<D, D> + Allocator<D, C>,
{
    let cols = b.ncols();
    lower_tr_solve_cols(l, b, cols);
}

/// [`lower_tr_solve`] on the first `cols` columns of `b` only.
pub(crate) fn lower_tr_solve_cols<D: Dim, C: Dim>(
    l: &OMatrix<f64, D, D>,
    b: &mut OMatrix<f64, D, C>,
    cols: usize,
) where
    DefaultAllocator: Allocator<D, D> + Allocator<D, C>,
{
    let n = l.nrows();
    let ls = l.as_slice();
    for col in b.as_mut_slice().chunks_exact_mut(n).take(cols) {
        // Column-oriented: x_i = y_i / L_ii, then y_k -= L_ik x_i for k < i.
        for i in (0..n).rev() {
            let v = col[i] * ls[i + i * n];
            col[i] = v;
            for k in 0..i {
                col[k] -= ls[i + k * n] * v;
            }
        }
    }
}

/// Solves `L L' X = B` in place with the factor of [`cholesky_in_place`].
pub(crate) fn cholesky_solve<D: Dim, C: Dim>(l: &OMatrix<f64, D, D>, b: &mut OMatrix<f64, D, C>)
where
    DefaultAllocator: Allocator<D, D> + Allocator<D, C>,
{
    lower_solve(l, b);
    lower_tr_solve(l, b);
}

/// `c = a b` (`acc`: `c += a b`) for owned column-major matrices: `a` is `r x k`, `b` is
/// `k x c`. Written on slices so that static sizes unroll and vectorise.
pub(crate) fn gemm_nn<R: Dim, K: Dim, C: Dim>(
    c: &mut OMatrix<f64, R, C>,
    a: &OMatrix<f64, R, K>,
    b: &OMatrix<f64, K, C>,
    acc: bool,
) where
    DefaultAllocator: Allocator<R, C> + Allocator<R, K> + Allocator<K, C>,
{
    let (nr, nk) = a.shape();
    let nc = b.ncols();
    let (cs, as_, bs) = (c.as_mut_slice(), a.as_slice(), b.as_slice());
    for (cj, bj) in cs.chunks_exact_mut(nr).zip(bs.chunks_exact(nk)).take(nc) {
        if !acc {
            cj.fill(0.0);
        }
        for (ak, &bkj) in as_.chunks_exact(nr).zip(bj) {
            axpy(cj, ak, bkj);
        }
    }
}

/// `c = alpha a' b` (`acc`: `c += alpha a' b`): `a` is `k x r`, `b` is `k x c`.
pub(crate) fn gemm_tn<R: Dim, K: Dim, C: Dim>(
    c: &mut OMatrix<f64, R, C>,
    alpha: f64,
    a: &OMatrix<f64, K, R>,
    b: &OMatrix<f64, K, C>,
    acc: bool,
) where
    DefaultAllocator: Allocator<R, C> + Allocator<K, R> + Allocator<K, C>,
{
    let (nk, nr) = a.shape();
    let (cs, as_, bs) = (c.as_mut_slice(), a.as_slice(), b.as_slice());
    for (cj, bj) in cs.chunks_exact_mut(nr).zip(bs.chunks_exact(nk)) {
        for (ci, ai) in cj.iter_mut().zip(as_.chunks_exact(nk)) {
            let d = dot(ai, bj);
            *ci = if acc { *ci + alpha * d } else { alpha * d };
        }
    }
}

/// `c = a' b` on the first `cols` columns of `b` and `c` (the rest of `c` is left alone):
/// `a` is `k x r`, `b` is `k x c`.
pub(crate) fn gemm_tn_cols<R: Dim, K: Dim, C: Dim>(
    c: &mut OMatrix<f64, R, C>,
    a: &OMatrix<f64, K, R>,
    b: &OMatrix<f64, K, C>,
    cols: usize,
) where
    DefaultAllocator: Allocator<R, C> + Allocator<K, R> + Allocator<K, C>,
{
    let (nk, nr) = a.shape();
    let (cs, as_, bs) = (c.as_mut_slice(), a.as_slice(), b.as_slice());
    for (cj, bj) in cs.chunks_exact_mut(nr).zip(bs.chunks_exact(nk)).take(cols) {
        for (ci, ai) in cj.iter_mut().zip(as_.chunks_exact(nk)) {
            *ci = dot(ai, bj);
        }
    }
}

/// `y += a[:, ..cols] x[..cols]` for an owned `r x c` matrix.
pub(crate) fn gemv_n_cols<R: Dim, C: Dim>(
    y: &mut OVector<f64, R>,
    a: &OMatrix<f64, R, C>,
    x: &OVector<f64, C>,
    cols: usize,
) where
    DefaultAllocator: Allocator<R, C> + Allocator<R> + Allocator<C>,
{
    let nr = a.nrows();
    let ys = y.as_mut_slice();
    for (ak, &xk) in a.as_slice().chunks_exact(nr).zip(x.as_slice()).take(cols) {
        for (yi, ai) in ys.iter_mut().zip(ak) {
            *yi += ai * xk;
        }
    }
}

/// `y[..cols] += a[:, ..cols]' x` for an owned `r x c` matrix.
pub(crate) fn gemv_t_cols<R: Dim, C: Dim>(
    y: &mut OVector<f64, C>,
    a: &OMatrix<f64, R, C>,
    x: &OVector<f64, R>,
    cols: usize,
) where
    DefaultAllocator: Allocator<R, C> + Allocator<R> + Allocator<C>,
{
    let nr = a.nrows();
    let xs = x.as_slice();
    for (yi, ai) in y
        .as_mut_slice()
        .iter_mut()
        .zip(a.as_slice().chunks_exact(nr))
        .take(cols)
    {
        *yi += dot(ai, xs);
    }
}

/// Symmetric `c = alpha a' b` (`acc`: `c += alpha a' b`) where `a' b` is known to be
/// symmetric (`b = M a` with `M` symmetric, or `b = a`): computes the upper triangle and
/// mirrors it, so `c` is exactly symmetric. `a`, `b` are `k x n`, `c` is `n x n`.
pub(crate) fn gemm_tn_sym<N: Dim, K: Dim>(
    c: &mut OMatrix<f64, N, N>,
    alpha: f64,
    a: &OMatrix<f64, K, N>,
    b: &OMatrix<f64, K, N>,
    acc: bool,
) where
    DefaultAllocator: Allocator<N, N> + Allocator<K, N>,
{
    let (nk, n) = a.shape();
    let (as_, bs) = (a.as_slice(), b.as_slice());
    for j in 0..n {
        let bj = &bs[j * nk..(j + 1) * nk];
        for i in 0..=j {
            let d = alpha * dot(&as_[i * nk..(i + 1) * nk], bj);
            let v = if acc { c[(i, j)] + d } else { d };
            c[(i, j)] = v;
            c[(j, i)] = v;
        }
    }
}

/// `y = a x` (`acc`: `y += a x`) for an owned `r x c` matrix.
pub(crate) fn gemv_n<R: Dim, C: Dim>(
    y: &mut OVector<f64, R>,
    a: &OMatrix<f64, R, C>,
    x: &OVector<f64, C>,
    acc: bool,
) where
    DefaultAllocator: Allocator<R, C> + Allocator<R> + Allocator<C>,
{
    if !acc {
        y.fill(0.0);
    }
    gemv_n_cols(y, a, x, a.ncols());
}

/// `y = a' x` (`acc`: `y += a' x`) for an owned `r x c` matrix.
pub(crate) fn gemv_t<R: Dim, C: Dim>(
    y: &mut OVector<f64, C>,
    a: &OMatrix<f64, R, C>,
    x: &OVector<f64, R>,
    acc: bool,
) where
    DefaultAllocator: Allocator<R, C> + Allocator<R> + Allocator<C>,
{
    if !acc {
        y.fill(0.0);
    }
    gemv_t_cols(y, a, x, a.ncols());
}

/// `y += a x` on equal-length slices, two entries at a time (each entry's arithmetic is the
/// scalar one, so the result is the same bit for bit; the pairs let the compiler use packed
/// instructions).
#[inline]
fn axpy(y: &mut [f64], a: &[f64], x: f64) {
    debug_assert_eq!(y.len(), a.len(), "axpy on slices of one length");
    let mut yc = y.chunks_exact_mut(2);
    let mut ac = a.chunks_exact(2);
    for (yi, ai) in (&mut yc).zip(&mut ac) {
        yi[0] += ai[0] * x;
        yi[1] += ai[1] * x;
    }
    for (yi, ai) in yc.into_remainder().iter_mut().zip(ac.remainder()) {
        *yi += ai * x;
    }
}

/// `a . b` of two equal-length slices.
#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
