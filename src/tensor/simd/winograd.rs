//! AVX2 + FMA kernels for the F(4×4, 3×3) tile transforms, the kernel transform and the
//! channels-innermost copy, one 16-channel lane as two `ymm` registers (the generic code
//! in `winograd_tiles` compiled to array moves and scalar shuffles; 256-bit rather than
//! 512-bit intrinsics because the crate's MSRV predates the AVX-512 ones, and Zen 4 splits
//! `zmm` work into two 256-bit halves anyway). Each kernel takes the [`Avx2Fma`] token and
//! computes what its generic counterpart does, as the tests here and in
//! `tests/tensor_winograd.rs` check.
//!
//! Unsafe code here is limited to unaligned 8-float loads and stores from slices whose
//! length is checked just before, and to calling `#[target_feature]` functions, which the
//! token proves the CPU runs.
#![allow(unsafe_code)] // reason: measured SIMD kernels; every unsafe entry has a SAFETY note

use std::arch::x86_64::*;

use super::super::winograd_tiles::{TileDst, LANES};
use super::Avx2Fma;
/// 16 f32 lanes (one `LANES` block of channels) as two 256-bit halves.
#[derive(Clone, Copy)]
struct L([__m256; 2]);

/// Loads `s[..16]`.
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn ld(s: &[f32]) -> L {
    let s = &s[..LANES];
    // SAFETY: `s` holds 16 f32 (bounds-checked above); loadu needs no alignment.
    L([_mm256_loadu_ps(s.as_ptr()), _mm256_loadu_ps(s[8..].as_ptr())])
}

/// Stores into `d[..16]`.
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn st(d: &mut [f32], v: L) {
    let d = &mut d[..LANES];
    // SAFETY: `d` holds 16 writable f32 (bounds-checked above); storeu is unaligned.
    _mm256_storeu_ps(d.as_mut_ptr(), v.0[0]);
    _mm256_storeu_ps(d[8..].as_mut_ptr(), v.0[1]);
}

#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn zero() -> L {
    L([_mm256_setzero_ps(); 2])
}

#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn splat(x: f32) -> L {
    L([_mm256_set1_ps(x); 2])
}

/// Lane-wise operations on both halves: `name(a, b)` is `op(a, b)`, and `name(a, b, c)`
/// is `op(a, b, c)` (`fma`: `a · b + c`, `fnma`: `c − a · b`).
macro_rules! lanewise {
    ($($name:ident($($arg:ident),+) = $op:ident;)+) => {$(
        #[inline]
        #[target_feature(enable = "avx2,fma")]
        unsafe fn $name($($arg: L),+) -> L {
            L([$op($($arg.0[0]),+), $op($($arg.0[1]),+)])
        }
    )+};
}

lanewise! {
    add(a, b) = _mm256_add_ps;
    sub(a, b) = _mm256_sub_ps;
    mul(a, b) = _mm256_mul_ps;
    max(a, b) = _mm256_max_ps;
    fma(a, b, c) = _mm256_fmadd_ps;
    fnma(a, b, c) = _mm256_fnmadd_ps;
}

/// Six lanes `stride` values apart (six pixels of a tile row, or six positions of a
/// transformed tile column); a macro so it always inlines.
macro_rules! ld6 {
    ($s:expr, $stride:expr) => {{
        let (s, k): (&[f32], usize) = ($s, $stride);
        [ld(s), ld(&s[k..]), ld(&s[2 * k..]), ld(&s[3 * k..]), ld(&s[4 * k..]), ld(&s[5 * k..])]
    }};
}

/// `Bᵀ · d` of F(4×4) (the matrix of `winograd_tiles`' tests), lane-wise.
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn bt(d: [L; 6]) -> [L; 6] {
    let (four, five, two) = (splat(4.0), splat(5.0), splat(2.0));
    let (s12, s34, m12, m43) = (add(d[1], d[2]), add(d[3], d[4]), sub(d[1], d[2]), sub(d[4], d[3]));
    let (m42, m31) = (sub(d[4], d[2]), sub(d[3], d[1]));
    [
        fma(four, d[0], fnma(five, d[2], d[4])),
        fnma(four, s12, s34),
        fma(four, m12, m43),
        fma(two, m31, m42),
        fnma(two, m31, m42),
        fma(four, d[1], fnma(five, d[3], d[5])),
    ]
}

