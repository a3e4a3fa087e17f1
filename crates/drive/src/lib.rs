//! # homing-drive
//!
//! Motor outputs for the homing robot: core's [`Command`] becomes line levels
//! on an H-bridge (two direction lines and an optional enable line per wheel).
//!
//! | module | what it does |
//! |---|---|
//! | [`config`] | the `[motors]` config section and opening its backend |
//! | [`wiring`] | which GPIO line is which, and the command → line-level table |
//! | [`gpio`] | the real backend: the kernel's GPIO character device (`gpio-cdev`) |
//! | [`dry_run`] | the dry-run backend: prints each command change |
//! | [`record`] | the recording backend, for tests and the simulator |
//! | [`failsafe`] | stops the motors on signals, panics, a stale command (deadman) or a fault |
//!
//! Every backend implements [`Motors`] with `&self` methods and is `Sync`, so the
//! fail-safe's watchdog, signal thread and panic hook can write STOP while the
//! robot loop holds its own reference.

pub mod config;
pub mod dry_run;
pub mod error;
pub mod failsafe;
pub mod gpio;
pub mod record;
pub mod wiring;

pub use config::MotorsConfig;
pub use dry_run::DryRun;
pub use error::{DriveError, ErrorKind};
pub use failsafe::{FailSafe, Trip};
pub use gpio::GpioMotors;
pub use homing_core::Command;
pub use record::{Recorder, Recording};
pub use wiring::{Line, Wheel, Wiring};

/// Something that drives the two wheels.
pub trait Motors: Send + Sync {
    /// Puts the motors into the state `command` asks for, at once.
    fn apply(&self, command: Command) -> Result<(), DriveError>;

    /// Stops both wheels (all lines at their STOP level).
    fn stop(&self) -> Result<(), DriveError> {
        self.apply(Command::Stop)
    }
}
