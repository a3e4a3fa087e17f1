//! The one error type of the core: every fallible routine returns it.

use core::fmt;

/// What was wrong with the arguments of a core routine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Error {
    /// Width or height is zero; frames have at least one pixel.
    ZeroSize {
        /// Width in pixels.
        width: usize,
        /// Height in pixels.
        height: usize,
    },
    /// The row stride (bytes) is shorter than one row of pixels.
    StrideTooSmall {
        /// Stride given, in bytes.
        stride: usize,
        /// Bytes one row needs.
        min: usize,
    },
    /// The pixel buffer is shorter than width, height and stride need.
    BufferTooSmall {
        /// Bytes needed.
        needed: usize,
        /// Bytes given.
        got: usize,
    },
    /// The frame dimensions overflow the address space.
    TooLarge,
    /// Source and destination differ in size.
    SizeMismatch {
        /// Source width × height in pixels.
        src: (usize, usize),
        /// Destination width × height in pixels.
        dst: (usize, usize),
    },
    /// The median window size must be odd and between 1 and 255.
    BadKernel(usize),
    /// Caller-provided scratch space is too small.
    ScratchTooSmall {
        /// Elements needed.
        needed: usize,
        /// Elements given.
        got: usize,
    },
    /// The object window or mask is larger than the frame.
    WindowTooLarge {
        /// Window width × height in pixels.
        window: (usize, usize),
        /// Frame width × height in pixels.
        frame: (usize, usize),
    },
    /// The object window has a zero side, or the mask has no set pixel.
    EmptyWindow,
    /// A shrink factor is 0 or above 16.
    BadFactor(usize),
    /// A tracker setting is out of range (its name).
    BadTracking(&'static str),
    /// A filter schedule band is invalid: its index and what is wrong.
    BadSchedule {
        /// Band index, from 0.
        band: usize,
        /// What is wrong.
        why: &'static str,
    },
    /// The steering widths (‰ of the frame width) are out of order or range.
    BadSteering {
        /// Straight-ahead half-width, ‰.
        dead_band: u16,
        /// Turn half-width, ‰.
        spin_band: u16,
        /// Arrival width, ‰.
        arrive_width: u16,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::ZeroSize { width, height } => {
                write!(
                    f,
                    "frame is {width}x{height}: width and height must be at least 1"
                )
            }
            Error::StrideTooSmall { stride, min } => {
                write!(
                    f,
                    "row stride {stride} bytes is shorter than one row ({min} bytes)"
                )
            }
            Error::BufferTooSmall { needed, got } => {
                write!(
                    f,
                    "pixel buffer holds {got} bytes but the frame needs {needed}"
                )
            }
            Error::TooLarge => write!(f, "frame dimensions are too large to address"),
            Error::SizeMismatch { src, dst } => write!(
                f,
                "source is {}x{} but destination is {}x{}: they must match",
                src.0, src.1, dst.0, dst.1
            ),
            Error::BadKernel(k) => {
                write!(
                    f,
                    "median size {k} is invalid: use an odd number from 1 to 255"
                )
            }
            Error::ScratchTooSmall { needed, got } => {
                write!(f, "scratch holds {got} elements but {needed} are needed")
            }
            Error::WindowTooLarge { window, frame } => write!(
                f,
                "object window {}x{} is larger than the {}x{} frame",
                window.0, window.1, frame.0, frame.1
            ),
            Error::EmptyWindow => write!(f, "object window is empty: it needs at least one pixel"),
            Error::BadFactor(n) => write!(f, "shrink factor {n} is invalid: use 1 to 16"),
            Error::BadTracking(field) => write!(
                f,
                "tracker setting {field} is out of range: confirm and full_frame_after 1 to 255, \
                 lost_ms at least 1, alpha in (0, 1], beta in [0, 2), margin 0 to 4"
            ),
            Error::BadSchedule { band, why } => write!(f, "filter schedule band {band}: {why}"),
            Error::BadSteering {
                dead_band,
                spin_band,
                arrive_width,
            } => write!(
                f,
                "steering dead band {dead_band}, spin band {spin_band}, arrive width \
                 {arrive_width} (‰ of the frame width) are invalid: \
                 need dead band <= spin band <= 500 and arrive width from 1 to 1000"
            ),
        }
    }
}

impl core::error::Error for Error {}
