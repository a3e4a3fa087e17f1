//! The robot's config file (TOML): `[camera]`, `[detect]`, `[target]`,
//! `[track]`, `[steer]`, `[motors]`. Every field has a default except the
//! motors' wiring; unknown fields are errors; every value is checked against
//! its range when the file is read, and an error is one line naming the
//! file, the field, the value and what is allowed.

use std::fmt;
use std::path::{Path, PathBuf};
use std::time::Duration;

use homing_capture::camera::{FourCc, DEFAULT_FORMATS};
use homing_capture::CameraConfig;
use homing_core::{Band, Error as CoreError, Schedule, Search, Steer, TrackConfig};
use homing_drive::MotorsConfig;
use serde::de::{self, Deserializer, Visitor};
use serde::Deserialize;

/// Largest camera frame side asked for, pixels.
pub const MAX_SIDE: u32 = 8192;
/// Largest object window side, pixels.
pub const MAX_WINDOW: usize = 2048;
/// Most angles a target is tried at.
pub const MAX_ANGLES: usize = 32;

/// A config problem: where, and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConfigError {
    /// The file, or `None` for command-line values.
    pub file: Option<PathBuf>,
    /// Line in the file, when known.
    pub line: Option<usize>,
    /// The field's dotted path (`detect.band[1].median`).
    pub field: String,
    /// What is wrong, naming the value and what is allowed.
    pub problem: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.file, self.line) {
            (Some(file), Some(line)) => write!(f, "{}:{line}: ", file.display())?,
            (Some(file), None) => write!(f, "{}: ", file.display())?,
            (None, _) => {}
        }
        if self.field.is_empty() {
            write!(f, "{}", self.problem)
        } else {
            write!(f, "{}: {}", self.field, self.problem)
        }
    }
}

impl std::error::Error for ConfigError {}

/// A range check's error for `field`.
fn bad(field: impl Into<String>, problem: impl Into<String>) -> ConfigError {
    ConfigError {
        file: None,
        line: None,
        field: field.into(),
        problem: problem.into(),
    }
}

/// Fails unless `lo <= v <= hi`, naming the field and the range.
fn range<T: PartialOrd + fmt::Display>(field: &str, v: T, lo: T, hi: T) -> Result<(), ConfigError> {
    if v < lo || v > hi {
        return Err(bad(field, format!("{v} is out of range: use {lo} to {hi}")));
    }
    Ok(())
}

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
                u8::try_from(v)
                    .map(Bright::Level)
                    .map_err(|_| E::custom(format!("{v} is out of range: use \"auto\" or 0 to 255")))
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

/// Values from the command line that replace the file's.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Overrides {
    /// One median size for every band.
    pub median: Option<usize>,
    /// A fixed bright threshold.
    pub bright: Option<u8>,
    /// A box window `WxH`.
    pub window: Option<String>,
    /// A mask image.
    pub mask: Option<PathBuf>,
    /// A fixed minimum count for every band, pixels.
    pub min_count: Option<u32>,
    /// The angles to try.
    pub angles: Option<Vec<i32>>,
}

impl RobotConfig {
    /// Reads and checks the file at `path`; relative mask paths are taken
    /// from the file's folder.
    pub fn load(path: &Path) -> Result<RobotConfig, ConfigError> {
        let in_file = |mut e: ConfigError| {
            e.file = Some(path.to_path_buf());
            e
        };
        let text = std::fs::read_to_string(path)
            .map_err(|e| in_file(bad("", format!("cannot read the config: {e}"))))?;
        let mut config = RobotConfig::parse(&text).map_err(in_file)?;
        if let Some(mask) = &mut config.target.mask {
            if mask.is_relative() {
                *mask = path.parent().unwrap_or(Path::new("")).join(&*mask);
            }
        }
        Ok(config)
    }

    /// Parses and checks config text.
    pub fn parse(text: &str) -> Result<RobotConfig, ConfigError> {
        let line_of = |offset: usize| text[..offset.min(text.len())].matches('\n').count() + 1;
        let deserializer = toml::Deserializer::parse(text).map_err(|e| ConfigError {
            file: None,
            line: e.span().map(|s| line_of(s.start)),
            field: String::new(),
            problem: format!("bad TOML: {}", e.message().trim_end()),
        })?;
        let config: RobotConfig = serde_path_to_error::deserialize(deserializer).map_err(|e| {
            let field = e.path().to_string();
            let inner = e.into_inner();
            ConfigError {
                file: None,
                line: inner.span().map(|s| line_of(s.start)),
                field: if field == "." { String::new() } else { field },
                problem: inner.message().trim_end().replace('\n', "; "),
            }
        })?;
        config.check()?;
        Ok(config)
    }

    /// Applies command-line values and checks the result.
    pub fn apply(&mut self, o: &Overrides) -> Result<(), ConfigError> {
        let flag = |e: ConfigError, name: &str| ConfigError {
            field: name.into(),
            ..e
        };
        if let Some(k) = o.median {
            self.check_median(k).map_err(|e| flag(e, "--median"))?;
        }
        if let Some(b) = o.bright {
            self.detect.bright = Bright::Level(b);
        }
        if let Some(w) = &o.window {
            parse_window(w).map_err(|e| flag(e, "--window"))?;
            self.target.window = w.clone();
            self.target.mask = None;
        }
        if let Some(m) = &o.mask {
            self.target.mask = Some(m.clone());
            self.target.window.clear();
        }
        if let Some(a) = &o.angles {
            check_angles(a).map_err(|e| flag(e, "--angles"))?;
            self.target.angles = a.clone();
        }
        self.check()
    }

    fn check_median(&self, k: usize) -> Result<(), ConfigError> {
        homing_core::median::check_kernel(k).map_err(|e| bad("", e.to_string()))
    }

