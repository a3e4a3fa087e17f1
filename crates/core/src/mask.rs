//! Object masks: a plain box, or an arbitrary binary shape stored as row spans.

use crate::{Error, Frame};

/// An axis-aligned rectangle in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Rect {
    /// Left column.
    pub x: usize,
    /// Top row.
    pub y: usize,
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
}

/// One run of set mask pixels on a row: columns `x0..x1` of row `y`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Span {
    /// Row within the mask.
    pub y: usize,
    /// First column of the run.
    pub x0: usize,
    /// One past the last column of the run.
    pub x1: usize,
}

/// An arbitrary binary mask: its size, its set pixels as spans and their bounding box.
#[derive(Debug, Clone, Copy)]
pub struct Mask<'s> {
    width: usize,
    height: usize,
    spans: &'s [Span],
    bbox: Rect,
    area: u32,
}

/// Mask pixels at or above this value are part of the object.
pub const MASK_ON: u8 = 128;

impl<'s> Mask<'s> {
    /// Spans needed to store the mask drawn in `frame` (one per run of set pixels).
    pub fn spans_needed(frame: &Frame<'_>) -> usize {
        (0..frame.height())
            .map(|y| runs(frame.row(y)).count())
            .sum()
    }

    /// Builds a mask from `frame` (pixels ≥ [`MASK_ON`] are set) into `storage`.
    ///
    /// Fails with [`Error::EmptyWindow`] when no pixel is set and with
    /// [`Error::ScratchTooSmall`] when `storage` has fewer than
    /// [`Mask::spans_needed`] entries. Cost: one pass over the mask.
    pub fn from_frame(frame: &Frame<'_>, storage: &'s mut [Span]) -> Result<Self, Error> {
        let needed = Self::spans_needed(frame);
        if needed == 0 {
            return Err(Error::EmptyWindow);
        }
        if storage.len() < needed {
            return Err(Error::ScratchTooSmall {
                needed,
                got: storage.len(),
            });
        }
        let (mut x_min, mut y_min, mut x_max, mut y_max) = (usize::MAX, usize::MAX, 0, 0);
        let mut area = 0u32;
        let mut spans = storage.iter_mut();
        for y in 0..frame.height() {
            for (x0, x1) in runs(frame.row(y)) {
                if let Some(s) = spans.next() {
                    *s = Span { y, x0, x1 };
                }
                x_min = x_min.min(x0);
                x_max = x_max.max(x1);
                y_min = y_min.min(y);
                y_max = y_max.max(y + 1);
                area += (x1 - x0) as u32;
            }
        }
        Ok(Mask {
            width: frame.width(),
            height: frame.height(),
            spans: &storage[..needed],
            bbox: Rect {
                x: x_min,
                y: y_min,
                width: x_max - x_min,
                height: y_max - y_min,
            },
            area,
        })
    }

    /// Width of the mask image in pixels (the scan window width).
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height of the mask image in pixels (the scan window height).
    pub fn height(&self) -> usize {
        self.height
    }

    /// The runs of set pixels, in raster order.
    pub fn spans(&self) -> &'s [Span] {
        self.spans
    }

    /// Bounding box of the set pixels, relative to the mask's top-left corner.
    pub fn bbox(&self) -> Rect {
        self.bbox
    }

    /// Number of set pixels.
    pub fn area(&self) -> u32 {
        self.area
    }
}

/// Runs `(x0, x1)` of pixels ≥ [`MASK_ON`] in one row.
fn runs(row: &[u8]) -> impl Iterator<Item = (usize, usize)> + '_ {
    let mut x = 0;
    core::iter::from_fn(move || {
        let start = x + row.get(x..)?.iter().position(|&v| v >= MASK_ON)?;
        let len = row[start..]
            .iter()
            .position(|&v| v < MASK_ON)
            .unwrap_or(row.len() - start);
        x = start + len;
        Some((start, x))
    })
}
