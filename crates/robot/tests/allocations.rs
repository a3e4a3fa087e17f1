//! The steady-state loop allocates nothing, telemetry included: the
//! simulated robot runs 1 000 frames after warming up under a global
//! allocator that counts every allocation in every thread (the fail-safe's
//! watchdog too), and the count must not move. Its own binary without the
//! test harness (`harness = false`), so no other thread runs while it counts:
//! libtest's own thread allocates to report a test running over 60 seconds,
//! as this one does under qemu.
//!
//! Then again with the live view serving and a viewer reading the stream:
//! the encoder and connection threads allocate (each JPEG is a new buffer),
//! so there the count is of the loop's own thread.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::io::{Read, Write};
use std::net::TcpStream;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

use homing_robot::sim::{Scenario, Sim, DEADMAN};
use homing_robot::{Live, Options, Robot, RobotConfig, Step, Telemetry};

/// The system allocator, counting allocations in all threads.
struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
/// Allocations made by threads that have set [`COUNTED`].
static IN_COUNTED_THREADS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// This thread's allocations go to [`IN_COUNTED_THREADS`] too.
    static COUNTED: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
    if COUNTED.try_with(Cell::get).unwrap_or(false) {
        IN_COUNTED_THREADS.fetch_add(1, Ordering::SeqCst);
    }
}

#[allow(
    unsafe_code,
    reason = "a counting global allocator: GlobalAlloc is an unsafe trait, and it forwards to \
              the system allocator's unsafe methods"
)]
// SAFETY: forwards every call unchanged to the system allocator; the counters
// are static atomics and a const-initialised thread-local `Cell` without a
// destructor, none of which allocates.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: the caller's contract for `alloc` is passed on as is.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's contract for `dealloc` is passed on as is.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: the caller's contract for `realloc` is passed on as is.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn main() {
    a_thousand_frames_of_the_loop_allocate_nothing();
    println!("a thousand frames of the loop allocate nothing: ok");
    the_loop_allocates_nothing_while_a_viewer_watches();
    println!("the loop allocates nothing while a viewer watches: ok");
}

/// The default scenario at 320x240 (fixtures/sim/small.toml), so that the
/// emulated ARM runs in CI stay short; the frame size does not matter here.
fn small() -> Scenario {
    let small = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/sim/small.toml");
    Scenario::load(std::path::Path::new(small)).unwrap()
}

