//! Perreault–Hébert constant-time median for k ≥ 7.
//!
//! Every column keeps a histogram of the `k` pixels above and below the current
//! row (fine: 256 bins, coarse: 16 bins of 16 values), updated by one removal and
//! one insertion per row. The window histogram is the sum of `k` column
//! histograms: its coarse level slides along the row by adding the entering
//! column and subtracting the leaving one; a fine 16-bin segment is only brought
//! up to date when the median search enters it (lazily, from where it was last
//! used, or summed afresh when that is cheaper). Column counts never exceed
//! k ≤ 255, so column histograms are bytes; window counts are `u16`.

use crate::{Frame, FrameMut};

const BINS: usize = 256;
const COARSE: usize = 16;
const SEG: usize = BINS / COARSE;

/// Bytes of scratch for column histograms of a frame `width` pixels wide.
pub(super) const fn scratch_len(width: usize) -> usize {
    width * (BINS + COARSE)
}

/// Column index `x` clamped into `0..width` (replicate border).
#[inline(always)]
fn clamp(x: isize, width: usize) -> usize {
    x.clamp(0, width as isize - 1) as usize
}

/// Median for odd `k` ≥ 7; about 100 ops per pixel whatever `k`.
pub(super) fn median(src: &Frame<'_>, dst: &mut FrameMut<'_>, k: usize, scratch: &mut [u8]) {
    let w = src.width();
    let r = (k / 2) as isize;
    let (fine, rest) = scratch.split_at_mut(w * BINS);
    let coarse = &mut rest[..w * COARSE];
    fine.fill(0);
    coarse.fill(0);
    for dy in -r..=r {
        for (x, &v) in src.row_clamped(dy).iter().enumerate() {
            fine[x * BINS + v as usize] += 1;
            coarse[x * COARSE + (v as usize >> 4)] += 1;
        }
    }
    // The median is the smallest value with more than `half` pixels at or below it.
    let half = (k * k / 2) as u16;
    for y in 0..src.height() {
        let yi = y as isize;
        if y > 0 {
            let (out, inp) = (src.row_clamped(yi - r - 1), src.row_clamped(yi + r));
            for (x, (&o, &i)) in out.iter().zip(inp).enumerate() {
                fine[x * BINS + o as usize] -= 1;
                coarse[x * COARSE + (o as usize >> 4)] -= 1;
                fine[x * BINS + i as usize] += 1;
                coarse[x * COARSE + (i as usize >> 4)] += 1;
            }
        }
        let mut window_coarse = [0u16; COARSE];
        let mut window_fine = [0u16; BINS];
        // Column at which each fine segment was last current; far in the past = stale.
        // Catching up costs two column ops per step, summing afresh costs k: catch
        // up only while the gap is at most k / 2.
        let mut current = [isize::MIN / 2; COARSE];
        for dx in -r..=r {
            add(&mut window_coarse, &coarse[clamp(dx, w) * COARSE..][..COARSE]);
        }
        let out = dst.row_mut(y);
        for (x, px) in out.iter_mut().enumerate() {
            let xi = x as isize;
            if x > 0 {
                add(&mut window_coarse, &coarse[clamp(xi + r, w) * COARSE..][..COARSE]);
                sub(&mut window_coarse, &coarse[clamp(xi - r - 1, w) * COARSE..][..COARSE]);
            }
            let mut below = 0u16;
            let mut c = 0;
            while c < COARSE - 1 && below + window_coarse[c] <= half {
                below += window_coarse[c];
                c += 1;
            }
            let seg = &mut window_fine[c * SEG..][..SEG];
            let column = |cx: isize| &fine[clamp(cx, w) * BINS + c * SEG..][..SEG];
            let last = current[c];
            if xi - last > r {
                seg.fill(0);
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
            let mut v = 0;
            while v < SEG - 1 && below + seg[v] <= half {
                below += seg[v];
                v += 1;
            }
            *px = (c * SEG + v) as u8;
        }
    }
}

#[inline(always)]
fn add(acc: &mut [u16], col: &[u8]) {
    for (a, &c) in acc.iter_mut().zip(col) {
        *a += c as u16;
    }
}

#[inline(always)]
fn sub(acc: &mut [u16], col: &[u8]) {
    for (a, &c) in acc.iter_mut().zip(col) {
        *a -= c as u16;
    }
}
