//! Median filter with an odd k×k window, border replicate (clamp to edge).
//!
//! Output is the exact median of the clamped window, the same as OpenCV's
//! `medianBlur` on 8-bit images, for every odd k from 1 to 255 and any frame
//! size down to 1×1 (windows larger than the frame included). Each k runs the
//! algorithm that is fastest for it:
//!
//! * k = 1 copies;
//! * k = 3 to 9: sorting networks over whole rows (`network.rs`): columns of
//!   the window are sorted once per row and shared by neighbouring pixels;
//!   at k = 3 a pruned selection network runs on 16 pixels at a time, at
//!   k = 5, 7, 9 generated merge networks (`network5.rs` …) share the work of
//!   two neighbouring windows on their common columns;
//! * k ≥ 11: Perreault–Hébert constant-time median (`histogram.rs`): per-column
//!   histograms with a coarse (16-bin) and fine (256-bin) level, updated lazily.

mod histogram;
mod network;
mod network5;
mod network7;
mod network9;

use crate::frame::same_size;
use crate::{Error, Frame, FrameMut};

/// Largest median window side supported.
pub const MAX_KERNEL: usize = 255;

/// Checks that `k` is an odd window side from 1 to [`MAX_KERNEL`].
pub fn check_kernel(k: usize) -> Result<(), Error> {
    if k % 2 == 1 && k <= MAX_KERNEL {
        Ok(())
    } else {
        Err(Error::BadKernel(k))
    }
}

/// Bytes of scratch [`median`] needs for frames up to `width` pixels wide at window `k`.
pub const fn scratch_len(width: usize, k: usize) -> usize {
    match k {
        0..=2 => 0,
        3 | 5 | 7 | 9 => network::scratch_len(width, k),
        _ => histogram::scratch_len(width, k),
    }
}

/// Writes the k×k median of `src` into `dst` (same size), border replicate.
///
/// Cost per pixel: about 18 byte min/max ops at k = 3, 59 at k = 5, 158 at
/// k = 7 and 369 at k = 9 (on 16 pixels at once), a constant of about 115
/// x86-64 instructions for k = 11 to 15 and 130 above. `scratch` must hold [`scratch_len`]`(width, k)` bytes.
pub fn median(
    src: &Frame<'_>,
    dst: &mut FrameMut<'_>,
    k: usize,
    scratch: &mut [u8],
) -> Result<(), Error> {
    check_kernel(k)?;
    same_size(src, dst)?;
    let needed = scratch_len(src.width(), k);
    if scratch.len() < needed {
        return Err(Error::ScratchTooSmall {
            needed,
            got: scratch.len(),
        });
    }
    match k {
        1 => {
            for y in 0..src.height() {
                dst.row_mut(y).copy_from_slice(src.row(y));
            }
        }
        3 => network::median3(src, dst, scratch),
        5 => network::shared(src, dst, scratch, &network5::NETWORKS),
        7 => network::shared(src, dst, scratch, &network7::NETWORKS),
        9 => network::shared(src, dst, scratch, &network9::NETWORKS),
        _ => histogram::median(src, dst, k, scratch),
    }
    Ok(())
}
