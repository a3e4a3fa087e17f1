//! A loop over frames allocates nothing: the detector and the steering run
//! under a counting global allocator, and the count must not move.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use homing_capture::synthetic::Scene;
use homing_core::{Config, Detector, Frame, FrameMut, Steer, Target};

/// The system allocator, counting every allocation.
struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards every call unchanged to the system allocator; the counter
// is a relaxed atomic that allocates nothing.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: the caller's contract for `alloc` is passed on as is.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's contract for `dealloc` is passed on as is.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: the caller's contract for `realloc` is passed on as is.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.load(Ordering::Relaxed)
}

#[test]
fn the_detector_and_steering_allocate_nothing_per_frame() {
    const W: usize = 640;
    const H: usize = 480;
    let frames: Vec<Vec<u8>> = (0..4u64)
        .map(|seed| {
            let mut buf = vec![0u8; W * H];
            let scene = Scene {
                seed,
                object_x: 200.0 + 50.0 * seed as f32,
                ..Scene::default()
            };
            scene.render(&mut FrameMut::packed(&mut buf, W, H).unwrap());
            buf
        })
        .collect();
    let mut binary = vec![0u8; Detector::binary_len(W, H)];
    let mut sums = vec![0u32; Detector::sums_len(W)];
    let mut detector = Detector::new(&mut binary, &mut sums, W, H).unwrap();
    let target = Target::Box {
        width: 41,
        height: 41,
    };
    let steer = Steer::default();
    let mut found = 0;
    // The counter does count.
    let before = allocations();
    std::hint::black_box(Vec::<u8>::with_capacity(1));
    assert_eq!(allocations() - before, 1);
    let before = allocations();
    for round in 0..3 {
        for (i, frame) in frames.iter().enumerate() {
            let config = Config {
                median: [3, 5, 11][round],
                min_count: 800,
                ..Config::default()
            };
            let frame = Frame::packed(frame, W, H).unwrap();
            let detection = detector.detect(&frame, &config, &target).unwrap();
            found += detection.is_some() as usize;
            std::hint::black_box(steer.command(detection.as_ref(), W));
            std::hint::black_box(i);
        }
    }
    assert_eq!(allocations() - before, 0, "allocations in the frame loop");
    // The loop did real work: the object is in every frame.
    assert_eq!(found, 12);
}
