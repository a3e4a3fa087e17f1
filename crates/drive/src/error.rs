//! What can go wrong driving the motors, in words a person can act on, and
//! what a loop can do about it ([`DriveError::kind`]).

use std::fmt;
use std::io;
use std::path::PathBuf;

use crate::failsafe::Trip;

/// What a robot loop can do about a [`DriveError`], whatever the backend.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// Opening or configuring the motors failed before anything was driven: fix the config or the wiring.
    Setup,
    /// A hardware write failed while driving (the fail-safe has tripped on it).
    Write,
    /// The fail-safe has tripped: no command is accepted; see the [`Trip`].
    Stopped,
}

/// The part of starting the fail-safe that failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum FailSafeStep {
    /// Spawning the deadman watchdog thread.
    Watchdog,
    /// Registering the signal handlers.
    Signals,
    /// Spawning the thread that receives the signals.
    SignalThread,
}

impl fmt::Display for FailSafeStep {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FailSafeStep::Watchdog => "cannot start the watchdog thread",
            FailSafeStep::Signals => "cannot handle signals",
            FailSafeStep::SignalThread => "cannot start the signal thread",
        })
    }
}

/// A motor backend or fail-safe error.
#[derive(Debug)]
#[non_exhaustive]
pub enum DriveError {
    /// No GPIO chip has this path, name or label.
    ChipNotFound {
        /// The chip as configured.
        chip: String,
        /// The chips that do exist (`/dev/gpiochipN (label)`).
        available: Vec<String>,
    },
    /// Opening the chip failed for another reason (permissions, not a GPIO chip).
    OpenChip {
        /// The chip's device path.
        path: PathBuf,
        /// Why, from the kernel.
        error: gpio_cdev::Error,
    },
    /// A configured line offset does not exist on the chip.
    LineOutOfRange {
        /// Line offset as configured.
        offset: u32,
        /// The chip's path.
        chip: PathBuf,
        /// How many lines the chip has.
        lines: u32,
    },
    /// The same line is configured twice.
    DuplicateLine(u32),
    /// Another consumer holds the line.
    LineBusy {
        /// Line offset.
        offset: u32,
        /// The chip's path.
        chip: PathBuf,
        /// Who holds it, as the kernel names it (if it does).
        consumer: Option<String>,
    },
    /// The kernel refused the v1 GPIO character-device request.
    NoV1Abi {
        /// The chip's path.
        chip: PathBuf,
    },
    /// Requesting the lines failed for another reason.
    Request {
        /// The chip's path.
        chip: PathBuf,
        /// Why, from the kernel.
        error: gpio_cdev::Error,
    },
    /// Writing the motor outputs failed.
    Write {
        /// The device written to (the GPIO chip's path).
        device: PathBuf,
        /// Why, from the kernel.
        error: io::Error,
    },
    /// The fail-safe has stopped the motors for good; no command is accepted.
    Stopped(Trip),
    /// The fail-safe was given a deadman timeout of 0.
    ZeroDeadman,
    /// Starting the fail-safe's threads or signal handling failed.
    FailSafe {
        /// What was being started.
        step: FailSafeStep,
        /// Why, from the system.
        error: io::Error,
    },
}

impl DriveError {
    /// What a loop can do about this error.
    pub fn kind(&self) -> ErrorKind {
        match self {
            DriveError::Write { .. } => ErrorKind::Write,
            DriveError::Stopped(_) => ErrorKind::Stopped,
            DriveError::ChipNotFound { .. }
            | DriveError::OpenChip { .. }
            | DriveError::LineOutOfRange { .. }
            | DriveError::DuplicateLine(_)
            | DriveError::LineBusy { .. }
            | DriveError::NoV1Abi { .. }
            | DriveError::Request { .. }
            | DriveError::ZeroDeadman
            | DriveError::FailSafe { .. } => ErrorKind::Setup,
        }
    }
}

impl fmt::Display for DriveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DriveError::ChipNotFound { chip, available } if available.is_empty() => write!(
                f,
                "GPIO chip {chip:?} not found, and there is no /dev/gpiochip* at all \
                 (is the GPIO driver loaded?)"
            ),
            DriveError::ChipNotFound { chip, available } => write!(
                f,
                "GPIO chip {chip:?} not found; the chips here are: {}",
                available.join(", ")
            ),
            DriveError::OpenChip { path, error } => write!(
                f,
                "cannot open GPIO chip {}: {error} (is the user in the chip's group? see deploy/)",
                path.display()
            ),
            DriveError::LineOutOfRange {
                offset,
                chip,
                lines,
            } => write!(
                f,
                "line {offset} is out of range: {} has lines 0 to {}",
                chip.display(),
                lines.saturating_sub(1)
            ),
            DriveError::DuplicateLine(offset) => {
                write!(f, "line {offset} is configured twice: each line drives one input")
            }
            DriveError::LineBusy {
                offset,
                chip,
                consumer: Some(c),
            } => write!(
                f,
                "line {offset} of {} is busy: {c:?} holds it (stop that program or choose another line)",
                chip.display()
            ),
            DriveError::LineBusy {
                offset,
                chip,
                consumer: None,
            } => write!(
                f,
                "line {offset} of {} is busy: another program or a kernel driver holds it",
                chip.display()
            ),
            DriveError::NoV1Abi { chip } => write!(
                f,
                "the kernel refused a v1 GPIO line request on {}: it may be built without \
                 CONFIG_GPIO_CDEV_V1, which homing needs",
                chip.display()
            ),
            DriveError::Request { chip, error } => {
                write!(f, "cannot request lines on {}: {error}", chip.display())
            }
            DriveError::Write { device, error } => write!(
                f,
                "cannot set the motor lines: {error} on {}",
                device.display()
            ),
            DriveError::Stopped(trip) => write!(f, "motors are stopped for good: {trip}"),
            DriveError::ZeroDeadman => write!(
                f,
                "cannot start the motor fail-safe: the deadman timeout must be above 0 ms"
            ),
            DriveError::FailSafe { step, error } => {
                write!(f, "cannot start the motor fail-safe: {step}: {error}")
            }
        }
    }
}

impl std::error::Error for DriveError {}
