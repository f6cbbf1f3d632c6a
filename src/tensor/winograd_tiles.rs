//! Winograd tile transforms F(m×m, 3×3) (Lavin & Gray 2016), vectorised over channels.
//!
//! With an input tile `d` (α×α, α = m + 2) and a 3×3 kernel `g`, the m×m output tile is
//! `Aᵀ [(G g Gᵀ) ⊙ (Bᵀ d B)] A`. Data here is channel-innermost, processed `LANES`
//! channels at a time so the loops over a lane vectorise; the transform matrices are
//! associated constants so the compiler folds their zeros and ones away.

#[cfg(target_arch = "x86_64")]
use super::simd::winograd as simd;
use super::simd::Isa;

/// Channels processed together (one AVX-512 register of f32).
pub(crate) const LANES: usize = 16;

type Lane = [f32; LANES];

/// The three transform matrices of one F(m×m, 3×3) variant.
pub(crate) trait Tiling<const M: usize, const A: usize> {
    /// Kernel transform `G` (α × 3).
    const G: [[f32; 3]; A];
    /// Whether the AVX2 kernels of `simd::winograd` compute this variant's tiles.
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))] // reason: read by the x86-64 path only
    const SIMD: bool = false;
    /// `Bᵀ · d` along one axis, lane-wise (hand-factored: the matrix has many repeats).
    fn bt(d: &[Lane; A]) -> [Lane; A];
    /// `Aᵀ · m` along one axis, lane-wise.
    fn at(m: &[Lane; A]) -> [Lane; M];
    /// `A · y` along one axis, lane-wise (the adjoint of [`Tiling::at`]).
    fn a(y: &[Lane; M]) -> [Lane; A];
}

/// Lane-wise `f(a, b)`.
#[inline(always)]
fn zip(a: &Lane, b: &Lane, f: impl Fn(f32, f32) -> f32) -> Lane {
    let mut r = [0.0f32; LANES];
    for (e, v) in r.iter_mut().enumerate() {
        *v = f(a[e], b[e]);
    }
    r
}

/// F(2×2, 3×3): 16 products per 4 outputs (2.25× fewer than direct), near-exact in f32.
pub(crate) struct F2;

impl Tiling<2, 4> for F2 {
    const G: [[f32; 3]; 4] = [[1.0, 0.0, 0.0], [0.5, 0.5, 0.5], [0.5, -0.5, 0.5], [0.0, 0.0, 1.0]];

    #[inline(always)]
    fn bt(d: &[Lane; 4]) -> [Lane; 4] {
        let sub = |a: f32, b: f32| a - b;
        [
            zip(&d[0], &d[2], sub),
            zip(&d[1], &d[2], |a, b| a + b),
            zip(&d[2], &d[1], sub),
            zip(&d[1], &d[3], sub),
        ]
    }

    #[inline(always)]
    fn at(m: &[Lane; 4]) -> [Lane; 2] {
        [
            zip(&zip(&m[0], &m[1], |a, b| a + b), &m[2], |a, b| a + b),
            zip(&zip(&m[1], &m[2], |a, b| a - b), &m[3], |a, b| a - b),
        ]
    }

    #[inline(always)]
    fn a(y: &[Lane; 2]) -> [Lane; 4] {
        [y[0], zip(&y[0], &y[1], |a, b| a + b), zip(&y[0], &y[1], |a, b| a - b), zip(&y[1], &y[1], |a, _| -a)]
    }
}

/// F(4×4, 3×3): 36 products per 16 outputs (4× fewer), interpolation points 0, ±1, ±2, ∞.
pub(crate) struct F4;

impl Tiling<4, 6> for F4 {
    const G: [[f32; 3]; 6] = [
        [1.0 / 4.0, 0.0, 0.0],
        [-1.0 / 6.0, -1.0 / 6.0, -1.0 / 6.0],
        [-1.0 / 6.0, 1.0 / 6.0, -1.0 / 6.0],
        [1.0 / 24.0, 1.0 / 12.0, 1.0 / 6.0],
        [1.0 / 24.0, -1.0 / 12.0, 1.0 / 6.0],
        [0.0, 0.0, 1.0],
    ];
    const SIMD: bool = true;

