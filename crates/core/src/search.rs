//! The robot's detector: the best of several object masks (the target at a
//! set of angles) in a region of the frame, exactly, without trying every
//! mask at every position.
//!
//! The region is turned into its binary image ([`majority_region`]) and a
//! summed-area table of it, so the bright pixels of any rectangle are counted
//! with four reads. Positions are taken in blocks of 8×8 and superblocks of
//! 32×32: a mask's bounding box widened to cover a whole block bounds the
//! count of every position in it, so a block whose bound cannot beat the best
//! count found so far is never looked at. The search starts from the block
//! with the highest bound, which on a frame with an object is on it, so
//! nearly everything else is skipped; only the surviving blocks are counted
//! exactly, span by span.
//!
//! The result is exactly that of trying every mask at every position in
//! raster order and keeping the highest count, ties going to the earliest
//! position and then to the earlier mask: a count must exceed the mask's
//! minimum ([`MinCount`] of its area) to be reported.

use crate::detect::MinCount;
use crate::fused::{self, majority_region};
use crate::scan::{describe_runs, Detection};
use crate::{Error, FrameMut, FrameRef, Mask, Rect, Span};

/// Positions per block side.
const BLOCK: usize = 8;
/// Positions per superblock side.
const SUPER: usize = 4 * BLOCK;

/// Where and how to search one frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SearchParams {
    /// The part of the frame to search (the whole frame, or a region of interest).
    pub region: Rect,
    /// Median window side (odd, 1..=255).
    pub median: usize,
    /// A negated filtered pixel at or above this value is "bright" (object).
    pub bright: u8,
    /// The count a mask's window must exceed, per mask area.
    pub min_count: MinCount,
}

/// The best window found, and which of the masks it was.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Found {
    /// The window (frame coordinates), count, centroid and bounding box.
    pub detection: Detection,
    /// Index of the mask in the slice given to [`Searcher::search`].
    pub mask: usize,
}

/// The search's storage, sized once for the largest frame; see the module docs.
#[derive(Debug)]
pub struct Searcher<B, I, S> {
    binary: B,
    integral: I,
    sums: S,
    max: (usize, usize),
    last: Rect,
}

impl Searcher<(), (), ()> {
    /// Bytes of binary storage for regions up to `width`×`height`.
    pub const fn binary_len(width: usize, height: usize) -> usize {
        width.saturating_mul(height)
    }

    /// `u32`s of summed-area table for regions up to `width`×`height`.
    pub const fn integral_len(width: usize, height: usize) -> usize {
        width
            .saturating_add(1)
            .saturating_mul(height.saturating_add(1))
    }

    /// `u32`s of front-end sums for frames up to `width` pixels wide.
    pub const fn sums_len(width: usize) -> usize {
        fused::scratch_len(width)
    }
}

/// The best candidate so far: count, position in the region, mask index.
#[derive(Debug, Clone, Copy)]
struct Best {
    count: u32,
    y: usize,
    x: usize,
    mask: usize,
}

/// A range of window positions: columns `x0..=x1`, rows `y0..=y1`.
#[derive(Debug, Clone, Copy)]
struct Positions {
    x0: usize,
    x1: usize,
    y0: usize,
    y1: usize,
}

/// The summed-area table of a `width`×`height` binary region.
struct Table<'a> {
    sums: &'a [u32],
    stride: usize,
}

impl Table<'_> {
    /// Bright pixels in columns `x0..x1`, rows `y0..y1`.
    #[inline(always)]
    fn count(&self, x0: usize, y0: usize, x1: usize, y1: usize) -> u32 {
        let s = self.sums;
        let (a, b) = (y0 * self.stride, y1 * self.stride);
        s[b + x1]
            .wrapping_sub(s[a + x1])
            .wrapping_sub(s[b + x0])
            .wrapping_add(s[a + x0])
    }

    /// Bright pixels under `mask` with its corner at (`x`, `y`).
    fn count_mask(&self, spans: &[Span], x: usize, y: usize) -> u32 {
        spans
            .iter()
            .map(|s| self.count(x + s.x0, y + s.y, x + s.x1, y + s.y + 1))
            .sum()
    }
}

/// One mask as the search sees it.
struct Candidate<'m> {
    spans: &'m [Span],
    bbox: Rect,
    area: u32,
    min_count: u32,
    /// The last position: windows fit at columns 0..=last.0, rows 0..=last.1.
    last: (usize, usize),
}

