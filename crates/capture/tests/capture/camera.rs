//! The buffer set and the camera state machine against a fake driver that
//! enforces buffer ownership like the kernel (queueing a buffer the driver
//! holds is EINVAL), counts maps and unmaps, notices reads of buffers it
//! holds, and fails on cue.

use std::cell::Cell;
use std::collections::VecDeque;
use std::io;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::time::Duration;

use homing_capture::camera::{
    CameraConfig, Driver, Filled, FourCc, Placement, Stream, StreamFormat, V4l2,
};
use homing_capture::{Call, Camera, CaptureError, ErrorKind, FrameSource};

const BUFFERS: usize = 4;
const ENODEV: i32 = 19;
const ENOENT: i32 = 2;
const EINVAL: i32 = 22;
const EIO: i32 = 5;
const EBUSY: i32 = 16;
const ENOMEM: i32 = 12;

/// What the fake driver does at the next `poll`.
enum Step {
    /// The driver fills one buffer per frame: (bytes, bytesused, sequence).
    Frames(Vec<(Vec<u8>, usize, u32)>),
    /// Nothing arrives.
    Silence,
    /// The driver hands over the frame it had before the stream started (as
    /// v4l2loopback does after a restart), stamped before the start.
    Stale(Vec<u8>),
    /// The camera is unplugged; opening fails for the given number of attempts.
    Unplug(u32),
}

/// What the test reads after the fake has moved into the camera.
#[derive(Default)]
struct Counts {
    maps: Cell<u32>,
    unmaps: Cell<u32>,
    opens: Cell<u32>,
    closes: Cell<u32>,
    starts: Cell<u32>,
    bad_queues: Cell<u32>,
    bad_reads: Cell<u32>,
}

/// A mapped fake buffer; dropping it counts an unmap.
struct FakeMap {
    index: usize,
    counts: Rc<Counts>,
}

impl Drop for FakeMap {
    fn drop(&mut self) {
        self.counts.unmaps.set(self.counts.unmaps.get() + 1);
    }
}

struct Fake {
    path: PathBuf,
    format: StreamFormat,
    offered: Vec<FourCc>,
    steps: VecDeque<Step>,
    buffers: Vec<Vec<u8>>,
    driver_owns: Vec<bool>,
    ready: VecDeque<Filled>,
    open: bool,
    requested: bool,
    streaming: bool,
    /// The fake's clock at the last stream start; frames are stamped after it.
    started: Duration,
    unplugged_opens: u32,
    /// The map call (1-based, counting every attempt) that fails.
    failing_map: Option<u32>,
    map_calls: u32,
    /// Queueing a dequeued buffer fails with this errno, this many times.
    failing_queues: (i32, u32),
    counts: Rc<Counts>,
}

impl Fake {
    fn new(fourcc: FourCc, width: u32, height: u32, stride: u32, steps: Vec<Step>) -> Self {
        Fake {
            path: PathBuf::from("/dev/video-fake"),
            format: StreamFormat {
                fourcc,
                width,
                height,
                stride,
                fps: None,
            },
            offered: vec![fourcc],
            steps: steps.into(),
            buffers: vec![vec![0; (stride * height) as usize + 4096]; BUFFERS],
            driver_owns: vec![false; BUFFERS],
            ready: VecDeque::new(),
            open: false,
            requested: false,
            streaming: false,
            started: Duration::ZERO,
            unplugged_opens: 0,
            failing_map: None,
            map_calls: 0,
            failing_queues: (0, 0),
            counts: Rc::default(),
        }
    }

    fn counts(&self) -> Rc<Counts> {
        self.counts.clone()
    }

    fn errno(n: i32) -> io::Error {
        io::Error::from_raw_os_error(n)
    }
}

impl Driver for Fake {
    type Map = FakeMap;

    fn path(&self) -> &Path {
        &self.path
    }

    fn open(&mut self) -> io::Result<()> {
        if self.unplugged_opens > 0 {
            self.unplugged_opens -= 1;
            return Err(Fake::errno(ENOENT));
        }
        self.counts.opens.set(self.counts.opens.get() + 1);
        self.open = true;
        Ok(())
    }

    fn close(&mut self) {
        assert!(self.open, "closing a closed device");
        self.counts.closes.set(self.counts.closes.get() + 1);
        self.open = false;
    }

    fn formats(&mut self) -> io::Result<Vec<FourCc>> {
        Ok(self.offered.clone())
    }

    fn set_format(&mut self, _: FourCc, _: u32, _: u32) -> io::Result<StreamFormat> {
        Ok(self.format)
    }

