//! The kernel operations a camera streams with: the seam between the buffer
//! set and state machine above ([`super::Stream`], [`super::Camera`]) and a
//! real device ([`super::V4l2`]) or a fake one in the tests.

use std::io;
use std::path::Path;
use std::time::Duration;

use super::{FourCc, StreamFormat};

/// Where the driver placed a buffer (VIDIOC_QUERYBUF): what to map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Placement {
    /// The mmap offset the driver gave for the buffer.
    pub offset: u32,
    /// The buffer's length in bytes.
    pub length: u32,
}

/// One buffer the driver has filled (VIDIOC_DQBUF).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Filled {
    /// Buffer index.
    pub index: usize,
    /// Bytes of the buffer the frame uses.
    pub bytesused: usize,
    /// The driver's frame counter.
    pub sequence: u32,
    /// Capture time (the driver's clock).
    pub timestamp: Duration,
    /// The timestamp may be on CLOCK_MONOTONIC, the clock [`Driver::stream_on`]
    /// reads: flagged so, or not flagged at all but set (v4l2loopback 0.12
    /// stamps with that clock and says nothing).
    pub monotonic: bool,
    /// The driver flagged the frame as damaged.
    pub error: bool,
}

/// The V4L2 operations a camera needs, one method per kernel call. Buffer
/// ownership is not tracked here: [`super::Stream`] does that, once, for
/// every driver.
pub trait Driver {
    /// One mapped buffer (mmap); dropping it unmaps it (munmap).
    type Map;

    /// The device path, for messages.
    fn path(&self) -> &Path;
    /// Opens the device node.
    fn open(&mut self) -> io::Result<()>;
    /// Closes the device node, if open; never fails.
    fn close(&mut self);
    /// The pixel formats the device offers (VIDIOC_ENUM_FMT).
    fn formats(&mut self) -> io::Result<Vec<FourCc>>;
    /// Asks for `fourcc` at `width`×`height` (VIDIOC_S_FMT); what was granted, without a rate.
    fn set_format(&mut self, fourcc: FourCc, width: u32, height: u32) -> io::Result<StreamFormat>;
    /// Asks for `fps` (VIDIOC_S_PARM, else VIDIOC_G_PARM); the granted rate, if the driver says.
    fn set_rate(&mut self, fps: u32) -> io::Result<Option<f32>>;
    /// Asks for `count` mmap buffers, 0 to free them (VIDIOC_REQBUFS); how many were granted.
    fn request_buffers(&mut self, count: u32) -> io::Result<u32>;
    /// Where buffer `index` is (VIDIOC_QUERYBUF).
    fn query_buffer(&mut self, index: u32) -> io::Result<Placement>;
    /// Maps a buffer the driver placed (mmap).
    fn map(&mut self, placement: Placement) -> io::Result<Self::Map>;
    /// The bytes of a mapped buffer.
    ///
    /// # Safety
    /// The buffer must not be queued (given to the driver, which may write into
    /// it) while the returned slice lives: it must have been dequeued, or never
    /// queued, and not queued again since.
    #[allow(
        unsafe_code,
        reason = "V4L2 kernel interface: a mapped buffer is memory the driver writes into \
                  while it is queued, which only the caller can rule out"
    )]
    unsafe fn bytes<'a>(&'a self, map: &'a Self::Map) -> &'a [u8];
    /// Gives buffer `index` to the driver to fill (VIDIOC_QBUF).
    fn queue(&mut self, index: u32) -> io::Result<()>;
    /// Takes a filled buffer without waiting (VIDIOC_DQBUF); `None` when there is none.
    fn dequeue(&mut self) -> io::Result<Option<Filled>>;
    /// Starts streaming (VIDIOC_STREAMON); CLOCK_MONOTONIC just before it, so
    /// that a buffer filled before the stream started can be told apart.
    fn stream_on(&mut self) -> io::Result<Duration>;
    /// Stops streaming (VIDIOC_STREAMOFF): every buffer comes back from the driver.
    fn stream_off(&mut self) -> io::Result<()>;
    /// Waits up to `timeout` for a filled buffer (poll); `Ok(false)` on timeout.
    fn poll(&mut self, timeout: Duration) -> io::Result<bool>;
}