    #[inline(always)]
    fn bt(d: &[Lane; 6]) -> [Lane; 6] {
        let mut r = [[0.0f32; LANES]; 6];
        for e in 0..LANES {
            let (d0, d1, d2, d3, d4, d5) = (d[0][e], d[1][e], d[2][e], d[3][e], d[4][e], d[5][e]);
            let (s12, s34, m12, m43, m42, m31) = (d1 + d2, d3 + d4, d1 - d2, d4 - d3, d4 - d2, d3 - d1);
            r[0][e] = 4.0 * d0 - 5.0 * d2 + d4;
            r[1][e] = s34 - 4.0 * s12;
            r[2][e] = m43 + 4.0 * m12;
            r[3][e] = m42 + 2.0 * m31;
            r[4][e] = m42 - 2.0 * m31;
            r[5][e] = 4.0 * d1 - 5.0 * d3 + d5;
        }
        r
    }

    #[inline(always)]
    fn at(m: &[Lane; 6]) -> [Lane; 4] {
        let mut o = [[0.0f32; LANES]; 4];
        for e in 0..LANES {
            let (a, b) = (m[1][e] + m[2][e], m[1][e] - m[2][e]);
            let (c, d) = (m[3][e] + m[4][e], m[3][e] - m[4][e]);
            o[0][e] = m[0][e] + a + c;
            o[1][e] = b + 2.0 * d;
            o[2][e] = a + 4.0 * c;
            o[3][e] = b + 8.0 * d + m[5][e];
        }
        o
    }

    #[inline(always)]
    fn a(y: &[Lane; 4]) -> [Lane; 6] {
        let mut r = [[0.0f32; LANES]; 6];
        for e in 0..LANES {
            let (y0, y1, y2, y3) = (y[0][e], y[1][e], y[2][e], y[3][e]);
            let (even, odd) = (y0 + y2, y1 + y3);
            let (even4, odd2) = (y0 + 4.0 * y2, 2.0 * y1 + 8.0 * y3);
            r[0][e] = y0;
            r[1][e] = even + odd;
            r[2][e] = even - odd;
            r[3][e] = even4 + odd2;
            r[4][e] = even4 - odd2;
            r[5][e] = y3;
        }
        r
    }
}

/// Transforms one 3×3 kernel `g` (row-major) into `α²` values `u[a·α + e] = (G g Gᵀ)[a][e]`.
pub(crate) fn kernel_tile<const M: usize, const A: usize, T: Tiling<M, A>>(g: &[f32], u: &mut [[f32; A]; A]) {
    let mut t = [[0.0f32; 3]; A];
    for (a, row) in t.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|i| T::G[a][i] * g[i * 3 + j]).sum();
        }
    }
    *u = std::array::from_fn(|a| std::array::from_fn(|e| (0..3).map(|j| t[a][j] * T::G[e][j]).sum()));
}

/// Input transform of the tile whose top-left pixel is `(y0, x0)` (may be negative:
/// padding) of an image `h × w × cp` (channels innermost, `cp` a multiple of `LANES`).
/// Writes `v[(xi·tiles + tile)·cp + c]` for the `α²` positions `xi`. The tile is never
/// staged in a zeroed array: columns are transformed as they are loaded.
#[allow(clippy::too_many_arguments)] // reason: a kernel on plain slices and their geometry
#[allow(clippy::needless_range_loop)] // reason: i picks row i of every column
pub(crate) fn input_tile<const M: usize, const A: usize, T: Tiling<M, A>>(
    isa: Isa,
    image: &[f32],
    h: usize,
    w: usize,
    cp: usize,
    (y0, x0): (isize, isize),
    v: &mut [f32],
    tile: usize,
    tiles: usize,
) {
    #[cfg(target_arch = "x86_64")]
    if let (true, Some(t)) = (T::SIMD, isa.avx2_fma()) {
        return simd::input_tile_f4(t, image, h, w, cp, (y0, x0), v, tile, tiles);
    }
    let _ = isa;
    let inside = |y: isize, x: isize| y >= 0 && y < h as isize && x >= 0 && x < w as isize;
    for cc in (0..cp).step_by(LANES) {
        let load = |j: usize, l: usize| -> Lane {
            let (y, x) = (y0 + j as isize, x0 + l as isize);
            if inside(y, x) {
                let at = (y as usize * w + x as usize) * cp + cc;
                image[at..at + LANES].try_into().expect("a lane is LANES long")
            } else {
                [0.0; LANES]
            }
        };
        // columns first: cols[l] = Bᵀ · (column l of the tile); then rows
        let cols: [[Lane; A]; A] = std::array::from_fn(|l| T::bt(&std::array::from_fn(|j| load(j, l))));
        for i in 0..A {
            let row = T::bt(&std::array::from_fn(|l| cols[l][i]));
            for (q, lane) in row.iter().enumerate() {
                let at = ((i * A + q) * tiles + tile) * cp + cc;
                v[at..at + LANES].copy_from_slice(lane);
            }
        }
    }
}