    fn set_rate(&mut self, _: u32) -> io::Result<Option<f32>> {
        Ok(Some(30.0))
    }

    fn request_buffers(&mut self, count: u32) -> io::Result<u32> {
        if count == 0 {
            // Like vb2: the buffers cannot be freed while still mapped.
            if self.counts.maps.get() != self.counts.unmaps.get() {
                return Err(Fake::errno(EBUSY));
            }
            self.requested = false;
            return Ok(0);
        }
        self.requested = true;
        Ok(BUFFERS as u32)
    }

    fn query_buffer(&mut self, index: u32) -> io::Result<Placement> {
        Ok(Placement {
            offset: index * 0x10000,
            length: self.buffers[index as usize].len() as u32,
        })
    }

    fn map(&mut self, placement: Placement) -> io::Result<FakeMap> {
        self.map_calls += 1;
        if self.failing_map == Some(self.map_calls) {
            return Err(Fake::errno(ENOMEM));
        }
        self.counts.maps.set(self.counts.maps.get() + 1);
        Ok(FakeMap {
            index: (placement.offset / 0x10000) as usize,
            counts: self.counts.clone(),
        })
    }

    #[allow(
        unsafe_code,
        reason = "Driver::bytes is an unsafe method; this fake's buffers are its own vectors"
    )]
    unsafe fn bytes<'a>(&'a self, map: &'a FakeMap) -> &'a [u8] {
        if self.driver_owns[map.index] || self.ready.iter().any(|f| f.index == map.index) {
            self.counts.bad_reads.set(self.counts.bad_reads.get() + 1);
        }
        &self.buffers[map.index]
    }

    fn queue(&mut self, index: u32) -> io::Result<()> {
        let index = index as usize;
        if !self.requested {
            return Err(Fake::errno(EINVAL));
        }
        if self.driver_owns[index] || self.ready.iter().any(|f| f.index == index) {
            self.counts.bad_queues.set(self.counts.bad_queues.get() + 1);
            return Err(Fake::errno(EINVAL));
        }
        if self.failing_queues.1 > 0 && self.streaming {
            self.failing_queues.1 -= 1;
            return Err(Fake::errno(self.failing_queues.0));
        }
        self.driver_owns[index] = true;
        Ok(())
    }

    fn dequeue(&mut self) -> io::Result<Option<Filled>> {
        if !self.streaming {
            return Err(Fake::errno(EINVAL));
        }
        Ok(self.ready.pop_front())
    }

    fn stream_on(&mut self) -> io::Result<Duration> {
        self.counts.starts.set(self.counts.starts.get() + 1);
        self.streaming = true;
        self.started = Duration::from_secs(self.counts.starts.get().into());
        Ok(self.started)
    }

    fn stream_off(&mut self) -> io::Result<()> {
        self.streaming = false;
        self.ready.clear();
        self.driver_owns = vec![false; BUFFERS];
        Ok(())
    }

    fn poll(&mut self, _: Duration) -> io::Result<bool> {
        if !self.streaming {
            return Err(Fake::errno(ENODEV));
        }
        if !self.ready.is_empty() {
            return Ok(true);
        }
        match self.steps.pop_front() {
            None | Some(Step::Silence) => Ok(false),
            Some(Step::Unplug(failed_opens)) => {
                self.streaming = false;
                self.unplugged_opens = failed_opens;
                Err(Fake::errno(ENODEV))
            }
            Some(Step::Stale(bytes)) => {
                let before = self.started - Duration::from_millis(1);
                self.fill(&bytes, bytes.len(), 0, before);
                Ok(true)
            }
            Some(Step::Frames(frames)) => {
                for (bytes, bytesused, sequence) in frames {
                    let at = self.started + Duration::from_millis(sequence as u64 * 33);
                    self.fill(&bytes, bytesused, sequence, at);
                }
                Ok(true)
            }
        }
    }
}

impl Fake {
    /// Fills the first buffer the driver holds and makes it ready to dequeue.
    fn fill(&mut self, bytes: &[u8], bytesused: usize, sequence: u32, timestamp: Duration) {
        let index = self
            .driver_owns
            .iter()
            .position(|&o| o)
            .expect("the driver has a free buffer");
        self.driver_owns[index] = false;
        self.buffers[index][..bytes.len()].copy_from_slice(bytes);
        self.ready.push_back(Filled {
            index,
            bytesused,
            sequence,
            timestamp,
            monotonic: true,
            error: false,
        });
    }
}

/// A 4×2 GREY frame whose pixels are all `v`.
fn grey(v: u8, sequence: u32) -> (Vec<u8>, usize, u32) {
    (vec![v; 8], 8, sequence)
}

