//! The majority vote over a run of pixels, row by row, in byte vectors.
//!
//! Each padded column keeps a count of the dark pixels of its k rows (a
//! byte: k ≤ 255), moved down a row by adding the entering row and
//! removing the leaving one, a loop over the row that the compiler
//! vectorises. A pixel's vote is the sum of the k counts from its column
//! on: with byte vectors and k ≤ 15 (sums ≤ 225), k shifted rows of counts
//! added, also vectorised; otherwise the difference of two prefix sums
//! along the row.
//!
//! Against the vote before this one (column counts and prefix sums in
//! `u32`, one pixel at a time), on the 640×480 bench scene's fused
//! detection, x86-64 release build (`qemu-icount`, `-cpu max`): k = 5 9.4 →
//! 2.2 instructions a pixel, k = 11 5.9 → 2.2, k = 21 5.6 → 5.0 (with the
//! dense vote up to k = 15, see `MIN_TILED`). Tried and dropped: sums of 2,
//! 4, 8 … counts in 16-bit lanes added up by the bits of k (k = 21 and 31:
//! 7.2 and 7.8 against 5.6 and 6.3, and 1.3 times the time).

use super::add_dark;
use crate::{FrameMut, FrameRef, Rect};

/// `u32` scratch a vote over `width` columns of radius `r` needs: a byte
/// count per padded column (`width + 2r`, in whole words) and their prefix
/// sums, one more.
pub(super) const fn needed(width: usize, r: usize) -> usize {
    let n = width + 2 * r;
    n.div_ceil(4) + n + 1
}

/// A prefix sum of the counts along a row, wrapping (a window's sum, at
/// most 255², fits either): 16 bits for twice the lanes of a vector, 32
/// without vectors, where 16-bit sums cost more masking (ARMv5TE fused
/// detection k = 21: 15.7 instructions a pixel with 16 bits, 15.5 with 32).
#[cfg(any(target_feature = "sse2", homing_neon))]
type Sum = u16;
/// See the vector targets' `Sum`.
#[cfg(not(any(target_feature = "sse2", homing_neon)))]
type Sum = u32;

/// Whether the window sums are taken in byte vectors (SSE2, NEON) up to
/// k = 15. Without them (ARMv5TE, ARMv7 without NEON, Cortex-M) the k taps
/// would cost k loads and adds a pixel; the running sum costs about 7.
pub(super) const VECTOR: bool = cfg!(any(target_feature = "sse2", homing_neon));

/// One majority vote: window side `k`, dark below `t`, bright from `votes` dark.
pub(super) struct Vote {
    /// Window side, odd, 1 to 255.
    pub k: usize,
    /// Dark below this level, 1 to 256.
    pub t: u32,
    /// Dark pixels that make a window bright.
    pub votes: u32,
}

impl Vote {
    /// Votes the pixels of `run` (frame coordinates) into `dst` with its
    /// corner at `at`; `sums` holds [`needed`]`(run.width, k / 2)`, and
    /// with `carried` the column counts of the same columns for the row
    /// above `run` (left there by the call that voted that row). Returns
    /// the bounding box (in `dst`) of the 1s it wrote if `FIND`, else `None`.
    /// Inlined into the fused detection's AVX2 build on x86-64; out of line
    /// elsewhere (inlined, the ARMv7 robot binary's tracked frame took 5.0
    /// instructions a pixel against release's 4.7).
    #[cfg_attr(target_arch = "x86_64", inline(always))]
    pub fn rows<const FIND: bool>(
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
        // frame column 0, the frame's columns c0..c1, then copies of its last.
        let lead = r.saturating_sub(run.x);
        let c0 = run.x.saturating_sub(r);
        let c1 = (run.x + w + r).min(fw);
        let n = w + 2 * r;
        let bytes: &mut [u8] = bytemuck::cast_slice_mut(sums);
        let (column, rest) = bytes.split_at_mut(n.next_multiple_of(4));
        let column = &mut column[..n];
        let prefix: &mut [Sum] = bytemuck::cast_slice_mut(rest);
        // t = 256 − bright is 1 to 256.
        let darkest = (self.t - 1) as u8;
        let (ri, y0) = (r as isize, run.y as isize);
        let mut ones = Ones::default();
        if !carried {
            let own = &mut column[lead..lead + c1 - c0];
            own.fill(0);
            for dy in -ri..=ri {
                add_dark(own, &src.row_clamped(y0 + dy)[c0..c1], darkest);
            }
        }
        for y in 0..run.height {
            let yi = y0 + y as isize;
            let own = &mut column[lead..lead + c1 - c0];
            if y > 0 || carried {
                let (out, inp) = (src.row_clamped(yi - ri - 1), src.row_clamped(yi + ri));
                slide(own, &inp[c0..c1], &out[c0..c1], darkest);
            }
            let (first, last) = (own.first().copied(), own.last().copied());
            let (first, last) = (first.unwrap_or(0), last.unwrap_or(0));
            column[..lead].fill(first);
            column[lead + c1 - c0..].fill(last);
            let out = &mut dst.row_mut(at.1 + y)[at.0..at.0 + w];
            let any = window_votes(column, k, self.votes, out, prefix);
            if FIND && any {
                ones.add_row(out, at.0, at.1 + y);
            }
        }
        ones.rect()
    }
}

