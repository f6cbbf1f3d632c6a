//! Winograd convolution for stride-1, dilation-1 3×3 layers: forward, and the input
//! gradient (itself a stride-1 3×3 convolution with the flipped, transposed kernel).
//!
//! Steps: kernels to `U[xi][c][k]`; per block of tile rows, the input rows it reads to
//! channels-innermost (NHWC, channels padded to `LANES`) in the block's scratch, input
//! tiles to `V[xi][tile][c]`, then α² GEMMs
//! `M[xi] = V[xi] · U[xi]`, then output tiles straight into the NCHW planes (bias, ReLU fused).
//! Blocks are spread over the pool, each with its own scratch and sequential GEMMs.

use rayon::prelude::*;

use super::gemm::{gemm, Parallelism};
use super::im2col::ColGeom;
use super::row_blocks::RowBlocks;
#[cfg(target_arch = "x86_64")]
use super::simd::winograd as simd;
use super::simd::Isa;
use super::winograd_tiles::{input_tile, kernel_tile, output_tile, TileDst, Tiling, F2, F4, LANES};
use super::workspace::{aligned_mut, Workspace, ALIGN_PAD};

/// Which F(m×m, 3×3) to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WinogradVariant {
    /// F(2×2, 3×3).
    F2,
    /// F(4×4, 3×3).
    F4,
}

/// Tiles per block (one block: consecutive tile rows of one image).
const BLOCK_TILES: usize = 128;

/// Whether Winograd can compute a convolution with geometry `g` at all.
pub(crate) fn fits(g: &ColGeom) -> bool {
    (g.kh, g.kw) == (3, 3)
        && g.stride == (1, 1)
        && g.dilation == (1, 1)
        && g.padding.0 <= 2
        && g.padding.1 <= 2
}

/// Whether a convolution with geometry `g` over `batch` images takes the Winograd path,
/// and with which tiling. Small tile counts make the per-position GEMMs too thin (and
/// leave cores idle), so they go to im2col + GEMM instead. From 8 channels up Winograd
/// wins: at 8 → 8 on 320×256 im2col's 9-fold copy of the input dominates (a fine
/// level's click, 37 → 31 ms on one core).
pub(crate) fn choose(g: &ColGeom, batch: usize, cin: usize, cout: usize) -> Option<WinogradVariant> {
    if !fits(g) || cin < 8 || cout < 8 {
        return None;
    }
    let per_image = |m: usize| g.ho.div_ceil(m) * g.wo.div_ceil(m);
    if per_image(4) >= 32 && batch * per_image(4) >= 128 {
        Some(WinogradVariant::F4)
    } else if per_image(2) >= 32 && batch * per_image(2) >= 512 {
        Some(WinogradVariant::F2)
    } else {
        None
    }
}

/// Tile rows per block: about `BLOCK_TILES` tiles, but at least two blocks per worker
/// when the batch has that many tile rows, so both cores work on one small image.
pub(crate) fn rows_per_block(batch: usize, ty: usize, tx: usize) -> usize {
    let threads = rayon::current_num_threads().max(1);
    let balance = (batch * ty / (2 * threads)).max(1);
    BLOCK_TILES.div_ceil(tx).min(balance).clamp(1, ty)
}

/// What to apply to each output value on its way out: `relu?(v + bias[k])`.
#[derive(Clone, Copy, Default)]
pub(crate) struct Epilogue<'a> {
    pub bias: Option<&'a [f32]>,
    pub relu: bool,
}

/// Problem sizes of one Winograd call.
#[derive(Clone, Copy)]
pub(crate) struct Problem {
    pub batch: usize,
    pub cin: usize,
    pub cout: usize,
    pub h: usize,
    pub w: usize,
    pub padding: (usize, usize),
}

/// Forward: `x` `[N, Cin, H, W]`, `weight` `[Cout, Cin, 3, 3]` into `out`
/// `[N, Cout, H + 2p − 2, W + 2p − 2]`, with `epilogue` (bias, ReLU) applied.
pub(crate) fn conv3x3(
    x: &[f32],
    weight: &[f32],
    p: Problem,
    out: &mut [f32],
    ws: &mut Workspace,
    v: WinogradVariant,
    epilogue: Epilogue,
) {
    match v {
        WinogradVariant::F2 => run::<2, 4, F2>(x, weight, false, p, out, ws, epilogue),
        WinogradVariant::F4 => run::<4, 6, F4>(x, weight, false, p, out, ws, epilogue),
    }
}

/// The input gradient of a forward [`conv3x3`] with sizes `p` is itself a stride-1 3×3
/// convolution of the output gradient with the flipped, transposed kernel: its sizes.
pub(crate) fn input_grad_problem(p: &Problem) -> Problem {
    let (ho, wo) = (p.h + 2 * p.padding.0 - 2, p.w + 2 * p.padding.1 - 2);
    Problem {
        batch: p.batch,
        cin: p.cout,
        cout: p.cin,
        h: ho,
        w: wo,
        padding: (2 - p.padding.0, 2 - p.padding.1),
    }
}

