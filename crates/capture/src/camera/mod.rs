//! A V4L2 camera as a frame source: latest-frame semantics, bounded waits,
//! recovery from timeouts and unplugging.
//!
//! Three layers, each written once:
//! - [`Driver`]: the kernel operations (REQBUFS, QUERYBUF, mmap, QBUF, DQBUF,
//!   STREAMON/OFF, poll, format negotiation), implemented for real devices by
//!   [`V4l2`] (typed ioctls over the `v4l` crate's bindings) and by fakes in
//!   the tests;
//! - [`Stream`]: the mapped buffers and who holds each; a filled buffer is
//!   read only through the [`Dequeued`] guard, which gives it back on drop;
//! - [`Camera`]: the state machine below, over any driver.
//!
//! Its behaviour:
//! - **Latest frame**: each `next_frame` takes every filled buffer the driver
//!   holds, keeps the newest, gives the older ones straight back, and reports
//!   the frames skipped (from the driver's sequence numbers, so frames the
//!   driver itself dropped count too).
//! - **Bounded waits**: no call blocks longer than the timeout (default 1 s).
//!   On a timeout the stream is stopped and started again (every buffer back
//!   to the driver) and [`CaptureError::Timeout`] is returned. A buffer
//!   stamped before the stream (re)started is given back unread: it holds an
//!   old picture, which a robot must not steer by.
//! - **Unplugging** (ENODEV) or any other failed driver call while streaming:
//!   the device is closed and [`CaptureError::Disconnected`] (or
//!   [`CaptureError::Driver`]) returned; later calls reopen it, waiting
//!   100 ms, 200 ms, … up to 3.2 s between attempts. A buffer the driver
//!   would not take back is reported by the next call, the same way.
//! - **Corrupt frames** (a bad JPEG, a buffer shorter than the format needs,
//!   the driver's error flag): [`CaptureError::Corrupt`] for that frame only.

mod config;
mod driver;
mod ioctl;
mod list;
mod stream;
mod v4l2;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use homing_core::PixelFormat;

pub use config::{
    parse_format, CameraConfig, FormatNameError, FourCc, StreamFormat, DEFAULT_FORMATS,
};
pub use driver::{Driver, Filled, Placement};
pub use list::{list_devices, DeviceInfo, FormatInfo, FrameInterval, FrameSize, Interval};
pub use stream::{Dequeued, Stream};
pub use v4l2::{Mapped, V4l2};

use crate::decode::{packed, Decoder};
use crate::error::Corruption;
use crate::{CaptureError, Captured, FrameInfo, FrameSource};

const FIRST_BACKOFF: Duration = Duration::from_millis(100);
const MAX_BACKOFF: Duration = Duration::from_millis(3200);

/// A camera as a [`FrameSource`] (see the module docs for its behaviour).
pub struct Camera<D: Driver> {
    stream: Stream<D>,
    config: CameraConfig,
    /// What the driver granted; `None` while closed, waiting to reopen.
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
        Camera::with_driver(V4l2::find(device)?, config)
    }
}

