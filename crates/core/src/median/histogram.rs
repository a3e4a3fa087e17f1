//! Perreault–Hébert constant-time median for k ≥ 7.
//!
//! Every column keeps a histogram of the `k` pixels above and below the current
//! row, at two levels: coarse (16 bins of 16 values) and fine (16 segments of 16
//! values). Both are stored *cumulatively* within their 16 bins (entry `i`
//! counts the bins `0..=i`), so inserting or removing a pixel is one 16-byte
//! vector add, and finding the median bin is one vector compare and a count:
//! no search loop, no branches. The window histogram is the sum of `k` column
//! histograms: its coarse level slides along the row by adding the entering
//! column and subtracting the leaving one; a fine segment is brought up to date
//! only when the median falls into it (lazily, from where it was last used, or
//! summed afresh when that is cheaper). Column counts never exceed k ≤ 255, so
//! column histograms are bytes; window counts are `u16`.

use crate::{Frame, FrameMut};

const SEG: usize = 16;
const COARSE: usize = 256 / SEG;

/// One column's cumulative counts over 16 bins (coarse, or one fine segment).
type Bins = [u8; SEG];
/// A window's cumulative counts over 16 bins.
type Counts = [u16; SEG];

/// `STEP[b]` adds one pixel in bin `b` to cumulative counts: 1 from `b` on.
const STEP: [Bins; SEG] = {
    let mut t = [[0u8; SEG]; SEG];
    let mut b = 0;
    while b < SEG {
        let mut i = b;
        while i < SEG {
            t[b][i] = 1;
            i += 1;
        }
        b += 1;
    }
    t
};

/// Bytes of scratch for column histograms of a frame `width` pixels wide.
pub(super) const fn scratch_len(width: usize) -> usize {
    width * (COARSE + 1) * SEG
}

/// Column index `x` clamped into `0..width` (replicate border).
#[inline(always)]
fn clamp(x: isize, width: usize) -> usize {
    x.clamp(0, width as isize - 1) as usize
}

/// Median for odd `k` ≥ 7; about 40 ops per pixel whatever `k`.
pub(super) fn median(src: &Frame<'_>, dst: &mut FrameMut<'_>, k: usize, scratch: &mut [u8]) {
    let w = src.width();
    let r = (k / 2) as isize;
    let (bins, _) = scratch[..scratch_len(w)].as_chunks_mut::<SEG>();
    // fine[x * COARSE + c] covers values 16 c ..= 16 c + 15 of column x; coarse[x]
    // covers all 16 coarse bins of column x.
    let (fine, coarse) = bins.split_at_mut(w * COARSE);
    for b in fine.iter_mut().chain(coarse.iter_mut()) {
        *b = [0; SEG];
    }
    for dy in -r..=r {
        for (x, &v) in src.row_clamped(dy).iter().enumerate() {
            insert(fine, coarse, x, v);
        }
    }
    // The median is the smallest value with more than `half` pixels at or below it.
    let half = (k * k / 2) as u16;
    for y in 0..src.height() {
        let yi = y as isize;
        if y > 0 {
            let (out, inp) = (src.row_clamped(yi - r - 1), src.row_clamped(yi + r));
            for (x, (&o, &i)) in out.iter().zip(inp).enumerate() {
                remove(fine, coarse, x, o);
                insert(fine, coarse, x, i);
            }
        }
        let (fine, coarse) = (&*fine, &*coarse);
        let mut window_coarse: Counts = [0; SEG];
        let mut window_fine = [[0u16; SEG]; COARSE];
        // Column at which each fine segment was last current; far in the past = stale.
        // Catching up costs two column ops per step, summing afresh costs k: catch
        // up only while the gap is at most k / 2.
        let mut current = [isize::MIN / 2; COARSE];
        for dx in -r..=r {
            add(&mut window_coarse, &coarse[clamp(dx, w)]);
        }
        for (x, px) in dst.row_mut(y).iter_mut().enumerate() {
            let xi = x as isize;
            if x > 0 {
                add(&mut window_coarse, &coarse[clamp(xi + r, w)]);
                sub(&mut window_coarse, &coarse[clamp(xi - r - 1, w)]);
            }
            let c = rank(&window_coarse, 0, half);
            let below = if c == 0 { 0 } else { window_coarse[c - 1] };
            let seg = &mut window_fine[c];
            let column = |cx: isize| &fine[clamp(cx, w) * COARSE + c];
            let last = current[c];
            if xi - last > r {
                *seg = [0; SEG];
                for cx in xi - r..=xi + r {
                    add(seg, column(cx));
                }
            } else {
                for cx in last + 1..=xi {
                    add(seg, column(cx + r));
                    sub(seg, column(cx - r - 1));
                }
            }
            current[c] = xi;
            *px = (c * SEG + rank(seg, below, half)) as u8;
        }
    }
}

/// Adds value `v` to the histograms of column `x`.
#[inline(always)]
fn insert(fine: &mut [Bins], coarse: &mut [Bins], x: usize, v: u8) {
    let (c, f) = ((v >> 4) as usize, (v & 15) as usize);
    for i in 0..SEG {
        fine[x * COARSE + c][i] += STEP[f][i];
        coarse[x][i] += STEP[c][i];
    }
}

/// Removes value `v` from the histograms of column `x`.
#[inline(always)]
fn remove(fine: &mut [Bins], coarse: &mut [Bins], x: usize, v: u8) {
    let (c, f) = ((v >> 4) as usize, (v & 15) as usize);
    for i in 0..SEG {
        fine[x * COARSE + c][i] -= STEP[f][i];
        coarse[x][i] -= STEP[c][i];
    }
}

/// The first bin whose cumulative count plus `below` exceeds `half`.
#[inline(always)]
fn rank(cumulative: &Counts, below: u16, half: u16) -> usize {
    let mut n = 0;
    for &v in cumulative {
        n += usize::from(below + v <= half);
    }
    n.min(SEG - 1)
}

#[inline(always)]
fn add(acc: &mut Counts, col: &Bins) {
    for i in 0..SEG {
        acc[i] += col[i] as u16;
    }
}

#[inline(always)]
fn sub(acc: &mut Counts, col: &Bins) {
    for i in 0..SEG {
        acc[i] -= col[i] as u16;
    }
}