impl Candidate<'_> {
    /// An upper bound of the count at every position of `p`: the bright
    /// pixels of the bounding boxes of all of them together.
    #[inline(always)]
    fn bound(&self, t: &Table<'_>, p: Positions) -> u32 {
        let b = self.bbox;
        t.count(
            p.x0 + b.x,
            p.y0 + b.y,
            p.x1 + b.x + b.width,
            p.y1 + b.y + b.height,
        )
        .min(self.area)
    }

    /// The positions of superblock or block (`bx`, `by`) of side `side`.
    fn positions(&self, bx: usize, by: usize, side: usize) -> Positions {
        Positions {
            x0: bx * side,
            x1: (bx * side + side - 1).min(self.last.0),
            y0: by * side,
            y1: (by * side + side - 1).min(self.last.1),
        }
    }
}

impl<B, I, S> Searcher<B, I, S>
where
    B: AsRef<[u8]> + AsMut<[u8]>,
    I: AsRef<[u32]> + AsMut<[u32]>,
    S: AsMut<[u32]>,
{
    /// A searcher for frames up to `max` = (width, height) over the given
    /// storage ([`Searcher::binary_len`], [`Searcher::integral_len`],
    /// [`Searcher::sums_len`]).
    pub fn new(
        mut binary: B,
        mut integral: I,
        mut sums: S,
        max: (usize, usize),
    ) -> Result<Self, Error> {
        FrameMut::packed(binary.as_mut(), max.0, max.1)?;
        for (needed, got) in [
            (
                Searcher::integral_len(max.0, max.1),
                integral.as_mut().len(),
            ),
            (Searcher::sums_len(max.0), sums.as_mut().len()),
        ] {
            if got < needed {
                return Err(Error::ScratchTooSmall { needed, got });
            }
        }
        Ok(Searcher {
            binary,
            integral,
            sums,
            max,
            last: Rect {
                x: 0,
                y: 0,
                width: max.0,
                height: max.1,
            },
        })
    }

    /// The best of `masks` in `params.region` of `gray`; `Ok(None)` when no
    /// mask's count exceeds its minimum anywhere. Masks larger than the
    /// region are skipped. Fails on a bad median size, a frame larger than
    /// the storage or a region outside the frame.
    pub fn search<M: AsRef<[Span]>>(
        &mut self,
        gray: &FrameRef<'_>,
        params: &SearchParams,
        masks: &[Mask<M>],
    ) -> Result<Option<Found>, Error> {
        let (fw, fh) = (gray.width(), gray.height());
        if fw > self.max.0 || fh > self.max.1 {
            return Err(Error::SizeMismatch {
                src: (fw, fh),
                dst: self.max,
            });
        }
        let region = params.region;
        let (rw, rh) = (region.width, region.height);
        gray.region(region)?;
        {
            let mut binary = FrameMut::packed(&mut self.binary.as_mut()[..rw * rh], rw, rh)?;
            majority_region(
                gray,
                region,
                &mut binary,
                params.median,
                params.bright,
                self.sums.as_mut(),
            )?;
        }
        self.last = region;
        let binary = &self.binary.as_ref()[..rw * rh];
        let table = integrate(binary, rw, rh, self.integral.as_mut());
        let mut best = None;
        let mut first: Option<(u32, usize, usize, usize)> = None;
        // The start: the superblock, then the block, with the highest bound.
        for (m, mask) in masks.iter().enumerate() {
            let Some(c) = candidate(mask, params.min_count, rw, rh) else {
                continue;
            };
            for by in 0..=c.last.1 / SUPER {
                for bx in 0..=c.last.0 / SUPER {
                    let bound = c.bound(&table, c.positions(bx, by, SUPER));
                    if first.is_none_or(|(b, ..)| bound > b) {
                        first = Some((bound, m, bx, by));
                    }
                }
            }
        }
        let mut start = None;
        if let Some((_, m, sx, sy)) = first {
            if let Some(c) = candidate(&masks[m], params.min_count, rw, rh) {
                let bound = |&(bx, by): &(usize, usize)| {
                    let p = c.positions(bx, by, BLOCK);
                    (c.bound(&table, p), core::cmp::Reverse((by, bx)))
                };
                if let Some((bx, by)) = blocks_of(&c, sx, sy).max_by_key(bound) {
                    count_block(&table, &c, m, c.positions(bx, by, BLOCK), &mut best);
                    start = Some((m, bx, by));
                }
            }
        }
        for (m, mask) in masks.iter().enumerate() {
            let Some(c) = candidate(mask, params.min_count, rw, rh) else {
                continue;
            };
            for sy in 0..=c.last.1 / SUPER {
                for sx in 0..=c.last.0 / SUPER {
                    let p = c.positions(sx, sy, SUPER);
                    if !can_win(c.bound(&table, p), &c, m, p, best) {
                        continue;
                    }
                    for (bx, by) in blocks_of(&c, sx, sy) {
                        let p = c.positions(bx, by, BLOCK);
                        if start != Some((m, bx, by)) && can_win(c.bound(&table, p), &c, m, p, best)
                        {
                            count_block(&table, &c, m, p, &mut best);
                        }
                    }
                }
            }
        }
        let Some(b) = best else {
            return Ok(None);
        };
        let mask = &masks[b.mask];
        let bin = FrameRef::checked_before(binary, rw, rh, rw);
        let window = Rect {
            x: b.x,
            y: b.y,
            width: mask.width(),
            height: mask.height(),
        };
        let mut detection = describe_runs(&bin, 1, window, b.count, mask.spans().iter().copied());
        for r in [&mut detection.window, &mut detection.bbox] {
            r.x += region.x;
            r.y += region.y;
        }
        detection.centroid_x += region.x as f32;
        detection.centroid_y += region.y as f32;
        Ok(Some(Found {
            detection,
            mask: b.mask,
        }))
    }

    /// The binary image (1 = bright) of the region searched last.
    pub fn binary(&self) -> FrameRef<'_> {
        let Rect { width, height, .. } = self.last;
        FrameRef::checked_before(
            &self.binary.as_ref()[..width * height],
            width,
            height,
            width,
        )
    }

    /// The region searched last, in frame coordinates.
    pub fn region(&self) -> Rect {
        self.last
    }
}