/// Moves the counts of `column` down a row: `inp` enters, `out` leaves.
#[inline(always)]
fn slide(column: &mut [u8], inp: &[u8], out: &[u8], darkest: u8) {
    for ((c, &i), &o) in column.iter_mut().zip(inp).zip(out) {
        // Wrapping: at k = 255 a full count plus the entering pixel is 256.
        *c = c
            .wrapping_add(u8::from(i <= darkest))
            .wrapping_sub(u8::from(o <= darkest));
    }
}

/// Writes to each `out[x]` whether the `k` counts `column[x..x + k]` add
/// up to at least `votes` (`column` holds `out.len() + k − 1`); returns
/// whether any did.
#[inline(always)]
fn window_votes(column: &[u8], k: usize, votes: u32, out: &mut [u8], prefix: &mut [Sum]) -> bool {
    if !VECTOR {
        return prefix_votes(column, k, votes as Sum, out, prefix);
    }
    // Sums up to 225 in bytes; `votes` is at most 113 there.
    let v = votes as u8;
    match k {
        1 => taps::<1>(column, v, out),
        3 => taps::<3>(column, v, out),
        5 => taps::<5>(column, v, out),
        7 => taps::<7>(column, v, out),
        9 => taps::<9>(column, v, out),
        11 => taps::<11>(column, v, out),
        13 => taps::<13>(column, v, out),
        15 => taps::<15>(column, v, out),
        _ => prefix_votes(column, k, votes as Sum, out, prefix),
    }
}

/// [`window_votes`] for `K` ≤ 15, adding `K` shifted rows of counts.
#[inline(always)]
fn taps<const K: usize>(column: &[u8], votes: u8, out: &mut [u8]) -> bool {
    let n = out.len().min((column.len() + 1).saturating_sub(K));
    let (column, out) = (&column[..n + K - 1], &mut out[..n]);
    let mut any = 0;
    for x in 0..n {
        let mut sum = 0u8;
        for i in 0..K {
            sum += column[x + i];
        }
        out[x] = u8::from(sum >= votes);
        any |= out[x];
    }
    any != 0
}

/// [`window_votes`] for any `k`: the prefix sums of the counts along the
/// row (`prefix`, at least `column.len() + 1` long), then each window's sum
/// as the difference of two (wrapping: a window's sum, at most 255², fits).
#[inline(always)]
fn prefix_votes(column: &[u8], k: usize, votes: Sum, out: &mut [u8], prefix: &mut [Sum]) -> bool {
    let n = column.len().min(prefix.len().saturating_sub(1));
    let prefix = &mut prefix[..n + 1];
    prefix[0] = 0;
    let mut acc: Sum = 0;
    for (p, &c) in prefix[1..].iter_mut().zip(column) {
        acc = acc.wrapping_add(Sum::from(c));
        *p = acc;
    }
    let w = out.len().min((n + 1).saturating_sub(k));
    let (lower, upper) = (&prefix[..w], &prefix[k..k + w]);
    let mut any = 0;
    for ((o, &hi), &lo) in out.iter_mut().zip(upper).zip(lower) {
        *o = u8::from(hi.wrapping_sub(lo) >= votes);
        any |= *o;
    }
    any != 0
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
        let Some(a) = first_one(px) else {
            return;
        };
        let b = last_one(px).unwrap_or(a);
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

/// The index of the first nonzero byte of `px`, eight bytes at a time.
fn first_one(px: &[u8]) -> Option<usize> {
    let (words, _) = px.as_chunks::<8>();
    let skip = 8 * words
        .iter()
        .position(|w| *w != [0; 8])
        .unwrap_or(words.len());
    let i = px[skip..].iter().position(|&v| v != 0)?;
    Some(skip + i)
}

/// The index of the last nonzero byte of `px`, eight bytes at a time.
fn last_one(px: &[u8]) -> Option<usize> {
    let (_, words) = px.as_rchunks::<8>();
    let zeros = words.iter().rev().take_while(|w| **w == [0; 8]).count();
    px[..px.len() - 8 * zeros].iter().rposition(|&v| v != 0)
}
