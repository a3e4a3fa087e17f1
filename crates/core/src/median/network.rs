//! Sorting-network medians for k = 3 and k = 5.
//!
//! Per output row, each window column is sorted once into `k` rank rows
//! (`ranks[i][x]` is the i-th smallest of column x), padded by `k / 2`
//! replicated columns on each side. The median then only combines sorted
//! columns: for k = 3 the median of (max of minima, median of medians, min of
//! maxima), which is exact, run on [`LANES`] pixels at once as fixed-size
//! arrays that the compiler turns into vector min/max instructions; for k = 5
//! the generated merge networks of [`network5`], where two neighbouring
//! windows share the work on their four common columns, run as loops over
//! whole rows of even and odd columns.

use super::network5;
use crate::{Frame, FrameMut};

/// Pixels processed together by one vector of min/max operations.
const LANES: usize = 16;
type V = [u8; LANES];

/// Bytes of scratch for `k` rank rows of a frame `width` pixels wide.
pub(super) const fn scratch_len(width: usize, k: usize) -> usize {
    match k {
        5 => 32 * half_len(width),
        _ => k * row_len(width, k),
    }
}

/// Length of the k = 5 even- and odd-column rows (a rank row is twice this).
const fn half_len(width: usize) -> usize {
    width.div_ceil(2) + 2
}

const fn row_len(width: usize, k: usize) -> usize {
    width.div_ceil(LANES) * LANES + 2 * (k / 2)
}

#[inline(always)]
fn vmin(a: V, b: V) -> V {
    let mut o = [0; LANES];
    for i in 0..LANES {
        o[i] = a[i].min(b[i]);
    }
    o
}

#[inline(always)]
fn vmax(a: V, b: V) -> V {
    let mut o = [0; LANES];
    for i in 0..LANES {
        o[i] = a[i].max(b[i]);
    }
    o
}

#[inline(always)]
fn load(row: &[u8], at: usize) -> V {
    let mut v = [0; LANES];
    v.copy_from_slice(&row[at..at + LANES]);
    v
}

/// Replicates the edge columns of a rank row into its padding.
fn pad(row: &mut [u8], width: usize, r: usize) {
    let (first, last) = (row[r], row[r + width - 1]);
    row[..r].fill(first);
    row[r + width..].fill(last);
}

/// Writes each tile of `LANES` output pixels of row `y`, computed by `tile(x0)`.
fn store_row(dst: &mut FrameMut<'_>, y: usize, mut tile: impl FnMut(usize) -> V) {
    let out = dst.row_mut(y);
    // Whole tiles as one fixed-size store each (a variable-length copy per
    // tile would be a memmove call); only the last tile may be partial.
    for (t, chunk) in out.chunks_mut(LANES).enumerate() {
        let v = tile(t * LANES);
        if let Ok(whole) = <&mut V>::try_from(&mut *chunk) {
            *whole = v;
        } else {
            chunk.copy_from_slice(&v[..chunk.len()]);
        }
    }
}

/// 3×3 median; about 12 min/max ops per pixel plus 6 for the column sort.
pub(super) fn median3(src: &Frame<'_>, dst: &mut FrameMut<'_>, scratch: &mut [u8]) {
    let w = src.width();
    let len = row_len(w, 3);
    let (lo, rest) = scratch.split_at_mut(len);
    let (mid, rest) = rest.split_at_mut(len);
    let hi = &mut rest[..len];
    for y in 0..src.height() {
        let y = y as isize;
        let (a, b, c) = (
            src.row_clamped(y - 1),
            src.row_clamped(y),
            src.row_clamped(y + 1),
        );
        // Every slice exactly `w` long, so the loop has no bounds checks and vectorises.
        let (a, b, c) = (&a[..w], &b[..w], &c[..w]);
        let (l, m, h) = (&mut lo[1..=w], &mut mid[1..=w], &mut hi[1..=w]);
        for x in 0..w {
            let (p, q) = (a[x].min(b[x]), a[x].max(b[x]));
            l[x] = p.min(c[x]);
            let pc = p.max(c[x]);
            m[x] = q.min(pc);
            h[x] = q.max(pc);
        }
        pad(lo, w, 1);
        pad(mid, w, 1);
        pad(hi, w, 1);
        store_row(dst, y as usize, |x| {
            let l = vmax(vmax(load(lo, x), load(lo, x + 1)), load(lo, x + 2));
            let h = vmin(vmin(load(hi, x), load(hi, x + 1)), load(hi, x + 2));
            let m = med3(load(mid, x), load(mid, x + 1), load(mid, x + 2));
            med3(l, m, h)
        });
    }
}

#[inline(always)]
fn med3(a: V, b: V, c: V) -> V {
    vmax(vmin(a, b), vmin(vmax(a, b), c))
}