/// `Aᵀ · m` of F(4×4), lane-wise.
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn at(m: [L; 6]) -> [L; 4] {
    let (a, b, c, d) = (add(m[1], m[2]), sub(m[1], m[2]), add(m[3], m[4]), sub(m[3], m[4]));
    [add(add(m[0], a), c), fma(splat(2.0), d, b), fma(splat(4.0), c, a), add(fma(splat(8.0), d, b), m[5])]
}

/// `A · y` of F(4×4) (the adjoint of [`at`]), lane-wise.
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn a(y: [L; 4]) -> [L; 6] {
    let (even, odd) = (add(y[0], y[2]), add(y[1], y[3]));
    let (even4, odd2) = (fma(splat(4.0), y[2], y[0]), fma(splat(8.0), y[3], mul(splat(2.0), y[1])));
    [y[0], add(even, odd), sub(even, odd), add(even4, odd2), sub(even4, odd2), y[3]]
}

/// F(4×4) input transform, as `winograd_tiles::input_tile` (same arguments).
#[allow(clippy::too_many_arguments)] // reason: input_tile's signature
pub(crate) fn input_tile_f4(
    _: Avx2Fma,
    image: &[f32],
    h: usize,
    w: usize,
    cp: usize,
    at: (isize, isize),
    v: &mut [f32],
    tile: usize,
    tiles: usize,
) {
    // SAFETY: the token proves the CPU has AVX2 and FMA.
    unsafe { input_tile_impl(image, h, w, cp, at, v, tile, tiles) }
}

#[allow(clippy::too_many_arguments)] // reason: input_tile's signature
#[allow(clippy::needless_range_loop)] // reason: j, l, q index rows and columns of the tile
#[target_feature(enable = "avx2,fma")]
unsafe fn input_tile_impl(
    image: &[f32],
    h: usize,
    w: usize,
    cp: usize,
    (y0, x0): (isize, isize),
    v: &mut [f32],
    tile: usize,
    tiles: usize,
) {
    let cols_ok: [bool; 6] = std::array::from_fn(|l| (0..w as isize).contains(&(x0 + l as isize)));
    let rows_ok: [bool; 6] = std::array::from_fn(|j| (0..h as isize).contains(&(y0 + j as isize)));
    let interior = cols_ok.iter().chain(&rows_ok).all(|&ok| ok);
    let rs = w * cp;
    for cc in (0..cp).step_by(LANES) {
        // rows first: r[j] = Bᵀ · (row j of the tile), zero outside the image
        let r = if interior {
            let px = &image[(y0 as usize * w + x0 as usize) * cp + cc..];
            [
                bt(ld6!(px, cp)),
                bt(ld6!(&px[rs..], cp)),
                bt(ld6!(&px[2 * rs..], cp)),
                bt(ld6!(&px[3 * rs..], cp)),
                bt(ld6!(&px[4 * rs..], cp)),
                bt(ld6!(&px[5 * rs..], cp)),
            ]
        } else {
            let mut r = [[zero(); 6]; 6];
            for j in 0..6 {
                if !rows_ok[j] {
                    continue;
                }
                let y = (y0 + j as isize) as usize;
                let mut d = [zero(); 6];
                for l in 0..6 {
                    if cols_ok[l] {
                        d[l] = ld(&image[(y * w + (x0 + l as isize) as usize) * cp + cc..]);
                    }
                }
                r[j] = bt(d);
            }
            r
        };
        for q in 0..6 {
            let col = bt([r[0][q], r[1][q], r[2][q], r[3][q], r[4][q], r[5][q]]);
            for (i, &c) in col.iter().enumerate() {
                st(&mut v[((i * 6 + q) * tiles + tile) * cp + cc..], c);
            }
        }
    }
}

/// F(4×4) output transform with bias and ReLU, as `winograd_tiles::output_tile`.
pub(crate) fn output_tile_f4(
    _: Avx2Fma,
    m_buf: &[f32],
    tile: usize,
    tiles: usize,
    kp: usize,
    dst: &mut TileDst,
) {
    // SAFETY: the token proves the CPU has AVX2 and FMA.
    unsafe { output_tile_impl(m_buf, tile, tiles, kp, dst) }
}

