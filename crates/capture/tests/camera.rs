//! The camera state machine against a fake driver that enforces buffer
//! ownership like the kernel (queueing a buffer the driver owns is EINVAL).

use std::collections::VecDeque;
use std::io;
use std::path::{Path, PathBuf};
use std::time::Duration;

use homing_capture::camera::{CameraConfig, Device, Filled, StreamFormat};
use homing_capture::{Camera, CaptureError, FrameSource};

/// What the fake driver does at the next `wait`.
enum Step {
    /// The driver fills one buffer per frame: (bytes, bytesused, sequence).
    Frames(Vec<(Vec<u8>, usize, u32)>),
    /// Nothing arrives.
    Silence,
    /// The camera is unplugged; `start` fails for the given number of attempts.
    Unplug(u32),
}

struct Fake {
    path: PathBuf,
    format: StreamFormat,
    steps: VecDeque<Step>,
    buffers: Vec<Vec<u8>>,
    driver_owns: Vec<bool>,
    ready: VecDeque<Filled>,
    streaming: bool,
    unplugged_starts: u32,
    starts: u32,
    bad_queues: u32,
}

impl Fake {
    fn new(fourcc: [u8; 4], width: u32, height: u32, stride: u32, steps: Vec<Step>) -> Self {
        Fake {
            path: PathBuf::from("/dev/video-fake"),
            format: StreamFormat {
                fourcc,
                width,
                height,
                stride,
                fps: Some(30.0),
            },
            steps: steps.into(),
            buffers: vec![vec![0; (stride * height) as usize + 4096]; 4],
            driver_owns: vec![false; 4],
            ready: VecDeque::new(),
            streaming: false,
            unplugged_starts: 0,
            starts: 0,
            bad_queues: 0,
        }
    }

    fn gone() -> io::Error {
        io::Error::from_raw_os_error(19) // ENODEV
    }
}

impl Device for Fake {
    fn path(&self) -> &Path {
        &self.path
    }

    fn start(&mut self, _: &CameraConfig) -> Result<StreamFormat, CaptureError> {
        if self.unplugged_starts > 0 {
            self.unplugged_starts -= 1;
            return Err(CaptureError::NotFound {
                path: self.path.clone(),
            });
        }
        self.starts += 1;
        self.streaming = true;
        self.driver_owns = vec![true; 4];
        self.ready.clear();
        Ok(self.format)
    }

    fn stop(&mut self) {
        self.streaming = false;
        self.ready.clear();
        self.driver_owns = vec![false; 4];
    }

    fn wait(&mut self, _: Duration) -> io::Result<bool> {
        if !self.streaming {
            return Err(Fake::gone());
        }
        if !self.ready.is_empty() {
            return Ok(true);
        }
        match self.steps.pop_front() {
            None | Some(Step::Silence) => Ok(false),
            Some(Step::Unplug(failed_starts)) => {
                self.streaming = false;
                self.unplugged_starts = failed_starts;
                Err(Fake::gone())
            }
            Some(Step::Frames(frames)) => {
                for (bytes, bytesused, sequence) in frames {
                    let index = self
                        .driver_owns
                        .iter()
                        .position(|&o| o)
                        .expect("the driver has a free buffer");
                    self.driver_owns[index] = false;
                    self.buffers[index][..bytes.len()].copy_from_slice(&bytes);
                    self.ready.push_back(Filled {
                        index,
                        bytesused,
                        sequence,
                        timestamp: Duration::from_millis(sequence as u64 * 33),
                        error: false,
                    });
                }
                Ok(true)
            }
        }
    }

    fn dequeue(&mut self) -> io::Result<Option<Filled>> {
        if !self.streaming {
            return Err(Fake::gone());
        }
        Ok(self.ready.pop_front())
    }

    fn buffer(&self, index: usize) -> &[u8] {
        &self.buffers[index]
    }

    fn queue(&mut self, index: usize) -> io::Result<()> {
        if !self.streaming {
            return Err(Fake::gone());
        }
        if self.driver_owns[index] || self.ready.iter().any(|f| f.index == index) {
            self.bad_queues += 1;
            return Err(io::Error::from_raw_os_error(22)); // EINVAL
        }
        self.driver_owns[index] = true;
        Ok(())
    }
}

/// A 4×2 GREY frame whose pixels are all `v`.
fn grey(v: u8, sequence: u32) -> (Vec<u8>, usize, u32) {
    (vec![v; 8], 8, sequence)
}

