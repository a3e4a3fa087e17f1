//! Real V4L2 devices: format negotiation through the `v4l` crate's safe API,
//! and mmap streaming written here over its raw bindings.
//!
//! The `v4l` 0.14 `MmapStream` is not used: after a poll timeout its `next()`
//! re-queues a buffer the driver still owns (the stream then fails with
//! EINVAL), its `Drop` panics when STREAMOFF fails, and it hands out whole
//! buffers instead of `bytesused`. Here every buffer's owner is tracked by the
//! state machine in [`super::Camera`], a timeout restarts the stream, frames
//! are cut to `bytesused`, and stopping ignores errors from a vanished device.

use std::ffi::c_void;
use std::io;
use std::path::{Path, PathBuf};
use std::time::Duration;

use v4l::v4l2::vidioc;
use v4l::v4l_sys::{v4l2_buffer, v4l2_requestbuffers};
use v4l::video::Capture;
use v4l::{Format, FourCC};

use super::{CameraConfig, Device, Filled, FourCc, StreamFormat, DEFAULT_FORMATS};
use crate::CaptureError;

const CAPTURE: u32 = 1; // V4L2_BUF_TYPE_VIDEO_CAPTURE
const MMAP: u32 = 1; // V4L2_MEMORY_MMAP
const FLAG_ERROR: u32 = 0x40; // V4L2_BUF_FLAG_ERROR

/// A V4L2 capture device (`/dev/videoN`), opened by [`Device::start`].
pub struct V4l2 {
    path: PathBuf,
    open: Option<Open>,
}

/// The open device and its mapped buffers.
struct Open {
    device: v4l::Device,
    buffers: Vec<Mapped>,
    streaming: bool,
}

/// One driver buffer mapped into our address space.
struct Mapped {
    ptr: *mut c_void,
    len: usize,
}

/// Runs one V4L2 ioctl on `fd` with `arg` as its argument.
///
/// Callers pair each `request` with the struct type the kernel expects for it.
fn ioctl<T>(fd: i32, request: vidioc::_IOC_TYPE, arg: &mut T) -> io::Result<()> {
    // SAFETY: `arg` is a live, exclusively borrowed `T`, and every caller passes
    // the request whose argument type is `T`, so the kernel reads and writes
    // only within it.
    unsafe { v4l::v4l2::ioctl(fd, request, arg as *mut T as *mut c_void) }
}

/// An all-zero `v4l2_buffer` for the capture queue with mmap memory.
fn buffer_desc(index: u32) -> v4l2_buffer {
    // SAFETY: v4l2_buffer is a plain C struct of integers, a timeval and a
    // union of an integer and pointers; all-zero bytes are a valid value.
    let mut b: v4l2_buffer = unsafe { std::mem::zeroed() };
    b.index = index;
    b.type_ = CAPTURE;
    b.memory = MMAP;
    b
}

fn request_buffers(fd: i32, count: u32) -> io::Result<u32> {
    // SAFETY: v4l2_requestbuffers is a plain C struct of integers.
    let mut req: v4l2_requestbuffers = unsafe { std::mem::zeroed() };
    req.count = count;
    req.type_ = CAPTURE;
    req.memory = MMAP;
    ioctl(fd, vidioc::VIDIOC_REQBUFS, &mut req)?;
    Ok(req.count)
}

impl V4l2 {
    /// The device at a path (`/dev/video0`) or the first whose card name is `spec`.
    pub fn find(spec: &str) -> Result<Self, CaptureError> {
        if spec.contains('/') {
            return Ok(V4l2 {
                path: spec.into(),
                open: None,
            });
        }
        let devices = list_devices();
        match devices.iter().find(|d| d.card == spec) {
            Some(d) => Ok(V4l2 {
                path: d.path.clone(),
                open: None,
            }),
            None => Err(CaptureError::NotFound {
                path: PathBuf::from(format!(
                    "camera named {spec:?} (cameras here: {})",
                    if devices.is_empty() {
                        "none".to_owned()
                    } else {
                        devices
                            .iter()
                            .map(|d| format!("{} {:?}", d.path.display(), d.card))
                            .collect::<Vec<_>>()
                            .join(", ")
                    }
                )),
            }),
        }
    }

