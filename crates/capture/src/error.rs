//! What can go wrong getting a frame, in words a person can act on, and what
//! a loop can do about it ([`CaptureError::kind`]).

use std::fmt;
use std::io;
use std::path::PathBuf;
use std::time::Duration;

use crate::camera::FourCc;
use crate::jpeg::JpegError;
use crate::video::VideoError;

/// What a loop can do about a [`CaptureError`], whatever the source.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// This frame is lost; call `next_frame` again.
    Skip,
    /// The source is unavailable for now (timeout, camera unplugged or
    /// reopening); call again, it waits with backoff; the robot must stop meanwhile.
    Retry,
    /// A finite source has no more frames.
    End,
    /// Cannot go on: fix the input or config.
    Fatal,
}

/// A frame source error.
#[derive(Debug)]
#[non_exhaustive]
pub enum CaptureError {
    /// No frame arrived within the timeout; the stream was restarted.
    Timeout {
        /// The device.
        device: PathBuf,
        /// How long we waited.
        waited: Duration,
    },
    /// The camera went away (unplugged: ENODEV, or its node is gone); `next_frame` reopens it with backoff.
    Disconnected {
        /// The device.
        device: PathBuf,
    },
    /// Reopening the camera failed for a reason other than its absence; `next_frame` tries again with backoff.
    Reopen {
        /// The device.
        device: PathBuf,
        /// Why the last attempt failed.
        cause: Box<CaptureError>,
    },
    /// A V4L2 call failed; while streaming, the stream is closed and `next_frame` reopens it.
    Driver {
        /// The device.
        device: PathBuf,
        /// The call that failed.
        call: Call,
        /// What failed, from the kernel.
        error: io::Error,
    },
    /// Another program holds the camera.
    Busy {
        /// The device.
        device: PathBuf,
    },
    /// The device, file or folder does not exist.
    NotFound {
        /// What was asked for.
        path: PathBuf,
    },
    /// No camera has this card name.
    NoCamera {
        /// The name asked for.
        name: String,
        /// The cameras there are: path and card name.
        cameras: Vec<(PathBuf, String)>,
    },
    /// A file source was given an empty list of files.
    NoFiles,
    /// Permission denied opening the device or file.
    Permission {
        /// The path.
        path: PathBuf,
    },
    /// The device cannot deliver any of the pixel formats we read.
    NoFormat {
        /// The device.
        device: PathBuf,
        /// The formats it offers.
        offered: Vec<FourCc>,
    },
    /// One frame could not be decoded; the source goes on.
    Corrupt {
        /// The device or file it came from.
        path: PathBuf,
        /// The frame's number in a video file.
        frame: Option<u64>,
        /// What was wrong.
        cause: Corruption,
    },
    /// The file is neither an AVI nor a raw MJPEG stream.
    NotVideo {
        /// The file.
        path: PathBuf,
    },
    /// The folder holds no image files.
    EmptyFolder {
        /// The folder.
        path: PathBuf,
    },
    /// A finite source (files, a video) has no more frames.
    End,
    /// Another I/O error reading a file or folder.
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What failed, from the system.
        error: io::Error,
    },
}

/// A V4L2 operation, as named in a [`CaptureError::Driver`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Call {
    /// Opening the device node.
    Open,
    /// VIDIOC_ENUM_FMT: listing the pixel formats.
    Formats,
    /// VIDIOC_S_FMT: setting the pixel format and size.
    SetFormat,
    /// VIDIOC_REQBUFS: allocating the buffers.
    RequestBuffers,
    /// VIDIOC_QUERYBUF: where a buffer is.
    QueryBuffer,
    /// mmap of a buffer.
    Map,
    /// VIDIOC_QBUF: giving a buffer to the driver.
    Queue,
    /// VIDIOC_DQBUF: taking a filled buffer.
    Dequeue,
    /// VIDIOC_STREAMON.
    StreamOn,
    /// poll: waiting for a frame.
    Poll,
}

