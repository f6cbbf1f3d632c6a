//! Winograd tile transforms F(m×m, 3×3) (Lavin & Gray 2016), vectorised over channels.
//!
//! With an input tile `d` (α×α, α = m + 2) and a 3×3 kernel `g`, the m×m output tile is
//! `Aᵀ [(G g Gᵀ) ⊙ (Bᵀ d B)] A`. Data here is channel-innermost, processed `LANES`
//! channels at a time so the loops over a lane vectorise; the transform matrices are
//! associated constants so the compiler folds their zeros and ones away.

/// Channels processed together (one AVX-512 register of f32).
pub(crate) const LANES: usize = 16;

type Lane = [f32; LANES];

/// The three transform matrices of one F(m×m, 3×3) variant.
pub(crate) trait Tiling<const M: usize, const A: usize> {
    /// Input transform `Bᵀ` (α × α).
    const BT: [[f32; A]; A];
    /// Kernel transform `G` (α × 3).
    const G: [[f32; 3]; A];
    /// Output transform `Aᵀ` (m × α).
    const AT: [[f32; A]; M];
}

/// F(2×2, 3×3): 16 products per 4 outputs (2.25× fewer than direct), near-exact in f32.
pub(crate) struct F2;

impl Tiling<2, 4> for F2 {
    const BT: [[f32; 4]; 4] =
        [[1.0, 0.0, -1.0, 0.0], [0.0, 1.0, 1.0, 0.0], [0.0, -1.0, 1.0, 0.0], [0.0, 1.0, 0.0, -1.0]];
    const G: [[f32; 3]; 4] = [[1.0, 0.0, 0.0], [0.5, 0.5, 0.5], [0.5, -0.5, 0.5], [0.0, 0.0, 1.0]];
    const AT: [[f32; 4]; 2] = [[1.0, 1.0, 1.0, 0.0], [0.0, 1.0, -1.0, -1.0]];
}

/// F(4×4, 3×3): 36 products per 16 outputs (4× fewer), interpolation points 0, ±1, ±2, ∞.
pub(crate) struct F4;

impl Tiling<4, 6> for F4 {
    const BT: [[f32; 6]; 6] = [
        [4.0, 0.0, -5.0, 0.0, 1.0, 0.0],
        [0.0, -4.0, -4.0, 1.0, 1.0, 0.0],
        [0.0, 4.0, -4.0, -1.0, 1.0, 0.0],
        [0.0, -2.0, -1.0, 2.0, 1.0, 0.0],
        [0.0, 2.0, -1.0, -2.0, 1.0, 0.0],
        [0.0, 4.0, 0.0, -5.0, 0.0, 1.0],
    ];
    const G: [[f32; 3]; 6] = [
        [1.0 / 4.0, 0.0, 0.0],
        [-1.0 / 6.0, -1.0 / 6.0, -1.0 / 6.0],
        [-1.0 / 6.0, 1.0 / 6.0, -1.0 / 6.0],
        [1.0 / 24.0, 1.0 / 12.0, 1.0 / 6.0],
        [1.0 / 24.0, -1.0 / 12.0, 1.0 / 6.0],
        [0.0, 0.0, 1.0],
    ];
    const AT: [[f32; 6]; 4] = [
        [1.0, 1.0, 1.0, 1.0, 1.0, 0.0],
        [0.0, 1.0, -1.0, 2.0, -2.0, 0.0],
        [0.0, 1.0, 1.0, 4.0, 4.0, 0.0],
        [0.0, 1.0, -1.0, 8.0, -8.0, 1.0],
    ];
}

#[inline(always)]
fn axpy(acc: &mut Lane, c: f32, x: &Lane) {
    for (a, v) in acc.iter_mut().zip(x) {
        *a += c * v;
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
/// Writes `v[(xi·tiles + tile)·cp + c]` for the `α²` positions `xi`.
#[allow(clippy::too_many_arguments)] // reason: a kernel on plain slices and their geometry
pub(crate) fn input_tile<const M: usize, const A: usize, T: Tiling<M, A>>(
    image: &[f32],
    h: usize,
    w: usize,
    cp: usize,
    (y0, x0): (isize, isize),
    v: &mut [f32],
    tile: usize,
    tiles: usize,
) {
    for cc in (0..cp).step_by(LANES) {
        let d: [[Lane; A]; A] = std::array::from_fn(|j| {
            let y = y0 + j as isize;
            std::array::from_fn(|l| {
                let x = x0 + l as isize;
                if y >= 0 && y < h as isize && x >= 0 && x < w as isize {
                    let at = (y as usize * w + x as usize) * cp + cc;
                    image[at..at + LANES].try_into().expect("a lane is LANES long")
                } else {
                    [0.0; LANES]
                }
            })
        });
        let t: [[Lane; A]; A] = std::array::from_fn(|i| {
            std::array::from_fn(|l| {
                let mut acc = [0.0f32; LANES];
                for (j, drow) in d.iter().enumerate() {
                    let c = T::BT[i][j];
                    if c != 0.0 {
                        axpy(&mut acc, c, &drow[l]);
                    }
                }
                acc
            })
        });
        for (i, trow) in t.iter().enumerate() {
            for q in 0..A {
                let mut acc = [0.0f32; LANES];
                for (l, tv) in trow.iter().enumerate() {
                    let c = T::BT[q][l];
                    if c != 0.0 {
                        axpy(&mut acc, c, tv);
                    }
                }
                let at = ((i * A + q) * tiles + tile) * cp + cc;
                v[at..at + LANES].copy_from_slice(&acc);
            }
        }
    }
}

/// Output transform of tile `tile` from `m_buf[(xi·tiles + tile)·kp + k]` into the m×m
/// block at column `x0` of `out` (rows of `row_len` values, channels innermost).
pub(crate) fn output_tile<const M: usize, const A: usize, T: Tiling<M, A>>(
    m_buf: &[f32],
    tile: usize,
    tiles: usize,
    kp: usize,
    out: &mut [f32],
    row_len: usize,
    x0: usize,
) {
    for kc in (0..kp).step_by(LANES) {
        let lane = |xi: usize| -> &Lane {
            let at = (xi * tiles + tile) * kp + kc;
            m_buf[at..at + LANES].try_into().expect("a lane is LANES long")
        };
        let mut t = [[[0.0f32; LANES]; A]; M];
        for (i, trow) in t.iter_mut().enumerate() {
            for a in 0..A {
                let c = T::AT[i][a];
                if c != 0.0 {
                    for (e, tv) in trow.iter_mut().enumerate() {
                        axpy(tv, c, lane(a * A + e));
                    }
                }
            }
        }
        for (i, trow) in t.iter().enumerate() {
            for j in 0..M {
                let mut acc = [0.0f32; LANES];
                for (e, tv) in trow.iter().enumerate() {
                    let c = T::AT[j][e];
                    if c != 0.0 {
                        axpy(&mut acc, c, tv);
                    }
                }
                let at = i * row_len + (x0 + j) * kp + kc;
                out[at..at + LANES].copy_from_slice(&acc);
            }
        }
    }
}