    fn map_buffers(&self, device: &v4l::Device, count: u32) -> Result<Vec<Mapped>, CaptureError> {
        let fd = device.handle().fd();
        let io = |e| CaptureError::io(&self.path, e);
        let granted = request_buffers(fd, count).map_err(io)?;
        let mut buffers = Vec::with_capacity(granted as usize);
        for index in 0..granted {
            let mut desc = buffer_desc(index);
            ioctl(fd, vidioc::VIDIOC_QUERYBUF, &mut desc).map_err(io)?;
            // SAFETY: for mmap memory the kernel fills the `offset` member of the union.
            let offset = unsafe { desc.m.offset };
            // SAFETY: maps `length` bytes of the device at the offset the driver
            // gave for this buffer; the mapping is checked and later unmapped
            // exactly once, in `Open::release`.
            let ptr = unsafe {
                v4l::v4l2::mmap(
                    std::ptr::null_mut(),
                    desc.length as usize,
                    libc::PROT_READ | libc::PROT_WRITE,
                    libc::MAP_SHARED,
                    fd,
                    offset as libc::off_t,
                )
            }
            .map_err(io)?;
            buffers.push(Mapped {
                ptr,
                len: desc.length as usize,
            });
        }
        Ok(buffers)
    }
}

impl Open {
    /// Stops streaming, unmaps and frees the buffers; errors are ignored (the
    /// device may be gone), so this never fails.
    fn release(&mut self) {
        let fd = self.device.handle().fd();
        if self.streaming {
            let mut typ = CAPTURE as i32;
            let _ = ioctl(fd, vidioc::VIDIOC_STREAMOFF, &mut typ);
            self.streaming = false;
        }
        for b in self.buffers.drain(..) {
            // SAFETY: `b` was mapped by `map_buffers` with this length and is
            // unmapped once (drained); no slice into it outlives `&mut self`.
            let _ = unsafe { v4l::v4l2::munmap(b.ptr, b.len) };
        }
        let _ = request_buffers(fd, 0);
    }
}

impl Drop for V4l2 {
    fn drop(&mut self) {
        self.stop();
    }
}

impl Device for V4l2 {
    fn path(&self) -> &Path {
        &self.path
    }

    fn start(&mut self, config: &CameraConfig) -> Result<StreamFormat, CaptureError> {
        self.stop();
        let io = |e| CaptureError::io(&self.path, e);
        let device = v4l::Device::with_path(&self.path).map_err(io)?;
        let offered: Vec<FourCc> = device
            .enum_formats()
            .map_err(io)?
            .iter()
            .map(|d| d.fourcc.repr)
            .collect();
        let no_format = || CaptureError::NoFormat {
            device: self.path.clone(),
            offered: offered
                .iter()
                .map(|f| String::from_utf8_lossy(f).into_owned())
                .collect(),
        };
        let fourcc = *config
            .formats
            .iter()
            .find(|f| offered.contains(f))
            .ok_or_else(no_format)?;
        let granted = device
            .set_format(&Format::new(
                config.width,
                config.height,
                FourCC::new(&fourcc),
            ))
            .map_err(io)?;
        if !DEFAULT_FORMATS.contains(&granted.fourcc.repr) {
            return Err(no_format());
        }
        // Not every driver lets the rate be set; the granted one is read back.
        let fps = device
            .set_params(&v4l::video::capture::Parameters::with_fps(config.fps))
            .or_else(|_| device.params())
            .ok()
            .filter(|p| p.interval.numerator > 0)
            .map(|p| p.interval.denominator as f32 / p.interval.numerator as f32);
        let buffers = self.map_buffers(&device, config.buffers.clamp(2, 32))?;
        let mut open = Open {
            device,
            buffers,
            streaming: false,
        };
        let fd = open.device.handle().fd();
        let started = (0..open.buffers.len() as u32)
            .try_for_each(|i| ioctl(fd, vidioc::VIDIOC_QBUF, &mut buffer_desc(i)))
            .and_then(|()| ioctl(fd, vidioc::VIDIOC_STREAMON, &mut (CAPTURE as i32)));
        if let Err(e) = started {
            open.release();
            return Err(io(e));
        }
        open.streaming = true;
        self.open = Some(open);
        Ok(StreamFormat {
            fourcc: granted.fourcc.repr,
            width: granted.width,
            height: granted.height,
            stride: granted.stride,
            fps,
        })
    }

    fn stop(&mut self) {
        if let Some(mut open) = self.open.take() {
            open.release();
        }
    }

    fn wait(&mut self, timeout: Duration) -> io::Result<bool> {
        let open = self
            .open
            .as_ref()
            .ok_or_else(|| io::Error::from_raw_os_error(libc::ENODEV))?;
        let ms = timeout.as_micros().div_ceil(1000).min(i32::MAX as u128) as i32;
        Ok(open.device.handle().poll(libc::POLLIN, ms)? > 0)
    }

