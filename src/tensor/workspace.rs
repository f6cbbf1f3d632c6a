//! [`Workspace`]: reusable scratch buffers so inference loops do not allocate.

use super::simd::Isa;

/// Scratch memory for the convolution kernels (im2col columns, Winograd tiles), one
/// buffer per parallel worker. Buffers grow on demand and never shrink, so after the
/// first call at the largest shape, later calls allocate nothing. It also carries the
/// instruction-set path its convolutions run on ([`Isa`]; detected by default).
#[derive(Debug)]
pub struct Workspace {
    isa: Isa,
    buffers: Vec<Vec<f32>>,
    slots: Vec<Vec<f32>>,
    /// The allocation behind [`Workspace::take_slices`], always empty between calls.
    slices: Vec<&'static mut [f32]>,
}

impl Default for Workspace {
    fn default() -> Self {
        Workspace::with_isa(Isa::detected())
    }
}

impl Workspace {
    /// An empty workspace on the detected path ([`Isa::detected`]).
    pub fn new() -> Self {
        Workspace::default()
    }

    /// An empty workspace whose convolutions take the path `isa`.
    pub fn with_isa(isa: Isa) -> Self {
        Workspace { isa, buffers: Vec::new(), slots: Vec::new(), slices: Vec::new() }
    }

    /// The instruction-set path of this workspace's convolutions.
    pub fn isa(&self) -> Isa {
        self.isa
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

    /// Takes the buffer of named `slot` out of the workspace, at least `len` long
    /// (contents unspecified); give it back with [`Workspace::put`].
    pub(crate) fn take(&mut self, slot: usize, len: usize) -> Vec<f32> {
        if self.slots.len() <= slot {
            self.slots.resize_with(slot + 1, Vec::new);
        }
        let mut b = std::mem::take(&mut self.slots[slot]);
        if b.len() < len {
            b.resize(len, 0.0);
        }
        b
    }

    /// Returns a buffer taken with [`Workspace::take`].
    pub(crate) fn put(&mut self, slot: usize, buffer: Vec<f32>) {
        self.slots[slot] = buffer;
    }

    /// An empty list of mutable slices on the allocation the workspace keeps for it (the
    /// per-block output planes of a blocked kernel); give it back with
    /// [`Workspace::put_slices`], so that after warm-up building the list allocates nothing.
    pub(crate) fn take_slices<'a>(&mut self) -> Vec<&'a mut [f32]> {
        relabel(std::mem::take(&mut self.slices))
    }

    /// Returns a list taken with [`Workspace::take_slices`] (emptied; its allocation kept).
    pub(crate) fn put_slices(&mut self, list: Vec<&mut [f32]>) {
        self.slices = relabel(list);
    }

    /// Total elements held (for tests and diagnostics).
    pub fn capacity(&self) -> usize {
        self.buffers.iter().chain(&self.slots).map(Vec::len).sum()
    }
}

/// `list` emptied, as a list of slices of another lifetime on the same allocation: the
/// standard library collects a `Vec`'s own iterator, mapped to a type of the same size
/// and alignment, in place (a test checks that the allocation is kept).
#[allow(clippy::unnecessary_filter_map)] // reason: the map changes the lifetime, which `filter` cannot
fn relabel<'b>(list: Vec<&mut [f32]>) -> Vec<&'b mut [f32]> {
    list.into_iter().filter_map(|_| None).collect()
}

/// Extra elements to request for a buffer that [`aligned_mut`] will trim.
pub(crate) const ALIGN_PAD: usize = 16;

/// The first `len` elements of `buf` from its first 64-byte boundary (cache-line aligned,
/// so 32-byte vector accesses never straddle two lines); `buf` must hold `len + ALIGN_PAD`.
pub(crate) fn aligned_mut(buf: &mut [f32], len: usize) -> &mut [f32] {
    let off = buf.as_ptr().align_offset(64).min(ALIGN_PAD);
    &mut buf[off..off + len]
}

/// [`aligned_mut`] for reading.
pub(crate) fn aligned(buf: &[f32], len: usize) -> &[f32] {
    let off = buf.as_ptr().align_offset(64).min(ALIGN_PAD);
    &buf[off..off + len]
}

thread_local! {
    /// The workspace behind the allocating entry points (`conv2d`, the backwards), one per
    /// calling thread, kept between calls so repeated shapes do not allocate.
    static THREAD_WORKSPACE: std::cell::RefCell<Workspace> = std::cell::RefCell::new(Workspace::new());
}

/// Runs `f` with this thread's cached workspace (a fresh one if it is already in use,
/// e.g. by a nested call from a rayon task on the same thread).
pub(crate) fn with_thread_workspace<R>(f: impl FnOnce(&mut Workspace) -> R) -> R {
    THREAD_WORKSPACE.with(|cell| match cell.try_borrow_mut() {
        Ok(mut ws) => f(&mut ws),
        Err(_) => f(&mut Workspace::new()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_slice_list_keeps_its_allocation() {
        let mut ws = Workspace::new();
        let mut data = vec![0.0f32; 64];
        let mut list = ws.take_slices();
        list.extend(data.chunks_mut(4));
        let (ptr, cap) = (list.as_ptr() as usize, list.capacity());
        ws.put_slices(list);
        let again: Vec<&mut [f32]> = ws.take_slices();
        assert!(again.is_empty());
        assert_eq!((again.as_ptr() as usize, again.capacity()), (ptr, cap));
    }
}