/// The search's view of `mask` in a `rw`×`rh` region; `None` if it does not fit.
fn candidate<M: AsRef<[Span]>>(
    mask: &Mask<M>,
    min: MinCount,
    rw: usize,
    rh: usize,
) -> Option<Candidate<'_>> {
    if mask.width() == 0
        || mask.height() == 0
        || mask.width() > rw
        || mask.height() > rh
        || mask.area() == 0
    {
        return None;
    }
    Some(Candidate {
        spans: mask.spans(),
        bbox: mask.bbox(),
        area: mask.area(),
        min_count: min.resolve(mask.area()),
        last: (rw - mask.width(), rh - mask.height()),
    })
}

/// The blocks of superblock (`sx`, `sy`) that hold positions of `c`.
fn blocks_of(c: &Candidate<'_>, sx: usize, sy: usize) -> impl Iterator<Item = (usize, usize)> {
    let per = SUPER / BLOCK;
    let (bx0, by0) = (sx * per, sy * per);
    let bx1 = (bx0 + per - 1).min(c.last.0 / BLOCK);
    let by1 = (by0 + per - 1).min(c.last.1 / BLOCK);
    (by0..=by1).flat_map(move |by| (bx0..=bx1).map(move |bx| (bx, by)))
}

/// Whether some position of `p` could still become the best with at most `bound` pixels.
#[inline(always)]
fn can_win(bound: u32, c: &Candidate<'_>, m: usize, p: Positions, best: Option<Best>) -> bool {
    if bound <= c.min_count {
        return false;
    }
    match best {
        None => true,
        Some(b) => bound > b.count || (bound == b.count && (p.y0, p.x0, m) < (b.y, b.x, b.mask)),
    }
}

/// Counts `c` exactly at every position of `p`, keeping the best.
fn count_block(t: &Table<'_>, c: &Candidate<'_>, m: usize, p: Positions, best: &mut Option<Best>) {
    let bound = c.bound(t, p);
    for y in p.y0..=p.y1 {
        for x in p.x0..=p.x1 {
            let count = t.count_mask(c.spans, x, y);
            // What the pruning rests on (checked wherever the tests count).
            debug_assert!(
                count <= bound,
                "bound {bound} < count {count} at ({x}, {y})"
            );
            if count <= c.min_count {
                continue;
            }
            let wins = match *best {
                None => true,
                Some(b) => count > b.count || (count == b.count && (y, x, m) < (b.y, b.x, b.mask)),
            };
            if wins {
                *best = Some(Best {
                    count,
                    y,
                    x,
                    mask: m,
                });
            }
        }
    }
}

/// Fills `out` with the summed-area table of the `w`×`h` binary image:
/// entry (x, y) of a table `w + 1` wide counts the pixels above and left of it.
fn integrate<'a>(binary: &[u8], w: usize, h: usize, out: &'a mut [u32]) -> Table<'a> {
    let stride = w + 1;
    let out = &mut out[..stride * (h + 1)];
    out[..stride].fill(0);
    for y in 0..h {
        let (above, below) = out[y * stride..(y + 2) * stride].split_at_mut(stride);
        below[0] = 0;
        let mut acc = 0u32;
        for ((o, &a), &v) in below[1..]
            .iter_mut()
            .zip(&above[1..])
            .zip(&binary[y * w..(y + 1) * w])
        {
            acc += v as u32;
            *o = a + acc;
        }
    }
    Table { sums: out, stride }
}
