//! Direct 3×3 convolution (stride 1, padding 1, dilation 1) for layers with at most 8
//! channels on one side: a fine level's 3 → 8 and 8 → 8, a stem's 3 → 16.
//!
//! Winograd works on 16-channel lanes, so an 8-channel layer computes twice its channels
//! on each side (four times the work); im2col copies the input nine times. Here each
//! output row is computed straight from the input rows: for a pass of 4 output channels ×
//! 3 strips of 8 pixels (12 accumulators), every tap loads 3 input vectors and broadcasts
//! 4 weights, then does 12 fused multiply-adds. The input rows a block of output rows
//! reads are first copied, zero-padded, into the block's scratch, so no load needs a
//! bounds test and the borders need no special case.
//!
//! Blocks of output rows are spread over the pool, each with its own scratch. The AVX2
//! kernel (`tensor::simd::direct3x3`, on the workspace's [`super::simd::Isa`]) and the generic one compute the same sums in the same order (the
//! generic one without fused rounding); tests check both against direct loops.

use rayon::prelude::*;

use super::im2col::ColGeom;
use super::row_blocks::RowBlocks;
#[cfg(target_arch = "x86_64")]
use super::simd::direct3x3 as simd;
use super::winograd::{Epilogue, Problem};
use super::workspace::Workspace;

/// Pixels per strip (one 256-bit vector of f32).
pub(crate) const STRIP: usize = 8;
/// Output channels per pass.
pub(crate) const KB: usize = 4;
/// Strips per pass.
pub(crate) const SB: usize = 3;
/// Output rows per block, at most.
const BLOCK_ROWS: usize = 16;

/// Whether this path can compute a convolution with geometry `g`.
pub(crate) fn fits(g: &ColGeom) -> bool {
    (g.kh, g.kw) == (3, 3) && g.stride == (1, 1) && g.dilation == (1, 1) && g.padding == (1, 1)
}

/// Whether the automatic choice takes this path: a layer it fits with at most 8 channels
/// in or out (where Winograd's 16-channel lanes would be at least half padding).
pub(crate) fn choose(g: &ColGeom, cin: usize, cout: usize) -> bool {
    fits(g) && cin.min(cout) <= 8
}

/// Padded row length: one zero column on the left, the image, and zeros up to the end
/// of the last strip plus its two right taps.
fn padded_width(w: usize) -> usize {
    w.div_ceil(STRIP) * STRIP + 2
}

/// Output rows per block: at most [`BLOCK_ROWS`], and at least two blocks per worker when
/// the batch has that many rows.
fn rows_per_block(batch: usize, h: usize) -> usize {
    let threads = rayon::current_num_threads().max(1);
    (batch * h / (2 * threads)).clamp(1, BLOCK_ROWS).min(h)
}

/// `x` `[N, Cin, H, W]` convolved with `weight` `[Cout, Cin, 3, 3]` (padding 1) into `out`
/// `[N, Cout, H, W]`, with `epilogue` (bias, ReLU) applied. `p.padding` must be `(1, 1)`.
pub(crate) fn conv3x3(
    x: &[f32],
    weight: &[f32],
    p: Problem,
    out: &mut [f32],
    ws: &mut Workspace,
    epilogue: Epilogue,
) {
    debug_assert_eq!(p.padding, (1, 1));
    let (h, w) = (p.h, p.w);
    if p.batch == 0 || p.cout == 0 || h == 0 || w == 0 {
        return;
    }
    let plane = h * w;
    let rb = RowBlocks::new(p.batch, h, rows_per_block(p.batch, h));
    let mut by_block = ws.take_slices();
    rb.split_planes(out, p.cout, plane, rb.rows_per_block * w, &mut by_block);
    let wp = padded_width(w);
    let avx2 = ws.isa().avx2_fma();
    let bufs = ws.buffers(rb.runs, p.cin * (rb.rows_per_block + 2) * wp);
    by_block.par_chunks_mut(rb.per_run * p.cout).zip(bufs.par_iter_mut()).enumerate().for_each(
        |(run, (outs, buf))| {
            for (j, planes) in outs.chunks_exact_mut(p.cout).enumerate() {
                let (n, y0, rows) = rb.locate(run, j);
                let band = &mut buf[..p.cin * (rows + 2) * wp];
                fill_band(&x[n * p.cin * plane..][..p.cin * plane], &p, y0, rows, wp, band);
                let block = Block { band, rows, wp, w, cin: p.cin, weight, epilogue };
                for k0 in (0..p.cout).step_by(KB) {
                    let kn = KB.min(p.cout - k0);
                    let dst = &mut planes[k0..k0 + kn];
                    match avx2 {
                        #[cfg(target_arch = "x86_64")]
                        Some(t) => simd::block(t, &block, k0, dst),
                        _ => generic_block(&block, k0, dst),
                    }
                }
            }
        },
    );
    ws.put_slices(by_block);
}