/// Sorts five values with the optimal 9-comparator network.
#[inline(always)]
fn sort5(v: &mut [u8; 5]) {
    for (i, j) in [
        (0, 1),
        (3, 4),
        (2, 4),
        (2, 3),
        (0, 3),
        (0, 2),
        (1, 4),
        (1, 3),
        (1, 2),
    ] {
        let (a, b) = (v[i], v[j]);
        v[i] = a.min(b);
        v[j] = a.max(b);
    }
}

/// 5×5 median; 41 min/max ops per pixel plus 18 for the column sort.
///
/// Columns are sorted into rank rows as for k = 3, then split into even and
/// odd columns so that a vector holds 16 windows two columns apart: each such
/// window and its right neighbour share four columns (see [`network5`]).
pub(super) fn median5(src: &Frame<'_>, dst: &mut FrameMut<'_>, scratch: &mut [u8]) {
    let w = src.width();
    let half = half_len(w);
    let (sorted, rest) = scratch[..scratch_len(w, 5)].split_at_mut(5 * 2 * half);
    let (halves, rest) = rest.split_at_mut(10 * half);
    let (pairs, rest) = rest.split_at_mut(10 * half);
    let (left, right) = rest.split_at_mut(half);
    let mut ranks = sorted.chunks_exact_mut(2 * half);
    let mut halves = halves.chunks_exact_mut(half);
    let mut merged = pairs.chunks_exact_mut(half);
    let (Some(s0), Some(s1), Some(s2), Some(s3), Some(s4)) = (
        ranks.next(),
        ranks.next(),
        ranks.next(),
        ranks.next(),
        ranks.next(),
    ) else {
        return;
    };
    let even: [&mut [u8]; 5] = core::array::from_fn(|_| halves.next().unwrap_or_default());
    let odd: [&mut [u8]; 5] = core::array::from_fn(|_| halves.next().unwrap_or_default());
    let pair: [&mut [u8]; 10] = core::array::from_fn(|_| merged.next().unwrap_or_default());
    let (mut even, mut odd, mut pair) = (even, odd, pair);
    for y in 0..src.height() {
        let y = y as isize;
        let [a, b, c, d, e] = [-2, -1, 0, 1, 2].map(|dy| src.row_clamped(y + dy));
        sort5_columns(
            [a, b, c, d, e],
            [&mut *s0, &mut *s1, &mut *s2, &mut *s3, &mut *s4].map(|s| &mut s[2..2 + w]),
        );
        for (rank, (ev, od)) in [&mut *s0, &mut *s1, &mut *s2, &mut *s3, &mut *s4]
            .into_iter()
            .zip(even.iter_mut().zip(odd.iter_mut()))
        {
            pad(rank, w, 2);
            split(rank, ev, od);
        }
        // pair[..][i] merges columns 2i + 1 and 2i + 2.
        let n = w.div_ceil(2);
        network5::pair(
            odd.each_ref().map(|r| &r[..n + 1]),
            even.each_ref().map(|r| &r[1..n + 2]),
            pair.each_mut().map(|r| &mut r[..n + 1]),
        );
        // Window 2i is columns 2i..=2i+4, window 2i+1 is 2i+1..=2i+5.
        network5::medians(
            pair.each_ref().map(|r| &r[..n]),
            pair.each_ref().map(|r| &r[1..n + 1]),
            even.each_ref().map(|r| &r[..n]),
            odd.each_ref().map(|r| &r[2..n + 2]),
            [&mut left[..n], &mut right[..n]],
        );
        interleave(left, right, dst.row_mut(y as usize));
    }
}

/// Sorts each column of the five rows into the five rank rows `out`.
fn sort5_columns([a, b, c, d, e]: [&[u8]; 5], [o0, o1, o2, o3, o4]: [&mut [u8]; 5]) {
    // One `&mut` argument per row tells the compiler they do not overlap.
    #[allow(clippy::too_many_arguments)]
    fn rows(
        a: &[u8],
        b: &[u8],
        c: &[u8],
        d: &[u8],
        e: &[u8],
        o0: &mut [u8],
        o1: &mut [u8],
        o2: &mut [u8],
        o3: &mut [u8],
        o4: &mut [u8],
    ) {
        // Every slice exactly `n` long, so the loop has no bounds checks and vectorises.
        let n = o0.len();
        let (a, b, c, d, e) = (&a[..n], &b[..n], &c[..n], &d[..n], &e[..n]);
        let (o1, o2, o3, o4) = (&mut o1[..n], &mut o2[..n], &mut o3[..n], &mut o4[..n]);
        for x in 0..n {
            let mut v = [a[x], b[x], c[x], d[x], e[x]];
            sort5(&mut v);
            o0[x] = v[0];
            o1[x] = v[1];
            o2[x] = v[2];
            o3[x] = v[3];
            o4[x] = v[4];
        }
    }
    rows(a, b, c, d, e, o0, o1, o2, o3, o4);
}

/// Splits `row` into its even and odd columns (as many as `even` holds).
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
