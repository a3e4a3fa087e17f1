//! # homing-capture
//!
//! Where frames come from, as 8-bit gray frames for core, through one trait.
//!
//! | module | what it does |
//! |---|---|
//! | [`open`] | which source a name means (camera, video, image files), opened |
//! | [`camera`] | a V4L2 camera: latest frame, bounded waits, reconnect |
//! | [`files`] | image files: a source (one, a folder sorted by name, a list), read as gray, written as PGM |
//! | [`video`] | Motion-JPEG AVI and raw MJPEG files |
//! | [`decode`] | YUYV/UYVY/GREY and luma-only JPEG decoding into reused buffers |
//! | [`jpeg`] | the luma-only baseline JPEG decoder behind [`decode`], and its errors |
//! | [`synthetic`] | a deterministic rendered scene for benchmarks and tests |
//!
//! Every source writes into a caller buffer that it grows only when a frame
//! is larger than any before, so a loop over frames of one size allocates
//! nothing in steady state (the `image`-crate path of [`files`] excepted).
//!
//! Every error says what a loop can do about it: [`CaptureError::kind`] is
//! skip the frame, retry (the source recovers by itself), end, or fatal.
//!
//! ```no_run
//! use homing_capture::{CameraConfig, ErrorKind, FrameSource};
//!
//! # fn main() -> Result<(), homing_capture::CaptureError> {
//! let mut source = homing_capture::open("/dev/video0", &CameraConfig::default(), false)?;
//! let mut frame = Vec::new();
//! loop {
//!     match source.next_frame(&mut frame) {
//!         Ok(info) => { /* detect in frame[..info.width * info.height] */ }
//!         Err(e) => match e.kind() {
//!             ErrorKind::Skip => {}
//!             ErrorKind::Retry => { /* stop the motors; the source waits and retries */ }
//!             ErrorKind::End => return Ok(()),
//!             _ => return Err(e),
//!         },
//!     }
//! }
//! # }
//! ```
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod camera;
pub mod decode;
mod error;
pub mod files;
pub mod jpeg;
mod source;
pub mod synthetic;
pub mod video;

use std::time::Duration;

pub use camera::{Camera, CameraConfig};
pub use error::{Call, CaptureError, Corruption, ErrorKind};
pub use files::Files;
pub use source::{open, Source, VIDEO_EXTENSIONS};
pub use video::Video;

/// What [`FrameSource::next_frame`] wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameInfo {
    /// This source's frame counter, from 0.
    pub sequence: u64,
    /// Capture time: the driver's monotonic clock for cameras, the frame's
    /// place in the video for AVIs with a frame rate, else time since opening.
    pub timestamp: Duration,
    /// Frames skipped since the previous one (stale or dropped by the driver).
    pub dropped: u32,
    /// Frame width in pixels.
    pub width: usize,
    /// Frame height in pixels; the gray frame is `buf[..width * height]`.
    pub height: usize,
}

/// A source of gray frames.
pub trait FrameSource {
    /// Writes the next frame, packed 8-bit gray, into `buf[..width * height]`
    /// (growing `buf` if needed) and says what it wrote.
    fn next_frame(&mut self, buf: &mut Vec<u8>) -> Result<FrameInfo, CaptureError>;
}

/// A boxed source (as the CLI opens by name) is a source too.
impl<S: FrameSource + ?Sized> FrameSource for Box<S> {
    fn next_frame(&mut self, buf: &mut Vec<u8>) -> Result<FrameInfo, CaptureError> {
        (**self).next_frame(buf)
    }
}
