//! Scenario files (TOML) and the built-in scenarios.
//!
//! Conventions: metres; at heading 0 the robot looks along +x and +y is to
//! its left; angles in degrees, counter-clockwise; `shade` is a gray level
//! (0–255) before noise and lighting.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::config::ConfigError;

/// `[camera]`: the simulated camera on the robot.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Camera {
    /// Frame width, pixels (16 to 4096).
    pub width: usize,
    /// Frame height, pixels (16 to 4096).
    pub height: usize,
    /// Horizontal field of view, degrees (10 to 170).
    pub fov_deg: f64,
    /// Frames per simulated second (1 to 240).
    pub fps: f64,
    /// Height of the lens above the floor, metres.
    pub height_m: f64,
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            width: 640,
            height: 480,
            fov_deg: 60.0,
            fps: 30.0,
            height_m: 0.25,
        }
    }
}

/// `[robot]`: where the robot starts and how it moves.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Robot {
    /// Start x, metres.
    pub x: f64,
    /// Start y, metres.
    pub y: f64,
    /// Start heading, degrees.
    pub heading_deg: f64,
    /// Wheel speed, m/s: straight ahead at this, half of it on a turn.
    pub speed_mps: f64,
    /// Spin rate on the spot, degrees per second (half of it on a turn).
    pub turn_dps: f64,
}

impl Default for Robot {
    fn default() -> Self {
        Robot {
            x: 0.0,
            y: 0.0,
            heading_deg: 0.0,
            speed_mps: 0.3,
            turn_dps: 60.0,
        }
    }
}

/// `[object]`: what the robot homes on.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Object {
    /// Centre x, metres.
    pub x: f64,
    /// Centre y, metres.
    pub y: f64,
    /// A disc of this radius, metres (when no mask is given).
    #[serde(default = "default_radius")]
    pub radius_m: f64,
    /// Gray level before noise.
    #[serde(default = "default_shade")]
    pub shade: u8,
    /// A mask image (pixels ≥ 128 are the object), relative to the scenario file.
    pub mask: Option<PathBuf>,
    /// The mask's height, metres.
    pub size_m: Option<f64>,
    /// Rotation in the image plane, degrees counter-clockwise.
    #[serde(default)]
    pub tilt_deg: f64,
    /// Waypoints `[[x, y], ...]` travelled at `speed_mps`; the object stays at the last.
    #[serde(default)]
    pub path: Vec<[f64; 2]>,
    /// Speed along the path, m/s.
    #[serde(default)]
    pub speed_mps: f64,
}

fn default_radius() -> f64 {
    0.2
}

fn default_shade() -> u8 {
    30
}

/// One `[[distractor]]`: a dark disc that is not the object.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Distractor {
    /// Centre x, metres.
    pub x: f64,
    /// Centre y, metres.
    pub y: f64,
    /// Radius, metres.
    pub radius_m: f64,
    /// Gray level before noise.
    #[serde(default = "default_shade")]
    pub shade: u8,
}

/// `[noise]`: sensor noise.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Noise {
    /// Gaussian noise's standard deviation, gray levels (0 to 100).
    pub gaussian_sigma: f64,
    /// Fraction of pixels replaced by 0 or 255 (0 to 1).
    pub salt_pepper: f64,
}

impl Default for Noise {
    fn default() -> Self {
        Noise {
            gaussian_sigma: 4.0,
            salt_pepper: 0.0,
        }
    }
}

/// `[light]`: the lighting gain, linear from the first to the last frame of the budget.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Light {
    /// Gain at frame 0 (0.05 to 4).
    pub gain_start: f64,
    /// Gain at the end of the frame budget (0.05 to 4).
    pub gain_end: f64,
}

impl Default for Light {
    fn default() -> Self {
        Light {
            gain_start: 1.0,
            gain_end: 1.0,
        }
    }
}

/// A whole scenario file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Its name, as in `homing sim --scenario NAME` and the results table.
    pub name: String,
    /// The frame budget: the robot must arrive within it.
    pub frames: u64,
    /// Seed of the noise; the same seed gives the same run.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// `[camera]`.
    #[serde(default)]
    pub camera: Camera,
    /// `[robot]`.
    #[serde(default)]
    pub robot: Robot,
    /// `[object]`.
    pub object: Object,
    /// `[[distractor]]`s.
    #[serde(default)]
    pub distractor: Vec<Distractor>,
    /// `[noise]`.
    #[serde(default)]
    pub noise: Noise,
    /// `[light]`.
    #[serde(default)]
    pub light: Light,
    /// Where relative paths in the file start (the file's folder); empty for built-ins.
    #[serde(skip)]
    pub dir: PathBuf,
}

fn default_seed() -> u64 {
    1
}

/// Most frames a scenario may budget.
pub const MAX_FRAMES: u64 = 100_000_000;

/// The built-in scenarios: (name, file text).
pub const BUILT_IN: [(&str, &str); 8] = [
    ("straight", include_str!("../../scenarios/straight.toml")),
    ("side", include_str!("../../scenarios/side.toml")),
    (
        "distractors",
        include_str!("../../scenarios/distractors.toml"),
    ),
    ("noise", include_str!("../../scenarios/noise.toml")),
    ("moving", include_str!("../../scenarios/moving.toml")),
    ("tilted", include_str!("../../scenarios/tilted.toml")),
    ("lighting", include_str!("../../scenarios/lighting.toml")),
    ("behind", include_str!("../../scenarios/behind.toml")),
];

