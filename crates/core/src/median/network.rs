//! Sorting-network medians for k = 3 to 9 (and 11 in the AVX2 build).
//!
//! Per output row, each window column is sorted once into `k` rank rows
//! (`ranks[i][x]` is the i-th smallest of column x), padded by `k / 2`
//! replicated columns on each side. The median then only combines sorted
//! columns: for k = 3 the median of (max of minima, median of medians, min of
//! maxima), which is exact, run on `L` pixels at once (16, or 32 with AVX2)
//! as fixed-size arrays that the compiler turns into vector min/max
//! instructions, two output rows per pass; for k = 5, 7, 9 (and 11) the generated
//! merge networks of `network5.rs` … `network11.rs`, where two neighbouring
//! windows share the work on their k − 1 common columns, run as loops over
//! whole rows of even and odd columns.
//!
//! Everything here is `#[inline(always)]` into the median's entry points, one
//! of which is compiled for AVX2: that is how the same loops vectorise twice
//! as wide where the CPU allows it.

use crate::{FrameMut, FrameRef};

/// Bytes of scratch for the median at `k` of a frame `width` pixels wide.
pub(super) const fn scratch_len(width: usize, k: usize) -> usize {
    match k {
        3 => 6 * row_len(width) + super::MAX_LANES - 1,
        _ => shared_len(width, k) + super::MAX_LANES - 1,
    }
}

/// Bytes the k = 5 to 11 networks use from the aligned start of their
/// scratch: the ring's k even and k odd source rows, k even and k odd rank
/// rows, the padded entering row (two halves), 2k pair rows and the two
/// output halves.
const fn shared_len(width: usize, k: usize) -> usize {
    (6 * k + 4) * half_len(width, k)
}

/// Length of the even- and odd-column rows at `k` (a rank row is twice this).
const fn half_len(width: usize, k: usize) -> usize {
    pairs_len(windows_len(width), k / 2) + super::MAX_LANES
}

/// Window pairs the k = 5 to 11 networks compute per row: every pair of the
/// row, and more up to a whole number of vectors, so that no loop but the
/// column sort ends in a scalar tail (at 640 pixels wide that took 0.80 to
/// 0.84 times the time at k = 5, 0.83 to 0.89 at k = 7 and 0.91 at k = 9,
/// with as many instructions: the tails were scalar networks, branching on
/// every compare).
const fn windows_len(width: usize) -> usize {
    width.div_ceil(2).next_multiple_of(super::MAX_LANES)
}

/// Merged column pairs for `windows` window pairs, `h` pairs each: also a
/// whole number of vectors.
const fn pairs_len(windows: usize, h: usize) -> usize {
    (windows + h - 1).next_multiple_of(super::MAX_LANES)
}

/// Length of a k = 3 rank row: its columns from byte [`MAX_LANES`], so that
/// the column sort's stores are aligned (with stores one byte off, as the
/// padding alone would have them, half of them split a cache line), with
/// room for whole tiles and the padding either side.
const fn row_len(width: usize) -> usize {
    width.div_ceil(super::MAX_LANES) * super::MAX_LANES + 2 * super::MAX_LANES
}

/// The first `len` bytes of `scratch` from an address aligned to
/// [`MAX_LANES`](super::MAX_LANES) (scratch lengths leave room for the skip).
/// Aligned rank rows took 0.75 times the time at k = 3 and 0.77 to 0.97 at
/// k = 5 to 9 (AVX2).
#[inline(always)]
fn aligned(scratch: &mut [u8], len: usize) -> &mut [u8] {
    let skip = scratch
        .as_ptr()
        .align_offset(super::MAX_LANES)
        .min(super::MAX_LANES - 1);
    scratch.get_mut(skip..skip + len).unwrap_or_default()
}

#[inline(always)]
fn vmin<const L: usize>(a: [u8; L], b: [u8; L]) -> [u8; L] {
    let mut o = [0; L];
    for i in 0..L {
        o[i] = a[i].min(b[i]);
    }
    o
}

#[inline(always)]
fn vmax<const L: usize>(a: [u8; L], b: [u8; L]) -> [u8; L] {
    let mut o = [0; L];
    for i in 0..L {
        o[i] = a[i].max(b[i]);
    }
    o
}

/// Replicates the edge columns of a rank row into the `r` columns either side
/// (bytes further right only feed output lanes past the frame, never stored).
#[inline(always)]
fn pad(row: &mut [u8], width: usize, r: usize) {
    let (first, last) = (row[r], row[r + width - 1]);
    row[..r].fill(first);
    row[r + width..2 * r + width].fill(last);
}

