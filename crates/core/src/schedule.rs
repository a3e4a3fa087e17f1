//! The adaptive filter of the original method: as the object grows in the
//! frame (the robot closes in), the median window, the object window and the
//! count threshold grow with it.
//!
//! A [`Schedule`] is a list of [`Band`]s, each starting at an apparent object
//! size (‰ of the frame width). [`Schedule::select`] moves up a band as soon
//! as the object reaches the next band's start, and down only once it is
//! `hysteresis` ‰ below the current band's start, so the median size does
//! not flap when the object sits on a boundary. Fixed size, no allocation.

use crate::median::check_kernel;
use crate::Error;

/// Most bands a schedule holds.
pub const MAX_BANDS: usize = 8;

/// One band: from which apparent size on it applies, and its settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Band {
    /// Apparent object size (its larger side) where the band starts, ‰ of the frame width.
    pub from: u16,
    /// Median window side (odd, 1..=255).
    pub median: usize,
    /// Object window size, ‰ of the target's own size (1000: as given).
    pub scale: u32,
    /// A window must hold more than this fraction of its mask's area, ‰.
    pub min_fill: u16,
}

/// Bands ordered by size, with hysteresis; see the module docs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Schedule {
    bands: [Band; MAX_BANDS],
    len: usize,
    hysteresis: u16,
}

impl Schedule {
    /// Checks and stores `bands`: 1 to [`MAX_BANDS`] of them, the first from
    /// 0, `from` strictly increasing, each median valid, scale 1 to 100 000 ‰,
    /// min_fill at most 1000 ‰; hysteresis below 1000 ‰.
    pub fn new(bands: &[Band], hysteresis: u16) -> Result<Self, Error> {
        if bands.is_empty() || bands.len() > MAX_BANDS {
            return Err(Error::BadSchedule {
                band: bands.len(),
                why: "a schedule has 1 to 8 bands",
            });
        }
        if hysteresis >= 1000 {
            return Err(Error::BadSchedule {
                band: 0,
                why: "hysteresis must be below 1000 ‰",
            });
        }
        for (i, b) in bands.iter().enumerate() {
            let bad = |why| Err(Error::BadSchedule { band: i, why });
            if i == 0 && b.from != 0 {
                return bad("the first band must start at 0");
            }
            if i > 0 && b.from <= bands[i - 1].from {
                return bad("bands must start at increasing sizes");
            }
            if check_kernel(b.median).is_err() {
                return bad("the median must be odd, 1 to 255");
            }
            if b.scale == 0 || b.scale > 100_000 {
                return bad("the scale must be 1 to 100000 ‰");
            }
            if b.min_fill > 1000 {
                return bad("min_fill must be at most 1000 ‰");
            }
        }
        let mut stored = [Band::default(); MAX_BANDS];
        stored[..bands.len()].copy_from_slice(bands);
        Ok(Schedule {
            bands: stored,
            len: bands.len(),
            hysteresis,
        })
    }

    /// The default schedule for a `frame` = (width, height) frame and a target
    /// `target` = (width, height) pixels: object windows 1.6× apart while
    /// they fit the frame, each band starting when the object fills 80 % of
    /// the band below's window, medians about a third of the smallest
    /// object's thinner side in the band (5 at least), more than 12 % of the
    /// window's mask bright,
    /// 100 ‰ hysteresis.
    pub fn derived(frame: (usize, usize), target: (usize, usize)) -> Self {
        let side = frame.0.min(frame.1).max(1) as f64;
        let base = target.0.max(target.1).max(1) as f64;
        let thin = target.0.min(target.1).max(1) as f64;
        let mut bands = [Band::default(); MAX_BANDS];
        let mut len = 0;
        let mut scale = 1.0f64;
        while len < MAX_BANDS && (len == 0 || base * scale <= side) {
            let from = if len == 0 {
                0.0
            } else {
                0.8 * base * scale / 1.6 * 1000.0 / frame.0.max(1) as f64
            };
            let smallest = if len == 0 { 0.0 } else { 0.5 * thin * scale };
            let median = ((smallest / 3.0) as usize | 1).min(255);
            let band = Band {
                from: (from + 0.5).min(u16::MAX as f64) as u16,
                median: median.max(5),
                scale: (scale * 1000.0 + 0.5) as u32,
                min_fill: 120,
            };
            if len > 0 && band.from <= bands[len - 1].from {
                break;
            }
            bands[len] = band;
            len += 1;
            scale *= 1.6;
        }
        Schedule {
            bands,
            len,
            hysteresis: 100,
        }
    }

    /// The bands, smallest first.
    pub fn bands(&self) -> &[Band] {
        &self.bands[..self.len]
    }

    /// Band `i` (the last band for `i` past the end).
    pub fn band(&self, i: usize) -> Band {
        self.bands[i.min(self.len - 1)]
    }

    /// The hysteresis, ‰ of a band's start.
    pub fn hysteresis(&self) -> u16 {
        self.hysteresis
    }

    /// The band for an object `size` ‰ of the frame width, coming from band
    /// `current`: up to the highest band whose start `size` reaches, down
    /// while `size` is `hysteresis` ‰ below the current band's start.
    pub fn select(&self, current: usize, size: u16) -> usize {
        let mut i = current.min(self.len - 1);
        while i + 1 < self.len && size >= self.bands[i + 1].from {
            i += 1;
        }
        while i > 0 {
            let from = self.bands[i].from as u32;
            let low = from * (1000 - self.hysteresis as u32) / 1000;
            if (size as u32) < low {
                i -= 1;
            } else {
                break;
            }
        }
        i
    }
}