/// The input gradient of [`conv3x3`]: `gout` `[N, Cout, H, W]` into `gin` `[N, Cin, H, W]`.
/// It is itself a padding-1 3×3 convolution of `gout`, with the kernel rotated by 180° and
/// its channel roles swapped (built in workspace slot 0).
pub(crate) fn input_grad(gout: &[f32], weight: &[f32], p: Problem, gin: &mut [f32], ws: &mut Workspace) {
    let (cin, cout) = (p.cin, p.cout);
    let mut adjoint = ws.take(0, cin * cout * 9);
    for c in 0..cin {
        for k in 0..cout {
            for t in 0..9 {
                adjoint[(c * cout + k) * 9 + t] = weight[(k * cin + c) * 9 + 8 - t];
            }
        }
    }
    let q = Problem { cin: cout, cout: cin, ..p };
    conv3x3(gout, &adjoint[..cin * cout * 9], q, gin, ws, Epilogue::default());
    ws.put(0, adjoint);
}

/// The weight gradient of [`conv3x3`]: `dw[k][c][t] = Σ_{n,y,x} gout[n][k][y][x] ·
/// x[n][c][y + ky − 1][x + kx − 1]` (zero outside the image) into `dw` `[Cout, Cin, 3, 3]`.
///
/// Blocks of [`BLOCK_ROWS`] rows (a fixed size, so the sums do not depend on the thread
/// count) each sum into their own partial gradient, which are then added in block order.
/// Per block, for 4 output channels × one input row offset `ky`, 12 lane accumulators
/// (4 channels × 3 column offsets) run along the rows.
pub(crate) fn weight_grad(x: &[f32], gout: &[f32], p: Problem, dw: &mut [f32], ws: &mut Workspace) {
    let (h, w, n_w) = (p.h, p.w, p.cout * p.cin * 9);
    dw[..n_w].fill(0.0);
    if p.batch == 0 || h == 0 || w == 0 {
        return;
    }
    let plane = h * w;
    // A fixed block size: the partial sums, and so the result, do not depend on the pool.
    let rb = RowBlocks::new(p.batch, h, BLOCK_ROWS.min(h));
    let wp = padded_width(w);
    let mut parts_buf = ws.take(0, rb.blocks * n_w);
    let parts = &mut parts_buf[..rb.blocks * n_w];
    let avx2 = ws.isa().avx2_fma();
    let bufs = ws.buffers(rb.runs, p.cin * (rb.rows_per_block + 2) * wp);
    parts.par_chunks_mut(rb.per_run * n_w).zip(bufs.par_iter_mut()).enumerate().for_each(
        |(run, (parts, buf))| {
            for (j, part) in parts.chunks_exact_mut(n_w).enumerate() {
                let (n, y0, rows) = rb.locate(run, j);
                let band = &mut buf[..p.cin * (rows + 2) * wp];
                fill_band(&x[n * p.cin * plane..][..p.cin * plane], &p, y0, rows, wp, band);
                let grads = &gout[(n * p.cout * h + y0) * w..];
                let sizes = (rows, wp, w, plane);
                match avx2 {
                    #[cfg(target_arch = "x86_64")]
                    Some(t) => simd::weight_grad_block(t, band, sizes, grads, (p.cin, p.cout), part),
                    _ => weight_grad_block(band, sizes, grads, (p.cin, p.cout), part),
                }
            }
        },
    );
    for part in parts.chunks_exact(n_w) {
        dw[..n_w].iter_mut().zip(part).for_each(|(d, &v)| *d += v);
    }
    ws.put(0, parts_buf);
}