fn config() -> CameraConfig {
    CameraConfig {
        timeout: Duration::from_millis(20),
        ..CameraConfig::default()
    }
}

fn camera(fake: Fake) -> Camera<Fake> {
    Camera::with_driver(fake, config()).unwrap()
}

/// Every buffer mapped was unmapped, every open closed, and the camera never
/// queued or read a buffer the driver held.
fn all_released_and_no_misuse(counts: &Counts) {
    assert_eq!(counts.maps.get(), counts.unmaps.get(), "maps vs unmaps");
    assert_eq!(counts.opens.get(), counts.closes.get(), "opens vs closes");
    assert_eq!(
        counts.bad_queues.get(),
        0,
        "queued a buffer the driver held"
    );
    assert_eq!(counts.bad_reads.get(), 0, "read a buffer the driver held");
}

/// Calls `next_frame` while it says the camera is disconnected (waiting out
/// the backoff); the first other result, and how many calls said so.
fn past_disconnected(
    cam: &mut Camera<Fake>,
    buf: &mut Vec<u8>,
) -> (Result<homing_capture::FrameInfo, CaptureError>, u32) {
    for errors in 0..100 {
        match cam.next_frame(buf) {
            Err(CaptureError::Disconnected { .. }) => {}
            other => return (other.map(|c| c.info), errors),
        }
    }
    panic!("never reconnected");
}

#[test]
fn the_newest_frame_wins_and_skipped_frames_are_counted() {
    let steps = vec![
        Step::Frames(vec![grey(1, 0)]),
        Step::Frames(vec![grey(2, 1), grey(3, 2), grey(4, 3)]),
        // The driver itself dropped 4, 5 and 6.
        Step::Frames(vec![grey(5, 7)]),
    ];
    let fake = Fake::new(*b"GREY", 4, 2, 4, steps);
    let counts = fake.counts();
    let mut cam = camera(fake);
    let mut buf = Vec::new();
    let info = cam.next_frame(&mut buf).unwrap().info;
    assert_eq!((info.sequence, info.dropped, buf[0]), (0, 0, 1));
    let info = cam.next_frame(&mut buf).unwrap().info;
    assert_eq!((info.sequence, info.dropped, buf[0]), (1, 2, 4));
    assert_eq!(info.timestamp, Duration::from_millis(1099));
    let info = cam.next_frame(&mut buf).unwrap().info;
    assert_eq!((info.sequence, info.dropped, buf[0]), (2, 3, 5));
    assert_eq!((info.width, info.height), (4, 2));
    assert_eq!(cam.format().unwrap().fps, Some(30.0));
    drop(cam);
    all_released_and_no_misuse(&counts);
    assert_eq!(counts.maps.get(), BUFFERS as u32);
}

#[test]
fn a_timeout_restarts_the_stream_without_requeueing_driver_buffers() {
    let steps = vec![
        Step::Frames(vec![grey(1, 0)]),
        Step::Silence,
        Step::Silence,
        Step::Frames(vec![grey(9, 0)]),
    ];
    let fake = Fake::new(*b"GREY", 4, 2, 4, steps);
    let counts = fake.counts();
    let mut cam = camera(fake);
    let mut buf = Vec::new();
    cam.next_frame(&mut buf).unwrap();
    for _ in 0..2 {
        let e = cam.next_frame(&mut buf).unwrap_err();
        assert!(matches!(e, CaptureError::Timeout { .. }), "{e}");
        assert_eq!(e.kind(), ErrorKind::Retry);
        assert!(
            e.to_string()
                .contains("/dev/video-fake: no frame within 20 ms"),
            "{e}"
        );
    }
    let info = cam.next_frame(&mut buf).unwrap().info;
    assert_eq!((buf[0], info.dropped), (9, 0));
    assert_eq!(counts.starts.get(), 3);
    drop(cam);
    all_released_and_no_misuse(&counts);
}

#[test]
fn a_frame_from_before_a_restart_is_not_a_new_frame() {
    let steps = vec![
        Step::Frames(vec![grey(1, 0)]),
        Step::Silence,
        Step::Stale(vec![1; 8]),
        Step::Frames(vec![grey(9, 5)]),
    ];
    let fake = Fake::new(*b"GREY", 4, 2, 4, steps);
    let counts = fake.counts();
    let mut cam = camera(fake);
    let mut buf = Vec::new();
    cam.next_frame(&mut buf).unwrap();
    let e = cam.next_frame(&mut buf).unwrap_err();
    assert!(matches!(e, CaptureError::Timeout { .. }), "{e}");
    let info = cam.next_frame(&mut buf).unwrap().info;
    assert_eq!((buf[0], info.sequence, info.dropped), (9, 1, 0));
    drop(cam);
    all_released_and_no_misuse(&counts);
}

