//! A process-wide cache of large `f32` buffers, so that a training loop does not hand its
//! activations and gradients back to the operating system at the end of every step and
//! fault them in again (zeroed page by page) at the next.
//!
//! A dropped [`super::Tensor`] of at least [`MIN_RECYCLED`] elements returns its buffer
//! here; [`zeroed`] and [`with_capacity`] take the smallest cached buffer that fits (and is
//! at most twice the request) before allocating. The cache holds at most
//! [`cache_limit`] bytes (default [`DEFAULT_LIMIT`]; [`set_cache_limit`]`(0)` turns it
//! off) and [`clear_cache`] frees it all. On bench-unet's training step this removed the
//! page-fault and `clear_page` time that made up about 10% of the profile.

use std::collections::BTreeMap;
use std::sync::Mutex;

/// Buffers smaller than this many elements (64 KiB) are left to the allocator.
pub const MIN_RECYCLED: usize = 16 * 1024;

/// The default cap of the cache: 1 GiB.
pub const DEFAULT_LIMIT: usize = 1 << 30;

struct Cache {
    /// Free buffers by capacity.
    free: BTreeMap<usize, Vec<Vec<f32>>>,
    /// Bytes held in `free`.
    bytes: usize,
    /// Cap on `bytes`.
    limit: usize,
}

/// A cache of free buffers (the crate uses one process-wide instance through the free
/// functions of this module; a separate one is for tests and special pools).
pub struct BufferCache {
    inner: Mutex<Cache>,
}