/// What was wrong with one frame.
#[derive(Debug)]
#[non_exhaustive]
pub enum Corruption {
    /// The JPEG did not decode.
    Jpeg(JpegError),
    /// The pixels do not fit the frame's size, stride and format.
    Pixels(homing_core::Error),
    /// The driver flagged the frame as damaged.
    Flagged,
    /// The buffer holds fewer bytes than the format needs.
    Short {
        /// Bytes the frame has.
        got: usize,
        /// Bytes the format needs.
        needed: usize,
    },
    /// A JPEG of another size than the stream's.
    Size {
        /// The JPEG's width and height.
        jpeg: (usize, usize),
        /// The stream's width and height.
        stream: (usize, usize),
    },
    /// The camera streams a pixel format homing does not decode.
    Format(FourCc),
    /// The `image` crate could not decode the file.
    Image(image::ImageError),
    /// The image has no pixels.
    Empty,
    /// The video file's container is damaged or cut short.
    Video(VideoError),
}

impl CaptureError {
    /// What a loop can do about this error.
    pub fn kind(&self) -> ErrorKind {
        match self {
            CaptureError::Corrupt { .. } => ErrorKind::Skip,
            CaptureError::Timeout { .. }
            | CaptureError::Disconnected { .. }
            | CaptureError::Reopen { .. }
            | CaptureError::Driver { .. } => ErrorKind::Retry,
            CaptureError::End => ErrorKind::End,
            CaptureError::Busy { .. }
            | CaptureError::NotFound { .. }
            | CaptureError::NoCamera { .. }
            | CaptureError::NoFiles
            | CaptureError::Permission { .. }
            | CaptureError::NoFormat { .. }
            | CaptureError::NotVideo { .. }
            | CaptureError::EmptyFolder { .. }
            | CaptureError::Io { .. } => ErrorKind::Fatal,
        }
    }

    /// The error for a failed file or folder access on `path`, by its errno.
    pub(crate) fn io(path: impl Into<PathBuf>, error: io::Error) -> Self {
        let path = path.into();
        match error.raw_os_error() {
            Some(libc::ENOENT) => CaptureError::NotFound { path },
            Some(libc::EACCES) | Some(libc::EPERM) => CaptureError::Permission { path },
            _ => CaptureError::Io { path, error },
        }
    }

    /// The error for a failed V4L2 `call` on `device`, by its errno: a
    /// vanished device is `Disconnected`, one another program streams from `Busy`.
    pub(crate) fn driver(device: impl Into<PathBuf>, call: Call, error: io::Error) -> Self {
        let device = device.into();
        match (error.raw_os_error(), call) {
            (Some(libc::ENODEV) | Some(libc::ENXIO), _) => CaptureError::Disconnected { device },
            (
                Some(libc::EBUSY),
                Call::Open | Call::SetFormat | Call::RequestBuffers | Call::StreamOn,
            ) => CaptureError::Busy { device },
            (Some(libc::ENOENT), Call::Open) => CaptureError::NotFound { path: device },
            (Some(libc::EACCES) | Some(libc::EPERM), Call::Open) => {
                CaptureError::Permission { path: device }
            }
            _ => CaptureError::Driver {
                device,
                call,
                error,
            },
        }
    }
}

