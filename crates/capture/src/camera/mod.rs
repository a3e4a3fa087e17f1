//! A V4L2 camera as a frame source: latest-frame semantics, bounded waits,
//! recovery from timeouts and unplugging.
//!
//! [`Camera`] is the state machine; [`Device`] is the small set of driver
//! operations it needs, implemented for real devices by [`V4l2`] (our own mmap
//! streaming over the `v4l` crate's bindings) and by a fake in the tests.
//!
//! - **Latest frame**: each `next_frame` takes every filled buffer the driver
//!   holds, keeps the newest, gives the older ones straight back, and reports
//!   the frames skipped (from the driver's sequence numbers, so frames the
//!   driver itself dropped count too).
//! - **Bounded waits**: no call blocks longer than the timeout (default 1 s).
//!   On a timeout the stream is stopped and started again (every buffer back
//!   to the driver) and [`CaptureError::Timeout`] is returned.
//! - **Unplugging** (ENODEV): the device is closed and
//!   [`CaptureError::Disconnected`] returned; later calls reopen it, waiting
//!   100 ms, 200 ms, … up to 3.2 s between attempts.
//! - **Corrupt frames** (a bad JPEG, a buffer shorter than the format needs,
//!   the driver's error flag): [`CaptureError::Corrupt`] for that frame only.

mod v4l2;

use std::io;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use homing_core::PixelFormat;

pub use v4l2::{list_devices, DeviceInfo, V4l2};

use crate::decode::{packed, Decoder};
use crate::{CaptureError, FrameInfo, FrameSource};

/// A V4L2 pixel format code, e.g. `*b"YUYV"`.
pub type FourCc = [u8; 4];

/// The formats homing reads, in the default order of preference.
pub const DEFAULT_FORMATS: [FourCc; 4] = [*b"GREY", *b"YUYV", *b"UYVY", *b"MJPG"];

/// What to ask the camera for.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraConfig {
    /// Frame width in pixels (the driver may grant another).
    pub width: u32,
    /// Frame height in pixels (the driver may grant another).
    pub height: u32,
    /// Frames per second (the driver may grant another).
    pub fps: u32,
    /// Pixel formats to try, first preferred; a subset of [`DEFAULT_FORMATS`].
    pub formats: Vec<FourCc>,
    /// Longest wait for a frame.
    pub timeout: Duration,
    /// Driver buffers to stream with (2 to 32).
    pub buffers: u32,
}

impl Default for CameraConfig {
    /// 640×480 at 30 fps, GREY → YUYV → UYVY → MJPG, 1 s timeout, 4 buffers.
    fn default() -> Self {
        CameraConfig {
            width: 640,
            height: 480,
            fps: 30,
            formats: DEFAULT_FORMATS.to_vec(),
            timeout: Duration::from_secs(1),
            buffers: 4,
        }
    }
}

/// What the driver granted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StreamFormat {
    /// Pixel format.
    pub fourcc: FourCc,
    /// Frame width in pixels.
    pub width: u32,
    /// Frame height in pixels.
    pub height: u32,
    /// Bytes per row (packed formats).
    pub stride: u32,
    /// Frames per second, if the driver says.
    pub fps: Option<f32>,
}

impl std::fmt::Display for StreamFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} {}x{}",
            String::from_utf8_lossy(&self.fourcc),
            self.width,
            self.height
        )?;
        match self.fps {
            Some(fps) => write!(f, " at {fps:.1} fps"),
            None => Ok(()),
        }
    }
}

/// One buffer the driver has filled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Filled {
    /// Buffer index.
    pub index: usize,
    /// Bytes of the buffer the frame uses.
    pub bytesused: usize,
    /// The driver's frame counter.
    pub sequence: u32,
    /// Capture time (the driver's monotonic clock).
    pub timestamp: Duration,
    /// The driver flagged the frame as damaged.
    pub error: bool,
}

