//! The V4L2 ioctls homing calls itself, one safe function per request, each
//! with the argument struct the kernel expects for it: a request can only be
//! issued through its [`Request`] impl, so it cannot meet the wrong struct.
//! (Format negotiation goes through the `v4l` crate's own safe wrappers.)

use std::ffi::{c_int, c_void};
use std::io;
use std::time::Duration;

use v4l::v4l2::vidioc;
use v4l::v4l_sys::{v4l2_buffer, v4l2_requestbuffers};

use super::driver::{Filled, Placement};

const CAPTURE: u32 = 1; // V4L2_BUF_TYPE_VIDEO_CAPTURE
const MMAP: u32 = 1; // V4L2_MEMORY_MMAP
const FLAG_ERROR: u32 = 0x40; // V4L2_BUF_FLAG_ERROR
const FLAG_TIMESTAMP_MASK: u32 = 0xe000; // V4L2_BUF_FLAG_TIMESTAMP_MASK
const FLAG_TIMESTAMP_UNKNOWN: u32 = 0x0000; // V4L2_BUF_FLAG_TIMESTAMP_UNKNOWN
const FLAG_TIMESTAMP_MONOTONIC: u32 = 0x2000; // V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC

/// An ioctl request and the one argument type its kernel handler reads and writes.
///
/// # Safety
/// `Arg` must be the struct the kernel's handler for `CODE` expects (its size
/// is encoded in the code, and the kernel reads and writes that many bytes).
#[allow(
    unsafe_code,
    reason = "V4L2 kernel interface: the kernel reads and writes the argument struct whose size \
              the request code encodes, so pairing them is a promise"
)]
unsafe trait Request {
    /// The request code.
    const CODE: vidioc::_IOC_TYPE;
    /// Its argument.
    type Arg;
}

/// Declares a request type: its name, code and argument struct.
macro_rules! request {
    ($name:ident = $code:ident, $arg:ty) => {
        #[doc = concat!("`", stringify!($code), "`.")]
        enum $name {}
        #[allow(
            unsafe_code,
            reason = "V4L2 kernel interface: pairs a request code with its argument struct"
        )]
        // SAFETY: the argument type is the one the kernel's videodev2.h gives
        // for this request, as the `v4l` crate's bindgen generated it.
        unsafe impl Request for $name {
            const CODE: vidioc::_IOC_TYPE = vidioc::$code;
            type Arg = $arg;
        }
    };
}

request!(RequestBuffers = VIDIOC_REQBUFS, v4l2_requestbuffers);
request!(QueryBuffer = VIDIOC_QUERYBUF, v4l2_buffer);
request!(Queue = VIDIOC_QBUF, v4l2_buffer);
request!(Dequeue = VIDIOC_DQBUF, v4l2_buffer);
// STREAMON and STREAMOFF take the buffer type.
request!(StreamOn = VIDIOC_STREAMON, c_int);
request!(StreamOff = VIDIOC_STREAMOFF, c_int);

/// Issues request `R` on `device` with `arg`.
#[allow(unsafe_code, reason = "V4L2 kernel interface: the ioctl system call")]
fn ioctl<R: Request>(device: &v4l::Device, arg: &mut R::Arg) -> io::Result<()> {
    // SAFETY: `arg` is a live, exclusively borrowed `R::Arg`, the type the
    // kernel expects for `R::CODE` (the `Request` impl's contract), so it reads
    // and writes only within it; `device` keeps the descriptor open.
    unsafe {
        v4l::v4l2::ioctl(
            device.handle().fd(),
            R::CODE,
            arg as *mut R::Arg as *mut c_void,
        )
    }
}

/// An all-zero `v4l2_buffer` for the capture queue with mmap memory.
fn buffer(index: u32) -> v4l2_buffer {
    #[allow(
        unsafe_code,
        reason = "V4L2 kernel interface: the bindings' C struct has no Default"
    )]
    // SAFETY: v4l2_buffer is a plain C struct of integers, a timeval and unions
    // of integers and pointers; all-zero bytes are a valid value of each.
    let mut b: v4l2_buffer = unsafe { std::mem::zeroed() };
    b.index = index;
    b.type_ = CAPTURE;
    b.memory = MMAP;
    b
}

