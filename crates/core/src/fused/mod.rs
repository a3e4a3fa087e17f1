//! The fused detection front end: median → negate → threshold in one pass.
//!
//! `255 - median(window) >= bright` holds exactly when the median is below
//! `t = 256 - bright`, which holds exactly when more than half of the k×k
//! window is below `t`. So the binary "bright" image is a majority vote over
//! the thresholded input, computed from running column counts and a prefix sum
//! along each row; the median itself is never formed. Tiles whose
//! neighbourhood holds too few dark pixels for any vote to pass are written
//! as 0 without being voted on ([`tiles`]): on a frame of background with
//! one object, most of the frame.

mod tiles;

use crate::frame::same_size;
use crate::median::{check_kernel, MAX_KERNEL};
use crate::{Error, FrameMut, FrameRef, Rect};
use tiles::Tiles;

/// `u32` scratch [`majority`] needs for frames up to `width` pixels wide.
pub const fn scratch_len(width: usize) -> usize {
    dense_needed(width, MAX_KERNEL / 2) + tiles::scratch_len(width)
}

/// `u32` scratch the vote over `width` columns of radius `r` needs: the
/// column counts (at most `width + 2r`) and their prefix sums.
const fn dense_needed(width: usize, r: usize) -> usize {
    2 * width + 4 * r + 1
}

/// Writes 1 where `255 - median_k(src) >= bright`, else 0, into `dst` (same size).
///
/// Border replicate, as [`crate::median()`]. Cost per pixel: about 1 op to
/// count the dark pixels of each tile, and about 6 integer ops whatever `k`
/// where a tile may vote bright. `sums` must hold [`scratch_len`]`(width)` values.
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
    let (w, h, r) = (region.width, region.height, k / 2);
    let needed = tiles::needed(w, r) + dense_needed(w, r);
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
    let mut lit = Lit::default();
    if k < MIN_TILED {
        // Every pixel voted, so finding the 1s would cost a tenth more here.
        vote.rows::<false>(src, region, dst, (0, 0), sums, false);
        lit.add(Rect {
            x: 0,
            y: 0,
            ..region
        });
        return Ok(lit);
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
        tiles.runs(j, |start, end| {
            let (x0, x1) = (start * side, (end * side).min(w));
            let run = Rect {
                x: region.x + x0,
                width: x1 - x0,
                ..band
            };
            if let Some(ones) = vote.rows::<true>(src, run, dst, (x0, y0), sums, false) {
                lit.add(ones);
            }
        });
    }
    Ok(lit)
}

/// Most bands voted whole in a row before the tiles are counted again.
const MAX_SKIP: usize = 16;

/// The smallest median the tiles are tried for: at k = 3 a tile's
/// neighbourhood is 36 pixels for a vote of 5, which noise alone passes.
const MIN_TILED: usize = 5;

/// One majority vote: window side `k`, dark below `t`, bright from `votes` dark.
struct Vote {
    k: usize,
    t: u32,
    votes: u32,
}

impl Vote {
    /// Votes the pixels of `run` (frame coordinates) into `dst` with its
    /// corner at `at`; `sums` holds [`dense_needed`]`(run.width, k / 2)`,
    /// and with `carried` the column counts of the same columns for the row
    /// above `run` (left there by the call that voted that row). Returns
    /// the bounding box (in `dst`) of the 1s it wrote if `FIND`, else `None`.
    fn rows<const FIND: bool>(
        &self,
        src: &FrameRef<'_>,
        run: Rect,
        dst: &mut FrameMut<'_>,
        at: (usize, usize),
        sums: &mut [u32],
        carried: bool,
    ) -> Option<Rect> {
        let (w, fw, k) = (run.width, src.width(), self.k);
        let r = k / 2;
        // The padded columns run.x - r .. run.x + w + r: `lead` copies of
        // frame column 0, the frame's columns c0..c1, `tail` copies of its last.
        let lead = r.saturating_sub(run.x);
        let c0 = run.x.saturating_sub(r);
        let c1 = (run.x + w + r).min(fw);
        let tail = (run.x + w + r).saturating_sub(fw);
        let columns = c1 - c0;
        let (column, rest) = sums.split_at_mut(columns);
        let prefix = &mut rest[..w + 2 * r + 1];
        let t = self.t;
        let dark = |v: u8| u32::from((v as u32) < t);
        let (ri, y0) = (r as isize, run.y as isize);
        let mut ones = Ones::default();
        if !carried {
            column.fill(0);
            for dy in -ri..=ri {
                for (c, &v) in column.iter_mut().zip(&src.row_clamped(y0 + dy)[c0..c1]) {
                    *c += dark(v);
                }
            }
        }
        for y in 0..run.height {
            let yi = y0 + y as isize;
            if y > 0 || carried {
                let (out, inp) = (src.row_clamped(yi - ri - 1), src.row_clamped(yi + ri));
                for ((c, &o), &i) in column.iter_mut().zip(&out[c0..c1]).zip(&inp[c0..c1]) {
                    *c = *c + dark(i) - dark(o);
                }
            }
            // prefix[i] = sum of the padded column counts before padded index i.
            let (left, rest) = prefix[1..].split_at_mut(lead);
            let (middle, right) = rest.split_at_mut(columns);
            let mut acc = 0;
            prefix_pad(left, column[0], &mut acc);
            for (p, &c) in middle.iter_mut().zip(column.iter()) {
                acc += c;
                *p = acc;
            }
            prefix_pad(&mut right[..tail], column[columns - 1], &mut acc);
            prefix[0] = 0;
            let (lower, upper) = (&prefix[..w], &prefix[k..k + w]);
            let out = &mut dst.row_mut(at.1 + y)[at.0..at.0 + w];
            let mut any = 0;
            for ((d, &hi), &lo) in out.iter_mut().zip(upper).zip(lower) {
                *d = u8::from(hi - lo >= self.votes);
                any |= *d;
            }
            if FIND && any != 0 {
                ones.add_row(out, at.0, at.1 + y);
            }
        }
        ones.rect()
    }
}

/// Continues a running sum over `out.len()` copies of `c`.
fn prefix_pad(out: &mut [u32], c: u32, acc: &mut u32) {
    for p in out {
        *acc += c;
        *p = *acc;
    }
}

/// The bounding box of the 1s seen so far, row by row.
#[derive(Default)]
struct Ones {
    /// Columns `x0..=x1`, rows `y0..=y1`, once any 1 is seen.
    seen: Option<(usize, usize, usize, usize)>,
}

impl Ones {
    /// Takes in the 1s of `px`, which is row `y` from column `x` on.
    fn add_row(&mut self, px: &[u8], x: usize, y: usize) {
        let Some(a) = px.iter().position(|&v| v != 0) else {
            return;
        };
        let b = px.iter().rposition(|&v| v != 0).unwrap_or(a);
        let (a, b) = (x + a, x + b);
        self.seen = Some(match self.seen {
            None => (a, b, y, y),
            Some((x0, x1, y0, _)) => (x0.min(a), x1.max(b), y0, y),
        });
    }

    /// The box, `None` when no 1 was seen.
    fn rect(&self) -> Option<Rect> {
        self.seen.map(|(x0, x1, y0, y1)| Rect {
            x: x0,
            y: y0,
            width: x1 + 1 - x0,
            height: y1 + 1 - y0,
        })
    }
}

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
