//! Winograd weight gradient of a stride-1 3×3 convolution.
//!
//! Forward per tile: `Y = Aᵀ [(G g Gᵀ) ⊙ (Bᵀ d B)] A`, summed over input channels. Hence
//! `dL/dg = Σ_tiles Gᵀ [(A dY Aᵀ) ⊙ (Bᵀ d B)] G`: per transformed position `xi`, one GEMM
//! `dU[xi] (Cout × Cin) += M̄[xi]ᵀ · V[xi]` over the tiles, then `Gᵀ dU G` per kernel.
//! Each block makes the bands of input and output-gradient rows it reads channels-innermost
//! in its own scratch; the input gradient is a [`run_planes`] of the output gradient.

use rayon::prelude::*;

use super::gemm::{gemm, Parallelism};
#[cfg(target_arch = "x86_64")]
use super::simd::winograd as simd;
use super::winograd::{
    band, band_len, input_grad_problem, round_up, rows_per_block, run_planes, Epilogue, Problem,
    WinogradVariant,
};
use super::winograd_tiles::{grad_tile, input_tile, kernel_grad, Tiling, F2, F4, LANES};
use super::workspace::{aligned, aligned_mut, Workspace, ALIGN_PAD};

/// Backward of a forward stride-1 3×3 convolution of `x` `[N, Cin, H, W]` with `weight`
/// and sizes `p`, given `grad_out` `[N, Cout, Ho, Wo]`: the weight gradient into `dw`
/// `[Cout, Cin, 3, 3]` and, if asked, the input gradient into `grad_in` `[N, Cin, H, W]`.
#[allow(clippy::too_many_arguments)] // reason: both gradients of one layer, on plain slices
pub(crate) fn conv3x3_backward(
    x: &[f32],
    weight: &[f32],
    grad_out: &[f32],
    p: Problem,
    dw: &mut [f32],
    grad_in: Option<&mut [f32]>,
    ws: &mut Workspace,
    v: WinogradVariant,
) {
    match v {
        WinogradVariant::F2 => run::<2, 4, F2>(x, weight, grad_out, p, dw, grad_in, ws),
        WinogradVariant::F4 => run::<4, 6, F4>(x, weight, grad_out, p, dw, grad_in, ws),
    }
}

fn run<const M: usize, const A: usize, T: Tiling<M, A>>(
    x: &[f32],
    weight: &[f32],
    grad_out: &[f32],
    p: Problem,
    dw: &mut [f32],
    grad_in: Option<&mut [f32]>,
    ws: &mut Workspace,
) {
    let (cp, kp) = (round_up(p.cin, LANES), round_up(p.cout, LANES));
    let (h, w) = (p.h, p.w);
    let (ho, wo) = (h + 2 * p.padding.0 - 2, w + 2 * p.padding.1 - 2);
    let (ty, tx) = (ho.div_ceil(M), wo.div_ceil(M));

    let rows_per_block = rows_per_block(p.batch, ty, tx);
    let blocks_per_image = ty.div_ceil(rows_per_block);
    let blocks = p.batch * blocks_per_image;
    let threads = rayon::current_num_threads().max(1);
    let per_group = blocks.div_ceil(threads.min(blocks).max(1));
    let groups = blocks.div_ceil(per_group);
    let max_tiles = rows_per_block * tx;
    let (v_len, m_len, du_len) = (A * A * max_tiles * cp, A * A * max_tiles * kp, A * A * kp * cp);
    let x_len = band_len::<M, A>(rows_per_block, w, cp);
    // the output gradient's band: tile rows of M rows, no padding (band::<M, M>)
    let gp = Problem { cin: p.cout, h: ho, w: wo, padding: (0, 0), ..p };
    let g_len = band_len::<M, M>(rows_per_block, wo, kp);
    let scratch = du_len + v_len + m_len + x_len + g_len;
    let isa = ws.isa();
    let bufs = ws.buffers(groups, scratch + ALIGN_PAD);
    bufs.par_iter_mut().enumerate().for_each(|(gi, buf)| {
        let (du, rest) = aligned_mut(buf, scratch).split_at_mut(du_len);
        let (vbuf, rest) = rest.split_at_mut(v_len);
        let (mbuf, rest) = rest.split_at_mut(m_len);
        let (xbuf, gbuf) = rest.split_at_mut(x_len);
        for (j, b) in (gi * per_group..((gi + 1) * per_group).min(blocks)).enumerate() {
            let (n, g) = (b / blocks_per_image, b % blocks_per_image);
            let ty0 = g * rows_per_block;
            let tiles = ((ty0 + rows_per_block).min(ty) - ty0) * tx;
            let ty1 = (ty0 + rows_per_block).min(ty);
            let (image, rows, y_off) = band::<M, A>(isa, x, n, &p, cp, (ty0, ty1), &mut xbuf[..]);
            let (grad, grad_rows, g_off) = band::<M, M>(isa, grad_out, n, &gp, kp, (ty0, ty1), &mut gbuf[..]);
            for t in 0..tiles {
                let (tyy, txx) = (ty0 + t / tx, t % tx);
                let y0 = (tyy * M) as isize - (p.padding.0 + y_off) as isize;
                let x0 = (txx * M) as isize - p.padding.1 as isize;
                input_tile::<M, A, T>(isa, image, rows, w, cp, (y0, x0), vbuf, t, tiles);
                grad_tile::<M, A, T>(
                    isa,
                    grad,
                    grad_rows,
                    wo,
                    kp,
                    (tyy * M - g_off, txx * M),
                    mbuf,
                    t,
                    tiles,
                );
            }
            for xi in 0..A * A {
                let mx = &mbuf[xi * tiles * kp..][..tiles * kp];
                let vx = &vbuf[xi * tiles * cp..][..tiles * cp];
                gemm(
                    kp,
                    cp,
                    tiles,
                    mx,
                    true,
                    vx,
                    false,
                    &mut du[xi * kp * cp..][..kp * cp],
                    j > 0,
                    Parallelism::Seq,
                );
            }
        }
    });
    let parts: Vec<&[f32]> = bufs[..groups].iter().map(|b| aligned(b, du_len)).collect();
    match isa.avx2_fma() {
        #[cfg(target_arch = "x86_64")]
        Some(t) => simd::kernel_grads::<A>(t, &T::G, &parts, (p.cin, p.cout), (cp, kp), dw),
        _ => {
            let mut du = [[0.0f32; A]; A];
            let mut g = [0.0f32; 9];
            for k in 0..p.cout {
                for c in 0..p.cin {
                    for (xi, v) in du.iter_mut().flatten().enumerate() {
                        *v = parts.iter().map(|b| b[(xi * kp + k) * cp + c]).sum();
                    }
                    kernel_grad::<M, A, T>(&du, &mut g);
                    dw[(k * p.cin + c) * 9..][..9].copy_from_slice(&g);
                }
            }
        }
    }
    if let Some(gi) = grad_in {
        let q = input_grad_problem(&p);
        run_planes::<M, A, T>(grad_out, weight, true, q, gi, ws, Epilogue::default());
    }
}