fn the_loop_allocates_nothing_while_a_viewer_watches() {
    let live = Live::serve("127.0.0.1:0".parse().unwrap(), 4).unwrap();
    let sim = Sim::new(small()).unwrap();
    let mut robot = Robot::new(
        sim.camera(),
        sim.motors(),
        DEADMAN,
        RobotConfig::default(),
        None,
        Telemetry::none(),
        Options {
            keep_running: true,
            quiet: true,
            ..Options::default()
        },
    )
    .unwrap();
    robot.serve(live.clone());
    // The viewer: reads the stream and counts its parts.
    let parts = Arc::new(AtomicUsize::new(0));
    let stop = Arc::new(AtomicBool::new(false));
    let viewer = {
        let (parts, stop) = (parts.clone(), stop.clone());
        let mut conn = TcpStream::connect(live.address()).unwrap();
        conn.write_all(b"GET /stream.mjpeg HTTP/1.1\r\nHost: test\r\n\r\n")
            .unwrap();
        std::thread::spawn(move || {
            let mut buf = vec![0u8; 1 << 16];
            let mut tail = Vec::new();
            while !stop.load(Ordering::SeqCst) {
                let n = conn.read(&mut buf).unwrap();
                assert!(n > 0, "the stream ended");
                tail.extend_from_slice(&buf[..n]);
                let marker = b"--homing-frame\r\n";
                while let Some(at) = tail.windows(marker.len()).position(|w| w == marker) {
                    parts.fetch_add(1, Ordering::SeqCst);
                    tail.drain(..at + marker.len());
                }
                let keep = tail.len().saturating_sub(marker.len());
                tail.drain(..keep);
            }
        })
    };
    // Warm up until the viewer has had frames (the slot's buffers are
    // made for the frame size by then).
    let mut warm = 0;
    while parts.load(Ordering::SeqCst) < 3 {
        assert!(matches!(robot.step().unwrap(), Step::Frame(_)));
        warm += 1;
        assert!(warm < 5_000, "no frame reached the viewer");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let seen = parts.load(Ordering::SeqCst);
    COUNTED.with(|c| c.set(true));
    let before = IN_COUNTED_THREADS.load(Ordering::SeqCst);
    for _ in 0..1_000 {
        assert!(matches!(robot.step().unwrap(), Step::Frame(_)));
        // At a camera's pace, so that the viewer gets many of the frames.
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    let allocated = IN_COUNTED_THREADS.load(Ordering::SeqCst) - before;
    COUNTED.with(|c| c.set(false));
    let shown = parts.load(Ordering::SeqCst) - seen;
    stop.store(true, Ordering::SeqCst);
    drop(robot);
    assert_eq!(
        allocated, 0,
        "allocations in the loop's thread in 1000 frames"
    );
    assert!(shown >= 20, "only {shown} frames reached the viewer");
    drop(viewer);
}

fn a_thousand_frames_of_the_loop_allocate_nothing() {
    // Search, tracking, band changes, arrival and then standing at the
    // object, telemetry written to a file all along.
    let path = std::env::temp_dir().join(format!("homing-alloc-{}.jsonl", std::process::id()));
    let file = std::fs::File::create(&path).unwrap();
    let sim = Sim::new(small()).unwrap();
    let mut robot = Robot::new(
        sim.camera(),
        sim.motors(),
        DEADMAN,
        RobotConfig::default(),
        None,
        Telemetry::to(Box::new(file)),
        Options {
            keep_running: true,
            quiet: true,
            frames: Some(1_100),
            ..Options::default()
        },
    )
    .unwrap();
    // The counter does count. Counted in this thread only: the fail-safe's
    // watchdog, just spawned, may still be allocating as it starts.
    COUNTED.with(|c| c.set(true));
    let before = IN_COUNTED_THREADS.load(Ordering::SeqCst);
    std::hint::black_box(Vec::<u8>::with_capacity(1));
    assert_eq!(IN_COUNTED_THREADS.load(Ordering::SeqCst) - before, 1);
    COUNTED.with(|c| c.set(false));
    for _ in 0..50 {
        assert!(matches!(robot.step().unwrap(), Step::Frame(_)));
    }
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let mut bands = std::collections::BTreeSet::new();
    let mut frames = 0;
    let mut found = 0;
    for _ in 0..1_000 {
        let Step::Frame(outcome) = robot.step().unwrap() else {
            panic!("the simulated camera always has a frame");
        };
        frames += 1;
        found += usize::from(outcome.found.is_some());
        // Recording the band allocates only the first time each is seen.
        if !bands.contains(&outcome.band) {
            let during = ALLOCATIONS.load(Ordering::SeqCst);
            bands.insert(outcome.band);
            let inserted = ALLOCATIONS.load(Ordering::SeqCst) - during;
            ALLOCATIONS.fetch_sub(inserted, Ordering::SeqCst);
        }
    }
    let allocated = ALLOCATIONS.load(Ordering::SeqCst) - before;
    let summary = *robot.summary();
    drop(robot);
    let records = std::fs::read_to_string(&path).unwrap().lines().count();
    std::fs::remove_file(&path).unwrap();
    assert_eq!(allocated, 0, "allocations in 1000 frames of the loop");
    // The loop did the real work: it tracked the object through several
    // bands of the filter schedule, arrived, and wrote every record.
    assert_eq!(frames, 1_000);
    assert!(found > 900, "object found in {found} of 1000 frames");
    assert!(bands.len() >= 3, "bands seen: {bands:?}");
    assert!(summary.reached_at.is_some(), "{summary:?}");
    assert_eq!(records, 1_050);
}