/// 3×3 median on `L` pixels at a time, two output rows per pass: their
/// windows share two source rows, whose column pairs are sorted once. About
/// 5 min/max ops per pixel for the column sorts and 12 for the selection.
#[inline(always)]
pub(super) fn median3<const L: usize>(
    src: &FrameRef<'_>,
    dst: &mut FrameMut<'_>,
    scratch: &mut [u8],
) {
    let (w, len) = (src.width(), row_len(src.width()));
    let scratch = aligned(scratch, 6 * len);
    // Each rank row from its byte of left padding, so that its columns start
    // at an aligned address.
    let mut rows = scratch
        .chunks_exact_mut(len)
        .map(|row| row.get_mut(super::MAX_LANES - 1..).unwrap_or_default());
    let mut row = || rows.next().unwrap_or_default();
    let [l1, m1, h1, l2, m2, h2] = [row(), row(), row(), row(), row(), row()];
    for y in (0..src.height()).step_by(2) {
        let y0 = y as isize;
        sort_columns(
            &src.row_clamped(y0 - 1)[..w],
            &src.row_clamped(y0)[..w],
            &src.row_clamped(y0 + 1)[..w],
            &src.row_clamped(y0 + 2)[..w],
            &mut l1[1..=w],
            &mut m1[1..=w],
            &mut h1[1..=w],
            &mut l2[1..=w],
            &mut m2[1..=w],
            &mut h2[1..=w],
        );
        for row in [&mut *l1, m1, h1, l2, m2, h2] {
            pad(row, w, 1);
        }
        select::<L>([l1, m1, h1], dst.row_mut(y));
        // The second row of the pass, if the frame has it.
        if y + 1 < src.height() {
            select::<L>([l2, m2, h2], dst.row_mut(y + 1));
        }
    }
}

/// Sorts the columns of rows `a`, `b`, `c` into `one` (minima, medians,
/// maxima) and those of `b`, `c`, `d` into `two`, sharing the sort of `b`
/// and `c`. Its own function, the ten rows separate arguments, so that they
/// are `noalias`: passed as arrays of slices (references inside an array
/// are not), LLVM checked every pair of them for overlap at run time before
/// its vector loop, on every row pair (AVX2 1.37 instead of 1.28 instructions
/// per pixel for the whole median, release build).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn sort_columns(
    a: &[u8],
    b: &[u8],
    c: &[u8],
    d: &[u8],
    l1: &mut [u8],
    m1: &mut [u8],
    h1: &mut [u8],
    l2: &mut [u8],
    m2: &mut [u8],
    h2: &mut [u8],
) {
    let n = [a, b, c, d, l1, m1, h1, l2, m2, h2]
        .map(|row| row.len())
        .into_iter()
        .fold(usize::MAX, usize::min);
    let (a, b, c, d) = (&a[..n], &b[..n], &c[..n], &d[..n]);
    let (l1, m1, h1, l2, m2, h2) = (
        &mut l1[..n],
        &mut m1[..n],
        &mut h1[..n],
        &mut l2[..n],
        &mut m2[..n],
        &mut h2[..n],
    );
    for x in 0..n {
        let (p, q) = (b[x].min(c[x]), b[x].max(c[x]));
        let (pa, pd) = (p.max(a[x]), p.max(d[x]));
        l1[x] = p.min(a[x]);
        m1[x] = q.min(pa);
        h1[x] = q.max(pa);
        l2[x] = p.min(d[x]);
        m2[x] = q.min(pd);
        h2[x] = q.max(pd);
    }
}

