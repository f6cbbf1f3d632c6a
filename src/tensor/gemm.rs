//! Matrix products: the only file that calls faer.
//!
//! Row-major slices are wrapped as faer views (`MatRef::from_row_major_slice`); a
//! transposed operand is the free `.transpose()` of the view.

use faer::linalg::matmul::matmul as faer_matmul;
use faer::{Accum, MatMut, MatRef, Par};

use super::Tensor;
use crate::{Error, Result};

/// How one product may use the thread pool.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Parallelism {
    /// On the calling thread only: use inside a rayon loop (over a batch, over tiles).
    Seq,
    /// Over the whole rayon pool: use for one big product called from a single thread.
    Rayon,
}

/// `c = op(a) · op(b)` (or `c += …` when `accumulate`), all row-major slices.
///
/// `op(a)` is `m × k`: `a` holds `m × k` values, or `k × m` when `a_trans`. `op(b)` is
/// `k × n`: `b` holds `k × n`, or `n × k` when `b_trans`. `c` holds `m × n`.
///
/// # Panics
/// If a slice length disagrees with the dimensions (a programmer error: public tensor
/// functions validate shapes before calling this).
#[allow(clippy::too_many_arguments)] // reason: the BLAS signature, every argument is needed
pub fn gemm(
    m: usize,
    n: usize,
    k: usize,
    a: &[f32],
    a_trans: bool,
    b: &[f32],
    b_trans: bool,
    c: &mut [f32],
    accumulate: bool,
    par: Parallelism,
) {
    assert_eq!(a.len(), m * k, "gemm: a has {} values for {m}x{k}", a.len());
    assert_eq!(b.len(), k * n, "gemm: b has {} values for {k}x{n}", b.len());
    assert_eq!(c.len(), m * n, "gemm: c has {} values for {m}x{n}", c.len());
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        if !accumulate {
            c.fill(0.0);
        }
        return;
    }
    let lhs = if a_trans {
        MatRef::from_row_major_slice(a, k, m).transpose()
    } else {
        MatRef::from_row_major_slice(a, m, k)
    };
    let rhs = if b_trans {
        MatRef::from_row_major_slice(b, n, k).transpose()
    } else {
        MatRef::from_row_major_slice(b, k, n)
    };
    let dst = MatMut::from_row_major_slice_mut(c, m, n);
    let accum = if accumulate { Accum::Add } else { Accum::Replace };
    let parts = match par {
        Parallelism::Seq => 1,
        Parallelism::Rayon => column_parts(m, n, k),
    };
    by_columns(dst, accum, lhs, rhs, parts);
}

/// Fewest multiply-adds for a product to be split over the pool.
const PARALLEL_MIN_WORK: usize = 1 << 18;
/// Fewest columns of `c` in one part.
const PART_MIN_COLUMNS: usize = 64;

/// Into how many column blocks a product over the pool is cut: one per thread, unless
/// the product is too small for that to pay.
fn column_parts(m: usize, n: usize, k: usize) -> usize {
    if m * n * k < PARALLEL_MIN_WORK {
        return 1;
    }
    rayon::current_num_threads().min(n / PART_MIN_COLUMNS).max(1)
}

/// `dst (+)= lhs · rhs` in `parts` blocks of columns, each a sequential faer product,
/// in parallel. faer's sequential kernel sums each entry of `c` over `k` in the same
/// order whichever block of columns holds it, so the result has the bits of the
/// sequential product on any number of threads (`tests/tensor_ops.rs` checks it on the
/// network's shapes); and unlike faer's own parallel product (which allocates its task
/// state every call) this allocates nothing.
fn by_columns(dst: MatMut<'_, f32>, accum: Accum, lhs: MatRef<'_, f32>, rhs: MatRef<'_, f32>, parts: usize) {
    if parts <= 1 {
        faer_matmul(dst, accum, lhs, rhs, 1.0f32, Par::Seq);
        return;
    }
    let half = parts / 2;
    let at = dst.ncols() * half / parts;
    let (d0, d1) = dst.split_at_col_mut(at);
    let (r0, r1) = rhs.split_at_col(at);
    rayon::join(|| by_columns(d0, accum, lhs, r0, half), || by_columns(d1, accum, lhs, r1, parts - half));
}

/// The matrix product of `a` (`[m, k]`) and `b` (`[k, n]`): `[m, n]`, over the whole pool.
///
/// ```
/// use pileseg::tensor::{matmul, Tensor};
/// let a = Tensor::from_vec(&[1, 2], vec![1.0, 2.0])?;
/// let b = Tensor::from_vec(&[2, 1], vec![3.0, 4.0])?;
/// assert_eq!(matmul(&a, &b)?.data(), &[11.0]);
/// # Ok::<(), pileseg::Error>(())
/// ```
pub fn matmul(a: &Tensor, b: &Tensor) -> Result<Tensor> {
    let (m, k, k2, n) = match (a.shape(), b.shape()) {
        (&[m, k], &[k2, n]) => (m, k, k2, n),
        _ => {
            return Err(Error::shape(
                "matmul",
                format!("expected [m,k]·[k,n], got {:?}·{:?}", a.shape(), b.shape()),
            ))
        }
    };
    if k != k2 {
        return Err(Error::shape(
            "matmul",
            format!("inner dimensions differ: {:?}·{:?}", a.shape(), b.shape()),
        ));
    }
    let mut out = Tensor::zeros(&[m, n]);
    gemm(m, n, k, a.data(), false, b.data(), false, out.data_mut(), false, Parallelism::Rayon);
    Ok(out)
}
