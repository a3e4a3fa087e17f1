//! Object masks: a plain box, or an arbitrary binary shape stored as row spans.

use crate::{Error, FrameRef};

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

impl Rect {
    /// Whether the two overlap or touch (share an edge or a corner).
    pub(crate) fn meets(&self, o: &Rect) -> bool {
        self.x <= o.x + o.width
            && o.x <= self.x + self.width
            && self.y <= o.y + o.height
            && o.y <= self.y + self.height
    }

    /// The bounding box of the two.
    pub(crate) fn union(&self, o: &Rect) -> Rect {
        let (x, y) = (self.x.min(o.x), self.y.min(o.y));
        Rect {
            x,
            y,
            width: (self.x + self.width).max(o.x + o.width) - x,
            height: (self.y + self.height).max(o.y + o.height) - y,
        }
    }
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

/// An arbitrary binary mask: its size, its set pixels as spans in the storage
/// `S` (borrowed `&[Span]`, or owned), and their bounding box.
#[derive(Debug, Clone, Copy)]
pub struct Mask<S> {
    width: usize,
    height: usize,
    spans: S,
    len: usize,
    bbox: Rect,
    area: u32,
}

/// A mask whose spans are borrowed.
pub type MaskRef<'s> = Mask<&'s [Span]>;

impl<'s> Mask<&'s [Span]> {
    /// The runs of set pixels, borrowed for as long as the storage is.
    pub(crate) fn borrowed_spans(&self) -> &'s [Span] {
        &self.spans[..self.len]
    }
}

/// Mask pixels at or above this value are part of the object.
pub const MASK_ON: u8 = 128;

/// Spans needed to store the mask drawn in `frame` (one per run of set pixels).
pub fn spans_needed(frame: &FrameRef<'_>) -> usize {
    (0..frame.height())
        .map(|y| runs(frame.row(y)).count())
        .sum()
}

impl<S: AsRef<[Span]> + AsMut<[Span]>> Mask<S> {
    /// Builds a mask from `frame` (pixels ≥ [`MASK_ON`] are set) into `storage`.
    ///
    /// Fails with [`Error::EmptyWindow`] when no pixel is set and with
    /// [`Error::ScratchTooSmall`] when `storage` has fewer than
    /// [`spans_needed`] entries. Cost: one pass over the mask.
    pub fn from_frame(frame: &FrameRef<'_>, mut storage: S) -> Result<Self, Error> {
        let needed = spans_needed(frame);
        if needed == 0 {
            return Err(Error::EmptyWindow);
        }
        let got = storage.as_ref().len();
        if got < needed {
            return Err(Error::ScratchTooSmall { needed, got });
        }
        let (mut x_min, mut y_min, mut x_max, mut y_max) = (usize::MAX, usize::MAX, 0, 0);
        let mut area = 0u32;
        let mut spans = storage.as_mut().iter_mut();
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
            spans: storage,
            len: needed,
            bbox: Rect {
                x: x_min,
                y: y_min,
                width: x_max - x_min,
                height: y_max - y_min,
            },
            area,
        })
    }
}

impl<S: AsRef<[Span]>> Mask<S> {
    /// Width of the mask image in pixels (the scan window width).
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height of the mask image in pixels (the scan window height).
    pub fn height(&self) -> usize {
        self.height
    }

    /// The runs of set pixels, in raster order.
    pub fn spans(&self) -> &[Span] {
        &self.spans.as_ref()[..self.len]
    }

    /// A view of the same mask with borrowed spans.
    pub fn view(&self) -> MaskRef<'_> {
        Mask {
            width: self.width,
            height: self.height,
            spans: self.spans(),
            len: self.len,
            bbox: self.bbox,
            area: self.area,
        }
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