/// One block's weight gradient into `part` (`[Cout, Cin, 3, 3]`, overwritten): `band` as
/// [`fill_band`] makes it, `grads` the output gradient from the block's first row of
/// channel 0 (channel `k` starts `k · plane` later).
fn weight_grad_block(
    band: &[f32],
    (rows, wp, w, plane): (usize, usize, usize, usize),
    grads: &[f32],
    (cin, cout): (usize, usize),
    part: &mut [f32],
) {
    let full = w / STRIP * STRIP;
    for k0 in (0..cout).step_by(KB) {
        let kn = KB.min(cout - k0);
        for c in 0..cin {
            for ky in 0..3 {
                let mut acc = [[[0.0f32; STRIP]; 3]; KB];
                let mut tail = [[0.0f32; 3]; KB];
                for r in 0..rows {
                    let v = &band[(c * (rows + 2) + r + ky) * wp..][..wp];
                    let g: [&[f32]; KB] =
                        std::array::from_fn(|k| &grads[(k0 + k.min(kn - 1)) * plane + r * w..][..w]);
                    for s in (0..full).step_by(STRIP) {
                        for (acc_k, g_k) in acc.iter_mut().zip(&g).take(kn) {
                            let gs = &g_k[s..s + STRIP];
                            for (acc_kx, kx) in acc_k.iter_mut().zip(0..3) {
                                let vs = &v[s + kx..s + kx + STRIP];
                                for ((a, &gv), &xv) in acc_kx.iter_mut().zip(gs).zip(vs) {
                                    *a += gv * xv;
                                }
                            }
                        }
                    }
                    for xx in full..w {
                        for (tail_k, g_k) in tail.iter_mut().zip(&g).take(kn) {
                            for (t, kx) in tail_k.iter_mut().zip(0..3) {
                                *t += g_k[xx] * v[xx + kx];
                            }
                        }
                    }
                }
                for k in 0..kn {
                    for kx in 0..3 {
                        part[((k0 + k) * cin + c) * 9 + 3 * ky + kx] =
                            acc[k][kx].iter().sum::<f32>() + tail[k][kx];
                    }
                }
            }
        }
    }
}

/// Input rows `y0 − 1 .. y0 + rows + 1` of every channel of one image (`[Cin, H, W]`),
/// zero outside the image, each at column 1 of a zero row of `wp`, into `band`
/// (`[Cin, rows + 2, wp]`).
fn fill_band(image: &[f32], p: &Problem, y0: usize, rows: usize, wp: usize, band: &mut [f32]) {
    let (h, w) = (p.h, p.w);
    for (c, chan) in band.chunks_exact_mut((rows + 2) * wp).enumerate() {
        for (r, row) in chan.chunks_exact_mut(wp).enumerate() {
            let y = (y0 + r).checked_sub(1).filter(|&y| y < h);
            row[0] = 0.0;
            match y {
                Some(y) => row[1..=w].copy_from_slice(&image[(c * h + y) * w..][..w]),
                None => row[1..=w].fill(0.0),
            }
            row[w + 1..].fill(0.0);
        }
    }
}

/// What every pass over one block of output rows reads.
pub(crate) struct Block<'a> {
    /// `[Cin, rows + 2, wp]`: the padded input rows ([`fill_band`]).
    pub(crate) band: &'a [f32],
    pub(crate) rows: usize,
    pub(crate) wp: usize,
    pub(crate) w: usize,
    pub(crate) cin: usize,
    pub(crate) weight: &'a [f32],
    pub(crate) epilogue: Epilogue<'a>,
}