impl fmt::Display for CaptureError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CaptureError::Timeout { device, waited } => write!(
                f,
                "{}: no frame within {} ms; restarted the stream",
                device.display(),
                waited.as_millis()
            ),
            CaptureError::Disconnected { device } => write!(
                f,
                "{}: camera disconnected; retrying (check the cable)",
                device.display()
            ),
            CaptureError::Reopen { device, cause } => write!(
                f,
                "{}: cannot reopen the camera yet; retrying ({cause})",
                device.display()
            ),
            CaptureError::Driver {
                device,
                call,
                error,
            } => write!(f, "{}: {call} failed: {error}", device.display()),
            CaptureError::Busy { device } => write!(
                f,
                "{}: camera is busy: another program is using it (find it with `fuser -v {}`)",
                device.display(),
                device.display()
            ),
            CaptureError::NotFound { path } => write!(f, "{}: no such file or device", path.display()),
            CaptureError::NoCamera { name, cameras } => {
                write!(f, "no camera named {name:?} (cameras here: ")?;
                if cameras.is_empty() {
                    f.write_str("none")?;
                }
                for (i, (path, card)) in cameras.iter().enumerate() {
                    let comma = if i > 0 { ", " } else { "" };
                    write!(f, "{comma}{} {card:?}", path.display())?;
                }
                f.write_str(")")
            }
            CaptureError::NoFiles => f.write_str("no image files given"),
            CaptureError::Permission { path } => write!(
                f,
                "{}: permission denied (for a camera: add the user to group \"video\")",
                path.display()
            ),
            CaptureError::NoFormat { device, offered } if offered.is_empty() => write!(
                f,
                "{}: not a V4L2 camera: it offers no video formats at all (`homing devices` lists the cameras)",
                device.display()
            ),
            CaptureError::NoFormat { device, offered } => {
                write!(
                    f,
                    "{}: the camera offers none of the formats homing reads (GREY, YUYV, UYVY, MJPG); it offers ",
                    device.display()
                )?;
                for (i, fourcc) in offered.iter().enumerate() {
                    let comma = if i > 0 { ", " } else { "" };
                    write!(f, "{comma}{}", String::from_utf8_lossy(fourcc))?;
                }
                Ok(())
            }
            CaptureError::Corrupt { path, frame, cause } => {
                write!(f, "{}", path.display())?;
                if let Some(n) = frame {
                    write!(f, " frame {n}")?;
                }
                write!(f, ": damaged: {cause}")
            }
            CaptureError::NotVideo { path } => write!(
                f,
                "{}: not an image or video homing reads: neither an AVI (RIFF ... AVI) nor a raw MJPEG stream (FF D8 ...)",
                path.display()
            ),
            CaptureError::EmptyFolder { path } => write!(
                f,
                "{}: not an image or video homing reads: the folder holds no {} files",
                path.display(),
                crate::files::IMAGE_EXTENSIONS.join("/")
            ),
            CaptureError::End => write!(f, "no more frames"),
            CaptureError::Io { path, error } => write!(f, "{}: {error}", path.display()),
        }
    }
}

impl std::error::Error for CaptureError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            CaptureError::Reopen { cause, .. } => Some(cause.as_ref()),
            CaptureError::Driver { error, .. } | CaptureError::Io { error, .. } => Some(error),
            CaptureError::Corrupt { cause, .. } => Some(cause),
            _ => None,
        }
    }
}

impl fmt::Display for Call {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Call::Open => "opening the device",
            Call::Formats => "listing its formats (VIDIOC_ENUM_FMT)",
            Call::SetFormat => "setting the format (VIDIOC_S_FMT)",
            Call::RequestBuffers => "allocating buffers (VIDIOC_REQBUFS)",
            Call::QueryBuffer => "querying a buffer (VIDIOC_QUERYBUF)",
            Call::Map => "mapping a buffer (mmap)",
            Call::Queue => "giving a buffer back to the driver (VIDIOC_QBUF)",
            Call::Dequeue => "taking a frame (VIDIOC_DQBUF)",
            Call::StreamOn => "starting the stream (VIDIOC_STREAMON)",
            Call::Poll => "waiting for a frame (poll)",
        })
    }
}

impl fmt::Display for Corruption {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Corruption::Jpeg(e) => write!(f, "{e}"),
            Corruption::Pixels(e) => write!(f, "{e}"),
            Corruption::Flagged => f.write_str("the driver flagged the frame as damaged"),
            Corruption::Short { got, needed } => write!(f, "short frame: {got} of {needed} bytes"),
            Corruption::Size { jpeg, stream } => write!(
                f,
                "JPEG is {}x{}, the stream {}x{}",
                jpeg.0, jpeg.1, stream.0, stream.1
            ),
            Corruption::Format(fourcc) => {
                write!(f, "unsupported format {}", String::from_utf8_lossy(fourcc))
            }
            Corruption::Image(e) => write!(f, "{e}"),
            Corruption::Empty => f.write_str("the image has no pixels"),
            Corruption::Video(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for Corruption {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Corruption::Image(e) => Some(e),
            _ => None,
        }
    }
}
