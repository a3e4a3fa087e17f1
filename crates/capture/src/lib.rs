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

pub mod camera;
pub mod decode;
mod error;
pub mod files;
pub mod jpeg;
mod source;
pub mod synthetic;
pub mod video;

use std::time::Duration;

use homing_core::FrameRef;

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
    /// Frame height in pixels.
    pub height: usize,
}

/// One frame from a source: what the source says of it, and a view of its
/// pixels in the caller's buffer.
#[derive(Debug, Clone, Copy)]
pub struct Captured<'b> {
    /// Sequence, time, drops and size.
    pub info: FrameInfo,
    /// The packed 8-bit gray frame, `info.width` × `info.height`.
    pub frame: FrameRef<'b>,
}

impl<'b> Captured<'b> {
    /// The frame `info` describes at the start of `buf`; fails if `buf`
    /// holds fewer than width × height bytes or the size is zero.
    pub fn new(buf: &'b [u8], info: FrameInfo) -> Result<Self, homing_core::Error> {
        let len = info.width.saturating_mul(info.height);
        let frame = FrameRef::packed(buf.get(..len).unwrap_or(buf), info.width, info.height)?;
        Ok(Captured { info, frame })
    }

    /// The frame's bytes, packed: `info.width * info.height` of them.
    pub fn bytes(&self) -> &'b [u8] {
        self.frame.into_inner()
    }
}

/// A source of gray frames.
pub trait FrameSource {
    /// Writes the next frame, packed 8-bit gray, into `buf` (growing it if
    /// needed, never shrinking it) and hands back a view of it.
    fn next_frame<'b>(&mut self, buf: &'b mut Vec<u8>) -> Result<Captured<'b>, CaptureError>;
}

/// A boxed source (as the CLI opens by name) is a source too.
impl<S: FrameSource + ?Sized> FrameSource for Box<S> {
    fn next_frame<'b>(&mut self, buf: &'b mut Vec<u8>) -> Result<Captured<'b>, CaptureError> {
        (**self).next_frame(buf)
    }
}