/// The driver operations [`Camera`] needs.
pub trait Device {
    /// The device path, for messages.
    fn path(&self) -> &Path;
    /// Opens the device, negotiates `config`, maps and queues every buffer, starts streaming.
    fn start(&mut self, config: &CameraConfig) -> Result<StreamFormat, CaptureError>;
    /// Stops streaming and releases the buffers and the device; never fails or panics.
    fn stop(&mut self);
    /// Waits up to `timeout` for a filled buffer; `Ok(false)` on timeout.
    fn wait(&mut self, timeout: Duration) -> io::Result<bool>;
    /// Takes a filled buffer without waiting; `None` when the driver has none.
    fn dequeue(&mut self) -> io::Result<Option<Filled>>;
    /// The whole mapped buffer `index`.
    fn buffer(&self, index: usize) -> &[u8];
    /// Gives buffer `index` back to the driver.
    fn queue(&mut self, index: usize) -> io::Result<()>;
}

const FIRST_BACKOFF: Duration = Duration::from_millis(100);
const MAX_BACKOFF: Duration = Duration::from_millis(3200);

/// A camera as a [`FrameSource`] (see the module docs for its behaviour).
pub struct Camera<D: Device> {
    device: D,
    config: CameraConfig,
    format: Option<StreamFormat>,
    decoder: Decoder,
    last_sequence: Option<u32>,
    sequence: u64,
    backoff: Duration,
    next_attempt: Instant,
}

impl Camera<V4l2> {
    /// Opens the V4L2 camera at a path (`/dev/video0`) or with this card name.
    pub fn open(device: &str, config: CameraConfig) -> Result<Self, CaptureError> {
        Camera::with_device(V4l2::find(device)?, config)
    }
}

impl<D: Device> Camera<D> {
    /// Starts streaming from `device`; errors (missing, busy, no format) come at once.
    pub fn with_device(mut device: D, config: CameraConfig) -> Result<Self, CaptureError> {
        let format = device.start(&config)?;
        Ok(Camera {
            device,
            config,
            format: Some(format),
            decoder: Decoder::new(),
            last_sequence: None,
            sequence: 0,
            backoff: FIRST_BACKOFF,
            next_attempt: Instant::now(),
        })
    }

    /// What the driver granted; `None` while disconnected.
    pub fn format(&self) -> Option<&StreamFormat> {
        self.format.as_ref()
    }

    /// The device underneath.
    pub fn device(&self) -> &D {
        &self.device
    }

    /// The device path.
    pub fn path(&self) -> &Path {
        self.device.path()
    }

    /// Closes and opens the device again; on failure the next attempt waits longer.
    pub fn reopen(&mut self) -> Result<(), CaptureError> {
        self.device.stop();
        self.format = None;
        self.last_sequence = None;
        match self.device.start(&self.config) {
            Ok(format) => {
                self.format = Some(format);
                self.backoff = FIRST_BACKOFF;
                Ok(())
            }
            Err(e) => {
                self.device.stop();
                self.next_attempt = Instant::now() + self.backoff;
                self.backoff = (self.backoff * 2).min(MAX_BACKOFF);
                Err(e)
            }
        }
    }

    fn device_path(&self) -> PathBuf {
        self.device.path().to_path_buf()
    }

    /// Classifies a driver error; a vanished device becomes `Disconnected`.
    fn fail(&mut self, e: io::Error) -> CaptureError {
        let error = CaptureError::io(self.device_path(), e);
        if matches!(error, CaptureError::Disconnected { .. }) {
            self.device.stop();
            self.format = None;
            self.next_attempt = Instant::now() + self.backoff;
        }
        error
    }

