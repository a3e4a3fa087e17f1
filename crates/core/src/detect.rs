//! The per-frame detector: gray frame in, detection out, over caller storage.
//!
//! A [`Detector`] borrows a binary frame buffer and a `u32` scratch slice sized
//! once for the largest frame it will see; every call to [`Detector::detect`]
//! reuses them, so a loop over frames allocates nothing.

use crate::fused::{self, majority};
use crate::median::check_kernel;
use crate::scan::{self, scan, Detection, Mode, Target};
use crate::{Error, Frame, FrameMut};

/// Detection parameters for one frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Config {
    /// Median window side (odd, 1..=255).
    pub median: usize,
    /// A negated filtered pixel at or above this value is "bright" (object).
    pub bright: u8,
    /// The object is reported only when its count exceeds this.
    pub min_count: u32,
    /// Which window position is reported.
    pub mode: Mode,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            median: 5,
            bright: 160,
            min_count: 0,
            mode: Mode::Best,
        }
    }
}

/// Median → negate → threshold → scan, over borrowed storage.
#[derive(Debug)]
pub struct Detector<'s> {
    binary: &'s mut [u8],
    sums: &'s mut [u32],
    max_width: usize,
    max_height: usize,
    last: (usize, usize),
}

impl<'s> Detector<'s> {
    /// Bytes of binary-frame storage for frames up to `max_width`×`max_height`.
    pub const fn binary_len(max_width: usize, max_height: usize) -> usize {
        max_width * max_height
    }

    /// `u32` scratch for frames up to `max_width` pixels wide.
    pub const fn sums_len(max_width: usize) -> usize {
        let (a, b) = (fused::scratch_len(max_width), scan::scratch_len(max_width));
        if a > b {
            a
        } else {
            b
        }
    }

    /// A detector for frames up to `max_width`×`max_height` over the given storage.
    pub fn new(
        binary: &'s mut [u8],
        sums: &'s mut [u32],
        max_width: usize,
        max_height: usize,
    ) -> Result<Self, Error> {
        FrameMut::packed(binary, max_width, max_height)?;
        let needed = Self::sums_len(max_width);
        if sums.len() < needed {
            return Err(Error::ScratchTooSmall {
                needed,
                got: sums.len(),
            });
        }
        Ok(Detector {
            binary,
            sums,
            max_width,
            max_height,
            last: (max_width, max_height),
        })
    }

    /// Finds `target` in `gray`; `Ok(None)` when nothing beats `config.min_count`.
    ///
    /// Uses the fused front end ([`majority`]), about 10 ops per pixel for any
    /// median size, then [`scan()`].
    pub fn detect(
        &mut self,
        gray: &Frame<'_>,
        config: &Config,
        target: &Target<'_>,
    ) -> Result<Option<Detection>, Error> {
        check_kernel(config.median)?;
        let (w, h) = (gray.width(), gray.height());
        if w > self.max_width || h > self.max_height {
            return Err(Error::SizeMismatch {
                src: (w, h),
                dst: (self.max_width, self.max_height),
            });
        }
        let mut binary = FrameMut::packed(&mut self.binary[..w * h], w, h)?;
        majority(gray, &mut binary, config.median, config.bright, self.sums)?;
        self.last = (w, h);
        scan(
            &binary.as_frame(),
            1,
            target,
            config.min_count,
            config.mode,
            self.sums,
        )
    }

    /// The binary image (1 = bright) of the last frame passed to [`Detector::detect`].
    pub fn binary(&self) -> Result<Frame<'_>, Error> {
        let (w, h) = self.last;
        Frame::packed(&self.binary[..w * h], w, h)
    }
}
