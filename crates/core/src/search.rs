//! The robot's detector: the best of several object masks (the target at a
//! set of angles) in a region of the frame, exactly, without trying every
//! mask at every position.
//!
//! The region is turned into its binary image ([`crate::majority_region`]) and a
//! summed-area table of it, so the bright pixels of any rectangle are counted
//! with four reads. Window positions are taken in nested squares of 32, 8, 2
//! and 1 positions a side. For a square, two cheap bounds say whether any of
//! its positions can reach a count: above, the bright pixels of the mask's
//! bounding box (and of its 16 horizontal strips) widened to cover every
//! position of the square; below, the pixels every position surely holds
//! (the strips' inner rectangles cut to what the positions share), whose
//! dark ones the count must fall short by. A square that cannot reach the
//! count sought is never looked into, and only single positions that pass
//! are counted exactly, span by span (one rectangle for a box).
//!
//! Phase 1 finds the highest count. It starts with every mask centred on the
//! median bright pixel (on a lone object smaller than the window, a window
//! holding all of it) and with the densest square, then looks only where a
//! count could beat the best so far; ties cannot raise it, so the plateau of
//! equal counts a window larger than the object makes is skipped whole.
//! Phase 2 finds, row by row, the first position (and at it the first mask)
//! holding that count, and stops there.
//!
//! The result is exactly that of trying every mask at every position in
//! raster order and keeping the highest count, ties going to the earliest
//! position and then to the earlier mask: a count must exceed the mask's
//! minimum ([`MinCount`] of its area) to be reported.

use crate::detect::MinCount;
use crate::fused::{self, majority_lit};
use crate::scan::{describe_runs, Detection};
use crate::{Error, FrameMut, FrameRef, Mask, MaskRef, Rect, Span};

/// The sides of the nested squares of positions the bounds are taken over:
/// superblocks of 32×32 positions, blocks of 8×8, quads of 2×2, single positions.
const LEVELS: [usize; 4] = [32, 8, 2, 1];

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

    /// The median bright pixel of the `w`×`h` region: the first column and
    /// the first row by which half of them are counted (binary searches).
    fn median(&self, w: usize, h: usize) -> (usize, usize) {
        let half = self.count(0, 0, w, h).div_ceil(2);
        let first = |len: usize, upto: &dyn Fn(usize) -> u32| {
            let (mut lo, mut hi) = (0, len.saturating_sub(1));
            while lo < hi {
                let mid = (lo + hi) / 2;
                if upto(mid + 1) >= half {
                    hi = mid;
                } else {
                    lo = mid + 1;
                }
            }
            lo
        };
        (
            first(w, &|x| self.count(0, 0, x, h)),
            first(h, &|y| self.count(0, 0, w, y)),
        )
    }

    /// Bright pixels under `mask` with its corner at (`x`, `y`).
    fn count_mask(&self, spans: &[Span], x: usize, y: usize) -> u32 {
        spans
            .iter()
            .map(|s| self.count(x + s.x0, y + s.y, x + s.x1, y + s.y + 1))
            .sum()
    }
}

/// Most rectangles a mask's bound is made of.
const STRIPS: usize = 16;

/// One mask as the search sees it.
struct Candidate<'m> {
    spans: &'m [Span],
    bbox: Rect,
    /// The mask cut into up to [`STRIPS`] horizontal strips, each the
    /// bounding box of its spans: together they hold the mask, so their
    /// counts bound it far more tightly than the bounding box (a tilted box
    /// fills only half of its own).
    strips: [Rect; STRIPS],
    /// In each strip, the rectangle every row's span covers (empty where a
    /// row has no span, or two): pixels the mask surely holds, so the
    /// dark ones among them bound how far below its area a count must be.
    inner: [Rect; STRIPS],
    area: u32,
    /// The mask fills its bounding box: a count is one rectangle.
    solid: bool,
    min_count: u32,
    /// The last position: windows fit at columns 0..=last.0, rows 0..=last.1.
    last: (usize, usize),
}

