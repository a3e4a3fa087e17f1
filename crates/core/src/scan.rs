//! The correlation scan: where does the object window hold the most bright pixels?
//!
//! At every window position (top-left corner in raster order) the scan counts
//! the pixels `>= bright` under the target. A box target is counted in O(1) per
//! position from running column counts over the window height and a prefix sum
//! along the row (O(width) memory). A mask target uses the same box count of the
//! mask's bounding box as an upper bound and counts its row spans only where
//! that bound could still win.

use crate::fused::Lit;
use crate::mask::{Mask, Rect, Span};
use crate::{Error, FrameRef};

/// Which window position the scan reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mode {
    /// The paper's rule: the first position in raster order whose count exceeds `min_count`.
    First,
    /// The position with the highest count above `min_count` (ties: first in raster order).
    #[default]
    Best,
}

/// What the scan looks for; a mask's spans live in `S`.
#[derive(Debug, Clone, Copy)]
pub enum Target<S> {
    /// A solid `width`×`height` box.
    Box {
        /// Window width in pixels.
        width: usize,
        /// Window height in pixels.
        height: usize,
    },
    /// An arbitrary binary mask; the window is the mask image.
    Mask(Mask<S>),
}

/// A target whose mask spans are borrowed.
pub type TargetRef<'m> = Target<&'m [Span]>;

impl<S: AsRef<[Span]>> Target<S> {
    /// Window width × height in pixels.
    pub fn size(&self) -> (usize, usize) {
        match self {
            Target::Box { width, height } => (*width, *height),
            Target::Mask(m) => (m.width(), m.height()),
        }
    }

    /// Pixels of the window that count: the box's area or the mask's set pixels.
    pub fn area(&self) -> u32 {
        match self {
            Target::Box { width, height } => {
                (*width as u64 * *height as u64).min(u32::MAX as u64) as u32
            }
            Target::Mask(m) => m.area(),
        }
    }

    /// A view of the same target with borrowed spans.
    pub fn view(&self) -> TargetRef<'_> {
        match self {
            Target::Box { width, height } => Target::Box {
                width: *width,
                height: *height,
            },
            Target::Mask(m) => Target::Mask(m.view()),
        }
    }

    /// Fails unless the target has pixels and fits a `width`×`height` frame.
    pub fn check_fits(&self, width: usize, height: usize) -> Result<(), Error> {
        let (ww, wh) = self.size();
        if ww == 0 || wh == 0 {
            return Err(Error::EmptyWindow);
        }
        if ww > width || wh > height {
            return Err(Error::WindowTooLarge {
                window: (ww, wh),
                frame: (width, height),
            });
        }
        Ok(())
    }

    /// The part of the window that can hold counted pixels.
    fn bounds(&self) -> Rect {
        match self {
            Target::Box { width, height } => Rect {
                x: 0,
                y: 0,
                width: *width,
                height: *height,
            },
            Target::Mask(m) => m.bbox(),
        }
    }
}

/// A found object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    /// The window: top-left corner and size in pixels.
    pub window: Rect,
    /// Bright pixels under the target (the correlation).
    pub count: u32,
    /// Centroid column of those pixels (pixel centres are at integers).
    pub centroid_x: f32,
    /// Centroid row of those pixels (pixel centres are at integers).
    pub centroid_y: f32,
    /// Bounding box of those pixels, in frame coordinates.
    pub bbox: Rect,
}

/// What [`scan()`] looks for and how it decides.
#[derive(Debug, Clone, Copy)]
pub struct Scan<'t> {
    /// A pixel at or above this value counts as object.
    pub bright: u8,
    /// The object window.
    pub target: TargetRef<'t>,
    /// A position is reported only when its count exceeds this.
    pub min_count: u32,
    /// Which position is reported.
    pub mode: Mode,
}

/// `u32` scratch [`scan`] needs for frames up to `width` pixels wide.
pub const fn scratch_len(width: usize) -> usize {
    2 * width + 1
}

/// Scans `frame` for `params.target`; `Ok(None)` when no position beats `params.min_count`.
///
/// Cost per position: about 4 ops for a box (plus 2 per pixel per row for the
/// column counts); for a mask, the same bound plus one op per mask pixel where
/// the bound passes. `sums` must hold [`scratch_len`]`(width)` values.
pub fn scan(
    frame: &FrameRef<'_>,
    params: &Scan<'_>,
    sums: &mut [u32],
) -> Result<Option<Detection>, Error> {
    Ok(best(frame, params, sums)?
        .map(|(x, y, count)| describe(frame, params.bright, &params.target, x, y, count)))
}

