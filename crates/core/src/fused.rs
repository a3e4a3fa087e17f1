//! The fused detection front end: median → negate → threshold in one pass.
//!
//! `255 - median(window) >= bright` holds exactly when the median is below
//! `t = 256 - bright`, which holds exactly when more than half of the k×k
//! window is below `t`. So the binary "bright" image is a majority vote over
//! the thresholded input, computed from running column counts and a prefix sum
//! along each row; the median itself is never formed.

use crate::frame::same_size;
use crate::median::{check_kernel, MAX_KERNEL};
use crate::{Error, FrameMut, FrameRef, Rect};

/// `u32` scratch [`majority`] needs for frames up to `width` pixels wide.
pub const fn scratch_len(width: usize) -> usize {
    2 * width + 2 * (MAX_KERNEL / 2) + 1
}

/// Writes 1 where `255 - median_k(src) >= bright`, else 0, into `dst` (same size).
///
/// Border replicate, as [`crate::median()`]. Cost per pixel: about 6 integer ops
/// whatever `k`. `sums` must hold [`scratch_len`]`(width)` values.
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
/// counts to start. `sums` must hold [`scratch_len`]`(region.width)` values.
// Out of line on purpose: generic callers (the searcher, the detector) are
// instantiated in the crates using them, which the robot profile builds for
// size, and fat LTO would inline this into them and optimise it for size too.
#[inline(never)]
pub fn majority_region(
    src: &FrameRef<'_>,
    region: Rect,
    dst: &mut FrameMut<'_>,
    k: usize,
    bright: u8,
    sums: &mut [u32],
) -> Result<(), Error> {
    check_kernel(k)?;
    let area = src.region(region)?;
    same_size(&area, dst)?;
    let (w, fw) = (region.width, src.width());
    let r = k / 2;
    let needed = 2 * w + 2 * r + 1;
    if sums.len() < needed {
        return Err(Error::ScratchTooSmall {
            needed,
            got: sums.len(),
        });
    }
    // The padded columns region.x - r .. region.x + w + r: `lead` copies of
    // frame column 0, the frame's columns c0..c1, `tail` copies of its last.
    let lead = r.saturating_sub(region.x);
    let c0 = region.x.saturating_sub(r);
    let c1 = (region.x + w + r).min(fw);
    let tail = (region.x + w + r).saturating_sub(fw);
    let columns = c1 - c0;
    let (column, rest) = sums.split_at_mut(columns);
    let prefix = &mut rest[..w + 2 * r + 1];
    let t = 256 - bright as u32;
    let dark = |v: u8| u32::from((v as u32) < t);
    let votes = (k * k).div_ceil(2) as u32;
    let (ri, y0) = (r as isize, region.y as isize);
    column.fill(0);
    for dy in -ri..=ri {
        for (c, &v) in column.iter_mut().zip(&src.row_clamped(y0 + dy)[c0..c1]) {
            *c += dark(v);
        }
    }
    for y in 0..region.height {
        let yi = y0 + y as isize;
        if y > 0 {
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
        for ((d, &hi), &lo) in dst.row_mut(y).iter_mut().zip(upper).zip(lower) {
            *d = u8::from(hi - lo >= votes);
        }
    }
    Ok(())
}

/// Continues a running sum over `out.len()` copies of `c`.
fn prefix_pad(out: &mut [u32], c: u32, acc: &mut u32) {
    for p in out {
        *acc += c;
        *p = *acc;
    }
}