/// One output row of the 3×3 median from the padded rank rows of its
/// columns (minima, medians and maxima). Its own function on 32-bit ARM:
/// inlined, the robot binary's loop reloaded its taps' pointers from the
/// stack (NEON: 43 instructions per 16 pixels against release's 38, and
/// the whole median 4.26 against 3.98 per pixel); as a call, 4.05 against
/// release's 4.34.
#[cfg_attr(target_arch = "arm", inline(never))]
#[cfg_attr(not(target_arch = "arm"), inline(always))]
fn select<const L: usize>([lo, mid, hi]: [&[u8]; 3], out: &mut [u8]) {
    let w = out.len();
    // Tile t of the row is the median of rank-row tiles t at offsets 0,
    // 1 and 2; a rank row holds w.div_ceil(L) tiles at each offset.
    let n = w.div_ceil(L);
    let ([l0, l1, l2], [m0, m1, m2], [h0, h1, h2]) =
        (taps::<L>(lo, n), taps::<L>(mid, n), taps::<L>(hi, n));
    let n = [l0, l1, l2, m0, m1, m2, h0, h1, h2]
        .map(<[_]>::len)
        .into_iter()
        .fold(n, usize::min);
    let ([l0, l1, l2], [m0, m1, m2], [h0, h1, h2]) = (
        [&l0[..n], &l1[..n], &l2[..n]],
        [&m0[..n], &m1[..n], &m2[..n]],
        [&h0[..n], &h1[..n], &h2[..n]],
    );
    let taps = [[l0, l1, l2], [m0, m1, m2], [h0, h1, h2]];
    // Whole tiles as one fixed-size store each, then the last one if it
    // is partial. The checked store keeps LLVM from vectorising the loop
    // across tiles (with SSE2 it did, storing byte by byte: 15.6
    // instructions per pixel instead of 3.7).
    let whole = (w / L).min(n);
    for t in 0..whole {
        let v = tile(&taps, t);
        if let Some(o) = out.get_mut(t * L..t * L + L) {
            o.copy_from_slice(&v);
        }
    }
    if let (Some(o), true) = (out.get_mut(whole * L..w), whole < n) {
        let v = tile(&taps, whole);
        o.copy_from_slice(&v[..o.len()]);
    }
}

/// Tile `t` of the 3×3 median from the taps of the minima, medians and
/// maxima rank rows.
#[inline(always)]
fn tile<const L: usize>(taps: &[[&[[u8; L]]; 3]; 3], t: usize) -> [u8; L] {
    let [[l0, l1, l2], [m0, m1, m2], [h0, h1, h2]] = taps;
    let l = vmax(vmax(l0[t], l1[t]), l2[t]);
    let h = vmin(vmin(h0[t], h1[t]), h2[t]);
    med3(l, med3(m0[t], m1[t], m2[t]), h)
}

/// The tiles of `L` bytes of `row` from offsets 0, 1 and 2, at most `n` each.
#[inline(always)]
fn taps<const L: usize>(row: &[u8], n: usize) -> [&[[u8; L]]; 3] {
    core::array::from_fn(|i| {
        let tiles = row.get(i..).unwrap_or_default().as_chunks::<L>().0;
        &tiles[..n.min(tiles.len())]
    })
}

#[inline(always)]
fn med3<const L: usize>(a: [u8; L], b: [u8; L], c: [u8; L]) -> [u8; L] {
    vmax(vmin(a, b), vmin(vmax(a, b), c))
}

/// The generated networks of one window side `K` (`M` = 2K values in a merged
/// pair, `H` = (K − 1) / 2 pairs shared by neighbouring windows), each on the
/// first `n` indices of its output rows. They take the driver's rows as they
/// are (the inputs read-only): re-slicing them into new arrays for each call
/// cost 0.9 AVX2 instructions per pixel at k = 5 (5.6 against 4.6).
pub(super) trait Networks<const K: usize, const M: usize, const H: usize> {
    /// Sorts K rows column by column into K rank rows.
    fn sort(r: &Rows<'_, K>, s: &mut Rows<'_, K>, n: usize);
    /// Merges the sorted columns `a` at `l` and `b` at `l + 1` into M rank rows.
    fn pair(a: &Rows<'_, K>, b: &Rows<'_, K>, m: &mut Rows<'_, M>, n: usize);
    /// Two neighbouring medians at every index `l` from merged pairs `l` to
    /// `l + H − 1` and each window's own column: `e` at `l`, `o` at `l + H`.
    fn medians(p: &Rows<'_, M>, e: &Rows<'_, K>, o: &Rows<'_, K>, out: &mut Rows<'_, 2>, n: usize);
}

/// `N` rows of bytes.
type Rows<'a, const N: usize> = [&'a mut [u8]; N];

