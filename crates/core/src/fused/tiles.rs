//! Where the fused vote can be bright at all, tile by tile.
//!
//! A pixel votes bright only when at least `votes` pixels of its k×k window
//! are dark. The region is cut into square tiles of side `r = k / 2` (at
//! least 3): the windows of a tile's pixels lie in the tile widened by
//! `r`, which meets only the tile and its eight neighbours. When those nine
//! tiles hold fewer than `votes` dark pixels, every vote of the tile is 0 and
//! it is never computed. Where a window reaches past the frame's edge the
//! border replicates pixels, each at most `2r + 1` times along that axis, so
//! such a tile's dark count is taken that many times over before comparing.

mod count;

use crate::{FrameRef, Rect};
use core::ops::Range;

/// The tile grid over a region and the dark counts of three rows of its tiles.
pub(super) struct Tiles<'s> {
    /// Tile side in pixels.
    pub side: usize,
    /// Tiles across the region (the last one may be narrower).
    pub across: usize,
    /// Tiles down the region (the last one may be shorter).
    pub down: usize,
    region: Rect,
    frame: (usize, usize),
    r: usize,
    /// Dark below this level.
    t: u32,
    votes: u32,
    /// The tile columns and rows whose windows stay inside the frame.
    inner: (Range<usize>, Range<usize>),
    /// Four rows of `across + 2` counts (tile columns -1..=across): the dark
    /// pixels of tile rows j - 1, j and j + 1 (row jj in slot (jj + 1) % 3),
    /// then those of each tile's 3×3 neighbourhood (tile i in slot i).
    counts: &'s mut [u32],
    /// Dark pixels per column of the tile row being counted.
    columns: &'s mut [u8],
    /// The last tile row counted.
    counted: isize,
}

/// Tile side for a vote of radius `r`: `r` (a tile widened by `r` is then
/// exactly its 3×3 tiles), at least 3 (2-pixel tiles cost more to count than
/// they save, and fat LTO built their count 1.5× slower than release did on
/// ARMv7 with NEON).
const fn side(r: usize) -> usize {
    if r > 3 {
        r
    } else {
        3
    }
}

/// `u32` counters the tiles of a `width`-pixel region need for radius `r`:
/// four rows of tile counts and a tile row's column counts.
pub(super) const fn needed(width: usize, r: usize) -> usize {
    let side = side(r);
    4 * (width.div_ceil(side) + 2) + column_words(width, side)
}

/// `u32` words holding a byte per column of tile columns -1..=across.
const fn column_words(width: usize, side: usize) -> usize {
    ((width.div_ceil(side) + 2) * side).div_ceil(4)
}

/// `u32` counters enough for any radius: the tile counts are most at side 3,
/// and a tile row's columns, `(across + 2) side`, are at most `width + 3 side`.
pub(super) const fn scratch_len(width: usize) -> usize {
    4 * (width.div_ceil(3) + 2) + (width + 3 * side(crate::median::MAX_KERNEL / 2)).div_ceil(4)
}

impl<'s> Tiles<'s> {
    /// The tiles of `region` of `src` for a vote of radius `r` that needs
    /// `votes` pixels below `t`, counting in the front of `scratch`, which
    /// must hold [`needed`]`(region.width, r)`; returns the rest of it.
    pub fn new(
        src: &FrameRef<'_>,
        region: Rect,
        r: usize,
        t: u32,
        votes: u32,
        scratch: &'s mut [u32],
    ) -> (Self, &'s mut [u32]) {
        let side = side(r);
        let across = region.width.div_ceil(side);
        let (counts, rest) = scratch.split_at_mut(4 * (across + 2));
        let (columns, rest) = rest.split_at_mut(column_words(region.width, side));
        let columns = bytemuck::cast_slice_mut(columns);
        let down = region.height.div_ceil(side);
        // Tiles `0..n` whose windows stay off the frame's edges, of `side`
        // pixels from `start` on an axis `size` long (the last up to `end`).
        let inner = |start: usize, end: usize, n: usize, size: usize| {
            let first = (0..n).find(|&i| start + i * side >= r).unwrap_or(n);
            let last = (0..n)
                .rev()
                .find(|&i| (start + (i + 1) * side).min(end) - 1 + r < size)
                .map_or(0, |i| i + 1);
            first..last.max(first)
        };
        let inner = (
            inner(region.x, region.x + region.width, across, src.width()),
            inner(region.y, region.y + region.height, down, src.height()),
        );
        let tiles = Tiles {
            side,
            across,
            down,
            inner,
            region,
            frame: (src.width(), src.height()),
            r,
            t,
            votes,
            counts,
            columns,
            counted: -2,
        };
        (tiles, rest)
    }

