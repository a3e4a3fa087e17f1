//! Real V4L2 devices: format negotiation through the `v4l` crate's safe API,
//! mmap streaming through our own typed ioctls ([`super::ioctl`]).
//!
//! The `v4l` 0.14 `MmapStream` is not used: after a poll timeout its `next()`
//! re-queues a buffer the driver still owns (the stream then fails with
//! EINVAL), its `Drop` panics when STREAMOFF fails, and it hands out whole
//! buffers instead of `bytesused`. Here buffer ownership is the business of
//! [`super::Stream`], a timeout restarts the stream (and a buffer filled
//! before it started is not taken for a new frame), frames are cut to
//! `bytesused`, and stopping ignores errors from a vanished device.

use std::io;
use std::path::{Path, PathBuf};
use std::ptr::NonNull;
use std::time::{Duration, Instant};

use v4l::video::Capture;
use v4l::{Format, FourCC};

use super::driver::{Driver, Filled, Placement};
use super::{ioctl, list_devices, FourCc, StreamFormat};
use crate::CaptureError;

/// A V4L2 capture device (`/dev/videoN`), opened by [`Driver::open`].
pub struct V4l2 {
    path: PathBuf,
    device: Option<v4l::Device>,
}

/// One driver buffer mapped into our address space; unmapped on drop.
pub struct Mapped {
    ptr: NonNull<u8>,
    len: usize,
}

#[allow(
    unsafe_code,
    reason = "V4L2 kernel interface: an mmap'd driver buffer is a raw pointer, not Send by itself"
)]
// SAFETY: a `Mapped` owns its mapping outright (nothing else unmaps it, and
// it is unmapped once, on drop); the mapping is plain shared memory, not tied
// to the thread that mapped it, so it may move to another thread. Its bytes
// are read only through `Driver::bytes`, whose contract (the buffer is not
// queued meanwhile) is the same whichever thread reads.
unsafe impl Send for Mapped {}

impl Drop for Mapped {
    fn drop(&mut self) {
        #[allow(unsafe_code, reason = "V4L2 kernel interface: unmaps a driver buffer")]
        // SAFETY: `ptr` and `len` are exactly what mmap returned and was
        // asked for in `V4l2::map`, and this is the one place it is unmapped;
        // `Driver::bytes` borrows the `Mapped`, so no slice into it outlives this.
        // A failure (only EINVAL for a bad range, impossible here) is ignored.
        let _ = unsafe { v4l::v4l2::munmap(self.ptr.as_ptr().cast(), self.len) };
    }
}

impl V4l2 {
    /// The device at `path`, not yet opened.
    pub fn new(path: impl Into<PathBuf>) -> Self {
        V4l2 {
            path: path.into(),
            device: None,
        }
    }

    /// The device at a path (`/dev/video0`) or the first whose card name is `spec`.
    pub fn find(spec: &str) -> Result<Self, CaptureError> {
        if spec.contains('/') {
            return Ok(V4l2::new(spec));
        }
        let devices = list_devices();
        match devices.iter().find(|d| d.card == spec) {
            Some(d) => Ok(V4l2::new(d.path.clone())),
            None => Err(CaptureError::NoCamera {
                name: spec.to_owned(),
                cameras: devices.into_iter().map(|d| (d.path, d.card)).collect(),
            }),
        }
    }

    /// The open device; ENODEV when it is closed.
    fn device(&self) -> io::Result<&v4l::Device> {
        self.device
            .as_ref()
            .ok_or_else(|| io::Error::from_raw_os_error(libc::ENODEV))
    }
}

impl Driver for V4l2 {
    type Map = Mapped;

    fn path(&self) -> &Path {
        &self.path
    }

    fn open(&mut self) -> io::Result<()> {
        self.device = Some(v4l::Device::with_path(&self.path)?);
        Ok(())
    }

    fn close(&mut self) {
        self.device = None;
    }

    fn formats(&mut self) -> io::Result<Vec<FourCc>> {
        Ok(self
            .device()?
            .enum_formats()?
            .iter()
            .map(|d| d.fourcc.repr)
            .collect())
    }

    fn set_format(&mut self, fourcc: FourCc, width: u32, height: u32) -> io::Result<StreamFormat> {
        let granted =
            self.device()?
                .set_format(&Format::new(width, height, FourCC::new(&fourcc)))?;
        Ok(StreamFormat {
            fourcc: granted.fourcc.repr,
            width: granted.width,
            height: granted.height,
            stride: granted.stride,
            fps: None,
        })
    }

    fn set_rate(&mut self, fps: u32) -> io::Result<Option<f32>> {
        let device = self.device()?;
        let params = device
            .set_params(&v4l::video::capture::Parameters::with_fps(fps))
            .or_else(|_| device.params())?;
        let i = params.interval;
        Ok((i.numerator > 0).then(|| i.denominator as f32 / i.numerator as f32))
    }

    fn request_buffers(&mut self, count: u32) -> io::Result<u32> {
        ioctl::request_buffers(self.device()?, count)
    }

    fn query_buffer(&mut self, index: u32) -> io::Result<Placement> {
        ioctl::query_buffer(self.device()?, index)
    }

    fn map(&mut self, placement: Placement) -> io::Result<Mapped> {
        let fd = self.device()?.handle().fd();
        let len = placement.length as usize;
        #[allow(unsafe_code, reason = "V4L2 kernel interface: maps a driver buffer")]
        // SAFETY: maps `len` bytes of the open device at the offset the driver
        // gave; the kernel checks both against the buffer and fails otherwise.
        // The result is owned by the `Mapped`, which unmaps it once.
        let ptr = unsafe {
            v4l::v4l2::mmap(
                std::ptr::null_mut(),
                len,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_SHARED,
                fd,
                placement.offset as libc::off_t,
            )
        }?;
        let ptr =
            NonNull::new(ptr.cast()).ok_or_else(|| io::Error::from_raw_os_error(libc::EFAULT))?;
        Ok(Mapped { ptr, len })
    }

    #[allow(
        unsafe_code,
        reason = "V4L2 kernel interface: the bytes of a mapped driver buffer"
    )]
    unsafe fn bytes<'a>(&'a self, map: &'a Mapped) -> &'a [u8] {
        // SAFETY: the mapping is `len` readable bytes and stays mapped while
        // `map` is borrowed; the caller guarantees the driver does not write
        // into it meanwhile (the buffer is not queued).
        unsafe { std::slice::from_raw_parts(map.ptr.as_ptr(), map.len) }
    }

    fn queue(&mut self, index: u32) -> io::Result<()> {
        ioctl::queue(self.device()?, index)
    }

    fn dequeue(&mut self) -> io::Result<Option<Filled>> {
        ioctl::dequeue(self.device()?)
    }

    fn stream_on(&mut self) -> io::Result<Duration> {
        let device = self.device()?;
        let now = ioctl::monotonic_now()?;
        ioctl::stream_on(device)?;
        Ok(now)
    }

    fn stream_off(&mut self) -> io::Result<()> {
        ioctl::stream_off(self.device()?)
    }

    /// A signal (EINTR) is not a device failure: the wait goes on until the
    /// timeout, and whoever handles the signal ends the run.
    fn poll(&mut self, timeout: Duration) -> io::Result<bool> {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let ms = left.as_micros().div_ceil(1000).min(i32::MAX as u128) as i32;
            match self.device()?.handle().poll(libc::POLLIN, ms) {
                Ok(n) => return Ok(n > 0),
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(e),
            }
        }
    }
}