/// K×K median (K = 5, 7, 9, and 11 in the AVX2 build) from shared-column
/// networks: per pixel 41, 126, 317 and 658 min/max ops after a column sort of
/// 18, 32, 52 and 74.
///
/// Each source row is padded and split into its even and odd columns once, as
/// it enters the window (a ring of K rows), and the even and the odd columns
/// are sorted apart into rank rows, so that a vector holds 16 windows two
/// columns apart: each such window and its right neighbour share K − 1
/// columns, which are merged once for both (see `scripts/median-networks.py`).
/// (Splitting the K rank rows of every output row instead took 1.2 times the
/// time at k = 5 and 7.)
#[inline(always)]
pub(super) fn shared<const K: usize, const M: usize, const H: usize, N: Networks<K, M, H>>(
    src: &FrameRef<'_>,
    dst: &mut FrameMut<'_>,
    scratch: &mut [u8],
) {
    let (w, r) = (src.width(), K / 2);
    let half = half_len(w, K);
    let scratch = aligned(scratch, shared_len(w, K));
    let (halves, rest) = scratch.split_at_mut(4 * K * half);
    let (line, rest) = rest.split_at_mut(2 * half);
    let (pairs, rest) = rest.split_at_mut(M * half);
    let mut out: [&mut [u8]; 2] = rest[..2 * half].split_at_mut(half).into();
    let mut halves = halves.chunks_exact_mut(half);
    let mut half_row = || halves.next().unwrap_or_default();
    // The window's source rows, split into even and odd columns (a ring: row
    // s in slot (s + r) mod K), and their columns sorted, also split.
    let ring_even: [&mut [u8]; K] = core::array::from_fn(|_| half_row());
    let ring_odd: [&mut [u8]; K] = core::array::from_fn(|_| half_row());
    let mut even: [&mut [u8]; K] = core::array::from_fn(|_| half_row());
    let mut odd: [&mut [u8]; K] = core::array::from_fn(|_| half_row());
    let mut pairs = pairs.chunks_exact_mut(half);
    let mut pair: [&mut [u8]; M] = core::array::from_fn(|_| pairs.next().unwrap_or_default());
    // Windows 2i and 2i + 1 for i < n; they use columns up to 2(n + H) − 1.
    // Those past the row (up to a whole number of vectors) read padding or
    // stale bytes, and only their outputs are dropped.
    let (n, m) = (windows_len(w), pairs_len(windows_len(w), H));
    for slot in 0..K {
        let row = src.row_clamped(slot as isize - r as isize);
        enter(row, r, line, ring_even[slot], ring_odd[slot]);
    }
    for y in 0..src.height() {
        if y > 0 {
            let slot = (y + K - 1) % K;
            enter(src.row(y + r), r, line, ring_even[slot], ring_odd[slot]);
        }
        // Sorting a column does not depend on the order of its rows.
        N::sort(&ring_even, &mut even, half);
        N::sort(&ring_odd, &mut odd, half);
        // pair[..][i] merges columns 2i + 1 and 2i + 2.
        N::pair(&odd, &even, &mut pair, m);
        // Window 2i is columns 2i..=2i+2H (pairs i..i+H and column 2i); window
        // 2i + 1 is columns 2i+1..=2i+2H+1 (the same pairs and column 2(i+H)+1).
        N::medians(&pair, &even, &odd, &mut out, n);
        interleave(out[0], out[1], dst.row_mut(y));
    }
}

/// Splits `row`, padded by `r` replicated columns each side in `line`, into
/// its even and odd columns.
#[inline(always)]
fn enter(row: &[u8], r: usize, line: &mut [u8], even: &mut [u8], odd: &mut [u8]) {
    let w = row.len();
    line[r..r + w].copy_from_slice(row);
    pad(line, w, r);
    split(line, even, odd);
}

/// Splits `row` into its even and odd columns (as many as `even` holds).
#[inline(always)]
fn split(row: &[u8], even: &mut [u8], odd: &mut [u8]) {
    let (pairs, _) = row.as_chunks::<2>();
    let n = even.len().min(odd.len()).min(pairs.len());
    let (even, odd, pairs) = (&mut even[..n], &mut odd[..n], &pairs[..n]);
    for i in 0..n {
        // As one 16-bit load split by shifts, which vectorises without shuffles.
        let two = u16::from_le_bytes(pairs[i]);
        even[i] = two as u8;
        odd[i] = (two >> 8) as u8;
    }
}

/// Writes `left[i]`, `right[i]` to `out[2i]`, `out[2i + 1]`.
#[inline(always)]
fn interleave(left: &[u8], right: &[u8], out: &mut [u8]) {
    let (pairs, tail) = out.as_chunks_mut::<2>();
    let n = pairs.len().min(left.len()).min(right.len());
    let (pairs, l, r) = (&mut pairs[..n], &left[..n], &right[..n]);
    for i in 0..n {
        pairs[i] = [l[i], r[i]];
    }
    if let (Some(t), Some(&l)) = (tail.first_mut(), left.get(n)) {
        *t = l;
    }
}