    fn dequeue(&mut self) -> io::Result<Option<Filled>> {
        let open = self
            .open
            .as_ref()
            .ok_or_else(|| io::Error::from_raw_os_error(libc::ENODEV))?;
        let mut desc = buffer_desc(0);
        match ioctl(open.device.handle().fd(), vidioc::VIDIOC_DQBUF, &mut desc) {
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
            error: desc.flags & FLAG_ERROR != 0,
        }))
    }

    fn buffer(&self, index: usize) -> &[u8] {
        match self.open.as_ref().and_then(|o| o.buffers.get(index)) {
            // SAFETY: the mapping is `len` readable bytes and stays mapped while
            // `self` is borrowed (only `stop`/`start`, taking `&mut self`, unmap).
            Some(b) => unsafe { std::slice::from_raw_parts(b.ptr as *const u8, b.len) },
            None => &[],
        }
    }

    fn queue(&mut self, index: usize) -> io::Result<()> {
        let open = self
            .open
            .as_ref()
            .ok_or_else(|| io::Error::from_raw_os_error(libc::ENODEV))?;
        ioctl(
            open.device.handle().fd(),
            vidioc::VIDIOC_QBUF,
            &mut buffer_desc(index as u32),
        )
    }
}

/// One pixel format a device offers, with its frame sizes and rates.
#[derive(Debug, Clone)]
pub struct FormatInfo {
    /// Pixel format code.
    pub fourcc: FourCc,
    /// The driver's description.
    pub description: String,
    /// Each frame size ("640x480" or a stepwise range) and its frame rates ("30", "15-30").
    pub sizes: Vec<(String, Vec<String>)>,
}

/// A V4L2 capture device and what it offers.
#[derive(Debug, Clone)]
pub struct DeviceInfo {
    /// `/dev/videoN`.
    pub path: PathBuf,
    /// The card name (what the camera calls itself).
    pub card: String,
    /// The kernel driver.
    pub driver: String,
    /// Where it is attached (`usb-0000:00:14.0-1`).
    pub bus: String,
    /// Its capture formats; empty for nodes that do not capture video (UVC metadata).
    pub formats: Vec<FormatInfo>,
}

fn fps(f: v4l::Fraction) -> String {
    if f.numerator == 0 {
        return "?".into();
    }
    let fps = f.denominator as f64 / f.numerator as f64;
    if fps.fract() == 0.0 {
        format!("{fps:.0}")
    } else {
        format!("{fps:.2}")
    }
}

/// Every `/dev/video*` that opens, sorted by path.
pub fn list_devices() -> Vec<DeviceInfo> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir("/dev")
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("video"))
        })
        .collect();
    paths.sort();
    paths
        .into_iter()
        .filter_map(|path| describe(&path))
        .collect()
}

fn describe(path: &Path) -> Option<DeviceInfo> {
    use v4l::frameinterval::FrameIntervalEnum;
    use v4l::framesize::FrameSizeEnum;
    let device = v4l::Device::with_path(path).ok()?;
    let caps = device.query_caps().ok()?;
    let formats = device
        .enum_formats()
        .unwrap_or_default()
        .into_iter()
        .map(|d| {
            let sizes = device
                .enum_framesizes(d.fourcc)
                .unwrap_or_default()
                .into_iter()
                .flat_map(|s| match s.size {
                    FrameSizeEnum::Discrete(size) => {
                        let rates = device
                            .enum_frameintervals(d.fourcc, size.width, size.height)
                            .unwrap_or_default()
                            .into_iter()
                            .map(|i| match i.interval {
                                FrameIntervalEnum::Discrete(f) => fps(f),
                                FrameIntervalEnum::Stepwise(s) => {
                                    format!("{}-{}", fps(s.max), fps(s.min))
                                }
                            })
                            .collect();
                        vec![(format!("{}x{}", size.width, size.height), rates)]
                    }
                    FrameSizeEnum::Stepwise(s) => vec![(
                        format!(
                            "{}x{} to {}x{} (step {}x{})",
                            s.min_width,
                            s.min_height,
                            s.max_width,
                            s.max_height,
                            s.step_width,
                            s.step_height
                        ),
                        vec![],
                    )],
                })
                .collect();
            FormatInfo {
                fourcc: d.fourcc.repr,
                description: d.description,
                sizes,
            }
        })
        .collect();
    Some(DeviceInfo {
        path: path.to_path_buf(),
        card: caps.card,
        driver: caps.driver,
        bus: caps.bus,
        formats,
    })
}