#[allow(clippy::needless_range_loop)] // reason: i picks row i of every column
#[target_feature(enable = "avx2,fma")]
unsafe fn output_tile_impl(m_buf: &[f32], tile: usize, tiles: usize, kp: usize, dst: &mut TileDst) {
    let (rows, cols_in) = dst.size;
    let (y0, x0) = dst.at;
    let channels = dst.planes.len();
    let mut staged = [0.0f32; 4 * LANES];
    let s = tiles * kp;
    for kc in (0..channels).step_by(LANES) {
        let kn = LANES.min(channels - kc);
        let mut bias = [0.0f32; LANES];
        if let Some(b) = dst.bias {
            bias[..kn].copy_from_slice(&b[kc..kc + kn]);
        }
        let bias = ld(&bias);
        // columns first: c[e] = Aᵀ · (column e of the 6×6 tile); then rows
        let m = &m_buf[tile * kp + kc..];
        let c = [
            at(ld6!(m, 6 * s)),
            at(ld6!(&m[s..], 6 * s)),
            at(ld6!(&m[2 * s..], 6 * s)),
            at(ld6!(&m[3 * s..], 6 * s)),
            at(ld6!(&m[4 * s..], 6 * s)),
            at(ld6!(&m[5 * s..], 6 * s)),
        ];
        for i in 0..rows {
            let mut o = at([c[0][i], c[1][i], c[2][i], c[3][i], c[4][i], c[5][i]]);
            for v in &mut o {
                *v = add(*v, bias);
                if dst.relu {
                    *v = max(*v, zero());
                }
            }
            // 4 × 8 transposes within 128-bit blocks: half h's t[r] block q holds the
            // 4 values of channel 8h + 4q + r
            let at = (y0 + i) * dst.wo + x0;
            for h in 0..2 {
                let lo01 = _mm256_castps_pd(_mm256_unpacklo_ps(o[0].0[h], o[1].0[h]));
                let hi01 = _mm256_castps_pd(_mm256_unpackhi_ps(o[0].0[h], o[1].0[h]));
                let lo23 = _mm256_castps_pd(_mm256_unpacklo_ps(o[2].0[h], o[3].0[h]));
                let hi23 = _mm256_castps_pd(_mm256_unpackhi_ps(o[2].0[h], o[3].0[h]));
                let t = [
                    _mm256_castpd_ps(_mm256_unpacklo_pd(lo01, lo23)),
                    _mm256_castpd_ps(_mm256_unpackhi_pd(lo01, lo23)),
                    _mm256_castpd_ps(_mm256_unpacklo_pd(hi01, hi23)),
                    _mm256_castpd_ps(_mm256_unpackhi_pd(hi01, hi23)),
                ];
                if cols_in == 4 && kn == LANES {
                    // each 128-bit half straight to its channel's plane
                    for (r, &tr) in t.iter().enumerate() {
                        let halves = [_mm256_castps256_ps128(tr), _mm256_extractf128_ps::<1>(tr)];
                        for (q, &half) in halves.iter().enumerate() {
                            let d = &mut dst.planes[kc + 8 * h + 4 * q + r][at..at + 4];
                            // SAFETY: `d` holds 4 writable f32 (bounds-checked above).
                            _mm_storeu_ps(d.as_mut_ptr(), half);
                        }
                    }
                    continue;
                }
                for (r, &tr) in t.iter().enumerate() {
                    let d = &mut staged[(h * 4 + r) * 8..][..8];
                    // SAFETY: `d` holds 8 writable f32 (bounds-checked above).
                    _mm256_storeu_ps(d.as_mut_ptr(), tr);
                }
                for (c8, plane) in dst.planes[kc + (8 * h).min(kn)..kc + kn].iter_mut().take(8).enumerate() {
                    let from = (h * 4 + c8 % 4) * 8 + c8 / 4 * 4;
                    plane[at..at + cols_in].copy_from_slice(&staged[from..from + cols_in]);
                }
            }
        }
    }
}

/// F(4×4) output-gradient transform, as `winograd_tiles::grad_tile` (same arguments).
#[allow(clippy::too_many_arguments)] // reason: grad_tile's signature
pub(crate) fn grad_tile_f4(
    _: Avx2Fma,
    grad: &[f32],
    ho: usize,
    wo: usize,
    kp: usize,
    at: (usize, usize),
    mbar: &mut [f32],
    tile: usize,
    tiles: usize,
) {
    // SAFETY: the token proves the CPU has AVX2 and FMA.
    unsafe { grad_tile_impl(grad, ho, wo, kp, at, mbar, tile, tiles) }
}