/// [`scan()`] of a frame whose pixels `>= params.bright` all lie in `lit`:
/// only the window positions meeting a box of `lit` are tried (the others
/// count 0, which never wins), with the same result.
// Out of line on purpose: the generic detector calling it is instantiated in
// the crates using it, which the robot profile builds for size, and fat LTO
// would inline this into it and optimise it for size too.
#[inline(never)]
pub(crate) fn scan_lit(
    frame: &FrameRef<'_>,
    params: &Scan<'_>,
    lit: &[Rect],
    sums: &mut [u32],
) -> Result<Option<Detection>, Error> {
    let (fw, fh) = (frame.width(), frame.height());
    params.target.check_fits(fw, fh)?;
    let (ww, wh) = params.target.size();
    // Corners whose window meets a box, as a range of the frame's corners.
    let corners = |start: usize, len: usize, window: usize, size: usize| {
        let first = (start + 1).saturating_sub(window);
        let last = (start + len - 1).min(size - window);
        (first, last + window - first)
    };
    // The part of the frame each box's corners and windows cover, parts that
    // meet merged (so no pixel is scanned twice).
    let mut parts = Lit::default();
    for b in lit {
        let (x, width) = corners(b.x, b.width, ww, fw);
        let (y, height) = corners(b.y, b.height, wh, fh);
        parts.add(Rect {
            x,
            y,
            width,
            height,
        });
    }
    let mut found: Option<(usize, usize, u32)> = None;
    for &rect in parts.boxes() {
        let (x, y) = (rect.x, rect.y);
        let part = frame.region(rect)?;
        let Some((px, py, count)) = best(&part, params, sums)? else {
            continue;
        };
        let here = (x + px, y + py, count);
        // Each box gives its first corner in raster order (of the highest
        // count, for `Best`); the frame's is the first of those (of the highest).
        let earlier = |a: (usize, usize, u32), b: (usize, usize, u32)| (a.1, a.0) < (b.1, b.0);
        found = match found {
            Some(f) if params.mode == Mode::Best && f.2 != here.2 => {
                Some(if here.2 > f.2 { here } else { f })
            }
            Some(f) if earlier(f, here) => Some(f),
            _ => Some(here),
        };
    }
    Ok(found.map(|(x, y, count)| describe(frame, params.bright, &params.target, x, y, count)))
}

/// The corner and count [`scan()`] reports, before it is described.
fn best(
    frame: &FrameRef<'_>,
    params: &Scan<'_>,
    sums: &mut [u32],
) -> Result<Option<(usize, usize, u32)>, Error> {
    let Scan {
        bright,
        ref target,
        min_count,
        mode,
    } = *params;
    let (fw, fh) = (frame.width(), frame.height());
    target.check_fits(fw, fh)?;
    let (ww, wh) = target.size();
    let needed = scratch_len(fw);
    if sums.len() < needed {
        return Err(Error::ScratchTooSmall {
            needed,
            got: sums.len(),
        });
    }
    let (column, rest) = sums.split_at_mut(fw);
    let prefix = &mut rest[..fw + 1];
    let b = target.bounds();
    let lit = |v: u8| u32::from(v >= bright);
    column.fill(0);
    for y in b.y..b.y + b.height {
        for (c, &v) in column.iter_mut().zip(frame.row(y)) {
            *c += lit(v);
        }
    }
    let mut best = min_count;
    let mut found = None;
    'rows: for y in 0..=fh - wh {
        if y > 0 {
            let (out, inp) = (frame.row(y + b.y - 1), frame.row(y + b.y + b.height - 1));
            for ((c, &o), &i) in column.iter_mut().zip(out).zip(inp) {
                *c = *c + lit(i) - lit(o);
            }
        }
        let mut acc = 0;
        prefix[0] = 0;
        for (p, &c) in prefix[1..].iter_mut().zip(column.iter()) {
            acc += c;
            *p = acc;
        }
        // The bound of every position on this row at once (vectorised); most
        // rows cannot beat the best so far and are skipped here.
        let positions = fw - ww + 1;
        let lower = &prefix[b.x..b.x + positions];
        let upper = &prefix[b.x + b.width..b.x + b.width + positions];
        let row_bound = upper.iter().zip(lower).map(|(h, l)| h - l).max();
        if row_bound.is_none_or(|m| m <= best) {
            continue;
        }
        for x in 0..positions {
            let bound = upper[x] - lower[x];
            if bound <= best {
                continue;
            }
            let count = match target {
                Target::Box { .. } => bound,
                Target::Mask(m) => count_mask(frame, bright, m, x, y),
            };
            if count > best {
                best = count;
                found = Some((x, y));
                if mode == Mode::First {
                    break 'rows;
                }
            }
        }
    }
    Ok(found.map(|(x, y)| (x, y, best)))
}