impl Candidate<'_> {
    /// An upper bound of the count at every position of `p`: the bright
    /// pixels of the bounding box widened to cover all of them, and of each
    /// strip widened so, summed (tighter for tilted masks over a few
    /// positions; widened strips overlap, so over many the box is tighter).
    #[inline(always)]
    fn bound(&self, t: &Table<'_>, p: Positions) -> u32 {
        let boxed = self.density(t, p).min(self.area);
        if self.solid {
            return boxed;
        }
        self.strips_count(t, p).min(boxed)
    }

    /// The bright pixels of the strips widened to cover every position of `p`.
    #[inline(always)]
    fn strips_count(&self, t: &Table<'_>, p: Positions) -> u32 {
        let mut sum = 0;
        for r in &self.strips {
            if r.width > 0 {
                sum += t.count(
                    p.x0 + r.x,
                    p.y0 + r.y,
                    p.x1 + r.x + r.width,
                    p.y1 + r.y + r.height,
                );
            }
        }
        sum
    }

    /// Pixels dark under the mask at every position of `p`: the dark pixels
    /// of each inner rectangle cut to what all those positions share.
    #[inline(always)]
    fn misses(&self, t: &Table<'_>, p: Positions) -> u32 {
        let mut dark = 0;
        for r in &self.inner {
            let (x0, x1) = (p.x1 + r.x, p.x0 + r.x + r.width);
            let (y0, y1) = (p.y1 + r.y, p.y0 + r.y + r.height);
            if r.width > 0 && x0 < x1 && y0 < y1 {
                dark += ((x1 - x0) * (y1 - y0)) as u32 - t.count(x0, y0, x1, y1);
            }
        }
        dark
    }

    /// Whether a position of `p` may count at least `target`: the upper
    /// bound reaches it and the surely-dark pixels leave room for it.
    #[inline(always)]
    fn may_reach(&self, t: &Table<'_>, p: Positions, target: u32) -> bool {
        // [`Candidate::bound`] reaching `target`, the bounding box tried
        // before the strips' sixteen rectangles.
        target <= self.area
            && self.density(t, p) >= target
            && (self.solid || self.strips_count(t, p) >= target)
            && self.misses(t, p) <= self.area - target
    }

    /// The bright pixels of the bounding boxes of all positions of `p`
    /// together: where it is highest, the object is.
    #[inline(always)]
    fn density(&self, t: &Table<'_>, p: Positions) -> u32 {
        let b = self.bbox;
        t.count(
            p.x0 + b.x,
            p.y0 + b.y,
            p.x1 + b.x + b.width,
            p.y1 + b.y + b.height,
        )
    }

    /// The exact count at (`x`, `y`).
    #[inline(always)]
    fn count(&self, t: &Table<'_>, x: usize, y: usize) -> u32 {
        if self.solid {
            let b = self.bbox;
            t.count(x + b.x, y + b.y, x + b.x + b.width, y + b.y + b.height)
        } else {
            t.count_mask(self.spans, x, y)
        }
    }

    /// Every position.
    fn all(&self) -> Positions {
        Positions {
            x0: 0,
            x1: self.last.0,
            y0: 0,
            y1: self.last.1,
        }
    }
}

impl Positions {
    /// The squares of `side` positions `self` splits into, in raster order
    /// (`self` starts on a multiple of `side`).
    fn split(self, side: usize) -> impl Iterator<Item = Positions> {
        (self.y0..=self.y1).step_by(side).flat_map(move |y0| {
            (self.x0..=self.x1).step_by(side).map(move |x0| Positions {
                x0,
                x1: (x0 + side - 1).min(self.x1),
                y0,
                y1: (y0 + side - 1).min(self.y1),
            })
        })
    }

