//! Which V4L2 devices there are and what each offers: formats, frame sizes
//! (discrete or stepwise) and frame intervals (discrete or stepwise).

use std::fmt;
use std::path::{Path, PathBuf};

use v4l::frameinterval::FrameIntervalEnum;
use v4l::framesize::FrameSizeEnum;
use v4l::video::Capture;

use super::FourCc;

/// A V4L2 capture device and what it offers.
#[derive(Debug, Clone, PartialEq)]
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

/// One pixel format a device offers, with its frame sizes and rates.
#[derive(Debug, Clone, PartialEq)]
pub struct FormatInfo {
    /// Pixel format code.
    pub fourcc: FourCc,
    /// The driver's description.
    pub description: String,
    /// The frame sizes it comes in.
    pub sizes: Vec<FrameSize>,
}

/// The frame sizes of a format (VIDIOC_ENUM_FRAMESIZES).
#[derive(Debug, Clone, PartialEq)]
pub enum FrameSize {
    /// One size, with the frame intervals it offers.
    Discrete {
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
        /// Its frame intervals.
        intervals: Vec<FrameInterval>,
    },
    /// Any size in a range, in steps.
    Stepwise {
        /// Smallest (width, height).
        min: (u32, u32),
        /// Largest (width, height).
        max: (u32, u32),
        /// Step of (width, height).
        step: (u32, u32),
    },
}

/// The time between frames (VIDIOC_ENUM_FRAMEINTERVALS).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrameInterval {
    /// One interval.
    Discrete(Interval),
    /// Any interval in a range, in steps.
    Stepwise {
        /// Shortest interval (the highest rate).
        min: Interval,
        /// Longest interval (the lowest rate).
        max: Interval,
        /// Step.
        step: Interval,
    },
}

/// A frame interval as the fraction `numerator / denominator` seconds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Interval {
    /// Seconds, numerator.
    pub numerator: u32,
    /// Seconds, denominator.
    pub denominator: u32,
}

impl Interval {
    /// Frames per second; `None` for a zero interval.
    pub fn fps(&self) -> Option<f64> {
        (self.numerator > 0).then(|| f64::from(self.denominator) / f64::from(self.numerator))
    }
}

impl From<v4l::Fraction> for Interval {
    fn from(f: v4l::Fraction) -> Self {
        Interval {
            numerator: f.numerator,
            denominator: f.denominator,
        }
    }
}

impl fmt::Display for Interval {
    /// The rate in frames per second: `30`, `7.50`, or `?` for a zero interval.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.fps() {
            None => f.write_str("?"),
            Some(fps) if fps.fract() == 0.0 => write!(f, "{fps:.0}"),
            Some(fps) => write!(f, "{fps:.2}"),
        }
    }
}

impl fmt::Display for FrameInterval {
    /// The rate or range of rates in frames per second: `30`, `15-30`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FrameInterval::Discrete(i) => write!(f, "{i}"),
            FrameInterval::Stepwise { min, max, .. } => write!(f, "{max}-{min}"),
        }
    }
}

impl fmt::Display for FrameSize {
    /// `640x480`, or `160x120 to 1920x1080 (step 8x8)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FrameSize::Discrete { width, height, .. } => write!(f, "{width}x{height}"),
            FrameSize::Stepwise { min, max, step } => write!(
                f,
                "{}x{} to {}x{} (step {}x{})",
                min.0, min.1, max.0, max.1, step.0, step.1
            ),
        }
    }
}

impl FrameSize {
    /// The frame intervals of a discrete size; none for a stepwise range.
    pub fn intervals(&self) -> &[FrameInterval] {
        match self {
            FrameSize::Discrete { intervals, .. } => intervals,
            FrameSize::Stepwise { .. } => &[],
        }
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

/// What the device at `path` offers; `None` if it does not open as V4L2.
fn describe(path: &Path) -> Option<DeviceInfo> {
    let device = v4l::Device::with_path(path).ok()?;
    let caps = device.query_caps().ok()?;
    let formats = device
        .enum_formats()
        .unwrap_or_default()
        .into_iter()
        .map(|d| FormatInfo {
            fourcc: d.fourcc.repr,
            sizes: sizes(&device, d.fourcc),
            description: d.description,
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

/// The frame sizes of `fourcc` on `device`, each discrete one with its intervals.
fn sizes(device: &v4l::Device, fourcc: v4l::FourCC) -> Vec<FrameSize> {
    device
        .enum_framesizes(fourcc)
        .unwrap_or_default()
        .into_iter()
        .map(|s| match s.size {
            FrameSizeEnum::Discrete(size) => FrameSize::Discrete {
                width: size.width,
                height: size.height,
                intervals: device
                    .enum_frameintervals(fourcc, size.width, size.height)
                    .unwrap_or_default()
                    .into_iter()
                    .map(|i| match i.interval {
                        FrameIntervalEnum::Discrete(f) => FrameInterval::Discrete(f.into()),
                        FrameIntervalEnum::Stepwise(s) => FrameInterval::Stepwise {
                            min: s.min.into(),
                            max: s.max.into(),
                            step: s.step.into(),
                        },
                    })
                    .collect(),
            },
            FrameSizeEnum::Stepwise(s) => FrameSize::Stepwise {
                min: (s.min_width, s.min_height),
                max: (s.max_width, s.max_height),
                step: (s.step_width, s.step_height),
            },
        })
        .collect()
}
