//! The histogram median without byte vectors (ARMv5TE, ARMv7 with or without
//! NEON, Cortex-M): the median's coarse bin is tracked, not searched for.
//!
//! The vector build slides the window's coarse counts along the row and finds
//! the median's bin with one compare. Without byte vectors that is 16 adds, 16
//! subtracts and a search per pixel, and the cumulative column updates are 48
//! byte adds: about 800 ARMv5TE instructions per pixel in the release build
//! (and 432 with NEON, where LLVM's vectorised loops did not pay). Here a
//! column keeps, for each of 32 coarse bins of 8 values, a [`Cell`]: how many
//! of its pixels lie below the bin, and the bin's 8 fine counts, four to a
//! 32-bit word. A column update is a run of steps over the cells between the
//! leaving and the entering pixel's coarse bins and two word adds. The row
//! keeps the median's coarse bin `c`, the window's count below it and the
//! window's fine counts of bin `c`. Per pixel it reads one cell of the entering
//! column and one of the leaving column: the count below moves by their
//! difference, the fine counts by two word adds and subtracts (SWAR: every lane
//! ends in range, so the carries between lanes cancel), and a scan of the fine
//! counts finds the median. Only when the median leaves bin `c` (on the bench
//! scene at 9 % of the pixels at k = 11, 0.7 % at k = 31) are the fine counts
//! of the new bin summed from the window's columns. 32 bins of 8 took 130
//! ARMv5TE instructions per pixel at k = 11 and 158 at k = 31, against 142 and
//! 183 for 16 bins of 16 and 153 and 161 for 64 of 4. These are instruction
//! counts (`qemu-arm`): on a core that predicts branches and pays for a miss
//! (Cortex-A7) its data-dependent branches cost more than they count, as on
//! x86-64, where it lost to the vector build in time (see `histogram.rs`).

mod seg;

use super::pad;
use crate::{FrameMut, FrameRef};
use seg::{Bytes, Halves, Seg};

/// Values per coarse bin, a power of two.
const SEG: usize = 8;
/// Coarse bins.
const COARSE: usize = 256 / SEG;
/// `v >> SHIFT` is value `v`'s coarse bin.
const SHIFT: u32 = SEG.trailing_zeros();

/// A column's words for one coarse bin `c`: `[0]` and `[2]` hold its fine
/// bins `8 c ..= 8 c + 3` and `8 c + 4 ..= 8 c + 7`, a byte each, the lowest
/// bin in the low byte; `[1]` counts the column's pixels below the bin; `[3]`
/// is unused, so that value `v`'s fine word is word `2 (v >> 2)` of the
/// column (two instructions to address on ARM).
type Cell = [u32; 4];
/// The word of a cell that counts the pixels below its bin.
const BELOW: usize = 1;
/// A column's cells, one per coarse bin.
type Column = [Cell; COARSE];

/// Output columns per strip at window `k`: at least 256 and `4 k`, wider than
/// the vector build's 96. Without vectors a column costs more to update than
/// the row's pixels cost to slide past it, so the strip's `k − 1` extra
/// columns cost more: at most a quarter more column updates than pixels. A
/// column (512 bytes) does not stay in an ARM9's 16 KB data cache at any width.
const fn strip_width(k: usize) -> usize {
    if 4 * k > 256 {
        4 * k
    } else {
        256
    }
}

/// Columns a strip keeps: its output columns and `k − 1` more.
const fn strip_columns(width: usize, k: usize) -> usize {
    let out = if width < strip_width(k) {
        width
    } else {
        strip_width(k)
    };
    out + k - 1
}

/// Bytes of scratch for a frame `width` pixels wide at window `k`: the
/// columns (aligned to words: up to 3 bytes more) and two padded rows.
pub(super) const fn scratch_len(width: usize, k: usize) -> usize {
    let n = strip_columns(width, k);
    n * size_of::<Column>() + 3 + 2 * n
}

/// The histogram median with the coarse bin tracked (this module).
pub(in crate::median) struct Tracked;

