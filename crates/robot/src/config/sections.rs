//! The sections of the config file, as written, with their defaults.

use std::fmt;
use std::path::PathBuf;

use homing_capture::CameraConfig;
use homing_core::TrackConfig;
use homing_drive::MotorsConfig;
use serde::de::{self, Deserializer, Visitor};
use serde::Deserialize;

/// The bright threshold: fixed, or from each frame's own levels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Bright {
    /// Half the frame's 80th-percentile level is dark (`homing_core::levels`).
    #[default]
    Auto,
    /// A negated filtered pixel at or above this is object.
    Level(u8),
}

impl<'de> Deserialize<'de> for Bright {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Bright;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("\"auto\" or a level from 0 to 255")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Bright, E> {
                u8::try_from(v).map(Bright::Level).map_err(|_| {
                    E::custom(format!("{v} is out of range: use \"auto\" or 0 to 255"))
                })
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Bright, E> {
                match v {
                    "auto" => Ok(Bright::Auto),
                    other => Err(E::custom(format!(
                        "{other:?} is not a threshold: use \"auto\" or 0 to 255"
                    ))),
                }
            }
        }
        d.deserialize_any(V)
    }
}

impl fmt::Display for Bright {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Bright::Auto => f.write_str("\"auto\""),
            Bright::Level(v) => write!(f, "{v}"),
        }
    }
}

/// `[camera]`: which camera, and what to ask it for.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CameraSection {
    /// The frame source when `--source` is not given: a camera path or card
    /// name, or a video, image or folder.
    pub device: String,
    /// Frame width to ask for, pixels.
    pub width: u32,
    /// Frame height to ask for, pixels.
    pub height: u32,
    /// Frames per second to ask for.
    pub fps: u32,
    /// Pixel formats to try, first preferred.
    pub formats: Vec<String>,
    /// Longest wait for a frame, ms.
    pub timeout_ms: u64,
    /// Driver buffers.
    pub buffers: u32,
}

impl Default for CameraSection {
    fn default() -> Self {
        let c = CameraConfig::default();
        CameraSection {
            device: "/dev/video0".into(),
            width: c.width,
            height: c.height,
            fps: c.fps,
            formats: c
                .formats
                .iter()
                .map(|f| String::from_utf8_lossy(f).into_owned())
                .collect(),
            timeout_ms: c.timeout.as_millis() as u64,
            buffers: c.buffers,
        }
    }
}

/// One `[[detect.band]]` as written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BandSection {
    /// Apparent object size where the band starts, ‰ of the frame width.
    pub from: u16,
    /// Median window side.
    pub median: usize,
    /// Object window size, ‰ of the target's size.
    #[serde(default = "thousand")]
    pub scale: u32,
    /// Bright fraction of the mask a window needs, ‰.
    #[serde(default = "default_fill")]
    pub min_fill: u16,
}

fn thousand() -> u32 {
    1000
}

fn default_fill() -> u16 {
    120
}

/// `[detect]`: the threshold and the filter schedule.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DetectSection {
    /// `"auto"` or a fixed level.
    pub bright: Bright,
    /// Band hysteresis, ‰ of a band's start.
    pub hysteresis: u16,
    /// The bands; empty: derived from the frame and target size.
    pub band: Vec<BandSection>,
}

impl Default for DetectSection {
    fn default() -> Self {
        DetectSection {
            bright: Bright::Auto,
            hysteresis: 100,
            band: Vec::new(),
        }
    }
}

/// `[target]`: what the object looks like.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TargetSection {
    /// A box `"WIDTHxHEIGHT"` in pixels at band scale 1000 ‰; empty: a square
    /// 1/16 of the frame width.
    pub window: String,
    /// A mask image (pixels ≥ 128 are the object), relative to the config file.
    pub mask: Option<PathBuf>,
    /// Angles to try, degrees counter-clockwise; `[0]` turns tilt off.
    pub angles: Vec<i32>,
    /// While tracking, angles within this many steps of the last are tried.
    pub near: usize,
}

impl Default for TargetSection {
    fn default() -> Self {
        TargetSection {
            window: String::new(),
            mask: None,
            angles: vec![-45, -30, -15, 0, 15, 30, 45],
            near: 1,
        }
    }
}

/// What to do without a track, as written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SearchSection {
    /// Stand still.
    Stop,
    /// Spin towards the side the object was last seen on.
    #[default]
    Spin,
}

/// `[track]`: the tracker and the search while lost.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackSection {
    /// Detections in a row that confirm a track.
    pub confirm: u8,
    /// Misses in a row before the whole frame is searched again.
    pub full_frame_after: u8,
    /// A track unseen this long is lost, ms.
    pub lost_ms: u32,
    /// Position gain.
    pub alpha: f32,
    /// Velocity gain.
    pub beta: f32,
    /// Search margin around the prediction, in window sizes.
    pub margin: f32,
    /// `"spin"` or `"stop"` while there is no track.
    pub search: SearchSection,
    /// Longest spin without seeing the object, ms.
    pub search_ms: u32,
}

impl Default for TrackSection {
    fn default() -> Self {
        let t = TrackConfig::default();
        TrackSection {
            confirm: t.confirm,
            full_frame_after: t.full_frame_after,
            lost_ms: t.lost_ms,
            alpha: t.alpha,
            beta: t.beta,
            margin: t.margin,
            search: SearchSection::Spin,
            search_ms: 12_000,
        }
    }
}

/// `[steer]`: the steering bands, ‰ of the frame width.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SteerSection {
    /// Drive straight while the object is within ± this of the centre.
    pub dead_band: u16,
    /// Turn within ± this; spin beyond.
    pub spin_band: u16,
    /// Arrived once the object is this wide.
    pub arrive_width: u16,
}

impl Default for SteerSection {
    fn default() -> Self {
        SteerSection {
            dead_band: 100,
            spin_band: 350,
            arrive_width: 500,
        }
    }
}

/// The whole file.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotConfig {
    /// `[camera]`.
    pub camera: CameraSection,
    /// `[detect]`.
    pub detect: DetectSection,
    /// `[target]`.
    pub target: TargetSection,
    /// `[track]`.
    pub track: TrackSection,
    /// `[steer]`.
    pub steer: SteerSection,
    /// `[motors]`; without it the robot drives the dry-run backend.
    pub motors: Option<MotorsConfig>,
}