    /// Counts what band `j` needs (tile rows `j - 1..=j + 1`, those of the
    /// band before kept; bands come in increasing order, some skipped);
    /// returns how many of its tiles hold at least `votes` dark pixels
    /// around them (live whatever the border).
    // Inlined into the fused detection's AVX2 build on x86-64 (its column
    // counts then take 256-bit vectors); on ARM, inlined, it and the row
    // count cost more (ARMv5TE fused detection k = 5 17.1 against 15.8
    // instructions a pixel).
    #[cfg_attr(target_arch = "x86_64", inline(always))]
    pub fn band(&mut self, src: &FrameRef<'_>, j: usize) -> usize {
        let j = j as isize;
        for jj in (self.counted + 1).max(j - 1)..=j + 1 {
            self.count_row(src, jj);
        }
        self.counted = j + 1;
        let n = self.across + 2;
        let (rows, sums) = self.counts.split_at_mut(3 * n);
        let (a, rest) = rows.split_at(n);
        let (b, c) = rest.split_at(n);
        for (((s, &a), &b), &c) in sums.iter_mut().zip(a).zip(b).zip(c) {
            *s = a + b + c;
        }
        // Then across, in place: tile i's 3×3 neighbourhood in slot i.
        let mut live = 0;
        for i in 0..self.across {
            let dark = sums[i] + sums[i + 1] + sums[i + 2];
            sums[i] = dark;
            live += usize::from(dark >= self.votes);
        }
        live
    }

    /// The first run of tiles `start..end` of band `j` (after
    /// [`Tiles::band`]`(j)`) from tile `from` on that may hold a bright vote.
    #[inline(always)]
    pub fn next_run(&self, j: usize, from: usize) -> Option<(usize, usize)> {
        let n = self.across + 2;
        let edge_row = !self.inner.1.contains(&j);
        let dark = self.counts.get(3 * n + from..3 * n + self.across)?;
        let mut tiles = (from..).zip(dark);
        let (start, _) = tiles.find(|&(i, &d)| self.live(d, i, edge_row))?;
        let end = tiles.find(|&(i, &d)| !self.live(d, i, edge_row));
        Some((start, end.map_or(self.across, |(i, _)| i)))
    }

    /// Whether tile column `i` of a band, `dark` pixels around it, may hold
    /// a bright vote; `edge_row` when the band is on the frame's edge.
    #[inline(always)]
    fn live(&self, dark: u32, i: usize, edge_row: bool) -> bool {
        dark >= self.votes
            || (dark > 0
                && (edge_row || !self.inner.0.contains(&i))
                && self.replicated(dark, i, edge_row))
    }

    /// Whether `dark` pixels can pass the vote in tile column `i` of a band
    /// on the frame's edge (`edge_row`) or not, the border replicating them.
    #[inline(always)]
    fn replicated(&self, dark: u32, i: usize, edge_row: bool) -> bool {
        let repeats = 2 * self.r as u64 + 1;
        let mx = if self.inner.0.contains(&i) {
            1
        } else {
            repeats
        };
        let my = if edge_row { repeats } else { 1 };
        dark as u64 * mx * my >= self.votes as u64
    }

    /// Counts the dark pixels of tile row `jj` (-1..=down), every tile column
    /// -1..=across, the frame cutting off what lies outside it.
    #[cfg_attr(target_arch = "x86_64", inline(always))]
    fn count_row(&mut self, src: &FrameRef<'_>, jj: isize) {
        let n = self.across + 2;
        let slot = (jj + 1) as usize % 3;
        let out = &mut self.counts[slot * n..(slot + 1) * n];
        out.fill(0);
        let (fw, fh) = (self.frame.0, self.frame.1 as isize);
        let top = self.region.y as isize + jj * self.side as isize;
        let (y0, y1) = (top.clamp(0, fh), (top + self.side as isize).clamp(0, fh));
        let x = self.region.x;
        let lead = x.min(self.side);
        let end = (x + (self.across + 1) * self.side).min(fw);
        // t = 256 − bright is 1 to 256.
        let darkest = (self.t - 1) as u8;
        let rows = (y0 as usize..y1 as usize).map(|y| &src.row(y)[x - lead..end]);
        if count::BY_COLUMNS {
            let columns = &mut self.columns[..end - (x - lead)];
            count::by_columns(out, rows, lead, self.side, darkest, columns);
        } else {
            count::by_rows(out, rows, lead, self.side, darkest);
        }
    }
}