    /// Converts the filled buffer into `buf`.
    fn convert(
        &mut self,
        filled: &Filled,
        format: &StreamFormat,
        buf: &mut Vec<u8>,
    ) -> Result<(), String> {
        let data = self.device.buffer(filled.index);
        let data = &data[..filled.bytesused.min(data.len())];
        if filled.error {
            return Err("the driver flagged the frame as damaged".into());
        }
        let (w, h, stride) = (
            format.width as usize,
            format.height as usize,
            format.stride as usize,
        );
        let pixel = match &format.fourcc {
            b"GREY" => PixelFormat::Gray8,
            b"YUYV" => PixelFormat::Yuyv,
            b"UYVY" => PixelFormat::Uyvy,
            b"MJPG" | b"JPEG" => {
                let (jw, jh) = self.decoder.jpeg(data, buf).map_err(|e| e.to_string())?;
                if (jw, jh) != (w, h) {
                    return Err(format!("JPEG is {jw}x{jh}, the stream {w}x{h}"));
                }
                return Ok(());
            }
            other => {
                return Err(format!(
                    "unsupported format {}",
                    String::from_utf8_lossy(other)
                ))
            }
        };
        let needed = stride * h.saturating_sub(1) + w * pixel.bytes_per_pixel();
        if data.len() < needed {
            return Err(format!("short frame: {} of {needed} bytes", data.len()));
        }
        packed(data, w, h, stride, pixel, buf)
    }
}

impl<D: Device> FrameSource for Camera<D> {
    fn next_frame(&mut self, buf: &mut Vec<u8>) -> Result<FrameInfo, CaptureError> {
        let deadline = Instant::now() + self.config.timeout;
        if self.format.is_none() {
            let now = Instant::now();
            if now < self.next_attempt {
                std::thread::sleep((self.next_attempt - now).min(self.config.timeout));
                if Instant::now() < self.next_attempt {
                    return Err(CaptureError::Disconnected {
                        device: self.device_path(),
                    });
                }
            }
            self.reopen()?;
        }
        let Some(format) = self.format else {
            return Err(CaptureError::Disconnected {
                device: self.device_path(),
            });
        };
        // Wait for a filled buffer; a readable device with nothing to dequeue waits on.
        let mut latest = loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let ready = match self.device.wait(left) {
                Ok(ready) => ready,
                Err(e) => return Err(self.fail(e)),
            };
            if ready {
                match self.device.dequeue() {
                    Ok(Some(filled)) => break filled,
                    Ok(None) if Instant::now() < deadline => continue,
                    Ok(None) => {}
                    Err(e) => return Err(self.fail(e)),
                }
            }
            // Timed out: every buffer back to the driver by restarting the stream.
            match self.reopen() {
                Ok(()) => {}
                Err(CaptureError::Disconnected { .. }) | Err(CaptureError::NotFound { .. }) => {
                    return Err(CaptureError::Disconnected {
                        device: self.device_path(),
                    });
                }
                Err(e) => return Err(e),
            }
            return Err(CaptureError::Timeout {
                device: self.device_path(),
                waited: self.config.timeout,
            });
        };
        // Latest frame: hand older filled buffers straight back.
        loop {
            match self.device.dequeue() {
                Ok(Some(newer)) => {
                    if let Err(e) = self.device.queue(latest.index) {
                        return Err(self.fail(e));
                    }
                    latest = newer;
                }
                Ok(None) => break,
                Err(e) => return Err(self.fail(e)),
            }
        }
        let dropped = match self.last_sequence {
            Some(prev) => latest.sequence.wrapping_sub(prev).saturating_sub(1),
            None => 0,
        };
        self.last_sequence = Some(latest.sequence);
        let converted = self.convert(&latest, &format, buf);
        if let Err(e) = self.device.queue(latest.index) {
            return Err(self.fail(e));
        }
        let sequence = self.sequence;
        self.sequence += 1;
        converted.map_err(|reason| CaptureError::Corrupt {
            source: self.device.path().display().to_string(),
            reason,
        })?;
        Ok(FrameInfo {
            sequence,
            timestamp: latest.timestamp,
            dropped,
            width: format.width as usize,
            height: format.height as usize,
        })
    }
}