impl Block<'_> {
    /// The weight of output channel `k`, input channel `c`, tap `t` (`3 ky + kx`).
    #[inline(always)]
    pub(crate) fn weight(&self, k: usize, c: usize, t: usize) -> f32 {
        self.weight[(k * self.cin + c) * 9 + t]
    }

    /// Padded input row `r` (band-local, so output row `r` reads rows `r .. r + 3`) of
    /// channel `c`.
    #[inline(always)]
    pub(crate) fn row(&self, c: usize, r: usize) -> &[f32] {
        &self.band[(c * (self.rows + 2) + r) * self.wp..][..self.wp]
    }

    /// `relu?(v + bias[k])`.
    #[inline(always)]
    pub(crate) fn finish(&self, k: usize, v: f32) -> f32 {
        let v = v + self.epilogue.bias.map_or(0.0, |b| b[k]);
        if self.epilogue.relu {
            v.max(0.0)
        } else {
            v
        }
    }
}

/// The block's output rows of channels `k0 .. k0 + dst.len()` (each `dst` entry that
/// channel's rows of the block), without SIMD.
fn generic_block(b: &Block, k0: usize, dst: &mut [&mut [f32]]) {
    let strips = b.w.div_ceil(STRIP);
    for r in 0..b.rows {
        let mut s0 = 0;
        while s0 < strips {
            let sn = SB.min(strips - s0);
            let mut acc = [[[0.0f32; STRIP]; SB]; KB];
            for c in 0..b.cin {
                for ky in 0..3 {
                    let row = b.row(c, r + ky);
                    for kx in 0..3 {
                        for (k, acc_k) in acc.iter_mut().enumerate().take(dst.len()) {
                            let wt = b.weight(k0 + k, c, 3 * ky + kx);
                            for (s, acc_ks) in acc_k.iter_mut().enumerate().take(sn) {
                                let x0 = (s0 + s) * STRIP + kx;
                                for (a, &v) in acc_ks.iter_mut().zip(&row[x0..x0 + STRIP]) {
                                    *a += wt * v;
                                }
                            }
                        }
                    }
                }
            }
            for (k, out) in dst.iter_mut().enumerate() {
                let out_row = &mut out[r * b.w..(r + 1) * b.w];
                for (s, lane) in acc[k].iter().enumerate().take(sn) {
                    let x0 = (s0 + s) * STRIP;
                    let n = STRIP.min(b.w - x0);
                    for (o, &v) in out_row[x0..x0 + n].iter_mut().zip(lane) {
                        *o = b.finish(k0 + k, v);
                    }
                }
            }
            s0 += sn;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tensor::simd::Isa;

    /// Direct loops in f64.
    fn naive(x: &[f32], weight: &[f32], p: &Problem, bias: Option<&[f32]>, relu: bool) -> Vec<f32> {
        let (h, w) = (p.h as isize, p.w as isize);
        let mut out = vec![0.0f32; p.batch * p.cout * p.h * p.w];
        for n in 0..p.batch {
            for k in 0..p.cout {
                for y in 0..h {
                    for xx in 0..w {
                        let mut s = f64::from(bias.map_or(0.0, |b| b[k]));
                        for c in 0..p.cin {
                            for t in 0..9 {
                                let (iy, ix) = (y + (t / 3) as isize - 1, xx + (t % 3) as isize - 1);
                                if (0..h).contains(&iy) && (0..w).contains(&ix) {
                                    let v = x[((n * p.cin + c) * p.h + iy as usize) * p.w + ix as usize];
                                    s += f64::from(v) * f64::from(weight[(k * p.cin + c) * 9 + t]);
                                }
                            }
                        }
                        let s = s as f32;
                        out[((n * p.cout + k) * p.h + y as usize) * p.w + xx as usize] =
                            if relu { s.max(0.0) } else { s };
                    }
                }
            }
        }
        out
    }

    fn values(len: usize, seed: usize) -> Vec<f32> {
        (0..len).map(|i| (((i + seed) * 7919 % 2003) as f32 / 1001.5) - 1.0).collect()
    }

    /// Sizes that are and are not multiples of the strip and of the passes, one row,
    /// channel counts that are and are not multiples of 4, batch 1 and several.
    #[test]
    fn both_kernels_match_direct_loops() {
        let cases =
            [(1, 3, 8, 7, 17), (2, 8, 8, 20, 48), (3, 5, 3, 1, 9), (1, 8, 16, 5, 8), (2, 16, 6, 9, 26)];
        for isa in Isa::all() {
            for (i, &(batch, cin, cout, h, w)) in cases.iter().enumerate() {
                let p = Problem { batch, cin, cout, h, w, padding: (1, 1) };
                let x = values(batch * cin * h * w, i);
                let wt = values(cout * cin * 9, 100 + i);
                let bias = values(cout, 200 + i);
                for (b, relu) in [(None, false), (Some(&bias[..]), true)] {
                    let want = naive(&x, &wt, &p, b, relu);
                    let mut out = vec![f32::NAN; want.len()];
                    conv3x3(&x, &wt, p, &mut out, &mut Workspace::with_isa(isa), Epilogue { bias: b, relu });
                    let err = out.iter().zip(&want).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
                    assert!(err < 1e-4, "{}, case {i}, relu {relu}: max error {err}", isa.name());
                }
            }
        }
    }

    /// The gradients against f64 direct loops: `Σ gout · ∂y/∂x` and `Σ gout · ∂y/∂w`.
    #[test]
    fn gradients_match_direct_loops() {
        let cases = [(1, 3, 8, 7, 17), (2, 8, 8, 20, 48), (3, 5, 3, 1, 9), (2, 8, 16, 37, 26)];
        for (i, &(batch, cin, cout, h, w)) in cases.iter().enumerate() {
            let p = Problem { batch, cin, cout, h, w, padding: (1, 1) };
            let x = values(batch * cin * h * w, i);
            let wt = values(cout * cin * 9, 100 + i);
            let gout = values(batch * cout * h * w, 300 + i);
            let (mut gin_want, mut dw_want) = (vec![0.0f64; x.len()], vec![0.0f64; wt.len()]);
            for n in 0..batch {
                for k in 0..cout {
                    for y in 0..h {
                        for xx in 0..w {
                            let g = f64::from(gout[((n * cout + k) * h + y) * w + xx]);
                            for c in 0..cin {
                                for t in 0..9 {
                                    let (iy, ix) =
                                        ((y + t / 3).wrapping_sub(1), (xx + t % 3).wrapping_sub(1));
                                    if iy < h && ix < w {
                                        let xi = ((n * cin + c) * h + iy) * w + ix;
                                        let wi = (k * cin + c) * 9 + t;
                                        gin_want[xi] += g * f64::from(wt[wi]);
                                        dw_want[wi] += g * f64::from(x[xi]);
                                    }
                                }
                            }
                        }
                    }
                }
            }
            for isa in Isa::all() {
                let mut ws = Workspace::with_isa(isa);
                let mut gin = vec![f32::NAN; x.len()];
                input_grad(&gout, &wt, p, &mut gin, &mut ws);
                let mut dw = vec![f32::NAN; wt.len()];
                weight_grad(&x, &gout, p, &mut dw, &mut ws);
                for (name, got, want) in [("input", &gin, &gin_want), ("weight", &dw, &dw_want)] {
                    let peak = want.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                    let err = got
                        .iter()
                        .zip(want.iter())
                        .map(|(&a, &b)| (f64::from(a) - b).abs())
                        .fold(0.0, f64::max);
                    assert!(
                        err / peak < 1e-5,
                        "case {i}, {}: {name} gradient error {err} (peak {peak})",
                        isa.name()
                    );
                }
            }
        }
    }

    #[test]
    fn the_weight_gradient_does_not_depend_on_the_thread_count() {
        let p = Problem { batch: 2, cin: 8, cout: 8, h: 40, w: 33, padding: (1, 1) };
        let x = values(2 * 8 * 40 * 33, 5);
        let gout = values(2 * 8 * 40 * 33, 6);
        for isa in Isa::all() {
            let run = |threads| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                let mut dw = vec![0.0f32; 8 * 8 * 9];
                pool.install(|| weight_grad(&x, &gout, p, &mut dw, &mut Workspace::with_isa(isa)));
                dw.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            };
            assert_eq!(run(1), run(2), "{}", isa.name());
            assert_eq!(run(1), run(3), "{}", isa.name());
        }
    }
}