/// VIDIOC_REQBUFS: asks for `count` mmap capture buffers; how many were granted.
pub(super) fn request_buffers(device: &v4l::Device, count: u32) -> io::Result<u32> {
    #[allow(
        unsafe_code,
        reason = "V4L2 kernel interface: the bindings' C struct has no Default"
    )]
    // SAFETY: v4l2_requestbuffers is a plain C struct of integers.
    let mut req: v4l2_requestbuffers = unsafe { std::mem::zeroed() };
    req.count = count;
    req.type_ = CAPTURE;
    req.memory = MMAP;
    ioctl::<RequestBuffers>(device, &mut req)?;
    Ok(req.count)
}

/// VIDIOC_QUERYBUF: where buffer `index` is, to map it.
pub(super) fn query_buffer(device: &v4l::Device, index: u32) -> io::Result<Placement> {
    let mut desc = buffer(index);
    ioctl::<QueryBuffer>(device, &mut desc)?;
    #[allow(
        unsafe_code,
        reason = "V4L2 kernel interface: reads the union member the kernel filled"
    )]
    // SAFETY: for mmap memory the kernel fills the `offset` member of the union.
    let offset = unsafe { desc.m.offset };
    Ok(Placement {
        offset,
        length: desc.length,
    })
}

/// VIDIOC_QBUF: gives buffer `index` to the driver.
pub(super) fn queue(device: &v4l::Device, index: u32) -> io::Result<()> {
    ioctl::<Queue>(device, &mut buffer(index))
}

/// VIDIOC_DQBUF on a non-blocking descriptor: a filled buffer, `None` if there is none yet.
pub(super) fn dequeue(device: &v4l::Device) -> io::Result<Option<Filled>> {
    let mut desc = buffer(0);
    match ioctl::<Dequeue>(device, &mut desc) {
        Ok(()) => {}
        Err(e) if e.raw_os_error() == Some(libc::EAGAIN) => return Ok(None),
        Err(e) => return Err(e),
    }
    let t = desc.timestamp;
    Ok(Some(Filled {
        index: desc.index as usize,
        bytesused: desc.bytesused as usize,
        sequence: desc.sequence,
        timestamp: Duration::new(
            t.tv_sec.max(0) as u64,
            (t.tv_usec.clamp(0, 999_999) as u32) * 1000,
        ),
        monotonic: match desc.flags & FLAG_TIMESTAMP_MASK {
            FLAG_TIMESTAMP_MONOTONIC => true,
            FLAG_TIMESTAMP_UNKNOWN => t.tv_sec != 0 || t.tv_usec != 0,
            _ => false,
        },
        error: desc.flags & FLAG_ERROR != 0,
    }))
}

/// CLOCK_MONOTONIC now: the clock of V4L2 timestamps flagged monotonic.
pub(super) fn monotonic_now() -> io::Result<Duration> {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    #[allow(unsafe_code, reason = "the kernel's clock: clock_gettime")]
    // SAFETY: clock_gettime writes one timespec, which `t` is, and keeps no pointer.
    let r = unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut t) };
    if r < 0 {
        return Err(io::Error::last_os_error());
    }
    Ok(Duration::new(
        t.tv_sec.max(0) as u64,
        t.tv_nsec.clamp(0, 999_999_999) as u32,
    ))
}

/// VIDIOC_STREAMON on the capture queue.
pub(super) fn stream_on(device: &v4l::Device) -> io::Result<()> {
    ioctl::<StreamOn>(device, &mut (CAPTURE as c_int))
}

/// VIDIOC_STREAMOFF on the capture queue.
pub(super) fn stream_off(device: &v4l::Device) -> io::Result<()> {
    ioctl::<StreamOff>(device, &mut (CAPTURE as c_int))
}
