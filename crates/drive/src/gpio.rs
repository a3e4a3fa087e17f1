//! The real backend: an H-bridge on the kernel's GPIO character device, through
//! `gpio-cdev` (v1 ABI).
//!
//! All lines are requested in one handle, as outputs already at their STOP
//! levels (the request's default values), with consumer label `homing`. The
//! handle lives as long as [`GpioMotors`]: dropping it would release the lines
//! silently, so the backend owns it and writes STOP before releasing it.

use std::path::{Path, PathBuf};

use gpio_cdev::{Chip, LineRequestFlags, MultiLineHandle};
use nix::errno::Errno;

use crate::wiring::Wiring;
use crate::{Command, DriveError, Motors};

/// The consumer label the kernel shows for our lines (`gpioinfo`).
pub const CONSUMER: &str = "homing";

/// Two wheels on GPIO lines of one chip.
#[derive(Debug)]
pub struct GpioMotors {
    handle: MultiLineHandle,
    wiring: Wiring,
    chip: PathBuf,
}

impl GpioMotors {
    /// Requests the wiring's lines on `chip` (a path like `/dev/gpiochip0`, a chip
    /// name like `gpiochip0`, or a chip label), all at the STOP level.
    pub fn open(chip: &str, wiring: Wiring) -> Result<Self, DriveError> {
        if let Some(offset) = wiring.duplicate() {
            return Err(DriveError::DuplicateLine(offset));
        }
        let mut chip = find_chip(chip)?;
        let path = chip.path().to_path_buf();
        let offsets: Vec<u32> = wiring.lines().map(|l| l.offset).collect();
        for &offset in &offsets {
            if offset >= chip.num_lines() {
                return Err(DriveError::LineOutOfRange {
                    offset,
                    chip: path,
                    lines: chip.num_lines(),
                });
            }
            let info = chip
                .get_line(offset)
                .and_then(|line| line.info())
                .map_err(|e| request_error(e, &path, offset))?;
            // Not `is_used()`: gpio-cdev 0.6 counts any flag as use, so a line
            // left an output by its last user (homing's own last run
            // included) would read busy; the kernel's "used" is the KERNEL flag.
            if info.is_kernel() {
                return Err(DriveError::LineBusy {
                    offset,
                    chip: path,
                    consumer: info.consumer().map(str::to_owned),
                });
            }
        }
        let stop = wiring.levels(Command::Stop);
        let handle = chip
            .get_lines(&offsets)
            .and_then(|lines| lines.request(LineRequestFlags::OUTPUT, stop.as_slice(), CONSUMER))
            .map_err(|e| request_error(e, &path, offsets[0]))?;
        Ok(GpioMotors {
            handle,
            wiring,
            chip: path,
        })
    }

    /// The chip's device path.
    pub fn chip(&self) -> &Path {
        &self.chip
    }
}

impl Motors for GpioMotors {
    fn apply(&self, command: Command) -> Result<(), DriveError> {
        self.handle
            .set_values(self.wiring.levels(command).as_slice())
            .map_err(|e| DriveError::Write {
                device: self.chip.clone(),
                error: std::io::Error::other(e),
            })
    }
}

impl Drop for GpioMotors {
    fn drop(&mut self) {
        // The handle is released right after; write STOP while it is still ours.
        let _ = self.stop();
    }
}

/// The chip named by `spec`: a path, a kernel name (`gpiochip0`) or a label.
fn find_chip(spec: &str) -> Result<Chip, DriveError> {
    if spec.contains('/') {
        return Chip::new(spec).map_err(|e| match io_kind(&e) {
            Some(std::io::ErrorKind::NotFound) => DriveError::ChipNotFound {
                chip: spec.to_owned(),
                available: available(),
            },
            _ => DriveError::OpenChip {
                path: spec.into(),
                error: e,
            },
        });
    }
    for chip in gpio_cdev::chips().into_iter().flatten().flatten() {
        if chip.name() == spec || chip.label() == spec {
            return Ok(chip);
        }
    }
    Err(DriveError::ChipNotFound {
        chip: spec.to_owned(),
        available: available(),
    })
}

/// `"/dev/gpiochipN (label)"` for every chip that opens.
fn available() -> Vec<String> {
    let mut chips: Vec<String> = gpio_cdev::chips()
        .into_iter()
        .flatten()
        .flatten()
        .map(|c| format!("{} ({})", c.path().display(), c.label()))
        .collect();
    chips.sort();
    chips
}

/// Maps a failed line-info or line-request ioctl to what it means.
fn request_error(e: gpio_cdev::Error, chip: &Path, offset: u32) -> DriveError {
    let chip = chip.to_path_buf();
    match errno(&e) {
        Some(Errno::EBUSY) => DriveError::LineBusy {
            offset,
            chip,
            consumer: None,
        },
        // Without CONFIG_GPIO_CDEV_V1 the v1 ioctls fall through to -EINVAL.
        Some(Errno::EINVAL) | Some(Errno::ENOTTY) => DriveError::NoV1Abi { chip },
        _ => DriveError::Request { chip, error: e },
    }
}

/// The errno inside a gpio-cdev error, if it carries one.
fn errno(e: &gpio_cdev::Error) -> Option<Errno> {
    let source = std::error::Error::source(e)?;
    if let Some(errno) = source.downcast_ref::<Errno>() {
        return Some(*errno);
    }
    let io = source.downcast_ref::<std::io::Error>()?;
    io.raw_os_error().map(Errno::from_i32)
}

/// The I/O error kind inside a gpio-cdev error, if it is one.
fn io_kind(e: &gpio_cdev::Error) -> Option<std::io::ErrorKind> {
    std::error::Error::source(e)?
        .downcast_ref::<std::io::Error>()
        .map(std::io::Error::kind)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn os_error(errno: Errno) -> gpio_cdev::Error {
        std::io::Error::from_raw_os_error(errno as i32).into()
    }

    #[test]
    fn kernel_errors_map_to_what_they_mean() {
        let chip = Path::new("/dev/gpiochip3");
        let busy = request_error(os_error(Errno::EBUSY), chip, 5);
        assert!(
            matches!(busy, DriveError::LineBusy { offset: 5, .. }),
            "{busy}"
        );
        assert!(busy
            .to_string()
            .contains("line 5 of /dev/gpiochip3 is busy"));
        let v1 = request_error(os_error(Errno::EINVAL), chip, 5);
        assert!(v1.to_string().contains("CONFIG_GPIO_CDEV_V1"), "{v1}");
        let other = request_error(os_error(Errno::EACCES), chip, 5);
        assert!(matches!(other, DriveError::Request { .. }), "{other}");
    }

    #[test]
    fn a_missing_chip_path_is_not_found() {
        let e = GpioMotors::open(
            "/dev/no-such-gpiochip",
            Wiring {
                left: crate::wiring::WheelLines {
                    forward: crate::Line::high(0),
                    back: crate::Line::high(1),
                    enable: None,
                },
                right: crate::wiring::WheelLines {
                    forward: crate::Line::high(2),
                    back: crate::Line::high(3),
                    enable: None,
                },
            },
        )
        .unwrap_err();
        assert!(matches!(e, DriveError::ChipNotFound { .. }), "{e}");
    }
}