pub(crate) fn round_up(v: usize, to: usize) -> usize {
    v.div_ceil(to) * to
}

/// Kernel transform into `u[xi][c][k]` (padded entries zero). With `flipped`, `weight` is
/// the forward `[Cin=k, Cout=c, 3, 3]` kernel of which we want the adjoint: rotate by 180°
/// and swap the channel roles.
fn weight_transform<const M: usize, const A: usize, T: Tiling<M, A>>(
    isa: Isa,
    weight: &[f32],
    flipped: bool,
    p: &Problem,
    cp: usize,
    kp: usize,
    u: &mut [f32],
) {
    #[cfg(target_arch = "x86_64")]
    if let Some(t) = isa.avx2_fma() {
        if cp != p.cin {
            u[..A * A * cp * kp].fill(0.0);
        }
        return simd::weight_transform::<A>(t, &T::G, weight, flipped, (p.cin, p.cout), (cp, kp), u);
    }
    let _ = isa;
    if cp != p.cin || kp != p.cout {
        u[..A * A * cp * kp].fill(0.0);
    }
    let mut tile = [[0.0f32; A]; A];
    for k in 0..p.cout {
        for c in 0..p.cin {
            let mut g = [0.0f32; 9];
            if flipped {
                let src = &weight[(c * p.cout + k) * 9..][..9];
                g.iter_mut().zip(src.iter().rev()).for_each(|(d, s)| *d = *s);
            } else {
                g.copy_from_slice(&weight[(k * p.cin + c) * 9..][..9]);
            }
            kernel_tile::<M, A, T>(&g, &mut tile);
            for (xi, &val) in tile.iter().flatten().enumerate() {
                u[(xi * cp + c) * kp + k] = val;
            }
        }
    }
}

fn run<const M: usize, const A: usize, T: Tiling<M, A>>(
    x: &[f32],
    weight: &[f32],
    flipped: bool,
    p: Problem,
    out: &mut [f32],
    ws: &mut Workspace,
    epilogue: Epilogue,
) {
    run_planes::<M, A, T>(x, weight, flipped, p, out, ws, epilogue);
}

/// Image rows `[y_lo, y_hi)` that the tiles of tile rows `[ty0, ty1)` read, for an image of
/// `h` rows padded by `pad` on top.
fn band_rows<const M: usize, const A: usize>(
    (ty0, ty1): (usize, usize),
    pad: usize,
    h: usize,
) -> (usize, usize) {
    let y_lo = (ty0 * M).saturating_sub(pad).min(h);
    let y_hi = ((ty1 - 1) * M + A).saturating_sub(pad).min(h);
    (y_lo, y_hi.max(y_lo))
}

/// The rows of image `n` of the planes `x` (`[N, p.cin, p.h, p.w]`) that the α-wide tiles of
/// tile rows `[ty0, ty1)` read, converted channels-innermost (`cp` per pixel) into
/// `scratch` just before they are transformed, so they are read back from cache, not
/// memory. Returns the band, its row count, and the image row of its first row.
pub(crate) fn band<'s, const M: usize, const A: usize>(
    isa: Isa,
    x: &[f32],
    n: usize,
    p: &Problem,
    cp: usize,
    tile_rows: (usize, usize),
    scratch: &'s mut [f32],
) -> (&'s [f32], usize, usize) {
    let (h, w) = (p.h, p.w);
    let (y_lo, y_hi) = band_rows::<M, A>(tile_rows, p.padding.0, h);
    let rows = &mut scratch[..(y_hi - y_lo) * w * cp];
    for (r, row) in rows.chunks_exact_mut(w * cp).enumerate() {
        let y = y_lo + r;
        to_channels_innermost(isa, |c| &x[((n * p.cin + c) * h + y) * w..][..w], p.cin, w, cp, row);
    }
    (rows, y_hi - y_lo, y_lo)
}

/// Scratch length [`band`] needs for blocks of `rows_per_block` tile rows (a multiple of
/// `LANES`, so what follows it stays aligned).
pub(crate) fn band_len<const M: usize, const A: usize>(rows_per_block: usize, w: usize, cp: usize) -> usize {
    round_up(((rows_per_block - 1) * M + A) * w * cp, LANES)
}

