//! What can go wrong driving the motors, in words a person can act on.

use std::fmt;
use std::path::PathBuf;

use crate::failsafe::Trip;

/// A motor backend or fail-safe error.
#[derive(Debug)]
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
        reason: String,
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
        reason: String,
    },
    /// Writing the line levels failed.
    Write(String),
    /// The fail-safe has stopped the motors for good; no command is accepted.
    Stopped(Trip),
    /// Starting the fail-safe's threads or signal handling failed.
    FailSafe(String),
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
            DriveError::OpenChip { path, reason } => write!(
                f,
                "cannot open GPIO chip {}: {reason} (is the user in the chip's group? see deploy/)",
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
            DriveError::Request { chip, reason } => {
                write!(f, "cannot request lines on {}: {reason}", chip.display())
            }
            DriveError::Write(reason) => write!(f, "cannot set the motor lines: {reason}"),
            DriveError::Stopped(trip) => write!(f, "motors are stopped for good: {trip}"),
            DriveError::FailSafe(reason) => write!(f, "cannot start the motor fail-safe: {reason}"),
        }
    }
}

impl std::error::Error for DriveError {}
