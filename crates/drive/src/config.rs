//! The `[motors]` section of the robot's config file, and opening its backend.

use std::io::Write;
use std::time::Duration;

use serde::Deserialize;

use crate::wiring::{WheelLines, Wiring};
use crate::{DriveError, DryRun, GpioMotors, Motors};

/// Which backend drives the motors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Backend {
    /// GPIO lines through the kernel's character device.
    #[default]
    Gpio,
    /// No hardware: log each command change.
    DryRun,
}

/// `[motors]`: backend, chip, deadman timeout and the wiring of both wheels.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorsConfig {
    /// `"gpio"` (default) or `"dry-run"`.
    #[serde(default)]
    pub backend: Backend,
    /// GPIO chip: a path (`/dev/gpiochip0`), a name (`gpiochip0`) or a label.
    pub chip: String,
    /// Deadman timeout in milliseconds (default 300): STOP when no command is newer.
    #[serde(default = "default_deadman_ms")]
    pub deadman_ms: u64,
    /// The left wheel's lines.
    pub left: WheelLines,
    /// The right wheel's lines.
    pub right: WheelLines,
}

fn default_deadman_ms() -> u64 {
    crate::failsafe::DEFAULT_DEADMAN.as_millis() as u64
}

impl MotorsConfig {
    /// Both wheels' lines.
    pub fn wiring(&self) -> Wiring {
        Wiring {
            left: self.left,
            right: self.right,
        }
    }

    /// The deadman timeout.
    pub fn deadman(&self) -> Duration {
        Duration::from_millis(self.deadman_ms)
    }

    /// Opens the configured backend (the dry-run one if `dry_run`), logging to `log`.
    pub fn open(
        &self,
        dry_run: bool,
        log: Box<dyn Write + Send>,
    ) -> Result<Box<dyn Motors>, DriveError> {
        if let Some(offset) = self.wiring().duplicate() {
            return Err(DriveError::DuplicateLine(offset));
        }
        if dry_run || self.backend == Backend::DryRun {
            return Ok(Box::new(DryRun::new(log)));
        }
        Ok(Box::new(GpioMotors::open(&self.chip, self.wiring())?))
    }
}
