//! What to ask a camera for, and what it granted.

use std::fmt;
use std::time::Duration;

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

impl fmt::Display for StreamFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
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

/// Why a pixel format name is not one homing reads.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum FormatNameError {
    /// The name is not four ASCII bytes.
    Length(String),
    /// A four-letter code homing does not decode.
    Unread(String),
}

impl fmt::Display for FormatNameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FormatNameError::Length(name) => write!(f, "{name}: a pixel format is 4 letters"),
            FormatNameError::Unread(name) => {
                write!(f, "{name}: homing reads GREY, YUYV, UYVY and MJPG")
            }
        }
    }
}

impl std::error::Error for FormatNameError {}

/// The code of a pixel format homing reads, from its name (`"YUYV"`).
pub fn parse_format(name: &str) -> Result<FourCc, FormatNameError> {
    let code: FourCc = name
        .as_bytes()
        .try_into()
        .map_err(|_| FormatNameError::Length(name.to_owned()))?;
    if !DEFAULT_FORMATS.contains(&code) {
        return Err(FormatNameError::Unread(name.to_owned()));
    }
    Ok(code)
}
