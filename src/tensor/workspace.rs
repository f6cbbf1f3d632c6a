//! [`Workspace`]: reusable scratch buffers so inference loops do not allocate.

/// Scratch memory for the convolution kernels (im2col columns, Winograd tiles), one
/// buffer per parallel worker. Buffers grow on demand and never shrink, so after the
/// first call at the largest shape, later calls allocate nothing.
#[derive(Debug, Default)]
pub struct Workspace {
    buffers: Vec<Vec<f32>>,
}

impl Workspace {
    /// An empty workspace.
    pub fn new() -> Self {
        Workspace::default()
    }

    /// `count` buffers of at least `len` elements each (contents unspecified).
    pub(crate) fn buffers(&mut self, count: usize, len: usize) -> &mut [Vec<f32>] {
        if self.buffers.len() < count {
            self.buffers.resize_with(count, Vec::new);
        }
        for b in &mut self.buffers[..count] {
            if b.len() < len {
                b.resize(len, 0.0);
            }
        }
        &mut self.buffers[..count]
    }

    /// Total elements held (for tests and diagnostics).
    pub fn capacity(&self) -> usize {
        self.buffers.iter().map(Vec::len).sum()
    }
}
