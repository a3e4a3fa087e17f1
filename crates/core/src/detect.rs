//! The per-frame detector: gray frame in, detection out, over its own storage.
//!
//! A [`Detector`] is built once, for the largest frame it will see, from a
//! [`Config`] and a [`Target`] that it checks then: a detector that exists is
//! valid, and [`Detector::detect`] can only fail on a frame of the wrong size.
//! Its storage (the binary frame and the `u32` sums) is any `AsMut` buffer:
//! a `Vec` on the robot, a static array on a microcontroller. Every frame
//! reuses it, so a loop over frames allocates nothing.
//!
//! ```
//! use homing_core::{Config, Detector, FrameRef, TargetRef};
//!
//! // A 64×48 bright frame with a dark 12×12 square whose top-left is (30, 20).
//! let (w, h) = (64, 48);
//! let mut pixels = vec![200u8; w * h];
//! for y in 20..32 {
//!     pixels[y * w + 30..y * w + 42].fill(20);
//! }
//! let gray = FrameRef::packed(&pixels, w, h)?;
//!
//! let target = TargetRef::Box { width: 16, height: 16 };
//! let mut detector = Detector::new(
//!     vec![0u8; Detector::binary_len(w, h)],
//!     vec![0u32; Detector::sums_len(w)],
//!     (w, h),
//!     Config::default(),
//!     target,
//! )?;
//! let found = detector.detect(&gray)?.expect("the square is found");
//! // 144 pixels, less the 3 the 5×5 median rounds off each corner.
//! assert_eq!(found.count, 132);
//! assert_eq!((found.centroid_x, found.centroid_y), (35.5, 25.5));
//! # Ok::<(), homing_core::Error>(())
//! ```

use crate::fused::{self, majority_lit};
use crate::median::check_kernel;
use crate::scan::{self, scan_lit, Detection, Mode, Scan, Target};
use crate::{Error, FrameMut, FrameRef, Rect, Span};

/// How many bright pixels make an object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MinCount {
    /// More than this fraction of the target's area, in ‰ (500: half of it).
    Fraction(u16),
    /// More than this many pixels.
    Pixels(u32),
}

impl Default for MinCount {
    /// Half the target's area.
    fn default() -> Self {
        MinCount::Fraction(500)
    }
}

impl MinCount {
    /// The count an object must exceed for a target of `area` pixels.
    pub fn resolve(self, area: u32) -> u32 {
        match self {
            MinCount::Fraction(permille) => (area as u64 * permille as u64 / 1000) as u32,
            MinCount::Pixels(n) => n,
        }
    }
}

/// Detection parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Config {
    /// Median window side (odd, 1..=255).
    pub median: usize,
    /// A negated filtered pixel at or above this value is "bright" (object).
    pub bright: u8,
    /// The object is reported only when its count exceeds this.
    pub min_count: MinCount,
    /// Which window position is reported.
    pub mode: Mode,
}

impl Default for Config {
    /// Median 5, bright at 160, more than half the target's area, the best position.
    fn default() -> Self {
        Config {
            median: 5,
            bright: 160,
            min_count: MinCount::default(),
            mode: Mode::Best,
        }
    }
}

/// Median → negate → threshold → scan for one target, over storage `B`
/// (binary frame) and `S` (sums); the target's mask spans live in `M`.
#[derive(Debug)]
pub struct Detector<B, S, M> {
    binary: B,
    sums: S,
    max: (usize, usize),
    config: Config,
    min_count: u32,
    target: Target<M>,
    last: (usize, usize),
}

impl Detector<(), (), ()> {
    /// Bytes of binary-frame storage for frames up to `max_width`×`max_height`.
    pub const fn binary_len(max_width: usize, max_height: usize) -> usize {
        max_width.saturating_mul(max_height)
    }

    /// `u32` sums for frames up to `max_width` pixels wide.
    pub const fn sums_len(max_width: usize) -> usize {
        let (a, b) = (fused::scratch_len(max_width), scan::scratch_len(max_width));
        if a > b {
            a
        } else {
            b
        }
    }
}

impl<B, S, M> Detector<B, S, M>
where
    B: AsRef<[u8]> + AsMut<[u8]>,
    S: AsMut<[u32]>,
    M: AsRef<[Span]>,
{
    /// A detector for frames up to `max` = (width, height) over the given
    /// storage; checks the storage sizes ([`Detector::binary_len`],
    /// [`Detector::sums_len`]), the median size and that `target` fits `max`.
    pub fn new(
        mut binary: B,
        mut sums: S,
        max: (usize, usize),
        config: Config,
        target: Target<M>,
    ) -> Result<Self, Error> {
        FrameMut::packed(binary.as_mut(), max.0, max.1)?;
        let needed = Detector::sums_len(max.0);
        let got = sums.as_mut().len();
        if got < needed {
            return Err(Error::ScratchTooSmall { needed, got });
        }
        check_kernel(config.median)?;
        target.check_fits(max.0, max.1)?;
        Ok(Detector {
            binary,
            sums,
            max,
            config,
            min_count: config.min_count.resolve(target.area()),
            target,
            last: max,
        })
    }

    /// Finds the target in `gray`; `Ok(None)` when nothing beats the minimum count.
    ///
    /// Fails only when `gray` is larger than the detector's maximum or smaller
    /// than the target. Uses the fused front end ([`fused::majority`]), then
    /// [`crate::scan()`] over the window positions that meet a bright pixel.
    pub fn detect(&mut self, gray: &FrameRef<'_>) -> Result<Option<Detection>, Error> {
        let (w, h) = (gray.width(), gray.height());
        if w > self.max.0 || h > self.max.1 {
            return Err(Error::SizeMismatch {
                src: (w, h),
                dst: self.max,
            });
        }
        self.target.check_fits(w, h)?;
        let sums = self.sums.as_mut();
        let mut binary = FrameMut::packed(&mut self.binary.as_mut()[..w * h], w, h)?;
        let all = Rect {
            x: 0,
            y: 0,
            width: w,
            height: h,
        };
        let lit = majority_lit(
            gray,
            all,
            &mut binary,
            self.config.median,
            self.config.bright,
            sums,
        )?;
        self.last = (w, h);
        let params = Scan {
            bright: 1,
            target: self.target.view(),
            min_count: self.min_count,
            mode: self.config.mode,
        };
        scan_lit(&binary.view(), &params, lit.boxes(), sums)
    }

    /// The binary image (1 = bright) of the last frame passed to [`Detector::detect`].
    pub fn binary(&self) -> FrameRef<'_> {
        let (w, h) = self.last;
        // `new` checked the storage for the largest frame, and `last` is never larger.
        FrameRef::checked_before(&self.binary.as_ref()[..w * h], w, h, w)
    }

    /// The largest frame (width, height) the detector takes.
    pub fn max(&self) -> (usize, usize) {
        self.max
    }

    /// The configuration the detector was built with.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The count an object must exceed (the configured minimum for this target).
    pub fn min_count(&self) -> u32 {
        self.min_count
    }

    /// The storage, given back (to build a detector for larger frames).
    pub fn into_storage(self) -> (B, S, Target<M>) {
        (self.binary, self.sums, self.target)
    }
}
