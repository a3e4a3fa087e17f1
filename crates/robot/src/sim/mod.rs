//! The simulator: a [`World`] shared by a frame source (its camera, which
//! renders the robot's view) and a motor backend (its wheels), so the very
//! loop that drives a real robot drives the simulated one.
//!
//! Each frame the camera advances the world by one frame period of
//! simulated time (the wheels doing what the last command said), then
//! renders it. Simulated time runs as fast as the loop does.

mod plot;
mod run;
pub mod scenario;
pub mod world;

use std::path::Path;
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::Duration;

use homing_capture::{CaptureError, Captured, Corruption, FrameInfo, FrameSource};
use homing_core::Command;
use homing_drive::{DriveError, Motors};

pub use plot::{draw, trajectory, Map};
pub use run::{simulate, Extras, SimError, SimResult};
pub use scenario::{MaskSource, Scenario};
pub use world::{Pose, World};

use crate::config::ConfigError;
use crate::target::Shape;

/// The deadman time of simulated motors: long, because simulated wheels
/// cannot run away, and a slow machine must not stop them between frames.
pub const DEADMAN: Duration = Duration::from_secs(10);

/// A world with its camera and wheels.
#[derive(Clone)]
pub struct Sim {
    world: Arc<Mutex<World>>,
}

/// The simulated camera: a [`FrameSource`].
pub struct SimCamera {
    world: Arc<Mutex<World>>,
    started: bool,
}

/// The simulated wheels: a [`Motors`] backend.
pub struct SimMotors {
    world: Arc<Mutex<World>>,
}

fn lock(world: &Mutex<World>) -> MutexGuard<'_, World> {
    world.lock().unwrap_or_else(PoisonError::into_inner)
}

impl Sim {
    /// The world of `scenario`, its object's mask read (a missing or bad
    /// mask image is an error naming it).
    pub fn new(scenario: Scenario) -> Result<Self, ConfigError> {
        let mask = match scenario.mask_source() {
            None => None,
            Some(source) => Some(load_mask(&source)?),
        };
        Ok(Sim {
            world: Arc::new(Mutex::new(World::new(scenario, mask))),
        })
    }

    /// The camera.
    pub fn camera(&self) -> SimCamera {
        SimCamera {
            world: self.world.clone(),
            started: false,
        }
    }

    /// The wheels.
    pub fn motors(&self) -> SimMotors {
        SimMotors {
            world: self.world.clone(),
        }
    }

    /// The world, locked.
    pub fn world(&self) -> MutexGuard<'_, World> {
        lock(&self.world)
    }

    /// The top-down map now, as PNG bytes (the world is locked only to copy
    /// what the map shows).
    pub fn map_png(&self) -> Vec<u8> {
        let map = Map::of(&self.world());
        let img = draw(&map);
        let mut png = Vec::new();
        // Encoding into memory cannot fail for an RGB image. The PNG encoder
        // alone, not `write_to`'s every format, for the robot binary's size.
        let _ = image::ImageEncoder::write_image(
            image::codecs::png::PngEncoder::new(&mut png),
            img.as_raw(),
            img.width(),
            img.height(),
            image::ExtendedColorType::Rgb8,
        );
        png
    }

    /// The object's shape as a target (`None` for a disc: the default window).
    pub fn target(&self) -> Result<Option<Shape>, ConfigError> {
        let world = self.world();
        match world.scenario().mask_source() {
            None => Ok(None),
            Some(source) => load_mask(&source).map(Some),
        }
    }
}

/// Reads a scenario's mask image as a [`Shape`].
pub fn load_mask(source: &MaskSource) -> Result<Shape, ConfigError> {
    let named = |mut e: ConfigError| {
        e.field = "object.mask".into();
        e
    };
    match source {
        MaskSource::Bytes(png) => Shape::from_bytes(png, "built-in mask").map_err(named),
        MaskSource::File(path) => Shape::load(path).map_err(named),
    }
}

impl FrameSource for SimCamera {
    fn next_frame<'b>(&mut self, buf: &'b mut Vec<u8>) -> Result<Captured<'b>, CaptureError> {
        let mut world = lock(&self.world);
        if self.started {
            world.step();
        }
        self.started = true;
        let (w, h) = (
            world.scenario().camera.width,
            world.scenario().camera.height,
        );
        if buf.len() < w * h {
            buf.resize(w * h, 0);
        }
        world.render(buf);
        let info = FrameInfo {
            sequence: world.frame(),
            timestamp: world.time(),
            dropped: 0,
            width: w,
            height: h,
        };
        Captured::new(buf, info).map_err(|e| CaptureError::Corrupt {
            path: "simulator".into(),
            frame: Some(info.sequence),
            cause: Corruption::Pixels(e),
        })
    }
}

impl Motors for SimMotors {
    fn apply(&self, command: Command) -> Result<(), DriveError> {
        lock(&self.world).drive(command);
        Ok(())
    }
}

/// Reads a scenario by name (a built-in) or file path.
pub fn scenario(name_or_path: &str) -> Result<Scenario, ConfigError> {
    if let Some(s) = Scenario::built_in(name_or_path) {
        return Ok(s);
    }
    let path = Path::new(name_or_path);
    if path.extension().is_some() || path.exists() {
        return Scenario::load(path);
    }
    Err(ConfigError::new(
        "--scenario",
        format!(
            "{name_or_path:?} is neither a scenario file nor a built-in scenario ({}, or all)",
            scenario::BUILT_IN.map(|(n, _)| n).join(", ")
        ),
    ))
}