impl super::Build for Tracked {
    fn median(src: &FrameRef<'_>, dst: &mut FrameMut<'_>, k: usize, scratch: &mut [u8]) {
        median(src, dst, k, scratch);
    }
}

/// Median for odd `k` ≥ 3; `scratch` holds [`scratch_len`]`(width, k)` bytes.
fn median(src: &FrameRef<'_>, dst: &mut FrameMut<'_>, k: usize, scratch: &mut [u8]) {
    let w = src.width();
    let n = strip_columns(w, k);
    let (lines, rest) = scratch[..scratch_len(w, k)].split_at_mut(2 * n);
    let (_, words, _) = bytemuck::pod_align_to_mut::<u8, u32>(rest);
    let (cells, _) = words.as_chunks_mut::<4>();
    let (cols, _) = cells.as_chunks_mut::<COARSE>();
    let mut x0 = 0;
    while x0 < w {
        let x1 = (x0 + strip_width(k)).min(w);
        strip(src, dst, k / 2, x0, &mut cols[..x1 - x0 + k - 1], lines);
        x0 = x1;
    }
}

/// Writes the median of output columns `x0..` of every row, as many as the
/// columns `cols` (from column `x0 − r`) cover; `lines` holds two padded rows
/// of `cols.len()` bytes.
fn strip(
    src: &FrameRef<'_>,
    dst: &mut FrameMut<'_>,
    r: usize,
    x0: usize,
    cols: &mut [Column],
    lines: &mut [u8],
) {
    let n = cols.len();
    let x1 = x0 + n - 2 * r;
    let (leaving, entering) = lines[..2 * n].split_at_mut(n);
    let start = x0 as isize - r as isize;
    let ri = r as isize;
    cols.fill([[0; 4]; COARSE]);
    for dy in -ri..=ri {
        pad(src.row_clamped(dy), start, entering);
        for (col, &v) in cols.iter_mut().zip(entering.iter()) {
            // For now each cell counts the pixels in its own bin.
            col[usize::from(v >> SHIFT)][BELOW] += 1;
            add_fine(col, v, 1);
        }
    }
    for col in cols.iter_mut() {
        let mut below = 0;
        for cell in col {
            (cell[BELOW], below) = (below, below + cell[BELOW]);
        }
    }
    let k = 2 * r + 1;
    // The median is the smallest value with more than `half` pixels at or below it.
    let half = (k * k / 2) as u32;
    let mut c = 0;
    for y in 0..src.height() {
        let yi = y as isize;
        if y > 0 {
            pad(src.row_clamped(yi - ri - 1), start, leaving);
            pad(src.row_clamped(yi + ri), start, entering);
            replace(cols, leaving, entering);
        }
        let out = &mut dst.row_mut(y)[x0..x1];
        c = if k * k <= u8::MAX as usize {
            row::<Bytes>(cols, k, half, c, out)
        } else {
            row::<Halves>(cols, k, half, c, out)
        };
    }
}

/// Adds `d` (1 or −1 as a wrapping `u32`) to a column's fine count of value `v`.
#[inline(always)]
fn add_fine(col: &mut Column, v: u8, d: u32) {
    let word = &mut col.as_flattened_mut()[2 * usize::from(v >> 2)];
    *word = word.wrapping_add(d << (8 * (v & 3)));
}

/// Replaces each column's value `leaving[x]` by `entering[x]`.
#[inline(never)]
fn replace(cols: &mut [Column], leaving: &[u8], entering: &[u8]) {
    for (col, (&o, &i)) in cols.iter_mut().zip(leaving.iter().zip(entering.iter())) {
        let (co, ci) = (usize::from(o >> SHIFT), usize::from(i >> SHIFT));
        // The cells above the lower of the two bins, up to the higher one.
        if ci < co {
            for cell in &mut col[ci + 1..=co] {
                cell[BELOW] += 1;
            }
        } else if co < ci {
            for cell in &mut col[co + 1..=ci] {
                cell[BELOW] -= 1;
            }
        }
        add_fine(col, o, u32::MAX);
        add_fine(col, i, 1);
    }
}