impl BufferCache {
    /// An empty cache holding at most `limit` bytes.
    pub const fn new(limit: usize) -> Self {
        BufferCache { inner: Mutex::new(Cache { free: BTreeMap::new(), bytes: 0, limit }) }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Cache> {
        // A panic while holding the lock cannot leave the map inconsistent (every update
        // is a single insert or remove), so a poisoned lock is still usable.
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// A cached buffer of capacity in `len..=2·len`, emptied, if there is one.
    fn take(&self, len: usize) -> Option<Vec<f32>> {
        let mut v = self.take_stale(len)?;
        v.clear();
        Some(v)
    }

    /// [`BufferCache::take`] with the buffer's old contents left in place.
    fn take_stale(&self, len: usize) -> Option<Vec<f32>> {
        if len < MIN_RECYCLED {
            return None;
        }
        let mut cache = self.lock();
        let cap = *cache.free.range(len..=len.saturating_mul(2)).next()?.0;
        let list = cache.free.get_mut(&cap).expect("key just found");
        let v = list.pop().expect("lists are never left empty");
        if list.is_empty() {
            cache.free.remove(&cap);
        }
        cache.bytes -= cap * 4;
        Some(v)
    }

    /// An empty vector with capacity at least `len`, from the cache when possible.
    pub fn with_capacity(&self, len: usize) -> Vec<f32> {
        self.take(len).unwrap_or_else(|| Vec::with_capacity(len))
    }

    /// `len` zeros, in a cached buffer when possible.
    pub fn zeroed(&self, len: usize) -> Vec<f32> {
        match self.take(len) {
            Some(mut v) => {
                v.resize(len, 0.0);
                v
            }
            None => vec![0.0; len],
        }
    }

    /// `len` values for a caller that writes every one of them before reading any: a cached
    /// buffer keeps whatever it held (only elements past its old length are zeroed), so
    /// the large memset of [`BufferCache::zeroed`] is skipped.
    pub fn overwritten(&self, len: usize) -> Vec<f32> {
        match self.take_stale(len) {
            Some(mut v) => {
                v.truncate(len);
                v.resize(len, 0.0);
                v
            }
            None => vec![0.0; len],
        }
    }

    /// Keeps `v` for reuse (or frees it if it is small or the cache is full).
    pub fn recycle(&self, v: Vec<f32>) {
        let cap = v.capacity();
        if cap < MIN_RECYCLED {
            return;
        }
        let mut cache = self.lock();
        if cache.bytes + cap * 4 > cache.limit {
            return;
        }
        cache.bytes += cap * 4;
        cache.free.entry(cap).or_default().push(v);
    }

    /// Caps the cache at `bytes` (0 disables it), freeing what no longer fits.
    pub fn set_limit(&self, bytes: usize) {
        let mut cache = self.lock();
        cache.limit = bytes;
        while cache.bytes > bytes {
            let Some((&cap, list)) = cache.free.iter_mut().next_back() else { break };
            list.pop();
            if list.is_empty() {
                cache.free.remove(&cap);
            }
            cache.bytes -= cap * 4;
        }
    }

    /// The cap in bytes.
    pub fn limit(&self) -> usize {
        self.lock().limit
    }

    /// Bytes of free buffers held now.
    pub fn bytes(&self) -> usize {
        self.lock().bytes
    }

    /// Frees every cached buffer.
    pub fn clear(&self) {
        let mut cache = self.lock();
        cache.free.clear();
        cache.bytes = 0;
    }
}

static GLOBAL: BufferCache = BufferCache::new(DEFAULT_LIMIT);

/// An empty vector with capacity at least `len`, from the process-wide cache when possible.
pub fn with_capacity(len: usize) -> Vec<f32> {
    GLOBAL.with_capacity(len)
}

/// `len` zeros, in a buffer of the process-wide cache when possible.
pub fn zeroed(len: usize) -> Vec<f32> {
    GLOBAL.zeroed(len)
}

/// `len` values to be overwritten, in a buffer of the process-wide cache when possible
/// ([`BufferCache::overwritten`]: the caller must write every element before reading it).
pub fn overwritten(len: usize) -> Vec<f32> {
    GLOBAL.overwritten(len)
}

/// Hands `v` to the process-wide cache.
pub fn recycle(v: Vec<f32>) {
    GLOBAL.recycle(v)
}

/// Caps the process-wide cache at `bytes` (0 turns it off), freeing what no longer fits.
pub fn set_cache_limit(bytes: usize) {
    GLOBAL.set_limit(bytes)
}

/// The cap of the process-wide cache in bytes.
pub fn cache_limit() -> usize {
    GLOBAL.limit()
}

/// Bytes of free buffers the process-wide cache holds now.
pub fn cached_bytes() -> usize {
    GLOBAL.bytes()
}

/// Frees every buffer of the process-wide cache.
pub fn clear_cache() {
    GLOBAL.clear()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buffers_come_back_zeroed_and_the_limit_holds() {
        let cache = BufferCache::new(DEFAULT_LIMIT);
        let mut v = cache.zeroed(MIN_RECYCLED * 3);
        v.iter_mut().for_each(|x| *x = 7.0);
        let ptr = v.as_ptr();
        cache.recycle(v);
        assert_eq!(cache.bytes(), MIN_RECYCLED * 3 * 4);
        // A request that fits (3 ≤ 2·2) reuses the buffer, zeroed to the new length.
        let w = cache.zeroed(MIN_RECYCLED * 2);
        assert_eq!(w.as_ptr(), ptr);
        assert_eq!(w.len(), MIN_RECYCLED * 2);
        assert!(w.iter().all(|&x| x == 0.0));
        assert_eq!(cache.bytes(), 0);
        cache.recycle(w);
        // A buffer more than twice the request is not handed out.
        let small = cache.with_capacity(MIN_RECYCLED);
        assert_ne!(small.as_ptr(), ptr);
        assert!(small.capacity() >= MIN_RECYCLED && small.is_empty());
        // Small buffers are not cached.
        cache.recycle(vec![1.0; 10]);
        assert_eq!(cache.bytes(), MIN_RECYCLED * 3 * 4);
        // Beyond the limit nothing more is kept; lowering it frees; 0 disables the cache.
        cache.set_limit(MIN_RECYCLED * 4 * 4);
        cache.recycle(cache.zeroed(MIN_RECYCLED * 5));
        assert_eq!(cache.bytes(), MIN_RECYCLED * 3 * 4);
        cache.set_limit(0);
        assert_eq!(cache.bytes(), 0);
        cache.recycle(small);
        assert_eq!((cache.bytes(), cache.limit()), (0, 0));
        cache.set_limit(1 << 20);
        cache.recycle(cache.zeroed(MIN_RECYCLED));
        cache.clear();
        assert_eq!(cache.bytes(), 0);
    }

    #[test]
    fn overwritten_buffers_keep_their_length_and_zero_only_what_is_new() {
        let cache = BufferCache::new(DEFAULT_LIMIT);
        let mut v = cache.zeroed(MIN_RECYCLED * 2);
        v.iter_mut().for_each(|x| *x = 7.0);
        v.truncate(MIN_RECYCLED);
        v.reserve_exact(MIN_RECYCLED * 3 - v.capacity());
        let ptr = v.as_ptr();
        cache.recycle(v);
        // longer than the old length: the old values stay, the new ones are zero
        let w = cache.overwritten(MIN_RECYCLED * 2);
        assert_eq!((w.as_ptr(), w.len()), (ptr, MIN_RECYCLED * 2));
        assert!(w[..MIN_RECYCLED].iter().all(|&x| x == 7.0) && w[MIN_RECYCLED..].iter().all(|&x| x == 0.0));
        cache.recycle(w);
        // shorter: cut to the request
        let w = cache.overwritten(MIN_RECYCLED * 3 / 2);
        assert_eq!((w.as_ptr(), w.len()), (ptr, MIN_RECYCLED * 3 / 2));
        // nothing cached: zeros
        assert!(BufferCache::new(0).overwritten(5).iter().all(|&x| x == 0.0));
    }
}