#[allow(clippy::too_many_arguments)] // reason: grad_tile's signature
#[allow(clippy::needless_range_loop)] // reason: e picks column e of every row
#[target_feature(enable = "avx2,fma")]
unsafe fn grad_tile_impl(
    grad: &[f32],
    ho: usize,
    wo: usize,
    kp: usize,
    (y0, x0): (usize, usize),
    mbar: &mut [f32],
    tile: usize,
    tiles: usize,
) {
    let (rows, cols) = (ho.saturating_sub(y0).min(4), wo.saturating_sub(x0).min(4));
    for kc in (0..kp).step_by(LANES) {
        // rows first: r[i] = A · (row i of the 4×4 gradient tile), zero outside
        let mut r = [[zero(); 6]; 4];
        for i in 0..rows {
            let row = &grad[((y0 + i) * wo + x0) * kp + kc..];
            let mut d = [zero(); 4];
            if cols == 4 {
                d = [ld(row), ld(&row[kp..]), ld(&row[2 * kp..]), ld(&row[3 * kp..])];
            } else {
                for (j, dj) in d.iter_mut().enumerate().take(cols) {
                    *dj = ld(&row[j * kp..]);
                }
            }
            r[i] = a(d);
        }
        for e in 0..6 {
            let col = a([r[0][e], r[1][e], r[2][e], r[3][e]]);
            for (i, &c) in col.iter().enumerate() {
                st(&mut mbar[((i * 6 + e) * tiles + tile) * kp + kc..], c);
            }
        }
    }
}

/// Every entry of the kernel transform matrix `G` broadcast to a lane.
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn splat_matrix<const A: usize>(g_mat: &[[f32; 3]; A]) -> [[L; 3]; A] {
    let mut gm = [[zero(); 3]; A];
    for (gr, row) in gm.iter_mut().zip(g_mat) {
        for (v, &x) in gr.iter_mut().zip(row) {
            *v = splat(x);
        }
    }
    gm
}

/// The kernel transform of `winograd::weight_transform`, 16 output channels at a time:
/// `u[((a·α + e)·cp + c)·kp + k] = (G g Gᵀ)[a][e]` of the 3×3 kernel `g` joining input
/// channel `c` to output channel `k`, read from `weight` `[cout, cin, 3, 3]`, or with
/// `flipped` from `[cin = k, cout = c, 3, 3]` rotated by 180°. Writes every `k < kp` of
/// every `c < cin` (lanes past `cout` zero); rows `c ≥ cin` are left to the caller.
pub(crate) fn weight_transform<const A: usize>(
    _: Avx2Fma,
    g_mat: &[[f32; 3]; A],
    weight: &[f32],
    flipped: bool,
    (cin, cout): (usize, usize),
    (cp, kp): (usize, usize),
    u: &mut [f32],
) {
    // SAFETY: the token proves the CPU has AVX2 and FMA.
    unsafe { weight_impl(g_mat, weight, flipped, (cin, cout), (cp, kp), u) }
}

#[target_feature(enable = "avx2,fma")]
unsafe fn weight_impl<const A: usize>(
    g_mat: &[[f32; 3]; A],
    weight: &[f32],
    flipped: bool,
    (cin, cout): (usize, usize),
    (cp, kp): (usize, usize),
    u: &mut [f32],
) {
    let gm = splat_matrix(g_mat);
    let mut lanes = [0.0f32; 9 * LANES];
    for c in 0..cin {
        for kb in (0..kp).step_by(LANES) {
            let kn = LANES.min(cout.saturating_sub(kb));
            lanes.fill(0.0);
            for e in 0..kn {
                let k = kb + e;
                for i in 0..9 {
                    lanes[i * LANES + e] = if flipped {
                        weight[(c * cout + k) * 9 + 8 - i]
                    } else {
                        weight[(k * cin + c) * 9 + i]
                    };
                }
            }
            let mut g = [zero(); 9];
            for (i, gi) in g.iter_mut().enumerate() {
                *gi = ld(&lanes[i * LANES..]);
            }
            // t[a][j] = Σ_i G[a][i] g[i][j]; then u[a][e] = Σ_j t[a][j] G[e][j]
            let mut t = [[zero(); 3]; A];
            for (ta, ga) in t.iter_mut().zip(&gm) {
                for (j, v) in ta.iter_mut().enumerate() {
                    *v = fma(ga[2], g[6 + j], fma(ga[1], g[3 + j], mul(ga[0], g[j])));
                }
            }
            for (a, ta) in t.iter().enumerate() {
                for (e, ge) in gm.iter().enumerate() {
                    let s = fma(ta[2], ge[2], fma(ta[1], ge[1], mul(ta[0], ge[0])));
                    st(&mut u[((a * A + e) * cp + c) * kp + kb..], s);
                }
            }
        }
    }
}

