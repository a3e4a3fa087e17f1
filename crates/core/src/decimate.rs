//! Shrinking a region of a frame by an integer factor, each output pixel the
//! rounded mean of a factor × factor block, so that a large object can be
//! searched for on a quarter (or a sixteenth) of the pixels.

use crate::{Error, FrameMut, FrameRef, Rect};

/// Largest shrink factor.
pub const MAX_FACTOR: usize = 16;

/// The output size of `region` shrunk by `factor`: each side divided,
/// rounding down (a partial block at the right or bottom edge is dropped),
/// at least 1 when the side is at least `factor`.
pub const fn size(region: Rect, factor: usize) -> (usize, usize) {
    (region.width / factor, region.height / factor)
}

/// Writes the mean of each `factor`×`factor` block of `region` of `src`
/// into `dst`, which is [`size`]`(region, factor)`; means round half up.
/// Cost: one add per source pixel. Fails on a factor of 0 or above
/// [`MAX_FACTOR`], a region outside the frame or smaller than one block,
/// or a destination of another size.
pub fn decimate(
    src: &FrameRef<'_>,
    region: Rect,
    factor: usize,
    dst: &mut FrameMut<'_>,
) -> Result<(), Error> {
    if factor == 0 || factor > MAX_FACTOR {
        return Err(Error::BadFactor(factor));
    }
    let area = src.region(region)?;
    let (w, h) = size(region, factor);
    if w == 0 || h == 0 {
        return Err(Error::ZeroSize {
            width: w,
            height: h,
        });
    }
    if (dst.width(), dst.height()) != (w, h) {
        return Err(Error::SizeMismatch {
            src: (w, h),
            dst: (dst.width(), dst.height()),
        });
    }
    let cells = (factor * factor) as u32;
    let mut sums = [0u32; 4096 / MAX_FACTOR];
    for y in 0..h {
        let out = dst.row_mut(y);
        for chunk in 0..w.div_ceil(sums.len()) {
            let x0 = chunk * sums.len();
            let n = sums.len().min(w - x0);
            let sums = &mut sums[..n];
            sums.fill(0);
            for dy in 0..factor {
                let row = &area.row(y * factor + dy)[x0 * factor..(x0 + n) * factor];
                for (s, block) in sums.iter_mut().zip(row.chunks_exact(factor)) {
                    *s += block.iter().map(|&v| v as u32).sum::<u32>();
                }
            }
            for (o, &s) in out[x0..x0 + n].iter_mut().zip(sums.iter()) {
                *o = ((s + cells / 2) / cells) as u8;
            }
        }
    }
    Ok(())
}