/// The Winograd convolution of the planes `x` (`[N, p.cin, p.h, p.w]`) into `out` (NCHW);
/// input bands go channels-innermost per block ([`band`]), output tiles straight into
/// their planes. Uses workspace slot 0 only.
pub(crate) fn run_planes<const M: usize, const A: usize, T: Tiling<M, A>>(
    x: &[f32],
    weight: &[f32],
    flipped: bool,
    p: Problem,
    out: &mut [f32],
    ws: &mut Workspace,
    epilogue: Epilogue,
) {
    let (cp, kp) = (round_up(p.cin, LANES), round_up(p.cout, LANES));
    let (h, w) = (p.h, p.w);
    let (ho, wo) = (h + 2 * p.padding.0 - 2, w + 2 * p.padding.1 - 2);
    let (ty, tx) = (ho.div_ceil(M), wo.div_ceil(M));
    let mut u_buf = ws.take(0, A * A * cp * kp + ALIGN_PAD);
    let u = aligned_mut(&mut u_buf, A * A * cp * kp);
    let isa = ws.isa();
    weight_transform::<M, A, T>(isa, weight, flipped, &p, cp, kp, u);

    // blocks of tile rows; each block gets, per output plane, the band of rows it covers
    let rb = RowBlocks::new(p.batch, ty, rows_per_block(p.batch, ty, tx));
    let rows_per_block = rb.rows_per_block;
    let plane = ho * wo;
    let mut by_block = ws.take_slices();
    rb.split_planes(out, p.cout, plane, rows_per_block * M * wo, &mut by_block);
    let max_tiles = rows_per_block * tx;
    let v_len = A * A * max_tiles * cp;
    let x_len = band_len::<M, A>(rows_per_block, w, cp);
    let scratch = v_len + A * A * max_tiles * kp + x_len;
    let bufs = ws.buffers(rb.runs, scratch + ALIGN_PAD);
    let u_ref = &u[..];
    by_block.par_chunks_mut(rb.per_run * p.cout).zip(bufs.par_iter_mut()).enumerate().for_each(
        |(run, (block_outs, buf))| {
            let (xbuf, rest) = aligned_mut(buf, scratch).split_at_mut(x_len);
            let (vbuf, mbuf) = rest.split_at_mut(v_len);
            for (j, planes) in block_outs.chunks_exact_mut(p.cout).enumerate() {
                let (n, ty0, tile_rows) = rb.locate(run, j);
                let ty1 = ty0 + tile_rows;
                let tiles = tile_rows * tx;
                let (image, rows, y_off) = band::<M, A>(isa, x, n, &p, cp, (ty0, ty1), &mut xbuf[..]);
                for t in 0..tiles {
                    let (tyy, txx) = (ty0 + t / tx, t % tx);
                    let y0 = (tyy * M) as isize - (p.padding.0 + y_off) as isize;
                    let x0 = (txx * M) as isize - p.padding.1 as isize;
                    input_tile::<M, A, T>(isa, image, rows, w, cp, (y0, x0), vbuf, t, tiles);
                }
                for xi in 0..A * A {
                    let vx = &vbuf[xi * tiles * cp..][..tiles * cp];
                    let ux = &u_ref[xi * cp * kp..][..cp * kp];
                    let mx = &mut mbuf[xi * tiles * kp..][..tiles * kp];
                    gemm(tiles, kp, cp, vx, false, ux, false, mx, false, Parallelism::Seq);
                }
                let mut dst = TileDst {
                    planes: &mut planes[..],
                    wo,
                    at: (0, 0),
                    size: (0, 0),
                    bias: epilogue.bias,
                    relu: epilogue.relu,
                };
                for t in 0..tiles {
                    let (row, txx) = (t / tx, t % tx);
                    dst.at = (row * M, txx * M);
                    dst.size = (M.min(ho - (ty0 + row) * M), M.min(wo - txx * M));
                    output_tile::<M, A, T>(isa, mbuf, t, tiles, kp, &mut dst);
                }
            }
        },
    );
    ws.put_slices(by_block);
    ws.put(0, u_buf);
}

/// Writes one image row, given per channel by `plane(c)` (`w` values), channels innermost
/// into `row` (`w × cp`, channels `cin..cp` zero): per block of `LANES` channels, each
/// pixel's lane is gathered from the block's planes and stored whole.
pub(crate) fn to_channels_innermost<'a>(
    isa: Isa,
    plane: impl Fn(usize) -> &'a [f32],
    cin: usize,
    w: usize,
    cp: usize,
    row: &mut [f32],
) {
    for cb in (0..cp).step_by(LANES) {
        let cn = LANES.min(cin.saturating_sub(cb));
        let empty: &[f32] = &[];
        let planes: [&[f32]; LANES] =
            std::array::from_fn(|c| if c < cn { &plane(cb + c)[..w] } else { empty });
        #[cfg_attr(not(target_arch = "x86_64"), allow(unused_mut))]
        // reason: only the x86-64 path advances it
        let mut done = 0;
        #[cfg(target_arch = "x86_64")]
        if let (LANES, Some(t)) = (cn, isa.avx2_fma()) {
            while done + LANES <= w {
                simd::transpose_block(t, &planes, done, row, cp, cb);
                done += LANES;
            }
        }
        let _ = isa;
        for (x, px) in row.chunks_exact_mut(cp).take(w).enumerate().skip(done) {
            let lane = &mut px[cb..cb + LANES];
            if cn == LANES {
                for (d, p) in lane.iter_mut().zip(&planes) {
                    *d = p[x];
                }
            } else {
                for (c, d) in lane.iter_mut().enumerate() {
                    *d = if c < cn { planes[c][x] } else { 0.0 };
                }
            }
        }
    }
}