/// The kernel gradients `Gᵀ · dU · G` of `winograd_tiles::kernel_grad`, 16 input
/// channels at a time: `dU[xi][k][c]` is the sum over `parts` of `part[(xi·kp + k)·cp + c]`,
/// and `dw[(k·cin + c)·9 + 3i + j]` receives the 3×3 result for `k < cout`, `c < cin`.
pub(crate) fn kernel_grads<const A: usize>(
    _: Avx2Fma,
    g_mat: &[[f32; 3]; A],
    parts: &[&[f32]],
    (cin, cout): (usize, usize),
    (cp, kp): (usize, usize),
    dw: &mut [f32],
) {
    // SAFETY: the token proves the CPU has AVX2 and FMA.
    unsafe { kernel_grads_impl(g_mat, parts, (cin, cout), (cp, kp), dw) }
}

#[target_feature(enable = "avx2,fma")]
unsafe fn kernel_grads_impl<const A: usize>(
    g_mat: &[[f32; 3]; A],
    parts: &[&[f32]],
    (cin, cout): (usize, usize),
    (cp, kp): (usize, usize),
    dw: &mut [f32],
) {
    let gm = splat_matrix(g_mat);
    let mut staged = [0.0f32; 9 * LANES];
    for k in 0..cout {
        for cb in (0..cin).step_by(LANES) {
            // t[a][j] = Σ_e dU[a][e] G[e][j]
            let mut t = [[zero(); 3]; A];
            for (a, ta) in t.iter_mut().enumerate() {
                for (e, ge) in gm.iter().enumerate() {
                    let at = ((a * A + e) * kp + k) * cp + cb;
                    let mut du = ld(&parts[0][at..]);
                    for part in &parts[1..] {
                        du = add(du, ld(&part[at..]));
                    }
                    for (v, &gj) in ta.iter_mut().zip(ge) {
                        *v = fma(du, gj, *v);
                    }
                }
            }
            // g[i][j] = Σ_a G[a][i] t[a][j], staged per (i, j) then spread per channel
            for i in 0..3 {
                for j in 0..3 {
                    let mut s = zero();
                    for (ga, ta) in gm.iter().zip(&t) {
                        s = fma(ga[i], ta[j], s);
                    }
                    st(&mut staged[(i * 3 + j) * LANES..], s);
                }
            }
            for e in 0..LANES.min(cin - cb) {
                let out = &mut dw[(k * cin + cb + e) * 9..][..9];
                for (ij, o) in out.iter_mut().enumerate() {
                    *o = staged[ij * LANES + e];
                }
            }
        }
    }
}

/// Writes `LANES` channel rows `planes[c][x0..x0 + 16]` as 16 pixels of `LANES`
/// channels each, `row[(x0 + x)·cp + cb ..][..16]`: four 8 × 8 transposes in registers.
pub(crate) fn transpose_block(
    _: Avx2Fma,
    planes: &[&[f32]; LANES],
    x0: usize,
    row: &mut [f32],
    cp: usize,
    cb: usize,
) {
    // SAFETY: the token proves the CPU has AVX2 and FMA.
    unsafe {
        for hc in 0..2 {
            for hx in 0..2 {
                let rows: [&[f32]; 8] = std::array::from_fn(|i| &planes[8 * hc + i][x0 + 8 * hx..]);
                transpose8(&rows, &mut row[(x0 + 8 * hx) * cp + cb + 8 * hc..], cp);
            }
        }
    }
}

