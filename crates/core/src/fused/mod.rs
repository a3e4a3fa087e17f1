//! The fused detection front end: median → negate → threshold in one pass.
//!
//! `255 - median(window) >= bright` holds exactly when the median is below
//! `t = 256 - bright`, which holds exactly when more than half of the k×k
//! window is below `t`. So the binary "bright" image is a majority vote over
//! the thresholded input, computed from running column counts and their sums
//! along each row ([`vote`]); the median itself is never formed. With byte
//! vectors every pixel is voted up to k = 15, band by band, each band's 1s
//! one box for the scan. For larger k, and every k > 1 without byte vectors,
//! tiles whose neighbourhood holds too few dark pixels for any vote to pass
//! are written as 0 without being voted on ([`tiles`]): on a frame of
//! background with one object, most of the frame.

mod tiles;
mod vote;

use crate::frame::same_size;
use crate::median::{check_kernel, MAX_KERNEL};
use crate::{Error, FrameMut, FrameRef, Rect};
use tiles::Tiles;
use vote::Vote;

/// `u32` scratch [`majority`] needs for frames up to `width` pixels wide.
pub const fn scratch_len(width: usize) -> usize {
    vote::needed(width, MAX_KERNEL / 2) + tiles::scratch_len(width)
}

/// Writes 1 where `255 - median_k(src) >= bright`, else 0, into `dst` (same size).
///
/// Border replicate, as [`crate::median()`]. Cost per pixel, x86-64 release
/// build on the bench scene: about 2 instructions up to k = 15 (AVX2; 3.4
/// to 4.5 with SSE2); about 5 above, the tiles costing about 1 and the vote
/// run only where a tile may vote bright. `sums` must hold
/// [`scratch_len`]`(width)` values.
pub fn majority(
    src: &FrameRef<'_>,
    dst: &mut FrameMut<'_>,
    k: usize,
    bright: u8,
    sums: &mut [u32],
) -> Result<(), Error> {
    same_size(src, dst)?;
    let all = Rect {
        x: 0,
        y: 0,
        width: src.width(),
        height: src.height(),
    };
    majority_region(src, all, dst, k, bright, sums)
}

/// [`majority`] for the pixels of `region` only, written into `dst`, which is
/// `region`'s size: `dst` at (x, y) is the full frame's output at
/// (`region.x + x`, `region.y + y`), windows reaching outside the region
/// reading the frame around it (replicated only at the frame's own border).
///
/// Cost per pixel of the region: as [`majority`], plus `k` rows of column
/// counts to start each run of tiles that may vote bright. `sums` must hold
/// [`scratch_len`]`(region.width)` values.
pub fn majority_region(
    src: &FrameRef<'_>,
    region: Rect,
    dst: &mut FrameMut<'_>,
    k: usize,
    bright: u8,
    sums: &mut [u32],
) -> Result<(), Error> {
    majority_lit(src, region, dst, k, bright, sums).map(drop)
}

/// [`majority_region`], also returning boxes (in `dst`) that hold all its 1s.
// Out of line on purpose: generic callers (the searcher, the detector) are
// instantiated in the crates using them, which the robot profile builds for
// size, and fat LTO would inline this into them and optimise it for size too.
#[inline(never)]
pub(crate) fn majority_lit(
    src: &FrameRef<'_>,
    region: Rect,
    dst: &mut FrameMut<'_>,
    k: usize,
    bright: u8,
    sums: &mut [u32],
) -> Result<Lit, Error> {
    check_kernel(k)?;
    let area = src.region(region)?;
    same_size(&area, dst)?;
    let (w, r) = (region.width, k / 2);
    let needed = tiles::needed(w, r) + vote::needed(w, r);
    if sums.len() < needed {
        return Err(Error::ScratchTooSmall {
            needed,
            got: sums.len(),
        });
    }
    let vote = Vote {
        k,
        t: 256 - bright as u32,
        votes: (k * k).div_ceil(2) as u32,
    };
    #[cfg(target_arch = "x86_64")]
    if crate::median::has_avx2() {
        #[allow(
            unsafe_code,
            reason = "enters the fused detection's AVX2 build once CPUID reported AVX2: \
                      twice the pixels per instruction in its row loops"
        )]
        // SAFETY: `lit_avx2` only needs AVX2, which CPUID just reported.
        return Ok(unsafe { lit_avx2(&vote, src, region, dst, sums) });
    }
    Ok(lit(&vote, src, region, dst, sums))
}

/// [`lit`] compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn lit_avx2(
    vote: &Vote,
    src: &FrameRef<'_>,
    region: Rect,
    dst: &mut FrameMut<'_>,
    sums: &mut [u32],
) -> Lit {
    lit(vote, src, region, dst, sums)
}

