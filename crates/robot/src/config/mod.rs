//! The robot's config file (TOML): `[camera]`, `[detect]`, `[target]`,
//! `[track]`, `[steer]`, `[motors]`. Every field has a default except the
//! motors' wiring; unknown fields are errors; every value is checked against
//! its range when the file is read, and an error is one line naming the
//! file, the field, the value and what is allowed.

mod effective;
mod sections;

use std::fmt;
use std::path::{Path, PathBuf};
use std::time::Duration;

use homing_capture::camera::{FourCc, DEFAULT_FORMATS};
use homing_capture::CameraConfig;
use homing_core::{Band, Error as CoreError, Schedule, Search, Steer, TrackConfig};

pub use sections::{
    BandSection, Bright, CameraSection, DetectSection, RobotConfig, SearchSection, SteerSection,
    TargetSection, TrackSection,
};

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
    /// The file could not be read at all (a runtime error, not a bad value).
    pub unreadable: bool,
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

impl ConfigError {
    /// A problem with `field` (empty: the file as a whole).
    pub fn new(field: impl Into<String>, problem: impl Into<String>) -> Self {
        ConfigError {
            file: None,
            line: None,
            field: field.into(),
            problem: problem.into(),
            unreadable: false,
        }
    }

    /// `path` could not be read.
    pub fn unreadable(path: &Path, e: &std::io::Error) -> Self {
        ConfigError {
            file: Some(path.to_path_buf()),
            unreadable: true,
            ..ConfigError::new("", format!("cannot read: {e}"))
        }
    }
}

/// A range check's error for `field`.
fn bad(field: impl Into<String>, problem: impl Into<String>) -> ConfigError {
    ConfigError::new(field, problem)
}

/// Fails unless `lo <= v <= hi`, naming the field and the range.
fn range<T: PartialOrd + fmt::Display>(field: &str, v: T, lo: T, hi: T) -> Result<(), ConfigError> {
    if v < lo || v > hi {
        return Err(bad(field, format!("{v} is out of range: use {lo} to {hi}")));
    }
    Ok(())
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
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError::unreadable(path, &e))?;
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
        let config: RobotConfig = from_toml(text)?;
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
            return Err(bad(
                "camera.device",
                "is empty: name a camera, video, image or folder",
            ));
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
        Steer::new(s.dead_band, s.spin_band, s.arrive_width)
            .map_err(|e| bad("steer", e.to_string()))?;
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
                    bad(
                        "camera.formats",
                        format!("{name:?} is not a pixel format: use 4 letters"),
                    )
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
            return Err(bad(
                "camera.formats",
                "is empty: name at least one of GREY, YUYV, UYVY, MJPG",
            ));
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

/// Deserializes TOML text; an error names the line, the field's dotted path
/// and the problem, on one line.
pub fn from_toml<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, ConfigError> {
    let line_of = |offset: usize| text[..offset.min(text.len())].matches('\n').count() + 1;
    let deserializer = toml::Deserializer::parse(text).map_err(|e| ConfigError {
        line: e.span().map(|s| line_of(s.start)),
        ..ConfigError::new("", format!("bad TOML: {}", one_line(e.message())))
    })?;
    T::deserialize(deserializer).map_err(|e| {
        let at = e.span().map(|s| s.start);
        ConfigError {
            line: at.map(line_of),
            ..ConfigError::new(
                at.map_or(String::new(), |at| key_path(text, at)),
                one_line(e.message()),
            )
        }
    })
}

/// The dotted key path (`detect.band[1].median`, `motors.left.forward`) of
/// the TOML item at byte `at` of `text`: the last table header before it
/// (an array of tables counted), the inline tables it is in, and its key.
fn key_path(text: &str, at: usize) -> String {
    let at = at.min(text.len());
    let start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let mut header = String::new();
    let mut arrays: Vec<(String, usize)> = Vec::new();
    let mut keyed: Option<(usize, Vec<String>)> = None;
    for (offset, line) in line_starts(text).take_while(|&(o, _)| o <= start) {
        let t = line.trim_start();
        if let Some(name) = t.strip_prefix("[[").and_then(|r| r.split(']').next()) {
            let name = name.trim().to_owned();
            let n = match arrays.iter_mut().find(|(a, _)| *a == name) {
                Some((_, n)) => {
                    *n += 1;
                    *n
                }
                None => {
                    arrays.push((name.clone(), 0));
                    0
                }
            };
            header = format!("{name}[{n}]");
            keyed = None;
        } else if let Some(name) = t.strip_prefix('[').and_then(|r| r.split(']').next()) {
            header = name.trim().to_owned();
            keyed = None;
        } else {
            let upto = if offset == start {
                at - start
            } else {
                line.len()
            };
            let keys = keys_before(&line[..upto.min(line.len())]);
            if !keys.is_empty() {
                keyed = Some((offset, keys));
            }
        }
    }
    let mut path: Vec<String> = Vec::new();
    if !header.is_empty() {
        path.push(header);
    }
    // The item's own line, or (inside a value spanning lines) the last key before it.
    if let Some((_, keys)) = keyed {
        path.extend(keys);
    }
    path.join(".")
}

/// Each line of `text` with its byte offset.
fn line_starts(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut offset = 0;
    text.split('\n').map(move |line| {
        let at = offset;
        offset += line.len() + 1;
        (at, line)
    })
}

/// The keys open at the end of `line`: those of the inline tables not yet
/// closed, then the key whose value it is in (strings and comments skipped).
fn keys_before(line: &str) -> Vec<String> {
    let mut open: Vec<String> = Vec::new();
    let (mut word, mut current) = (String::new(), None::<String>);
    let mut chars = line.chars();
    while let Some(c) = chars.next() {
        match c {
            '"' | '\'' => {
                for d in chars.by_ref() {
                    if d == c {
                        break;
                    }
                }
            }
            '#' => break,
            '=' => current = Some(std::mem::take(&mut word)),
            '{' => {
                if let Some(k) = current.take() {
                    open.push(k);
                }
                word.clear();
            }
            '}' => {
                open.pop();
                current = None;
                word.clear();
            }
            ',' => {
                current = None;
                word.clear();
            }
            c if c.is_alphanumeric() || c == '_' || c == '-' || c == '.' => word.push(c),
            _ => {
                if !word.is_empty() && current.is_none() {
                    // A bare key ends at the space before `=`.
                    continue;
                }
                word.clear();
            }
        }
    }
    open.extend(current);
    open
}

/// A message with its line breaks folded into "; ".
fn one_line(message: &str) -> String {
    message.trim_end().replace('\n', "; ")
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
        return Err(bad(
            field,
            format!(
                "has {} angles: use 1 to {MAX_ANGLES} ([0] turns tilt off)",
                angles.len()
            ),
        ));
    }
    for &a in angles {
        range(field, a, -90, 90)?;
    }
    if angles.windows(2).any(|w| w[0] >= w[1]) {
        return Err(bad(
            field,
            format!("{angles:?} must increase, each angle once"),
        ));
    }
    Ok(())
}