impl<D: Driver> Camera<D> {
    /// Starts streaming from `driver`; errors (missing, busy, no format) come at once.
    pub fn with_driver(driver: D, config: CameraConfig) -> Result<Self, CaptureError> {
        let mut stream = Stream::new(driver);
        let format = stream.start(&config)?;
        Ok(Camera {
            stream,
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

    /// The driver underneath.
    pub fn driver(&self) -> &D {
        self.stream.driver()
    }

    /// The device path.
    pub fn path(&self) -> &Path {
        self.stream.driver().path()
    }

    fn device_path(&self) -> PathBuf {
        self.path().to_path_buf()
    }

    /// Closes and opens the device again; on failure the next attempt waits
    /// longer, and the error is `Disconnected` if the device is absent, else
    /// `Reopen` with the cause.
    pub fn reopen(&mut self) -> Result<(), CaptureError> {
        self.format = None;
        self.last_sequence = None;
        match self.stream.start(&self.config) {
            Ok(format) => {
                self.format = Some(format);
                self.backoff = FIRST_BACKOFF;
                Ok(())
            }
            Err(e) => {
                self.next_attempt = Instant::now() + self.backoff;
                self.backoff = (self.backoff * 2).min(MAX_BACKOFF);
                Err(match e {
                    CaptureError::NotFound { .. } | CaptureError::Disconnected { .. } => {
                        CaptureError::Disconnected {
                            device: self.device_path(),
                        }
                    }
                    cause => CaptureError::Reopen {
                        device: self.device_path(),
                        cause: Box::new(cause),
                    },
                })
            }
        }
    }

    /// A driver call failed while streaming: close the device, to reopen after the backoff.
    fn fail(&mut self, e: CaptureError) -> CaptureError {
        self.stream.stop();
        self.format = None;
        self.next_attempt = Instant::now() + self.backoff;
        e
    }

    /// While closed: waits (at most the timeout) for the next attempt, then reopens.
    fn reconnect(&mut self) -> Result<StreamFormat, CaptureError> {
        if let Some(format) = self.format {
            return Ok(format);
        }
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
        self.format.ok_or_else(|| CaptureError::Disconnected {
            device: self.device_path(),
        })
    }
}

impl<D: Driver> FrameSource for Camera<D> {
    fn next_frame<'b>(&mut self, buf: &'b mut Vec<u8>) -> Result<Captured<'b>, CaptureError> {
        let deadline = Instant::now() + self.config.timeout;
        let format = self.reconnect()?;
        // Wait for a filled buffer; a readable device with nothing to dequeue waits on.
        let mut frame = loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let ready = match self.stream.poll(left) {
                Ok(ready) => ready,
                Err(e) => return Err(self.fail(e)),
            };
            if ready {
                let failed = match self.stream.dequeue() {
                    Ok(Some(frame)) => break frame,
                    Ok(None) if Instant::now() < deadline => continue,
                    Ok(None) => None,
                    Err(e) => Some(e),
                };
                if let Some(e) = failed {
                    return Err(self.fail(e));
                }
            }
            // Timed out: every buffer back to the driver by restarting the stream.
            self.reopen()?;
            return Err(CaptureError::Timeout {
                device: self.device_path(),
                waited: self.config.timeout,
            });
        };
        // Latest frame: hand older filled buffers straight back.
        if let Err(e) = frame.newest() {
            drop(frame);
            return Err(self.fail(e));
        }
        let filled = *frame.info();
        let converted = convert(&mut self.decoder, &frame, filled.error, &format, buf);
        // Back to the driver; a failure is reported by the next call.
        drop(frame);
        let dropped = match self.last_sequence {
            Some(prev) => filled.sequence.wrapping_sub(prev).saturating_sub(1),
            None => 0,
        };
        self.last_sequence = Some(filled.sequence);
        let sequence = self.sequence;
        self.sequence += 1;
        let corrupt = |cause| CaptureError::Corrupt {
            path: self.device_path(),
            frame: None,
            cause,
        };
        converted.map_err(corrupt)?;
        let info = FrameInfo {
            sequence,
            timestamp: filled.timestamp,
            dropped,
            width: format.width as usize,
            height: format.height as usize,
        };
        Captured::new(buf, info).map_err(|e| corrupt(Corruption::Pixels(e)))
    }
}

/// Converts a frame's bytes in `format` into gray in `buf`.
fn convert(
    decoder: &mut Decoder,
    data: &[u8],
    flagged: bool,
    format: &StreamFormat,
    buf: &mut Vec<u8>,
) -> Result<(), Corruption> {
    if flagged {
        return Err(Corruption::Flagged);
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
            let jpeg = decoder.jpeg(data, buf).map_err(Corruption::Jpeg)?;
            if jpeg != (w, h) {
                return Err(Corruption::Size {
                    jpeg,
                    stream: (w, h),
                });
            }
            return Ok(());
        }
        other => return Err(Corruption::Format(*other)),
    };
    let needed = stride * h.saturating_sub(1) + w * pixel.bytes_per_pixel();
    if data.len() < needed {
        return Err(Corruption::Short {
            got: data.len(),
            needed,
        });
    }
    packed(data, w, h, stride, pixel, buf).map_err(Corruption::Pixels)
}