/// Writes one row's medians into `out` from the columns `cols` (`out.len() +
/// k − 1` of them), starting the search at coarse bin `c`; returns the first
/// pixel's coarse bin, where the next row starts.
#[inline(always)]
fn row<S: Seg>(cols: &[Column], k: usize, half: u32, c: usize, out: &mut [u8]) -> usize {
    if out.is_empty() {
        return c;
    }
    let c = c & (COARSE - 1);
    let window = &cols[..k];
    let under = window.iter().map(|col| col[c][BELOW]).sum();
    let (mut m, f) = Median::settle(window, c, under, S::sum(window, c), half);
    out[0] = m.value(f);
    let first = m.c;
    let mut j = 1;
    while j < out.len() {
        let todo = out.len() - j;
        let entering = &cols[j + k - 1..][..todo];
        let leaving = &cols[j - 1..][..todo];
        j += slide(&mut m, half, entering, leaving, &mut out[j..]);
        if j < out.len() {
            // The median left bin `c` at pixel `j`: `m` is its window's.
            let f;
            (m, f) = Median::settle(&cols[j..j + k], m.c, m.under, m.seg, half);
            out[j] = m.value(f);
            j += 1;
        }
    }
    first
}

/// Slides the window `m` along `out` by the columns `entering` and `leaving`
/// (one each per pixel) and writes the medians while they stay in bin `m.c`;
/// returns how many it wrote. At a pixel whose median left the bin, `m` is
/// that pixel's window, not yet searched.
#[inline(never)]
fn slide<S: Seg>(
    m: &mut Median<S>,
    half: u32,
    entering: &[Column],
    leaving: &[Column],
    out: &mut [u8],
) -> usize {
    let c = m.c & (COARSE - 1);
    // The median's rank above the pixels below bin `c`: negative once the
    // median is below the bin.
    let mut t = half as i32 - m.under as i32;
    let mut seg = m.seg;
    let base = (c * SEG) as u8;
    let mut done = out.len();
    for (x, (px, (e, l))) in out.iter_mut().zip(entering.iter().zip(leaving)).enumerate() {
        let (e, l) = (&e[c], &l[c]);
        t = t
            .wrapping_sub(e[BELOW] as i32)
            .wrapping_add(l[BELOW] as i32);
        seg.add(e);
        seg.sub(l);
        let found = match t >= 0 {
            true => seg.find(t as u32),
            false => Err(0),
        };
        let Ok(f) = found else {
            done = x;
            break;
        };
        *px = base + f as u8;
    }
    m.under = (half as i32 - t) as u32;
    m.seg = seg;
    done
}

/// A window's median search: its coarse bin `c`, the count of its pixels
/// below that bin, and its fine counts of the bin.
#[derive(Clone, Copy)]
struct Median<S> {
    c: usize,
    under: u32,
    seg: S,
}

impl<S: Seg> Median<S> {
    /// Moves coarse bin `c` (with `under` and `seg` counted over `window`)
    /// until it holds the median; returns the search and the median's fine bin.
    #[cold]
    #[inline(never)]
    fn settle(
        window: &[Column],
        mut c: usize,
        mut under: u32,
        mut seg: S,
        half: u32,
    ) -> (Self, usize) {
        loop {
            if under > half {
                // Bin 0 has no pixels below it, so c > 0 here.
                c = (c - 1) & (COARSE - 1);
                seg = S::sum(window, c);
                under -= seg.total();
                continue;
            }
            match seg.find(half - under) {
                Ok(f) => return (Self { c, under, seg }, f),
                Err(total) => {
                    under += total;
                    c = (c + 1) & (COARSE - 1);
                    seg = S::sum(window, c);
                }
            }
        }
    }

    /// The median, fine bin `f` of coarse bin `c`.
    #[inline(always)]
    fn value(&self, f: usize) -> u8 {
        (self.c * SEG + f) as u8
    }
}