#[test]
fn unplugging_reports_disconnected_then_reconnects_with_backoff() {
    let steps = vec![
        Step::Frames(vec![grey(1, 0)]),
        Step::Unplug(2),
        Step::Frames(vec![grey(7, 0)]),
    ];
    let fake = Fake::new(*b"GREY", 4, 2, 4, steps);
    let counts = fake.counts();
    let mut cam = camera(fake);
    let mut buf = Vec::new();
    cam.next_frame(&mut buf).unwrap();
    let e = cam.next_frame(&mut buf).unwrap_err();
    assert!(matches!(e, CaptureError::Disconnected { .. }), "{e}");
    assert_eq!(e.kind(), ErrorKind::Retry);
    assert!(cam.format().is_none());
    // Two failed reopen attempts (the node is missing: still unplugged, not
    // a missing file), then the camera is back.
    let (info, errors) = past_disconnected(&mut cam, &mut buf);
    let info = info.unwrap();
    assert!(errors >= 2, "{errors}");
    assert_eq!(buf[0], 7);
    assert_eq!(info.dropped, 0);
    drop(cam);
    all_released_and_no_misuse(&counts);
}

#[test]
fn corrupt_frames_are_skipped_and_the_stream_goes_on() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/capture/");
    let good = std::fs::read(format!("{dir}frame.jpg")).unwrap();
    let truncated = std::fs::read(format!("{dir}truncated.jpg")).unwrap();
    let nodht = std::fs::read(format!("{dir}nodht.jpg")).unwrap();
    let (gl, tl, nl) = (good.len(), truncated.len(), nodht.len());
    let steps = vec![
        Step::Frames(vec![(truncated, tl, 0)]),
        Step::Frames(vec![(good.clone(), gl, 1)]),
        // bytesused cuts the frame short of its end: corrupt, though the buffer holds it all.
        Step::Frames(vec![(good, gl / 2, 2)]),
        Step::Frames(vec![(nodht, nl, 3)]),
    ];
    let fake = Fake::new(*b"MJPG", 64, 48, 0, steps);
    let counts = fake.counts();
    let mut cam = camera(fake);
    let mut buf = Vec::new();
    let e = cam.next_frame(&mut buf).unwrap_err();
    assert!(matches!(e, CaptureError::Corrupt { .. }), "{e}");
    assert_eq!(e.kind(), ErrorKind::Skip);
    assert!(
        e.to_string()
            .starts_with("/dev/video-fake: damaged: JPEG: data ends after"),
        "{e}"
    );
    cam.next_frame(&mut buf).unwrap();
    let first = buf[..64 * 48].to_vec();
    assert!(matches!(
        cam.next_frame(&mut buf),
        Err(CaptureError::Corrupt { .. })
    ));
    cam.next_frame(&mut buf).unwrap();
    assert_eq!(&buf[..64 * 48], &first[..]);
    drop(cam);
    all_released_and_no_misuse(&counts);
}

#[test]
fn yuyv_rows_honour_the_stride_and_bytesused() {
    // 3×2 YUYV with 8 bytes per row: Y at even offsets.
    let row = |y0: u8| vec![y0, 128, y0 + 1, 128, y0 + 2, 128, 0xEE, 0xEE];
    let frame: Vec<u8> = [row(10), row(20)].concat();
    let steps = vec![
        Step::Frames(vec![(frame.clone(), 16, 0)]),
        Step::Frames(vec![(frame, 13, 1)]),
    ];
    let mut cam = camera(Fake::new(*b"YUYV", 3, 2, 8, steps));
    let mut buf = Vec::new();
    cam.next_frame(&mut buf).unwrap();
    assert_eq!(&buf[..6], &[10, 11, 12, 20, 21, 22]);
    let e = cam.next_frame(&mut buf).unwrap_err();
    assert!(e.to_string().contains("short frame: 13 of 14 bytes"), "{e}");
}