/// `out[p·stride ..][..8]` = column `p` of the 8 × 8 block whose row `i` is `rows[i][..8]`.
#[target_feature(enable = "avx2,fma")]
unsafe fn transpose8(rows: &[&[f32]; 8], out: &mut [f32], stride: usize) {
    let mut r = [_mm256_setzero_ps(); 8];
    for (ri, src) in r.iter_mut().zip(rows) {
        let src = &src[..8];
        // SAFETY: `src` holds 8 f32 (bounds-checked above).
        *ri = _mm256_loadu_ps(src.as_ptr());
    }
    let t: [__m256; 8] = [
        _mm256_unpacklo_ps(r[0], r[1]),
        _mm256_unpackhi_ps(r[0], r[1]),
        _mm256_unpacklo_ps(r[2], r[3]),
        _mm256_unpackhi_ps(r[2], r[3]),
        _mm256_unpacklo_ps(r[4], r[5]),
        _mm256_unpackhi_ps(r[4], r[5]),
        _mm256_unpacklo_ps(r[6], r[7]),
        _mm256_unpackhi_ps(r[6], r[7]),
    ];
    // u[m] (rows 0..4) and u[4 + m] (rows 4..8) hold columns m and m + 4
    let u: [__m256; 8] = [
        _mm256_shuffle_ps::<0x44>(t[0], t[2]),
        _mm256_shuffle_ps::<0xEE>(t[0], t[2]),
        _mm256_shuffle_ps::<0x44>(t[1], t[3]),
        _mm256_shuffle_ps::<0xEE>(t[1], t[3]),
        _mm256_shuffle_ps::<0x44>(t[4], t[6]),
        _mm256_shuffle_ps::<0xEE>(t[4], t[6]),
        _mm256_shuffle_ps::<0x44>(t[5], t[7]),
        _mm256_shuffle_ps::<0xEE>(t[5], t[7]),
    ];
    for m in 0..4 {
        let lo = &mut out[m * stride..][..8];
        // SAFETY: `lo` holds 8 writable f32 (bounds-checked above).
        _mm256_storeu_ps(lo.as_mut_ptr(), _mm256_permute2f128_ps::<0x20>(u[m], u[4 + m]));
        let hi = &mut out[(m + 4) * stride..][..8];
        // SAFETY: as above.
        _mm256_storeu_ps(hi.as_mut_ptr(), _mm256_permute2f128_ps::<0x31>(u[m], u[4 + m]));
    }
}

#[cfg(test)]
mod tests {
    use crate::tensor::simd::Isa;
    use crate::tensor::{conv2d_into_with, Conv2dParams, ConvAlgo, Tensor, Workspace};
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    fn random(shape: &[usize], rng: &mut StdRng) -> Tensor {
        let n = shape.iter().product();
        Tensor::from_vec(shape, (0..n).map(|_| rng.random_range(-1.0f32..1.0)).collect()).unwrap()
    }

    fn max_rel(a: &Tensor, b: &Tensor) -> f32 {
        let peak = b.data().iter().fold(0.0f32, |m, v| m.max(v.abs()));
        a.data().iter().zip(b.data()).fold(0.0f32, |m, (x, y)| m.max((x - y).abs())) / peak
    }

    /// Forward (bias, ReLU) and both gradients of F(4×4) layers with border tiles, padded
    /// channel blocks and widths that are not multiples of 16: the SIMD kernels and the
    /// generic ones agree (each is also checked against direct loops in tests/).
    #[test]
    fn simd_kernels_match_the_generic_ones() {
        let Some(token) = super::Avx2Fma::detect() else { return };
        let mut rng = StdRng::seed_from_u64(7);
        for (batch, cin, cout, h, w, pad) in
            [(4, 16, 16, 13, 35, 1), (4, 17, 20, 30, 22, 0), (4, 32, 33, 29, 18, 2)]
        {
            let p = Conv2dParams { padding: (pad, pad), ..Conv2dParams::default() };
            let x = random(&[batch, cin, h, w], &mut rng);
            let wt = random(&[cout, cin, 3, 3], &mut rng).scale(0.2);
            let b = random(&[cout], &mut rng);
            let run = |isa: Isa| {
                let mut ws = Workspace::with_isa(isa);
                let mut y = Tensor::zeros(&[1]);
                let algo = ConvAlgo::WinogradF4;
                conv2d_into_with(&x, &wt, Some(&b), p, &mut y, &mut ws, true, algo).unwrap();
                let up = Tensor::from_vec(y.shape(), y.data().iter().map(|v| v - 0.3).collect()).unwrap();
                let g = crate::tensor::conv::backward_with(&x, &wt, &up, p, (true, false), &mut ws).unwrap();
                (y, g.weight, g.input.unwrap())
            };
            let (fast, slow) = (run(Isa::Avx2Fma(token)), run(Isa::Generic));
            let case = (batch, cin, cout, h, w, pad);
            assert!(max_rel(&fast.0, &slow.0) < 1e-5, "forward {case:?}");
            assert!(max_rel(&fast.1, &slow.1) < 1e-5, "weight gradient {case:?}");
            assert!(max_rel(&fast.2, &slow.2) < 1e-5, "input gradient {case:?}");
            // and they are different code: the fused rounding shows in the last bits
            assert_ne!(fast.0.data(), slow.0.data(), "forward {case:?}: the same bits on both paths");
        }
    }
}
