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

/// The counter is global: the tests take turns.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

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
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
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

/// A corrective query (three clicks, the previous mask, accepted objects) on a metric
/// model with a camera allocates nothing after warm-up either, with one phase and four.
#[test]
fn corrective_queries_after_warm_up_allocate_nothing() {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    use pileseg::model::Query;
    use pileseg::stereo::Intrinsics;
    use pileseg::Click;
    let coarse = FcnDol::new(&FcnDolConfig::default(), 3).unwrap();
    let model = FcnDol::with_clicks(&FcnDol::with_fine(&coarse, 8, 4).unwrap(), 2.4).unwrap();
    let counts = rayon::join(
        || {
            let mut out = Vec::new();
            for (w, h, f) in [(320, 240, 386.0), (640, 480, 772.0)] {
                let (depth, _, _) = box_pile(w, h, 10, 7);
                let prev =
                    Raster::from_vec(w, h, (0..w * h).map(|i| u8::from(i % w < w / 2)).collect()).unwrap();
                let exclude =
                    Raster::from_vec(w, h, (0..w * h).map(|i| u8::from(i / w < 8)).collect()).unwrap();
                let mut seg = Segmenter::builder(model.clone())
                    .camera(Some(Intrinsics::centred(w, h, f)))
                    .build()
                    .unwrap();
                let x = (w / 2..w).find(|&x| *depth.get(x, h / 2) > 0.0).unwrap();
                let clicks =
                    [Click::positive(x, h / 2), Click::negative(x / 2, h / 3), Click::positive(x, h / 2 + 3)];
                let query =
                    Query::new(&depth, &clicks).with_prev_mask(Some(&prev)).with_exclude(Some(&exclude));
                for _ in 0..2 {
                    seg.segment_query(&query).unwrap();
                }
                let before = ALLOCATIONS.load(Ordering::SeqCst);
                for _ in 0..3 {
                    seg.segment_query(&query).unwrap();
                }
                out.push(ALLOCATIONS.load(Ordering::SeqCst) - before);
            }
            out
        },
        || (),
    )
    .0;
    assert_eq!(counts, vec![0, 0], "320x240 and 640x480 (four phases)");
}
