//! 3×3 median one pixel at a time, for CPUs without vector min/max (ARMv7
//! without NEON, ARMv5TE, Cortex-M).
//!
//! The same selection as the vector k = 3 network (`network.rs`): the median
//! of (max of the column minima, median of the column medians, min of the
//! column maxima), which is exact. Here the sorted columns slide through
//! registers instead of going through rank rows in memory, and two
//! neighbouring outputs share the work on their two common columns: about 16
//! byte min/max ops per pixel, 3 loads and 1 store, and no scratch. In ARM
//! state (ARMv4T to ARMv7 without NEON) the loop over output pairs is
//! assembly (`scalar3/arm.rs`): 37.4 instead of 47.7 ARMv5TE instructions
//! per pixel (release build); Thumb (Cortex-M) runs the loop below.

use crate::{FrameMut, FrameRef};

#[cfg(homing_arm_state)]
mod arm;

/// One sorted window column: (min, median, max), each a pixel value held in
/// a `u32` so that ARM does not zero-extend it after every min/max.
type Column = (u32, u32, u32);

#[inline(always)]
fn sort3(a: u8, b: u8, c: u8) -> Column {
    let (a, b, c) = (u32::from(a), u32::from(b), u32::from(c));
    let (p, q) = (a.min(b), a.max(b));
    let pc = p.max(c);
    (p.min(c), q.min(pc), q.max(pc))
}

#[inline(always)]
fn med3(a: u32, b: u32, c: u32) -> u32 {
    a.min(b).max(a.max(b).min(c))
}

/// The median of the window of sorted columns `l`, `m`, `r` (a pixel value).
#[inline(always)]
fn window(l: Column, m: Column, r: Column) -> u8 {
    med3(
        l.0.max(m.0).max(r.0),
        med3(l.1, m.1, r.1),
        l.2.min(m.2).min(r.2),
    ) as u8
}

/// Writes the 3×3 median of `src` into `dst` (same size), border replicate.
pub(super) fn median3(src: &FrameRef<'_>, dst: &mut FrameMut<'_>) {
    let w = src.width();
    for y in 0..src.height() {
        let y = y as isize;
        let (a, b, c) = (
            &src.row_clamped(y - 1)[..w],
            &src.row_clamped(y)[..w],
            &src.row_clamped(y + 1)[..w],
        );
        let out = &mut dst.row_mut(y as usize)[..w];
        let col = |x: usize| sort3(a[x], b[x], c[x]);
        // Columns x − 1 and x; column −1 is column 0 (border replicate).
        let (mut left, mut here) = (col(0), col(0));
        #[allow(unused_mut, reason = "only the ARM loop starts further on")]
        let mut done = 0;
        #[cfg(homing_arm_state)]
        if let Some((n, l, h)) = arm::pairs(a, b, c, out, left, here) {
            (done, left, here) = (n, l, h);
        }
        // Outputs x and x + 1 (x even) from columns x − 1 to x + 2, while
        // x + 2 < w: columns x + 1 and x + 2 are the pairs of a[1..] etc.
        let pairs = out
            .as_chunks_mut::<2>()
            .0
            .iter_mut()
            .zip(a[1..].as_chunks::<2>().0)
            .zip(b[1..].as_chunks::<2>().0)
            .zip(c[1..].as_chunks::<2>().0)
            .skip(done);
        let mut x = 2 * done;
        for (((o, a), b), c) in pairs {
            let (next, last) = (sort3(a[0], b[0], c[0]), sort3(a[1], b[1], c[1]));
            let lo = here.0.max(next.0);
            let hi = here.2.min(next.2);
            let (s, t) = (here.1.min(next.1), here.1.max(next.1));
            *o = [
                med3(lo.max(left.0), s.max(t.min(left.1)), hi.min(left.2)) as u8,
                med3(lo.max(last.0), s.max(t.min(last.1)), hi.min(last.2)) as u8,
            ];
            (left, here) = (next, last);
            x += 2;
        }
        // The last one or two outputs; column w is column w − 1.
        while x < w {
            let next = col((x + 1).min(w - 1));
            out[x] = window(left, here, next);
            (left, here) = (here, next);
            x += 1;
        }
    }
}
