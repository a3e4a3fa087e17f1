//! Loops over frames allocate nothing: the detector and the steering, and a
//! camera streaming GREY, YUYV, UYVY or MJPEG frames once the caller's buffer
//! has grown, run under a counting global allocator, and the count must not move.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::io;
use std::path::{Path, PathBuf};
use std::time::Duration;

use homing_capture::camera::{CameraConfig, Driver, Filled, FourCc, Placement, StreamFormat};
use homing_capture::synthetic::Scene;
use homing_capture::{Camera, FrameSource};
use homing_core::{Config, Detector, FrameMut, FrameRef, MinCount, Sighting, Span, Steer, Target};

/// The system allocator, counting every allocation.
struct Counting;

thread_local! {
    // Per thread, so tests running in parallel do not count each other.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// Counts one allocation on this thread (not during its teardown).
fn count() {
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

#[allow(
    unsafe_code,
    reason = "a counting global allocator: GlobalAlloc is an unsafe trait, and it forwards to \
              the system allocator's unsafe methods"
)]
// SAFETY: forwards every call unchanged to the system allocator; the counter
// is a const-initialised thread-local `Cell`, which allocates nothing.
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

/// Allocations made on this thread so far.
fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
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
    let mut detectors: Vec<_> = [3, 5, 11]
        .into_iter()
        .map(|median| {
            let config = Config {
                median,
                min_count: MinCount::Pixels(800),
                ..Config::default()
            };
            let target = Target::<Vec<Span>>::Box {
                width: 41,
                height: 41,
            };
            let binary = vec![0u8; Detector::binary_len(W, H)];
            let sums = vec![0u32; Detector::sums_len(W)];
            Detector::new(binary, sums, (W, H), config, target).unwrap()
        })
        .collect();
    let steer = Steer::default();
    let mut found = 0;
    // The counter does count.
    let before = allocations();
    std::hint::black_box(Vec::<u8>::with_capacity(1));
    assert_eq!(allocations() - before, 1);
    let before = allocations();
    for detector in &mut detectors {
        for (i, frame) in frames.iter().enumerate() {
            let frame = FrameRef::packed(frame, W, H).unwrap();
            let detection = detector.detect(&frame).unwrap();
            found += detection.is_some() as usize;
            std::hint::black_box(steer.command(detection.as_ref().map(Sighting::from), W));
            std::hint::black_box(i);
        }
    }
    assert_eq!(allocations() - before, 0, "allocations in the frame loop");
    // The loop did real work: the object is in every frame.
    assert_eq!(found, 12);
}

const BUFFERS: usize = 4;

/// A driver that fills the buffers round-robin, one new frame per poll, with
/// all its memory allocated up front.
struct Steady {
    path: PathBuf,
    used: usize,
    format: StreamFormat,
    buffers: Vec<Vec<u8>>,
    driver_owns: [bool; BUFFERS],
    next: usize,
    sequence: u32,
    pending: bool,
}

impl Steady {
    /// Buffers of `stride * height` bytes, each holding `frame` at its start
    /// (or a byte pattern when `frame` is empty); `bytesused` is its length.
    fn new(fourcc: [u8; 4], width: u32, height: u32, stride: u32, frame: &[u8]) -> Self {
        let len = (stride * height) as usize;
        let fill = |b: usize| -> Vec<u8> {
            let mut buf: Vec<u8> = (0..len).map(|i| (i * 7 + b) as u8).collect();
            buf[..frame.len()].copy_from_slice(frame);
            buf
        };
        Steady {
            used: if frame.is_empty() { len } else { frame.len() },
            path: PathBuf::from("/dev/video-steady"),
            format: StreamFormat {
                fourcc,
                width,
                height,
                stride,
                fps: Some(30.0),
            },
            buffers: (0..BUFFERS).map(fill).collect(),
            driver_owns: [false; BUFFERS],
            next: 0,
            sequence: 0,
            pending: false,
        }
    }
}

impl Driver for Steady {
    type Map = usize;

    fn path(&self) -> &Path {
        &self.path
    }

    fn open(&mut self) -> io::Result<()> {
        Ok(())
    }

    fn close(&mut self) {}

    fn formats(&mut self) -> io::Result<Vec<FourCc>> {
        Ok(vec![self.format.fourcc])
    }