/// Where one output tile goes: channel planes `dst[k]` (rows of `wo` values), the tile's
/// top-left at `(y0, x0)` of them, of which only `rows × cols` lie inside the image; each
/// value becomes `relu?(v + bias[k])`.
pub(crate) struct TileDst<'a, 'b> {
    pub planes: &'a mut [&'b mut [f32]],
    pub wo: usize,
    pub at: (usize, usize),
    pub size: (usize, usize),
    pub bias: Option<&'a [f32]>,
    pub relu: bool,
}

/// Output transform of tile `tile` from `m_buf[(xi·tiles + tile)·kp + k]` straight into
/// the channel planes of `dst` (NCHW), with bias and ReLU fused.
#[allow(clippy::needless_range_loop)] // reason: i picks row i of every column
pub(crate) fn output_tile<const M: usize, const A: usize, T: Tiling<M, A>>(
    isa: Isa,
    m_buf: &[f32],
    tile: usize,
    tiles: usize,
    kp: usize,
    dst: &mut TileDst,
) {
    #[cfg(target_arch = "x86_64")]
    if let (true, Some(t)) = (T::SIMD, isa.avx2_fma()) {
        return simd::output_tile_f4(t, m_buf, tile, tiles, kp, dst);
    }
    let _ = isa;
    let (rows, cols_in) = dst.size;
    let (y0, x0) = dst.at;
    let channels = dst.planes.len();
    for kc in (0..channels).step_by(LANES) {
        let lane = |xi: usize| -> Lane {
            let at = (xi * tiles + tile) * kp + kc;
            m_buf[at..at + LANES].try_into().expect("a lane is LANES long")
        };
        let kn = LANES.min(channels - kc);
        let bias: Lane = std::array::from_fn(|e| match dst.bias {
            Some(b) if e < kn => b[kc + e],
            _ => 0.0,
        });
        // columns first: cols[e] = Aᵀ · (column e of the α×α tile); then rows
        let mut cols = [[[0.0f32; LANES]; M]; A];
        let mut tmp = [[0.0f32; LANES]; A];
        for (e, col) in cols.iter_mut().enumerate() {
            for (a, t) in tmp.iter_mut().enumerate() {
                *t = lane(a * A + e);
            }
            *col = T::at(&tmp);
        }
        let mut by_channel = [[0.0f32; M]; LANES];
        for i in 0..rows {
            for (e, t) in tmp.iter_mut().enumerate() {
                *t = cols[e][i];
            }
            let row = T::at(&tmp);
            // bias and ReLU lane-wise (vectorised), then each channel's M values to its plane
            for (j, r) in row.iter().enumerate() {
                for (e, ch) in by_channel.iter_mut().enumerate() {
                    let v = r[e] + bias[e];
                    ch[j] = if dst.relu { v.max(0.0) } else { v };
                }
            }
            let at = (y0 + i) * dst.wo + x0;
            for (plane, ch) in dst.planes[kc..kc + kn].iter_mut().zip(&by_channel) {
                if cols_in == M {
                    plane[at..at + M].copy_from_slice(ch);
                } else {
                    plane[at..at + cols_in].copy_from_slice(&ch[..cols_in]);
                }
            }
        }
    }
}

