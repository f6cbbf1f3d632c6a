//! Spreading per-sample work over the thread pool: either one chunk of samples per
//! worker (each product sequential), or, for a single sample, one product over the pool.

use std::ops::Range;

use rayon::prelude::*;

use super::gemm::Parallelism;
use super::workspace::Workspace;

/// Runs `f(samples, out_chunk, scratch, par)` over the batch.
///
/// With at least two samples and two workers, samples are split into one contiguous chunk
/// per worker, run in parallel, each with its own `scratch` buffer (from `ws`, at least
/// `scratch_len` long) and `par = Seq`. Otherwise one chunk holds every sample and
/// `par = Rayon` lets its products use the pool. `out` (if any) is split to match, with
/// `out_per` elements per sample. Returns the number of chunks: their scratch buffers
/// stay in `ws.buffers(chunks, scratch_len)` for the caller to reduce partial results.
pub(crate) fn for_sample_chunks<F>(
    batch: usize,
    out: Option<&mut [f32]>,
    out_per: usize,
    ws: &mut Workspace,
    scratch_len: usize,
    f: F,
) -> usize
where
    F: Fn(Range<usize>, Option<&mut [f32]>, &mut [f32], Parallelism) + Sync,
{
    let threads = rayon::current_num_threads();
    if batch < 2 || threads < 2 {
        let buf = &mut ws.buffers(1, scratch_len)[0][..scratch_len];
        f(0..batch, out, buf, Parallelism::Rayon);
        return 1;
    }
    let per_chunk = batch.div_ceil(threads);
    let chunks = batch.div_ceil(per_chunk);
    let mut outs = ws.take_slices();
    let has_out = out.is_some();
    match out {
        Some(o) => outs.extend(o.chunks_mut(per_chunk * out_per)),
        None => outs.resize_with(chunks, Default::default),
    }
    let bufs = ws.buffers(chunks, scratch_len);
    outs.par_iter_mut().zip(bufs.par_iter_mut()).enumerate().for_each(|(c, (o, buf))| {
        let samples = c * per_chunk..((c + 1) * per_chunk).min(batch);
        let o = has_out.then(|| std::mem::take(o));
        f(samples, o, &mut buf[..scratch_len], Parallelism::Seq);
    });
    ws.put_slices(outs);
    chunks
}

/// Sums the first `len` elements of the first `chunks` workspace buffers into `dst`.
pub(crate) fn sum_partials(
    ws: &mut Workspace,
    chunks: usize,
    scratch_len: usize,
    len: usize,
    dst: &mut [f32],
) {
    let bufs = ws.buffers(chunks, scratch_len);
    dst.copy_from_slice(&bufs[0][..len]);
    for b in &bufs[1..chunks] {
        dst.iter_mut().zip(&b[..len]).for_each(|(d, v)| *d += v);
    }
}
