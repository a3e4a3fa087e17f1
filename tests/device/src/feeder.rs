//! The frame feeder: writes the scene's JPEG frames into the v4l2loopback
//! device at a steady rate, as the driver's output side, so that `homing`
//! reads them as an MJPEG camera. It can pause (the camera goes silent) and
//! close the device (the writer goes away) and come back.

use std::fs::{File, OpenOptions};
use std::io::{self, Write};
use std::os::fd::AsRawFd;
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};
use std::sync::{Arc, Mutex};
use std::thread;
use std::time::{Duration, Instant};

use v4l::v4l2::vidioc;
use v4l::v4l_sys::v4l2_format;

use crate::scene::{Scene, HEIGHT, WIDTH};

/// Frames of the growing object precomputed (it stops growing before this).
const NEAR_FRAMES: u64 = 30;
const SCENES: [Scene; 5] = [
    Scene::Left,
    Scene::Centre,
    Scene::Right,
    Scene::Near,
    Scene::Absent,
];

/// What the feeder thread does now.
const RUN: u8 = 0;
const PAUSE: u8 = 1;
const CLOSED: u8 = 2;

/// A running feeder; dropping it stops the thread and closes the device.
pub struct Feeder {
    shared: Arc<Shared>,
    thread: Option<thread::JoinHandle<()>>,
}

struct Shared {
    path: String,
    scene: AtomicU8,
    mode: AtomicU8,
    quit: AtomicBool,
    /// The scene's frame counter restarts when the scene changes.
    restart: AtomicBool,
    /// When the last frame went into the device.
    last_write: Mutex<Option<Instant>>,
    frames: [Vec<Vec<u8>>; 5],
    period: Duration,
}

impl Feeder {
    /// Opens `path` (the loopback device), sets it to 640×480 MJPEG and starts
    /// writing `scene` at `fps` frames a second.
    pub fn start(path: &str, fps: u32, scene: Scene) -> io::Result<Feeder> {
        let frames = SCENES.map(|s| {
            let n = if s == Scene::Near { NEAR_FRAMES } else { 1 };
            (0..n).map(|i| s.jpeg(i)).collect()
        });
        let device = open(path)?;
        let shared = Arc::new(Shared {
            path: path.to_owned(),
            scene: AtomicU8::new(index(scene)),
            mode: AtomicU8::new(RUN),
            quit: AtomicBool::new(false),
            restart: AtomicBool::new(false),
            last_write: Mutex::new(None),
            frames,
            period: Duration::from_secs(1) / fps,
        });
        let s = shared.clone();
        let thread = thread::spawn(move || feed(&s, Some(device)));
        Ok(Feeder {
            shared,
            thread: Some(thread),
        })
    }

    /// Shows `scene` from the next frame on.
    pub fn show(&self, scene: Scene) {
        self.shared.scene.store(index(scene), Ordering::SeqCst);
        self.shared.restart.store(true, Ordering::SeqCst);
    }

    /// Stops writing frames (the device stays open) and returns when the last
    /// frame was written.
    pub fn pause(&self) -> Instant {
        self.set_mode(PAUSE)
    }

    /// Closes the device and returns when the last frame was written.
    pub fn close(&self) -> Instant {
        self.set_mode(CLOSED)
    }

    /// Writes frames again (reopening the device if it was closed).
    pub fn resume(&self) {
        self.shared.mode.store(RUN, Ordering::SeqCst);
    }

    /// Sets the mode and waits a period for the thread to see it.
    fn set_mode(&self, mode: u8) -> Instant {
        self.shared.mode.store(mode, Ordering::SeqCst);
        thread::sleep(self.shared.period * 2);
        self.shared
            .last_write
            .lock()
            .unwrap()
            .unwrap_or_else(Instant::now)
    }
}

impl Drop for Feeder {
    fn drop(&mut self) {
        self.shared.quit.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn index(scene: Scene) -> u8 {
    SCENES.iter().position(|&s| s == scene).unwrap_or(0) as u8
}

/// The feeder thread: one frame a period while running.
fn feed(s: &Shared, mut device: Option<File>) {
    let mut n = 0u64;
    let mut next = Instant::now();
    while !s.quit.load(Ordering::SeqCst) {
        match s.mode.load(Ordering::SeqCst) {
            CLOSED => device = None,
            PAUSE => {}
            _ => {
                if device.is_none() {
                    device = open(&s.path)
                        .map_err(|e| eprintln!("device-check: feeder: {e}"))
                        .ok();
                }
                if s.restart.swap(false, Ordering::SeqCst) {
                    n = 0;
                }
                let frames = &s.frames[s.scene.load(Ordering::SeqCst) as usize];
                let frame = &frames[(n as usize).min(frames.len() - 1)];
                if let Some(d) = device.as_mut() {
                    // One write() is one frame: a short one is an error, not to be continued.
                    match d.write(frame) {
                        Ok(n) if n == frame.len() => {
                            *s.last_write.lock().unwrap() = Some(Instant::now())
                        }
                        Ok(n) => eprintln!(
                            "device-check: feeder: {} took {n} of {} bytes",
                            s.path,
                            frame.len()
                        ),
                        Err(e) => eprintln!("device-check: feeder: writing {}: {e}", s.path),
                    }
                }
                n += 1;
            }
        }
        next += s.period;
        let now = Instant::now();
        if next > now {
            thread::sleep(next - now);
        } else {
            next = now;
        }
    }
}

/// Opens the loopback device as its writer and sets the output format.
#[allow(
    unsafe_code,
    reason = "V4L2 kernel interface: VIDIOC_S_FMT on the loopback's output side"
)]
fn open(path: &str) -> io::Result<File> {
    let file = OpenOptions::new().read(true).write(true).open(path)?;
    // SAFETY: v4l2_format is a plain C struct of integers and unions of
    // integers, for which all zero bytes are a valid value.
    let mut format: v4l2_format = unsafe { std::mem::zeroed() };
    format.type_ = 2; // V4L2_BUF_TYPE_VIDEO_OUTPUT
    format.fmt.pix.width = WIDTH as u32;
    format.fmt.pix.height = HEIGHT as u32;
    format.fmt.pix.pixelformat = u32::from_le_bytes(*b"MJPG");
    format.fmt.pix.field = 1; // V4L2_FIELD_NONE
    format.fmt.pix.sizeimage = (WIDTH * HEIGHT * 2) as u32;
    format.fmt.pix.colorspace = 7; // V4L2_COLORSPACE_JPEG
                                   // SAFETY: VIDIOC_S_FMT reads and writes a v4l2_format, which `format` is,
                                   // and the descriptor is open for as long as the call.
    let r = unsafe {
        libc::ioctl(
            file.as_raw_fd(),
            vidioc::VIDIOC_S_FMT as _,
            &mut format as *mut v4l2_format,
        )
    };
    if r < 0 {
        let e = io::Error::last_os_error();
        return Err(io::Error::new(
            e.kind(),
            format!("{path}: VIDIOC_S_FMT (output, 640x480 MJPG): {e}"),
        ));
    }
    Ok(file)
}
