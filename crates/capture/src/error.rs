//! What can go wrong getting a frame, in words a person can act on.

use std::fmt;
use std::path::PathBuf;
use std::time::Duration;

/// What a loop should do about a [`CaptureError`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// This frame is lost; call `next_frame` again.
    Skip,
    /// The source is unavailable for now; call again, it waits with backoff.
    Retry,
    /// A finite source has no more frames.
    End,
    /// Cannot go on: fix the input or config.
    Fatal,
}

/// A frame source error. `Timeout` and `Corrupt` concern one frame: the source
/// goes on. `Disconnected` means the camera is gone until it reopens.
#[derive(Debug)]
pub enum CaptureError {
    /// No frame arrived within the timeout; the stream was restarted.
    Timeout {
        /// The device.
        device: PathBuf,
        /// How long we waited.
        waited: Duration,
    },
    /// The camera went away (unplugged: ENODEV); `next_frame` retries with backoff.
    Disconnected {
        /// The device.
        device: PathBuf,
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
        offered: Vec<String>,
    },
    /// One frame could not be decoded (corrupt or truncated JPEG, short buffer); the source goes on.
    Corrupt {
        /// Where the frame came from (device, file, or file and frame number).
        source: String,
        /// What was wrong.
        reason: String,
    },
    /// The file is not an image or video we read.
    Unsupported {
        /// The file.
        path: PathBuf,
        /// What was wrong.
        reason: String,
    },
    /// A finite source (files, a video) has no more frames.
    End,
    /// Another I/O error.
    Io {
        /// The device or file.
        path: PathBuf,
        /// What failed, from the system.
        error: std::io::Error,
    },
}

impl CaptureError {
    /// What a loop should do about this error.
    pub fn kind(&self) -> ErrorKind {
        match self {
            CaptureError::Corrupt { .. } => ErrorKind::Skip,
            CaptureError::Timeout { .. } | CaptureError::Disconnected { .. } => ErrorKind::Retry,
            CaptureError::End => ErrorKind::End,
            _ => ErrorKind::Fatal,
        }
    }

    /// The error for an I/O failure on `path`, by its kind.
    pub fn io(path: impl Into<PathBuf>, error: std::io::Error) -> Self {
        let path = path.into();
        match error.raw_os_error() {
            Some(libc::ENOENT) => CaptureError::NotFound { path },
            Some(libc::EACCES) | Some(libc::EPERM) => CaptureError::Permission { path },
            Some(libc::EBUSY) => CaptureError::Busy { device: path },
            Some(libc::ENODEV) | Some(libc::ENXIO) => CaptureError::Disconnected { device: path },
            _ => CaptureError::Io { path, error },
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
            CaptureError::Busy { device } => write!(
                f,
                "{}: camera is busy: another program is using it (find it with `fuser -v {}`)",
                device.display(),
                device.display()
            ),
            CaptureError::NotFound { path } => write!(f, "{}: no such file or device", path.display()),
            CaptureError::Permission { path } => write!(
                f,
                "{}: permission denied (for a camera: add the user to group \"video\")",
                path.display()
            ),
            CaptureError::NoFormat { device, offered } => write!(
                f,
                "{}: the camera offers none of the formats homing reads (GREY, YUYV, UYVY, MJPG); it offers {}",
                device.display(),
                if offered.is_empty() { "nothing".to_owned() } else { offered.join(", ") }
            ),
            CaptureError::Corrupt { source, reason } => {
                write!(f, "{source}: corrupt frame skipped: {reason}")
            }
            CaptureError::Unsupported { path, reason } => {
                write!(f, "{}: not an image or video homing reads: {reason}", path.display())
            }
            CaptureError::End => write!(f, "no more frames"),
            CaptureError::Io { path, error } => write!(f, "{}: {error}", path.display()),
        }
    }
}

impl std::error::Error for CaptureError {}
