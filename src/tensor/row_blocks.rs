//! The work partition of the blocked 3×3 convolutions ([`super::direct3x3`],
//! [`super::winograd`]): each image of a batch cut into blocks of rows, the blocks of the
//! whole batch numbered image by image, and runs of consecutive blocks handed to the
//! workers, one run (and one scratch buffer) each.

/// Blocks of `rows_per_block` rows over a batch of images of `rows` rows, in runs of
/// `per_run` blocks (the last run may be shorter).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct RowBlocks {
    /// Rows of each image.
    pub rows: usize,
    /// Rows in each block but an image's last.
    pub rows_per_block: usize,
    /// Blocks per image.
    pub per_image: usize,
    /// Blocks in the batch.
    pub blocks: usize,
    /// Blocks per run.
    pub per_run: usize,
    /// Runs: at most one per thread of the pool, and at most one per block.
    pub runs: usize,
}

impl RowBlocks {
    /// The partition of `batch` images of `rows` rows (`rows_per_block ≥ 1`) over the
    /// current rayon pool.
    pub(crate) fn new(batch: usize, rows: usize, rows_per_block: usize) -> Self {
        Self::with_threads(batch, rows, rows_per_block, rayon::current_num_threads())
    }

    /// The partition over `threads` workers.
    pub(crate) fn with_threads(batch: usize, rows: usize, rows_per_block: usize, threads: usize) -> Self {
        let rows_per_block = rows_per_block.max(1);
        let per_image = rows.div_ceil(rows_per_block);
        let blocks = batch * per_image;
        let per_run = blocks.div_ceil(threads.clamp(1, blocks.max(1))).max(1);
        RowBlocks { rows, rows_per_block, per_image, blocks, per_run, runs: blocks.div_ceil(per_run) }
    }

    /// The block at position `j` of run `run` (block `run · per_run + j`):
    /// `(image, first row, rows)`.
    pub(crate) fn locate(&self, run: usize, j: usize) -> (usize, usize, usize) {
        let b = run * self.per_run + j;
        let (n, g) = (b / self.per_image, b % self.per_image);
        let y0 = g * self.rows_per_block;
        (n, y0, self.rows_per_block.min(self.rows - y0))
    }

    /// `out` (`[batch, channels, plane]`, at least that long) cut into `list` (emptied
    /// first), block by block: each block's part of each of the `channels` planes, so
    /// block `b`'s parts are `list[b · channels..(b + 1) · channels]`. Planes are cut into
    /// consecutive pieces of `piece` values (a block's rows; an image's last is shorter).
    pub(crate) fn split_planes<'a>(
        &self,
        out: &'a mut [f32],
        channels: usize,
        plane: usize,
        piece: usize,
        list: &mut Vec<&'a mut [f32]>,
    ) {
        list.clear();
        list.resize_with(self.blocks * channels, Default::default);
        let images = self.blocks / self.per_image.max(1);
        for (nk, pl) in out[..images * channels * plane].chunks_mut(plane).enumerate() {
            let (n, k) = (nk / channels, nk % channels);
            for (g, rows) in pl.chunks_mut(piece.max(1)).enumerate() {
                list[(n * self.per_image + g) * channels + k] = rows;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_cover_every_block_once_in_order() {
        for threads in 1..6 {
            for (batch, rows, rpb) in [(1, 1, 1), (1, 17, 16), (3, 40, 7), (2, 5, 9), (4, 64, 16)] {
                let rb = RowBlocks::with_threads(batch, rows, rpb, threads);
                assert!(rb.runs <= threads.max(1) && rb.runs <= rb.blocks);
                let mut seen = Vec::new();
                for run in 0..rb.runs {
                    for j in 0..rb.per_run.min(rb.blocks - run * rb.per_run) {
                        let (n, y0, r) = rb.locate(run, j);
                        assert!(n < batch && y0 + r <= rows && r >= 1);
                        seen.push((n, y0, r));
                    }
                }
                // Every row of every image, once, in order.
                let expected: Vec<(usize, usize)> =
                    (0..batch).flat_map(|n| (0..rows).map(move |y| (n, y))).collect();
                let got: Vec<(usize, usize)> =
                    seen.iter().flat_map(|&(n, y0, r)| (y0..y0 + r).map(move |y| (n, y))).collect();
                assert_eq!(got, expected, "batch {batch} rows {rows} per block {rpb} threads {threads}");
            }
        }
    }

    #[test]
    fn an_empty_batch_has_no_runs() {
        let rb = RowBlocks::with_threads(0, 10, 4, 2);
        assert_eq!((rb.blocks, rb.runs), (0, 0));
    }

    #[test]
    fn planes_split_into_each_blocks_rows() {
        let (batch, channels, rows, w, rpb) = (2, 3, 5, 4, 2);
        let plane = rows * w;
        let mut out: Vec<f32> = (0..batch * channels * plane).map(|i| i as f32).collect();
        let rb = RowBlocks::with_threads(batch, rows, rpb, 2);
        let mut stale = [7.0f32; 2];
        let mut list: Vec<&mut [f32]> = vec![&mut stale[..]];
        rb.split_planes(&mut out, channels, plane, rpb * w, &mut list);
        assert_eq!(list.len(), rb.blocks * channels);
        for (b, planes) in list.chunks(channels).enumerate() {
            let (n, g) = (b / rb.per_image, b % rb.per_image);
            assert_eq!(planes.len(), channels);
            for (k, piece) in planes.iter().enumerate() {
                let y0 = g * rpb;
                let r = rpb.min(rows - y0);
                let start = (n * channels + k) * plane + y0 * w;
                let expected: Vec<f32> = (start..start + r * w).map(|i| i as f32).collect();
                assert_eq!(&piece[..], &expected[..]);
            }
        }
    }
}