    fn set_format(&mut self, _: FourCc, _: u32, _: u32) -> io::Result<StreamFormat> {
        Ok(self.format)
    }

    fn set_rate(&mut self, _: u32) -> io::Result<Option<f32>> {
        Ok(self.format.fps)
    }

    fn request_buffers(&mut self, _: u32) -> io::Result<u32> {
        Ok(BUFFERS as u32)
    }

    fn query_buffer(&mut self, index: u32) -> io::Result<Placement> {
        Ok(Placement {
            offset: index,
            length: self.buffers[index as usize].len() as u32,
        })
    }

    fn map(&mut self, placement: Placement) -> io::Result<usize> {
        Ok(placement.offset as usize)
    }

    #[allow(
        unsafe_code,
        reason = "Driver::bytes is an unsafe method; this fake's buffers are its own vectors"
    )]
    unsafe fn bytes<'a>(&'a self, map: &'a usize) -> &'a [u8] {
        &self.buffers[*map]
    }

    fn queue(&mut self, index: u32) -> io::Result<()> {
        self.driver_owns[index as usize] = true;
        Ok(())
    }

    fn dequeue(&mut self) -> io::Result<Option<Filled>> {
        let index = self.next;
        if !std::mem::take(&mut self.pending) || !self.driver_owns[index] {
            return Ok(None);
        }
        self.driver_owns[index] = false;
        self.next = (index + 1) % BUFFERS;
        self.sequence += 1;
        Ok(Some(Filled {
            index,
            bytesused: self.used,
            sequence: self.sequence,
            timestamp: Duration::from_millis(self.sequence as u64 * 33),
            monotonic: true,
            error: false,
        }))
    }

    fn stream_on(&mut self) -> io::Result<Duration> {
        Ok(Duration::ZERO)
    }

    fn stream_off(&mut self) -> io::Result<()> {
        self.driver_owns = [false; BUFFERS];
        Ok(())
    }

    fn poll(&mut self, _: Duration) -> io::Result<bool> {
        self.pending = true;
        Ok(true)
    }
}

/// The synthetic scene as a 640×480 colour JPEG, as a camera's MJPEG frame.
fn mjpeg_frame() -> Vec<u8> {
    let mut gray = vec![0u8; 640 * 480];
    Scene::default().render(&mut FrameMut::packed(&mut gray, 640, 480).unwrap());
    let rgb: Vec<u8> = gray.iter().flat_map(|&v| [v, v / 2, 255 - v]).collect();
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 80)
        .encode(&rgb, 640, 480, image::ExtendedColorType::Rgb8)
        .unwrap();
    jpeg
}

#[test]
fn camera_frames_allocate_nothing() {
    // The counter does count.
    let before = allocations();
    std::hint::black_box(Vec::<u8>::with_capacity(1));
    assert_eq!(allocations() - before, 1);

    let jpeg = mjpeg_frame();
    for (fourcc, stride, frame) in [
        (*b"GREY", 640, &[][..]),
        (*b"YUYV", 1280 + 64, &[]),
        (*b"UYVY", 1280, &[]),
        // A JPEG shorter than the driver's buffer: bytesused counts.
        (*b"MJPG", 1280, &jpeg),
    ] {
        let name = String::from_utf8_lossy(&fourcc).into_owned();
        let device = Steady::new(fourcc, 640, 480, stride, frame);
        let mut camera = Camera::with_driver(device, CameraConfig::default()).unwrap();
        let mut frame = Vec::new();
        // The first frame grows the caller's buffer.
        camera.next_frame(&mut frame).unwrap();
        let before = allocations();
        let mut last = 0;
        for _ in 0..30 {
            let captured = camera.next_frame(&mut frame).unwrap();
            let info = captured.info;
            assert_eq!((info.width, info.height, info.dropped), (640, 480, 0));
            assert_eq!(
                (captured.frame.width(), captured.frame.height()),
                (640, 480)
            );
            last = info.sequence;
        }
        assert_eq!(
            allocations() - before,
            0,
            "{name}: allocations in 30 frames"
        );
        assert_eq!(last, 30, "{name}");
        assert_eq!(frame.len(), 640 * 480, "{name}");
    }
}
