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
    let par = match par {
        Parallelism::Seq => Par::Seq,
        Parallelism::Rayon => Par::rayon(0),
    };
    faer_matmul(dst, accum, lhs, rhs, 1.0f32, par);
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