    /// The positions of row `y` only.
    fn row(self, y: usize) -> Positions {
        Positions {
            y0: y,
            y1: y,
            ..self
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
        gray.region(params.region)?;
        let found = find(
            gray,
            params,
            self.binary.as_mut(),
            self.integral.as_mut(),
            self.sums.as_mut(),
            &masks,
        )?;
        self.last = params.region;
        Ok(found)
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

/// [`Searcher::search`] after its checks, on plain slices and a mask list of
/// any storage: compiled once, here. Out of line on purpose: the generic
/// searcher is instantiated in the crate using it, which the robot profile
/// builds for size, and fat LTO would inline this into it and optimise it
/// for size too (x86-64: 41.4 instructions per pixel a searching frame of
/// the robot loop, against 34.3 in release).
#[inline(never)]
fn find(
    gray: &FrameRef<'_>,
    params: &SearchParams,
    binary: &mut [u8],
    integral: &mut [u32],
    sums: &mut [u32],
    masks: &dyn MaskList,
) -> Result<Option<Found>, Error> {
    let region = params.region;
    let (rw, rh) = (region.width, region.height);
    let lit = {
        let mut binary = FrameMut::packed(&mut binary[..rw * rh], rw, rh)?;
        majority_lit(
            gray,
            region,
            &mut binary,
            params.median,
            params.bright,
            sums,
        )?
    };
    let binary = &binary[..rw * rh];
    let table = integrate(binary, rw, rh, lit.boxes(), integral);
    let Some(count) = best_count(&table, masks, params.min_count, rw, rh) else {
        return Ok(None);
    };
    let Some(b) = earliest(&table, masks, params.min_count, rw, rh, count) else {
        return Ok(None);
    };
    let mask = masks.mask(b.mask);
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

/// The masks a search looks at, whatever stores their spans.
trait MaskList {
    /// How many masks.
    fn len(&self) -> usize;
    /// Mask `i` (below [`MaskList::len`]).
    fn mask(&self, i: usize) -> MaskRef<'_>;
}

impl<M: AsRef<[Span]>> MaskList for &[Mask<M>] {
    fn len(&self) -> usize {
        <[Mask<M>]>::len(self)
    }

    fn mask(&self, i: usize) -> MaskRef<'_> {
        self[i].view()
    }
}

/// The search's view of `mask` in a `rw`×`rh` region; `None` if it does not fit.
fn candidate(mask: MaskRef<'_>, min: MinCount, rw: usize, rh: usize) -> Option<Candidate<'_>> {
    if mask.width() == 0
        || mask.height() == 0
        || mask.width() > rw
        || mask.height() > rh
        || mask.area() == 0
    {
        return None;
    }
    let bbox = mask.bbox();
    let rows = bbox.height.div_ceil(STRIPS).max(1);
    let mut strips = [Rect::default(); STRIPS];
    // Per strip: the latest start and earliest end of its spans (two spans
    // on one row leave nothing between them), and the rows that have any.
    let mut inner = [(0usize, usize::MAX, 0usize); STRIPS];
    let spans = mask.borrowed_spans();
    for (i, s) in spans.iter().enumerate() {
        let (lo, hi, seen) = &mut inner[((s.y - bbox.y) / rows).min(STRIPS - 1)];
        *lo = (*lo).max(s.x0);
        *hi = (*hi).min(s.x1);
        *seen += usize::from(i == 0 || spans[i - 1].y != s.y);
    }
    let mut inside = [Rect::default(); STRIPS];
    for (i, r) in inside.iter_mut().enumerate() {
        let y = bbox.y + i * rows;
        let height = rows.min((bbox.y + bbox.height).saturating_sub(y));
        let (lo, hi, seen) = inner[i];
        if seen == height && height > 0 && lo < hi {
            *r = Rect {
                x: lo,
                y,
                width: hi - lo,
                height,
            };
        }
    }
    for s in spans {
        let r = &mut strips[((s.y - bbox.y) / rows).min(STRIPS - 1)];
        if r.width == 0 {
            *r = Rect {
                x: s.x0,
                y: bbox.y + (s.y - bbox.y) / rows * rows,
                width: s.x1 - s.x0,
                height: rows.min(bbox.y + bbox.height - (bbox.y + (s.y - bbox.y) / rows * rows)),
            };
        } else {
            let (x0, x1) = (r.x.min(s.x0), (r.x + r.width).max(s.x1));
            r.x = x0;
            r.width = x1 - x0;
        }
    }
    Some(Candidate {
        spans,
        bbox,
        strips,
        inner: inside,
        area: mask.area(),
        solid: mask.area() as usize == bbox.width * bbox.height,
        min_count: min.resolve(mask.area()),
        last: (rw - mask.width(), rh - mask.height()),
    })
}

/// The masks of `masks` that fit a `rw`×`rh` region, with their indices.
fn candidates<'m>(
    masks: &'m dyn MaskList,
    min: MinCount,
    rw: usize,
    rh: usize,
) -> impl Iterator<Item = (usize, Candidate<'m>)> + 'm {
    (0..masks.len()).filter_map(move |m| Some((m, candidate(masks.mask(m), min, rw, rh)?)))
}

/// Phase 1: the highest count any mask reaches above its minimum. Starts at
/// the densest position (found by descending the levels to the densest
/// square each time), then, level by level, looks only into squares whose
/// bound beats the best count so far (ties cannot raise it, so they are skipped).
fn best_count(
    t: &Table<'_>,
    masks: &dyn MaskList,
    min: MinCount,
    rw: usize,
    rh: usize,
) -> Option<u32> {
    let mut start: Option<(u32, usize, Positions)> = None;
    for (m, c) in candidates(masks, min, rw, rh) {
        let mut p = c.all();
        for side in LEVELS {
            let densest = p
                .split(side)
                .max_by_key(|&q| (c.density(t, q), core::cmp::Reverse((q.y0, q.x0))));
            p = densest.unwrap_or(p);
        }
        let density = c.density(t, p);
        if start.is_none_or(|(d, ..)| density > d) {
            start = Some((density, m, p));
        }
    }
    let (_, m, p) = start?;
    let mut top = None;
    if let Some(c) = candidate(masks.mask(m), min, rw, rh) {
        climb(t, &c, LEVELS.len(), p, &mut top);
    }
    // And every mask centred on the median bright pixel: on a lone object
    // smaller than the window, that is a window holding all of it.
    let (mx, my) = t.median(rw, rh);
    for (_, c) in candidates(masks, min, rw, rh) {
        let centre = |m: usize, offset: usize, half: usize, last: usize| {
            m.saturating_sub(offset + half).min(last)
        };
        let (x, y) = (
            centre(mx, c.bbox.x, c.bbox.width / 2, c.last.0),
            centre(my, c.bbox.y, c.bbox.height / 2, c.last.1),
        );
        climb(
            t,
            &c,
            LEVELS.len(),
            Positions {
                x0: x,
                x1: x,
                y0: y,
                y1: y,
            },
            &mut top,
        );
    }
    for (_, c) in candidates(masks, min, rw, rh) {
        climb(t, &c, 0, c.all(), &mut top);
    }
    top
}

/// Raises `top` to the highest count of `c` in `p` above its minimum,
/// looking into the squares of `LEVELS[level]` whose bound beats it.
// Out of line on purpose: the generic searcher that calls it is instantiated
// in the crate using it, which the robot profile builds for size, and fat LTO
// would inline this into it and optimise it for size too.
#[inline(never)]
fn climb(t: &Table<'_>, c: &Candidate<'_>, level: usize, p: Positions, top: &mut Option<u32>) {
    let beats = |bound: u32, top: Option<u32>| bound > c.min_count && top.is_none_or(|b| bound > b);
    let Some(&side) = LEVELS.get(level) else {
        let count = c.count(t, p.x0, p.y0);
        // What the pruning rests on (checked wherever the tests count).
        debug_assert!(
            count <= c.bound(t, p) && c.misses(t, p) <= c.area - count,
            "bounds wrong at ({}, {})",
            p.x0,
            p.y0
        );
        if beats(count, *top) {
            *top = Some(count);
        }
        return;
    };
    // To beat the best (or the minimum) a count must reach one more.
    let target = top.map_or(c.min_count, |b| b.max(c.min_count)) + 1;
    for q in p.split(side) {
        if c.may_reach(t, q, target) {
            climb(t, c, level + 1, q, top);
        }
    }
}

/// Phase 2: the first position in raster order, and at it the first mask,
/// whose count is `count` (the highest). The masks are taken [`CHUNK`] at a
/// time, each chunk's candidates built once (built again for every row, as
/// they were, they took half the searching frame's instructions), and each
/// chunk looks only before the earliest hit of the chunks before it.
fn earliest(
    t: &Table<'_>,
    masks: &dyn MaskList,
    min: MinCount,
    rw: usize,
    rh: usize,
    count: u32,
) -> Option<Best> {
    let mut best = None;
    for first in (0..masks.len()).step_by(CHUNK) {
        let chunk: [Option<Candidate<'_>>; CHUNK] = core::array::from_fn(|i| {
            let m = first + i;
            let c = (m < masks.len()).then(|| candidate(masks.mask(m), min, rw, rh));
            c.flatten().filter(|c| c.min_count < count)
        });
        if let Some(b) = earliest_of(t, &chunk, first, count, best) {
            best = Some(b);
        }
    }
    best
}

/// Masks whose candidates [`earliest`] keeps at once.
const CHUNK: usize = 8;

/// [`earliest`] over the candidates `chunk` of masks `first..`, where a hit
/// must come before `before` (a hit of an earlier mask) to win. Rows are
/// taken in order (32 at a time skipped where no bound reaches `count`); in
/// each, the squares whose bound for that row reaches `count` are looked
/// into, and the scan stops at the first hit.
fn earliest_of(
    t: &Table<'_>,
    chunk: &[Option<Candidate<'_>>],
    first: usize,
    count: u32,
    before: Option<Best>,
) -> Option<Best> {
    let eligible = || {
        let masks = chunk.iter().enumerate();
        masks.filter_map(move |(i, c)| Some((first + i, c.as_ref()?)))
    };
    let last_row = eligible().map(|(_, c)| c.last.1).max()?;
    let last_row = before.map_or(last_row, |b| last_row.min(b.y));
    let band = LEVELS[0];
    for y0 in (0..=last_row).step_by(band) {
        let live = eligible().any(|(_, c)| {
            let squares = Positions {
                y0,
                y1: (y0 + band - 1).min(c.last.1),
                ..c.all()
            };
            y0 <= c.last.1 && squares.split(band).any(|q| c.bound(t, q) >= count)
        });
        if !live {
            continue;
        }
        for y in y0..(y0 + band).min(last_row + 1) {
            // In `before`'s row only columns left of it win: its mask is earlier.
            let mut hit = before.filter(|b| b.y == y).map(|b| (b.x, b.mask));
            for (m, c) in eligible() {
                if y > c.last.1 {
                    continue;
                }
                let end = hit.map_or(c.last.0 + 1, |(x, _)| x.min(c.last.0 + 1));
                if let Some(x) = first_in_row(t, c, 0, c.all().row(y), count, end) {
                    hit = Some((x, m));
                }
            }
            if let Some((x, mask)) = hit {
                return Some(Best { count, y, x, mask });
            }
        }
    }
    None
}

/// The first column before `end` of the one-row positions `p` where `c`
/// counts exactly `count`, looking into the squares of `LEVELS[level]`
/// (cut to the row) whose bound reaches it.
// Out of line on purpose: the generic searcher that calls it is instantiated
// in the crate using it, which the robot profile builds for size, and fat LTO
// would inline this into it and optimise it for size too.
#[inline(never)]
fn first_in_row(
    t: &Table<'_>,
    c: &Candidate<'_>,
    level: usize,
    p: Positions,
    count: u32,
    end: usize,
) -> Option<usize> {
    let Some(&side) = LEVELS.get(level) else {
        return (p.x0 < end && c.count(t, p.x0, p.y0) == count).then_some(p.x0);
    };
    // Squares are aligned on the whole range, so split from a multiple of the side.
    let mut x0 = p.x0 - p.x0 % side;
    while x0 <= p.x1 {
        let q = Positions {
            x0: x0.max(p.x0),
            x1: (x0 + side - 1).min(p.x1),
            ..p
        };
        if q.x0 >= end {
            break;
        }
        if c.may_reach(t, q, count) {
            if let Some(x) = first_in_row(t, c, level + 1, q, count, end) {
                return Some(x);
            }
        }
        x0 += side;
    }
    None
}

/// Fills `out` with the summed-area table of the `w`×`h` binary image whose
/// 1s all lie in the boxes `lit`: entry (x, y) of a table `w + 1` wide counts
/// the pixels above and left of it.
// Out of line on purpose: the generic searcher that calls it is instantiated
// in the crate using it, which the robot profile builds for size, and fat LTO
// would inline this into it and optimise it for size too.
#[inline(never)]
fn integrate<'a>(binary: &[u8], w: usize, h: usize, lit: &[Rect], out: &'a mut [u32]) -> Table<'a> {
    let stride = w + 1;
    let out = &mut out[..stride * (h + 1)];
    out[..stride].fill(0);
    for y in 0..h {
        let (above, below) = out[y * stride..(y + 2) * stride].split_at_mut(stride);
        // The columns x0..x1 that the boxes holding row y cover: outside
        // them the row is 0, so the sums copy the row above, plus the row's
        // total right of them.
        let (x0, x1) = lit
            .iter()
            .filter(|b| (b.y..b.y + b.height).contains(&y))
            .fold((w, 0), |(x0, x1), b| (x0.min(b.x), x1.max(b.x + b.width)));
        let x1 = x1.min(w);
        if x0 >= x1 {
            below.copy_from_slice(above);
            continue;
        }
        below[..=x0].copy_from_slice(&above[..=x0]);
        let mut acc = 0u32;
        for ((o, &a), &v) in below[x0 + 1..=x1]
            .iter_mut()
            .zip(&above[x0 + 1..=x1])
            .zip(&binary[y * w + x0..y * w + x1])
        {
            acc += v as u32;
            *o = a + acc;
        }
        for (o, &a) in below[x1 + 1..].iter_mut().zip(&above[x1 + 1..]) {
            *o = a + acc;
        }
    }
    Table { sums: out, stride }
}
