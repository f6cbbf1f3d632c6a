//! Inference allocates nothing after warm-up: a global allocator counts every allocation
//! (of every thread) while clicks run on the shipped architecture (a 160×128 network with
//! a fine level of 8 channels), at 320×240 and at 640×480 with four phases (a batch of 4),
//! and with four mirrored views.
//!
//! One test function, so that no other test of this binary allocates while it counts.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use pileseg::model::synthetic::box_pile;
use pileseg::model::{FcnDol, FcnDolConfig, Phases, Segmenter};
use pileseg::Raster;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards every call to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: the caller's contract for `alloc`, passed on.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: as above.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `clicks` clicks after two warm-up clicks.
fn allocations_per_run(
    seg: &mut Segmenter,
    depth: &Raster<f32>,
    click: (usize, usize),
    clicks: usize,
) -> usize {
    let mut mask = Raster::filled(1, 1, 0u8);
    for _ in 0..2 {
        seg.segment_into(depth, click, &mut mask).unwrap();
    }
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for _ in 0..clicks {
        seg.segment_into(depth, click, &mut mask).unwrap();
    }
    ALLOCATIONS.load(Ordering::SeqCst) - before
}

#[test]
fn clicks_after_warm_up_allocate_nothing() {
    let coarse = FcnDol::new(&FcnDolConfig::default(), 3).unwrap();
    let model = FcnDol::with_fine(&coarse, 8, 4).unwrap();
    let (small, _, _) = box_pile(320, 240, 8, 5);
    let (large, _, _) = box_pile(640, 480, 12, 6);

    // From a worker of the pool (how a robot cell's own rayon tasks would call it).
    let (one, phases, views) = rayon::join(
        || {
            let mut seg = Segmenter::new(model.clone());
            let one = allocations_per_run(&mut seg, &small, (160, 120), 3);
            seg.set_phases(Phases::Four);
            let phases = allocations_per_run(&mut seg, &large, (320, 240), 3);
            seg.set_phases(Phases::One);
            seg.set_views(4).unwrap();
            let views = allocations_per_run(&mut seg, &small, (100, 80), 3);
            (one, phases, views)
        },
        || (),
    )
    .0;
    assert_eq!((one, phases, views), (0, 0, 0), "320x240, 640x480 four phases, four views");

    // From a thread outside the pool: each click queues one task on the pool's shared
    // queue, which takes a new block of memory every 63 tasks, so 10 clicks may cross one.
    let mut seg = Segmenter::new(model);
    let outside = allocations_per_run(&mut seg, &small, (160, 120), 10);
    assert!(outside <= 1, "{outside} allocations in 10 clicks from outside the pool");
}