fn camera(fake: Fake) -> Camera<Fake> {
    let config = CameraConfig {
        timeout: Duration::from_millis(20),
        ..CameraConfig::default()
    };
    Camera::with_device(fake, config).unwrap()
}

#[test]
fn the_newest_frame_wins_and_skipped_frames_are_counted() {
    let steps = vec![
        Step::Frames(vec![grey(1, 0)]),
        Step::Frames(vec![grey(2, 1), grey(3, 2), grey(4, 3)]),
        // The driver itself dropped 4, 5 and 6.
        Step::Frames(vec![grey(5, 7)]),
    ];
    let mut cam = camera(Fake::new(*b"GREY", 4, 2, 4, steps));
    let mut buf = Vec::new();
    let info = cam.next_frame(&mut buf).unwrap();
    assert_eq!((info.sequence, info.dropped, buf[0]), (0, 0, 1));
    let info = cam.next_frame(&mut buf).unwrap();
    assert_eq!((info.sequence, info.dropped, buf[0]), (1, 2, 4));
    assert_eq!(info.timestamp, Duration::from_millis(99));
    let info = cam.next_frame(&mut buf).unwrap();
    assert_eq!((info.sequence, info.dropped, buf[0]), (2, 3, 5));
    assert_eq!((info.width, info.height), (4, 2));
}

#[test]
fn a_timeout_restarts_the_stream_without_requeueing_driver_buffers() {
    let steps = vec![
        Step::Frames(vec![grey(1, 0)]),
        Step::Silence,
        Step::Silence,
        Step::Frames(vec![grey(9, 0)]),
    ];
    let mut cam = camera(Fake::new(*b"GREY", 4, 2, 4, steps));
    let mut buf = Vec::new();
    cam.next_frame(&mut buf).unwrap();
    for _ in 0..2 {
        let e = cam.next_frame(&mut buf).unwrap_err();
        assert!(matches!(e, CaptureError::Timeout { .. }), "{e}");
        assert!(
            e.to_string()
                .contains("/dev/video-fake: no frame within 20 ms"),
            "{e}"
        );
    }
    let info = cam.next_frame(&mut buf).unwrap();
    assert_eq!((buf[0], info.dropped), (9, 0));
    let fake = cam_device(&cam);
    assert_eq!(fake.starts, 3);
    assert_eq!(fake.bad_queues, 0);
}

#[test]
fn unplugging_reports_disconnected_then_reconnects_with_backoff() {
    let steps = vec![
        Step::Frames(vec![grey(1, 0)]),
        Step::Unplug(2),
        Step::Frames(vec![grey(7, 0)]),
    ];
    let mut cam = camera(Fake::new(*b"GREY", 4, 2, 4, steps));
    let mut buf = Vec::new();
    cam.next_frame(&mut buf).unwrap();
    let e = cam.next_frame(&mut buf).unwrap_err();
    assert!(matches!(e, CaptureError::Disconnected { .. }), "{e}");
    assert!(cam.format().is_none());
    // Two failed reopen attempts, then the camera is back.
    let mut errors = 0;
    let info = loop {
        match cam.next_frame(&mut buf) {
            Ok(info) => break info,
            Err(CaptureError::Disconnected { .. }) | Err(CaptureError::NotFound { .. }) => {
                errors += 1
            }
            Err(e) => panic!("unexpected {e}"),
        }
        assert!(errors < 100, "never reconnected");
    };
    assert!(errors >= 2, "{errors}");
    assert_eq!(buf[0], 7);
    assert_eq!(info.dropped, 0);
    assert_eq!(cam_device(&cam).bad_queues, 0);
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
    let mut cam = camera(Fake::new(*b"MJPG", 64, 48, 0, steps));
    let mut buf = Vec::new();
    let e = cam.next_frame(&mut buf).unwrap_err();
    assert!(matches!(e, CaptureError::Corrupt { .. }), "{e}");
    assert!(e.to_string().contains("corrupt frame skipped"), "{e}");
    cam.next_frame(&mut buf).unwrap();
    let first = buf[..64 * 48].to_vec();
    assert!(matches!(
        cam.next_frame(&mut buf),
        Err(CaptureError::Corrupt { .. })
    ));
    cam.next_frame(&mut buf).unwrap();
    assert_eq!(&buf[..64 * 48], &first[..]);
    assert_eq!(cam_device(&cam).bad_queues, 0);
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

fn cam_device(cam: &Camera<Fake>) -> &Fake {
    cam.device()
}