/// The mask images the built-in scenarios use: (file name, PNG bytes).
pub const BUILT_IN_MASKS: [(&str, &[u8]); 1] =
    [("bar.png", include_bytes!("../../scenarios/bar.png"))];

/// The scenario `homing sim` runs when none is named.
pub const DEFAULT: &str = "straight";

fn bad(field: &str, problem: String) -> ConfigError {
    ConfigError::new(field, problem)
}

fn within(field: &str, v: f64, lo: f64, hi: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(bad(field, format!("{v} is out of range: use {lo} to {hi}")))
    }
}

impl Scenario {
    /// A built-in scenario by name.
    pub fn built_in(name: &str) -> Option<Scenario> {
        let (_, text) = BUILT_IN.iter().find(|(n, _)| *n == name)?;
        Some(Scenario::parse(text).expect("the built-in scenarios are valid"))
    }

    /// Reads and checks a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, ConfigError> {
        let in_file = |mut e: ConfigError| {
            e.file = Some(path.to_path_buf());
            e
        };
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError::unreadable(path, &e))?;
        let mut s = Scenario::parse(&text).map_err(in_file)?;
        s.dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
        Ok(s)
    }

    /// Parses and checks scenario text.
    pub fn parse(text: &str) -> Result<Scenario, ConfigError> {
        let s: Scenario = crate::config::from_toml(text)?;
        s.check()?;
        Ok(s)
    }

    /// Checks every value against its range.
    pub fn check(&self) -> Result<(), ConfigError> {
        if self.name.trim().is_empty() {
            return Err(bad("name", "is empty".into()));
        }
        if self.frames == 0 || self.frames > MAX_FRAMES {
            return Err(bad(
                "frames",
                format!("{} is out of range: use 1 to {MAX_FRAMES}", self.frames),
            ));
        }
        let c = &self.camera;
        for (field, v) in [("camera.width", c.width), ("camera.height", c.height)] {
            if !(16..=4096).contains(&v) {
                return Err(bad(field, format!("{v} is out of range: use 16 to 4096")));
            }
        }
        within("camera.fov_deg", c.fov_deg, 10.0, 170.0)?;
        within("camera.fps", c.fps, 1.0, 240.0)?;
        within("camera.height_m", c.height_m, 0.01, 10.0)?;
        let r = &self.robot;
        for (field, v) in [("robot.x", r.x), ("robot.y", r.y)] {
            within(field, v, -100.0, 100.0)?;
        }
        within("robot.heading_deg", r.heading_deg, -3600.0, 3600.0)?;
        within("robot.speed_mps", r.speed_mps, 0.0, 10.0)?;
        within("robot.turn_dps", r.turn_dps, 0.0, 3600.0)?;
        let o = &self.object;
        within("object.x", o.x, -100.0, 100.0)?;
        within("object.y", o.y, -100.0, 100.0)?;
        within("object.radius_m", o.radius_m, 0.01, 10.0)?;
        within("object.tilt_deg", o.tilt_deg, -180.0, 180.0)?;
        within("object.speed_mps", o.speed_mps, 0.0, 10.0)?;
        match (&o.mask, o.size_m) {
            (Some(_), Some(size)) => within("object.size_m", size, 0.01, 10.0)?,
            (Some(_), None) => {
                return Err(bad(
                    "object.size_m",
                    "is missing: a mask needs its height in metres".into(),
                ))
            }
            (None, Some(_)) => {
                return Err(bad(
                    "object.size_m",
                    "is only for a mask: a disc has radius_m".into(),
                ))
            }
            (None, None) => {}
        }
        for (i, p) in o.path.iter().enumerate() {
            within(&format!("object.path[{i}]"), p[0], -100.0, 100.0)?;
            within(&format!("object.path[{i}]"), p[1], -100.0, 100.0)?;
        }
        for (i, d) in self.distractor.iter().enumerate() {
            within(&format!("distractor[{i}].x"), d.x, -100.0, 100.0)?;
            within(&format!("distractor[{i}].y"), d.y, -100.0, 100.0)?;
            within(&format!("distractor[{i}].radius_m"), d.radius_m, 0.01, 10.0)?;
        }
        within(
            "noise.gaussian_sigma",
            self.noise.gaussian_sigma,
            0.0,
            100.0,
        )?;
        within("noise.salt_pepper", self.noise.salt_pepper, 0.0, 1.0)?;
        within("light.gain_start", self.light.gain_start, 0.05, 4.0)?;
        within("light.gain_end", self.light.gain_end, 0.05, 4.0)?;
        Ok(())
    }

    /// The object's mask image bytes or path, if it has one: a built-in
    /// scenario's masks are inside the binary.
    pub fn mask_source(&self) -> Option<MaskSource> {
        let mask = self.object.mask.as_ref()?;
        if self.dir.as_os_str().is_empty() {
            if let Some((_, png)) = BUILT_IN_MASKS.iter().find(|(n, _)| Path::new(n) == mask) {
                return Some(MaskSource::Bytes(png));
            }
        }
        Some(MaskSource::File(self.dir.join(mask)))
    }
}

/// Where a mask image comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum MaskSource {
    /// A built-in image.
    Bytes(&'static [u8]),
    /// A file.
    File(PathBuf),
}
