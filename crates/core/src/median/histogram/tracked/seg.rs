//! The window's fine counts of one coarse bin, in 32-bit words: [`Bytes`] for
//! windows of at most 255 pixels, [`Halves`] above.

use super::{Cell, Column, SEG};

/// The window's 8 fine counts of one coarse bin.
pub(super) trait Seg: Copy {
    /// The fine counts of coarse bin `c` summed over `cols`.
    fn sum(cols: &[Column], c: usize) -> Self {
        let mut s = Self::zero();
        for col in cols {
            s.add(&col[c]);
        }
        s
    }
    /// No pixels.
    fn zero() -> Self;
    /// Adds a column's fine counts from its cell.
    fn add(&mut self, cell: &Cell);
    /// Subtracts a column's fine counts from its cell.
    fn sub(&mut self, cell: &Cell);
    /// All the counts added up.
    fn total(&self) -> u32;
    /// The first bin at which the running count exceeds `t`, or the total if none does.
    fn find(&self, t: u32) -> Result<usize, u32>;
}

/// Counts of a window of at most 255 pixels (k ≤ 15): four bytes to a word,
/// as the columns hold them. Any sum of them fits a byte, so two shifted adds
/// give a word's running sums, one per byte.
#[derive(Clone, Copy)]
pub(super) struct Bytes([u32; SEG / 4]);

/// The running sums of a word's four byte counts, which fit in bytes.
#[inline(always)]
fn bytes_prefix(w: u32) -> u32 {
    let p = w.wrapping_add(w << 8);
    p.wrapping_add(p << 16)
}

impl Seg for Bytes {
    #[inline(always)]
    fn zero() -> Self {
        Self([0; SEG / 4])
    }

    #[inline(always)]
    fn add(&mut self, cell: &Cell) {
        for (a, b) in self.0.iter_mut().zip([cell[0], cell[2]]) {
            *a = a.wrapping_add(b);
        }
    }

    #[inline(always)]
    fn sub(&mut self, cell: &Cell) {
        for (a, b) in self.0.iter_mut().zip([cell[0], cell[2]]) {
            *a = a.wrapping_sub(b);
        }
    }

    #[inline(always)]
    fn total(&self) -> u32 {
        bytes_prefix(self.0.iter().fold(0, |a, &w| a.wrapping_add(w))) >> 24
    }

    #[inline(always)]
    fn find(&self, t: u32) -> Result<usize, u32> {
        let mut acc = 0;
        for (j, &w) in self.0.iter().enumerate() {
            let p = bytes_prefix(w);
            if acc + (p >> 24) > t {
                let t = t - acc;
                let f = 4 * j;
                return Ok(match () {
                    _ if p & 0xff > t => f,
                    _ if (p >> 8) & 0xff > t => f + 1,
                    _ if (p >> 16) & 0xff > t => f + 2,
                    _ => f + 3,
                });
            }
            acc += p >> 24;
        }
        Err(acc)
    }
}

/// Counts above 255: `[2 j]` holds bins `4 j` and `4 j + 2` in its two
/// halves, `[2 j + 1]` bins `4 j + 1` and `4 j + 3`. Any sum of the window's
/// counts fits 16 bits (k² ≤ 65 025).
#[derive(Clone, Copy)]
pub(super) struct Halves([u32; SEG / 2]);

/// Bytes 0 and 2 of a word.
const LOW_BYTES: u32 = 0x00ff_00ff;

impl Seg for Halves {
    #[inline(always)]
    fn zero() -> Self {
        Self([0; SEG / 2])
    }

    #[inline(always)]
    fn add(&mut self, cell: &Cell) {
        let (pairs, _) = self.0.as_chunks_mut::<2>();
        for (p, w) in pairs.iter_mut().zip([cell[0], cell[2]]) {
            p[0] = p[0].wrapping_add(w & LOW_BYTES);
            p[1] = p[1].wrapping_add((w >> 8) & LOW_BYTES);
        }
    }

    #[inline(always)]
    fn sub(&mut self, cell: &Cell) {
        let (pairs, _) = self.0.as_chunks_mut::<2>();
        for (p, w) in pairs.iter_mut().zip([cell[0], cell[2]]) {
            p[0] = p[0].wrapping_sub(w & LOW_BYTES);
            p[1] = p[1].wrapping_sub((w >> 8) & LOW_BYTES);
        }
    }

    #[inline(always)]
    fn total(&self) -> u32 {
        let s = self.0.iter().fold(0u32, |a, &w| a.wrapping_add(w));
        s.wrapping_mul(0x0001_0001) >> 16
    }

    #[inline(always)]
    fn find(&self, t: u32) -> Result<usize, u32> {
        let mut acc = 0;
        let (pairs, _) = self.0.as_chunks::<2>();
        for (j, p) in pairs.iter().enumerate() {
            // Bins 4j + 4j+1 in the low half, 4j+2 + 4j+3 in the high one.
            let s = p[0].wrapping_add(p[1]);
            let total = s.wrapping_mul(0x0001_0001) >> 16;
            if acc + total > t {
                let t = t - acc;
                let f = 4 * j;
                let b0 = p[0] & 0xffff;
                return Ok(match () {
                    _ if b0 > t => f,
                    _ if s & 0xffff > t => f + 1,
                    _ if (s & 0xffff) + (p[0] >> 16) > t => f + 2,
                    _ => f + 3,
                });
            }
            acc += total;
        }
        Err(acc)
    }
}
