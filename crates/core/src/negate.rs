//! Negation (`255 - x`) and thresholding of 8-bit frames.

use crate::frame::same_size;
use crate::{Error, FrameMut, FrameRef};

/// Replaces every pixel by `255 - x`, in place; one op per pixel, no border.
pub fn negate_in_place(frame: &mut FrameMut<'_>) {
    for y in 0..frame.height() {
        for p in frame.row_mut(y) {
            *p = 255 - *p;
        }
    }
}

/// Writes `255 - x` of `src` into `dst` (same size); one op per pixel, no border.
pub fn negate(src: &FrameRef<'_>, dst: &mut FrameMut<'_>) -> Result<(), Error> {
    same_size(src, dst)?;
    for y in 0..src.height() {
        for (d, s) in dst.row_mut(y).iter_mut().zip(src.row(y)) {
            *d = 255 - *s;
        }
    }
    Ok(())
}

/// Writes 1 where `src >= bright` and 0 elsewhere into `dst`; one op per pixel.
pub fn threshold(src: &FrameRef<'_>, dst: &mut FrameMut<'_>, bright: u8) -> Result<(), Error> {
    same_size(src, dst)?;
    for y in 0..src.height() {
        for (d, s) in dst.row_mut(y).iter_mut().zip(src.row(y)) {
            *d = u8::from(*s >= bright);
        }
    }
    Ok(())
}