#[test]
fn a_mapping_failure_half_way_unmaps_what_was_mapped_and_says_so() {
    // The 3rd of 4 mmaps fails when the camera opens.
    let mut fake = Fake::new(*b"GREY", 4, 2, 4, vec![]);
    fake.failing_map = Some(3);
    let counts = fake.counts();
    let e = Camera::with_driver(fake, config()).err().unwrap();
    assert!(
        matches!(
            e,
            CaptureError::Driver {
                call: Call::Map,
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(
        e.to_string(),
        "/dev/video-fake: mapping a buffer (mmap) failed: Cannot allocate memory (os error 12)"
    );
    assert_eq!(counts.maps.get(), 2);
    all_released_and_no_misuse(&counts);

    // The same when reopening after an unplug: the camera says why and retries.
    let mut fake = Fake::new(*b"GREY", 4, 2, 4, vec![Step::Unplug(0)]);
    fake.failing_map = Some(BUFFERS as u32 + 2);
    let counts = fake.counts();
    let mut cam = camera(fake);
    let mut buf = Vec::new();
    let e = cam.next_frame(&mut buf).unwrap_err();
    assert!(matches!(e, CaptureError::Disconnected { .. }), "{e}");
    let e = past_disconnected(&mut cam, &mut buf).0.unwrap_err();
    assert!(matches!(e, CaptureError::Reopen { .. }), "{e}");
    assert_eq!(e.kind(), ErrorKind::Retry);
    assert!(
        e.to_string().contains("mapping a buffer (mmap) failed"),
        "{e}"
    );
    assert_eq!(counts.maps.get(), BUFFERS as u32 + 1);
    assert_eq!(counts.maps.get(), counts.unmaps.get());
    drop(cam);
    all_released_and_no_misuse(&counts);
}

#[test]
fn a_buffer_the_driver_refuses_back_is_reported_not_swallowed() {
    let steps = vec![
        Step::Frames(vec![grey(1, 0)]),
        Step::Frames(vec![grey(2, 1)]),
        Step::Frames(vec![grey(3, 0)]),
    ];
    let mut fake = Fake::new(*b"GREY", 4, 2, 4, steps);
    fake.failing_queues = (EIO, 1);
    let counts = fake.counts();
    let mut cam = camera(fake);
    let mut buf = Vec::new();
    // The frame arrives; giving its buffer back fails, and the next call says so.
    cam.next_frame(&mut buf).unwrap();
    let e = cam.next_frame(&mut buf).unwrap_err();
    assert!(
        matches!(
            e,
            CaptureError::Driver {
                call: Call::Queue,
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(e.kind(), ErrorKind::Retry);
    assert!(
        e.to_string()
            .contains("giving a buffer back to the driver (VIDIOC_QBUF) failed"),
        "{e}"
    );
    // The camera closed the stream; after the backoff it streams again.
    let info = past_disconnected(&mut cam, &mut buf).0.unwrap();
    assert_eq!(buf[0], 2);
    assert_eq!(info.dropped, 0);
    assert_eq!(counts.starts.get(), 2);
    drop(cam);
    all_released_and_no_misuse(&counts);

    // A device gone by the time its buffer goes back: disconnected.
    let mut fake = Fake::new(*b"GREY", 4, 2, 4, vec![Step::Frames(vec![grey(1, 0)])]);
    fake.failing_queues = (ENODEV, 1);
    let mut cam = camera(fake);
    cam.next_frame(&mut buf).unwrap();
    let e = cam.next_frame(&mut buf).unwrap_err();
    assert!(matches!(e, CaptureError::Disconnected { .. }), "{e}");
}

#[test]
fn the_guard_reads_bytesused_and_gives_the_buffer_back_when_dropped() {
    let fake = Fake::new(*b"GREY", 4, 2, 4, vec![Step::Frames(vec![grey(6, 0)])]);
    let counts = fake.counts();
    let mut stream = Stream::new(fake);
    stream.start(&config()).unwrap();
    assert!(stream.poll(Duration::ZERO).unwrap());
    let frame = stream.dequeue().unwrap().unwrap();
    assert_eq!(&frame[..], &[6; 8]);
    let index = frame.info().index;
    drop(frame);
    assert!(stream.driver().driver_owns[index]);
    assert!(stream.dequeue().unwrap().is_none());
    stream.stop();
    assert!(!stream.is_streaming());
    assert!(matches!(
        stream.dequeue().err().unwrap(),
        CaptureError::Disconnected { .. }
    ));
    drop(stream);
    all_released_and_no_misuse(&counts);
}

#[test]
fn a_camera_without_our_formats_says_what_it_offers() {
    let mut fake = Fake::new(*b"GREY", 4, 2, 4, vec![]);
    fake.offered = vec![*b"RGB3", *b"H264"];
    let counts = fake.counts();
    let e = Camera::with_driver(fake, config()).err().unwrap();
    assert_eq!(e.kind(), ErrorKind::Fatal);
    assert!(e.to_string().ends_with("it offers RGB3, H264"), "{e}");
    all_released_and_no_misuse(&counts);
}

#[test]
fn a_real_camera_can_move_to_another_thread() {
    fn send<T: Send>() {}
    send::<Camera<V4l2>>();
    send::<homing_capture::Source>();
}
