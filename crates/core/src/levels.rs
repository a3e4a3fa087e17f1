//! The bright threshold from the frame itself, so lighting changes do not
//! turn the whole background into "object" or the object into background.

use crate::FrameRef;

/// Sample spacing in pixels, both ways.
const STEP: usize = 8;

/// The `bright` threshold (of the negated image) for `frame`: a pixel counts
/// as dark when it is below half the 80th percentile of the frame's levels,
/// taken on a grid of every 8th pixel of every 8th row (so it costs about
/// 1/64 of a pass). The object may cover up to a fifth of the frame before it
/// moves the percentile. Returns 1 to 255.
pub fn auto_bright(frame: &FrameRef<'_>) -> u8 {
    let mut histogram = [0u32; 256];
    let mut n = 0u32;
    for y in (STEP / 2..frame.height()).step_by(STEP) {
        for &v in frame.row(y).iter().skip(STEP / 2).step_by(STEP) {
            histogram[v as usize] += 1;
            n += 1;
        }
    }
    if n == 0 {
        // Smaller than the grid: take the centre pixel.
        histogram[frame.get(frame.width() / 2, frame.height() / 2) as usize] = 1;
        n = 1;
    }
    let rank = (n as u64 * 8).div_ceil(10) as u32;
    let mut seen = 0;
    let mut level = 255;
    for (v, &count) in histogram.iter().enumerate() {
        seen += count;
        if seen >= rank {
            level = v as u32;
            break;
        }
    }
    // Dark: below t = level / 2, which is `255 - x >= 256 - t` once negated.
    let t = (level / 2).clamp(1, 255);
    (256 - t) as u8
}