/// The body of [`majority_lit`] once its arguments are checked, inlined
/// into each instruction set's build.
#[inline(always)]
fn lit(
    vote: &Vote,
    src: &FrameRef<'_>,
    region: Rect,
    dst: &mut FrameMut<'_>,
    sums: &mut [u32],
) -> Lit {
    let (w, h, k) = (region.width, region.height, vote.k);
    let r = k / 2;
    let mut lit = Lit::default();
    if k < MIN_TILED {
        // Band by band, each band's 1s a box: the scan then skips what
        // lies between objects in different bands.
        for (i, y0) in (0..h).step_by(DENSE_BAND).enumerate() {
            let band = Rect {
                x: region.x,
                y: region.y + y0,
                width: w,
                height: DENSE_BAND.min(h - y0),
            };
            if let Some(ones) = vote.rows::<true>(src, band, dst, (0, y0), sums, i > 0) {
                lit.add(ones);
            }
        }
        return lit;
    }
    let (mut tiles, sums) = Tiles::new(src, region, r, vote.t, vote.votes, sums);
    let side = tiles.side;
    // Whether the vote's column counts are those of the full width up to
    // the last row of the band before.
    let mut carried = false;
    // Bands voted whole without counting their tiles, the last time a
    // mostly live band was met, and how many are left.
    let (mut skip, mut left) = (0, 0);
    for j in 0..tiles.down {
        let (y0, y1) = (j * side, ((j + 1) * side).min(h));
        let band = Rect {
            x: region.x,
            y: region.y + y0,
            width: w,
            height: y1 - y0,
        };
        let whole = left > 0 || {
            let live = tiles.band(src, j);
            2 * live > tiles.across
        };
        if whole {
            // Mostly live: the whole band, going on from the band above. The
            // bands after it are voted whole too, twice as many each time
            // (up to 16), so a dark frame costs little more than a vote.
            if left > 0 {
                left -= 1;
            } else {
                skip = (2 * skip).clamp(1, MAX_SKIP);
                left = skip;
            }
            let ones = vote.rows::<true>(src, band, dst, (0, y0), sums, carried);
            carried = true;
            if let Some(ones) = ones {
                lit.add(ones);
            }
            continue;
        }
        (skip, carried) = (0, false);
        for y in y0..y1 {
            dst.row_mut(y).fill(0);
        }
        let mut from = 0;
        while let Some((start, end)) = tiles.next_run(j, from) {
            let (x0, x1) = (start * side, (end * side).min(w));
            let run = Rect {
                x: region.x + x0,
                width: x1 - x0,
                ..band
            };
            if let Some(ones) = vote.rows::<true>(src, run, dst, (x0, y0), sums, false) {
                lit.add(ones);
            }
            from = end;
        }
    }
    lit
}

/// Adds 1 to `columns[x]` where `row[x]` is at most `darkest` (the vote's
/// column counts, the tiles' dark counts). Its own function, so that LLVM
/// knows the two do not overlap and vectorises it.
#[inline(always)]
fn add_dark(columns: &mut [u8], row: &[u8], darkest: u8) {
    for (c, &v) in columns.iter_mut().zip(row) {
        *c += u8::from(v <= darkest);
    }
}

/// Most bands voted whole in a row before the tiles are counted again.
const MAX_SKIP: usize = 16;

/// The smallest median the tiles are tried for. With byte vectors, voting
/// every pixel costs less up to k = 15 (x86-64 fused detection on the bench
/// scene, release, this vote before its AVX2 build: k = 7 8.4 → 4.1
/// instructions a pixel, k = 11 5.9 → 4.7, k = 15 5.3 → 5.2; at k = 17 5.4
/// → 12.4, so not there). Without them, at k = 3 a tile's neighbourhood is
/// 36 pixels for a vote of 5, which noise alone passes.
const MIN_TILED: usize = if vote::VECTOR { 17 } else { 5 };

/// Rows of a band of the vote below [`MIN_TILED`] whose 1s make one box.
const DENSE_BAND: usize = 16;

/// Most boxes a [`Lit`] keeps apart.
const BOXES: usize = 16;

/// Up to [`BOXES`] rectangles that together hold every 1 of a binary image.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Lit {
    boxes: [Rect; BOXES],
    len: usize,
}

impl Lit {
    /// The boxes.
    pub fn boxes(&self) -> &[Rect] {
        &self.boxes[..self.len]
    }

    /// Takes in `b`: merged into a box it meets or touches (and so on, while
    /// merged boxes meet others), a box of its own while there is room, else
    /// merged into the box that grows least.
    pub fn add(&mut self, mut b: Rect) {
        let mut i = 0;
        while i < self.len {
            if self.boxes[i].meets(&b) {
                b = self.boxes[i].union(&b);
                self.len -= 1;
                self.boxes[i] = self.boxes[self.len];
                i = 0;
            } else {
                i += 1;
            }
        }
        if self.len < BOXES {
            self.boxes[self.len] = b;
            self.len += 1;
            return;
        }
        let area = |r: Rect| r.width * r.height;
        let growth = |r: Rect| area(r.union(&b)) - area(r);
        let mut best = 0;
        for (i, &r) in self.boxes.iter().enumerate() {
            if growth(r) < growth(self.boxes[best]) {
                best = i;
            }
        }
        self.boxes[best] = self.boxes[best].union(&b);
    }
}