/// Bright pixels under `mask` placed with its top-left corner at (`x`, `y`).
fn count_mask(frame: &FrameRef<'_>, bright: u8, mask: &Mask<&[Span]>, x: usize, y: usize) -> u32 {
    mask.spans()
        .iter()
        .map(|s| {
            let row = &frame.row(y + s.y)[x + s.x0..x + s.x1];
            row.iter().map(|&v| u32::from(v >= bright)).sum::<u32>()
        })
        .sum()
}

/// Centroid and bounding box of the counted pixels of the window at (`x`, `y`).
fn describe(
    frame: &FrameRef<'_>,
    bright: u8,
    target: &TargetRef<'_>,
    x: usize,
    y: usize,
    count: u32,
) -> Detection {
    let (width, height) = target.size();
    let window = Rect {
        x,
        y,
        width,
        height,
    };
    match target {
        Target::Box { .. } => {
            let rows = (0..height).map(|dy| Span {
                y: dy,
                x0: 0,
                x1: width,
            });
            describe_runs(frame, bright, window, count, rows)
        }
        Target::Mask(mask) => {
            describe_runs(frame, bright, window, count, mask.spans().iter().copied())
        }
    }
}

/// The detection of `count` pixels `>= bright` under `runs` (spans relative
/// to `window`'s corner): the window, their centroid and bounding box.
pub(crate) fn describe_runs(
    frame: &FrameRef<'_>,
    bright: u8,
    window: Rect,
    count: u32,
    runs: impl Iterator<Item = Span>,
) -> Detection {
    let (x, y) = (window.x, window.y);
    let mut m = Moments::default();
    for s in runs {
        m.add_run(frame.row(y + s.y), bright, x + s.x0, x + s.x1, y + s.y);
    }
    let n = m.n.max(1) as f64;
    Detection {
        window,
        count,
        centroid_x: (m.sx as f64 / n) as f32,
        centroid_y: (m.sy as f64 / n) as f32,
        bbox: Rect {
            x: m.x_min.min(m.x_max),
            y: m.y_min.min(m.y_max),
            width: (m.x_max + 1).saturating_sub(m.x_min),
            height: (m.y_max + 1).saturating_sub(m.y_min),
        },
    }
}

/// First moments and extent of a set of pixels.
struct Moments {
    n: u64,
    sx: u64,
    sy: u64,
    x_min: usize,
    x_max: usize,
    y_min: usize,
    y_max: usize,
}

impl Default for Moments {
    fn default() -> Self {
        Moments {
            n: 0,
            sx: 0,
            sy: 0,
            x_min: usize::MAX,
            x_max: 0,
            y_min: usize::MAX,
            y_max: 0,
        }
    }
}

impl Moments {
    /// Adds the pixels `>= bright` of `row[x0..x1]`, which is frame row `y`.
    fn add_run(&mut self, row: &[u8], bright: u8, x0: usize, x1: usize, y: usize) {
        let px = &row[x0..x1];
        let (Some(first), Some(last)) = (
            px.iter().position(|&v| v >= bright),
            px.iter().rposition(|&v| v >= bright),
        ) else {
            return;
        };
        // Count and column sum in 32 bits, which vectorises, over pieces
        // short enough for the sum (2^16 columns: under 2^31).
        for (j, piece) in px.chunks(1 << 16).enumerate() {
            let (mut n, mut sx) = (0u32, 0u32);
            for (i, &v) in piece.iter().enumerate() {
                let lit = v >= bright;
                n += u32::from(lit);
                sx += if lit { i as u32 } else { 0 };
            }
            let (n, start) = (u64::from(n), (x0 + (j << 16)) as u64);
            self.n += n;
            self.sx += u64::from(sx) + n * start;
            self.sy += n * y as u64;
        }
        self.x_min = self.x_min.min(x0 + first);
        self.x_max = self.x_max.max(x0 + last);
        self.y_min = self.y_min.min(y);
        self.y_max = self.y_max.max(y);
    }
}