/// Transform of the output-gradient tile whose top-left pixel is `(y0, x0)` of a
/// `ho × wo × kp` image (zero outside): `A · dY · Aᵀ`, written to `mbar[(xi·tiles + tile)·kp + k]`.
#[allow(clippy::needless_range_loop)] // reason: a picks row a of every column
#[allow(clippy::too_many_arguments)] // reason: a kernel on plain slices and their geometry
pub(crate) fn grad_tile<const M: usize, const A: usize, T: Tiling<M, A>>(
    isa: Isa,
    grad: &[f32],
    ho: usize,
    wo: usize,
    kp: usize,
    (y0, x0): (usize, usize),
    mbar: &mut [f32],
    tile: usize,
    tiles: usize,
) {
    #[cfg(target_arch = "x86_64")]
    if let (true, Some(t)) = (T::SIMD, isa.avx2_fma()) {
        return simd::grad_tile_f4(t, grad, ho, wo, kp, (y0, x0), mbar, tile, tiles);
    }
    let _ = isa;
    for kc in (0..kp).step_by(LANES) {
        let mut d = [[[0.0f32; LANES]; M]; M];
        for (i, drow) in d.iter_mut().enumerate().take(ho.saturating_sub(y0)) {
            for (j, dv) in drow.iter_mut().enumerate().take(wo.saturating_sub(x0)) {
                let at = ((y0 + i) * wo + x0 + j) * kp + kc;
                *dv = grad[at..at + LANES].try_into().expect("a lane is LANES long");
            }
        }
        let mut cols = [[[0.0f32; LANES]; A]; M];
        let mut tmp = [[0.0f32; LANES]; M];
        for (j, col) in cols.iter_mut().enumerate() {
            for (i, t) in tmp.iter_mut().enumerate() {
                *t = d[i][j];
            }
            *col = T::a(&tmp);
        }
        for a in 0..A {
            for (j, t) in tmp.iter_mut().enumerate() {
                *t = cols[j][a];
            }
            let row = T::a(&tmp);
            for (e, lane) in row.iter().enumerate() {
                let at = ((a * A + e) * tiles + tile) * kp + kc;
                mbar[at..at + LANES].copy_from_slice(lane);
            }
        }
    }
}

/// The kernel gradient `Gᵀ · dU · G` (3×3, row-major) of one transformed-domain gradient.
pub(crate) fn kernel_grad<const M: usize, const A: usize, T: Tiling<M, A>>(
    du: &[[f32; A]; A],
    g: &mut [f32; 9],
) {
    let mut t = [[0.0f32; 3]; A]; // t[a][j] = Σ_e dU[a][e] G[e][j]
    for (a, row) in t.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..A).map(|e| du[a][e] * T::G[e][j]).sum();
        }
    }
    for (ij, v) in g.iter_mut().enumerate() {
        let (i, j) = (ij / 3, ij % 3);
        *v = (0..A).map(|a| T::G[a][i] * t[a][j]).sum();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // The published matrices (Lavin & Gray 2016), against which the factored code is checked.
    const BT2: [[f32; 4]; 4] =
        [[1.0, 0.0, -1.0, 0.0], [0.0, 1.0, 1.0, 0.0], [0.0, -1.0, 1.0, 0.0], [0.0, 1.0, 0.0, -1.0]];
    const AT2: [[f32; 4]; 2] = [[1.0, 1.0, 1.0, 0.0], [0.0, 1.0, -1.0, -1.0]];
    const BT4: [[f32; 6]; 6] = [
        [4.0, 0.0, -5.0, 0.0, 1.0, 0.0],
        [0.0, -4.0, -4.0, 1.0, 1.0, 0.0],
        [0.0, 4.0, -4.0, -1.0, 1.0, 0.0],
        [0.0, -2.0, -1.0, 2.0, 1.0, 0.0],
        [0.0, 2.0, -1.0, -2.0, 1.0, 0.0],
        [0.0, 4.0, 0.0, -5.0, 0.0, 1.0],
    ];
    const AT4: [[f32; 6]; 4] = [
        [1.0, 1.0, 1.0, 1.0, 1.0, 0.0],
        [0.0, 1.0, -1.0, 2.0, -2.0, 0.0],
        [0.0, 1.0, 1.0, 4.0, 4.0, 0.0],
        [0.0, 1.0, -1.0, 8.0, -8.0, 1.0],
    ];

    fn unit<const A: usize>(j: usize) -> [Lane; A] {
        std::array::from_fn(|i| [if i == j { 1.0 } else { 0.0 }; LANES])
    }

    #[allow(clippy::needless_range_loop)] // reason: i, j index two matrices at once
    fn check<const M: usize, const A: usize, T: Tiling<M, A>>(bt: &[[f32; A]; A], at: &[[f32; A]; M]) {
        for j in 0..A {
            let col = T::bt(&unit(j));
            for i in 0..A {
                assert!(col[i].iter().all(|&v| v == bt[i][j]), "Bᵀ[{i}][{j}]");
            }
            let col = T::at(&unit(j));
            for i in 0..M {
                assert!(col[i].iter().all(|&v| v == at[i][j]), "Aᵀ[{i}][{j}]");
            }
        }
        for j in 0..M {
            let col = T::a(&unit(j));
            for i in 0..A {
                assert!(col[i].iter().all(|&v| v == at[j][i]), "A[{i}][{j}]");
            }
        }
    }

    #[test]
    fn factored_transforms_equal_the_matrices() {
        check::<2, 4, F2>(&BT2, &AT2);
        check::<4, 6, F4>(&BT4, &AT4);
    }
}