    /// Checks every value against its range.
    pub fn check(&self) -> Result<(), ConfigError> {
        let c = &self.camera;
        if c.device.is_empty() {
            return Err(bad("camera.device", "is empty: name a camera, video, image or folder"));
        }
        range("camera.width", c.width, 1, MAX_SIDE)?;
        range("camera.height", c.height, 1, MAX_SIDE)?;
        range("camera.fps", c.fps, 1, 1000)?;
        range("camera.timeout_ms", c.timeout_ms, 1, 60_000)?;
        range("camera.buffers", c.buffers, 2, 32)?;
        self.camera_config()?;
        range("detect.hysteresis", self.detect.hysteresis, 0, 999)?;
        if !self.detect.band.is_empty() {
            Schedule::new(&self.bands(), self.detect.hysteresis).map_err(|e| match e {
                CoreError::BadSchedule { band, why } => bad(format!("detect.band[{band}]"), why),
                other => bad("detect.band", other.to_string()),
            })?;
        }
        if !self.target.window.is_empty() {
            parse_window(&self.target.window)?;
        }
        check_angles(&self.target.angles)?;
        range("target.near", self.target.near, 0, MAX_ANGLES)?;
        self.track_config().check().map_err(|e| match e {
            CoreError::BadTracking(field) => bad(format!("track.{field}"), e.to_string()),
            other => bad("track", other.to_string()),
        })?;
        range("track.search_ms", self.track.search_ms, 0, 3_600_000)?;
        let s = &self.steer;
        Steer::new(s.dead_band, s.spin_band, s.arrive_width).map_err(|e| bad("steer", e.to_string()))?;
        if let Some(m) = &self.motors {
            range("motors.deadman_ms", m.deadman_ms, 1, 60_000)?;
            if let Some(offset) = m.wiring().duplicate() {
                return Err(bad(
                    "motors",
                    format!("line {offset} is configured twice: each line drives one input"),
                ));
            }
        }
        Ok(())
    }

    /// What to ask the camera for.
    pub fn camera_config(&self) -> Result<CameraConfig, ConfigError> {
        let c = &self.camera;
        let formats = c
            .formats
            .iter()
            .map(|name| {
                let code: FourCc = name.as_bytes().try_into().map_err(|_| {
                    bad("camera.formats", format!("{name:?} is not a pixel format: use 4 letters"))
                })?;
                if DEFAULT_FORMATS.contains(&code) {
                    Ok(code)
                } else {
                    Err(bad(
                        "camera.formats",
                        format!("{name:?}: homing reads GREY, YUYV, UYVY and MJPG"),
                    ))
                }
            })
            .collect::<Result<Vec<_>, _>>()?;
        if formats.is_empty() {
            return Err(bad("camera.formats", "is empty: name at least one of GREY, YUYV, UYVY, MJPG"));
        }
        Ok(CameraConfig {
            width: c.width,
            height: c.height,
            fps: c.fps,
            formats,
            timeout: Duration::from_millis(c.timeout_ms),
            buffers: c.buffers,
        })
    }

    /// The configured bands (empty when they are to be derived).
    pub fn bands(&self) -> Vec<Band> {
        self.detect
            .band
            .iter()
            .map(|b| Band {
                from: b.from,
                median: b.median,
                scale: b.scale,
                min_fill: b.min_fill,
            })
            .collect()
    }

    /// The tracker's settings.
    pub fn track_config(&self) -> TrackConfig {
        let t = &self.track;
        TrackConfig {
            confirm: t.confirm,
            full_frame_after: t.full_frame_after,
            lost_ms: t.lost_ms,
            alpha: t.alpha,
            beta: t.beta,
            margin: t.margin,
        }
    }

    /// What to do without a track.
    pub fn search(&self) -> Search {
        match self.track.search {
            SearchSection::Spin => Search::Spin,
            SearchSection::Stop => Search::Stop,
        }
    }

    /// The steering rule (checked in [`RobotConfig::check`]).
    pub fn steer(&self) -> Steer {
        let s = &self.steer;
        Steer::new(s.dead_band, s.spin_band, s.arrive_width).unwrap_or_default()
    }

    /// The box window, if one is configured.
    pub fn window(&self) -> Option<(usize, usize)> {
        parse_window(&self.target.window).ok()
    }
}

/// Parses `WIDTHxHEIGHT`, each 1 to [`MAX_WINDOW`].
pub fn parse_window(s: &str) -> Result<(usize, usize), ConfigError> {
    let wrong = || {
        bad(
            "target.window",
            format!("{s:?} is not a window: use WIDTHxHEIGHT, each 1 to {MAX_WINDOW}, e.g. 40x40"),
        )
    };
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(wrong)?;
    let (w, h): (usize, usize) = (
        w.trim().parse().map_err(|_| wrong())?,
        h.trim().parse().map_err(|_| wrong())?,
    );
    if !(1..=MAX_WINDOW).contains(&w) || !(1..=MAX_WINDOW).contains(&h) {
        return Err(wrong());
    }
    Ok((w, h))
}

/// Checks an angle list: 1 to [`MAX_ANGLES`] angles from -90 to 90, increasing.
pub fn check_angles(angles: &[i32]) -> Result<(), ConfigError> {
    let field = "target.angles";
    if angles.is_empty() || angles.len() > MAX_ANGLES {
        return Err(bad(field, format!("has {} angles: use 1 to {MAX_ANGLES} ([0] turns tilt off)", angles.len())));
    }
    for &a in angles {
        range(field, a, -90, 90)?;
    }
    if angles.windows(2).any(|w| w[0] >= w[1]) {
        return Err(bad(field, format!("{angles:?} must increase, each angle once")));
    }
    Ok(())
}
