//! The AVX2 + FMA kernel of the direct 3×3 convolution (`tensor::direct3x3`) and of its
//! weight gradient. Unsafe code is limited to unaligned 8-float loads from rows whose
//! length is checked before the loop that reads them, and to calling `#[target_feature]`
//! functions, which the [`Avx2Fma`] token proves the CPU runs.
#![allow(unsafe_code)] // reason: a measured SIMD kernel; every unsafe entry has a SAFETY note

use std::arch::x86_64::*;

use super::super::direct3x3::{Block, KB, SB, STRIP};
use super::Avx2Fma;

/// [`super::generic_block`] with AVX2 + FMA.
pub(crate) fn block(_: Avx2Fma, b: &Block, k0: usize, dst: &mut [&mut [f32]]) {
    // SAFETY: the token proves the CPU has AVX2 and FMA.
    unsafe {
        match dst.len() {
            4 => rows::<4>(b, k0, dst),
            3 => rows::<3>(b, k0, dst),
            2 => rows::<2>(b, k0, dst),
            _ => rows::<1>(b, k0, dst),
        }
    }
}

#[target_feature(enable = "avx2,fma")]
unsafe fn rows<const K: usize>(b: &Block, k0: usize, dst: &mut [&mut [f32]]) {
    let strips = b.w.div_ceil(STRIP);
    for r in 0..b.rows {
        let mut s0 = 0;
        while s0 + SB <= strips {
            let acc = pass::<K, SB>(b, k0, r, s0);
            store(b, k0, r, s0, &acc, dst);
            s0 += SB;
        }
        match strips - s0 {
            2 => store(b, k0, r, s0, &pass::<K, 2>(b, k0, r, s0), dst),
            1 => store(b, k0, r, s0, &pass::<K, 1>(b, k0, r, s0), dst),
            _ => {}
        }
    }
}

/// The sums of `K` output channels from `k0` over `S` strips from strip `s0` of output
/// row `r`.
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn pass<const K: usize, const S: usize>(
    b: &Block,
    k0: usize,
    r: usize,
    s0: usize,
) -> [[__m256; S]; K] {
    debug_assert!(K <= KB && S <= SB);
    let mut acc = [[_mm256_setzero_ps(); S]; K];
    let x0 = s0 * STRIP;
    for c in 0..b.cin {
        let w = &b.weight[(k0 * b.cin + c) * 9..];
        for ky in 0..3 {
            let row = b.row(c, r + ky);
            // the last load of this pass reads row[x0 + 2 + (S − 1)·8 ..][..8]
            assert!(x0 + S * STRIP + 2 <= row.len());
            for kx in 0..3 {
                let mut v = [_mm256_setzero_ps(); S];
                for (s, v) in v.iter_mut().enumerate() {
                    // SAFETY: x0 + s·8 + kx + 8 ≤ x0 + S·8 + 2 ≤ row.len() (asserted above).
                    *v = _mm256_loadu_ps(row.as_ptr().add(x0 + s * STRIP + kx));
                }
                for (k, acc) in acc.iter_mut().enumerate() {
                    let wt = _mm256_set1_ps(w[k * b.cin * 9 + 3 * ky + kx]);
                    for (a, &v) in acc.iter_mut().zip(&v) {
                        *a = _mm256_fmadd_ps(wt, v, *a);
                    }
                }
            }
        }
    }
    acc
}

/// [`super::weight_grad_block`] with AVX2 + FMA.
pub(crate) fn weight_grad_block(
    _: Avx2Fma,
    band: &[f32],
    sizes: (usize, usize, usize, usize),
    grads: &[f32],
    channels: (usize, usize),
    part: &mut [f32],
) {
    // SAFETY: the token proves the CPU has AVX2 and FMA.
    unsafe { weight_grad_impl(band, sizes, grads, channels, part) }
}

#[target_feature(enable = "avx2,fma")]
unsafe fn weight_grad_impl(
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
                let mut acc = [[_mm256_setzero_ps(); 3]; KB];
                let mut tail = [[0.0f32; 3]; KB];
                for r in 0..rows {
                    let v = &band[(c * (rows + 2) + r + ky) * wp..][..wp];
                    // channels past `kn` repeat the last one; their sums are dropped
                    let g: [&[f32]; KB] =
                        std::array::from_fn(|k| &grads[(k0 + k.min(kn - 1)) * plane + r * w..][..w]);
                    // the last loads read v[full − 8 + 2 ..][..8] and g[k][full − 8 ..][..8]
                    assert!(full + 2 <= v.len());
                    let mut s = 0;
                    while s < full {
                        // SAFETY: s + 8 ≤ full ≤ w = g[k].len(), and s + kx + 8 ≤ full + 2 ≤ v.len().
                        let vs = [0, 1, 2].map(|kx| _mm256_loadu_ps(v.as_ptr().add(s + kx)));
                        for (acc_k, g_k) in acc.iter_mut().zip(&g) {
                            let gs = _mm256_loadu_ps(g_k.as_ptr().add(s));
                            for (a, &x) in acc_k.iter_mut().zip(&vs) {
                                *a = _mm256_fmadd_ps(gs, x, *a);
                            }
                        }
                        s += STRIP;
                    }
                    for xx in full..w {
                        for (tail_k, g_k) in tail.iter_mut().zip(&g) {
                            for (t, kx) in tail_k.iter_mut().zip(0..3) {
                                *t += g_k[xx] * v[xx + kx];
                            }
                        }
                    }
                }
                for k in 0..kn {
                    for kx in 0..3 {
                        let mut lanes = [0.0f32; STRIP];
                        // SAFETY: `lanes` holds 8 writable f32.
                        _mm256_storeu_ps(lanes.as_mut_ptr(), acc[k][kx]);
                        part[((k0 + k) * cin + c) * 9 + 3 * ky + kx] =
                            lanes.iter().sum::<f32>() + tail[k][kx];
                    }
                }
            }
        }
    }
}

/// Bias, ReLU and the store of one pass's sums into row `r` of the `K` planes `dst`.
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn store<const K: usize, const S: usize>(
    b: &Block,
    k0: usize,
    r: usize,
    s0: usize,
    acc: &[[__m256; S]; K],
    dst: &mut [&mut [f32]],
) {
    for (k, (acc, out)) in acc.iter().zip(dst.iter_mut()).enumerate() {
        let bias = _mm256_set1_ps(b.epilogue.bias.map_or(0.0, |bias| bias[k0 + k]));
        let out_row = &mut out[r * b.w..(r + 1) * b.w];
        for (s, &a) in acc.iter().enumerate() {
            let mut v = _mm256_add_ps(a, bias);
            if b.epilogue.relu {
                v = _mm256_max_ps(v, _mm256_setzero_ps());
            }
            let x0 = (s0 + s) * STRIP;
            if x0 + STRIP <= b.w {
                let o = &mut out_row[x0..x0 + STRIP];
                // SAFETY: `o` holds 8 writable f32; storeu needs no alignment.
                _mm256_storeu_ps(o.as_mut_ptr(), v);
            } else {
                let mut lane = [0.0f32; STRIP];
                // SAFETY: `lane` holds 8 writable f32.
                _mm256_storeu_ps(lane.as_mut_ptr(), v);
                out_row[x0..].copy_from_slice(&lane[..b.w - x0]);
            }
        }
    }
}
