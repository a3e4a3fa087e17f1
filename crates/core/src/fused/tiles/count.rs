//! The dark pixels of each tile of one tile row, two ways.
//!
//! With byte vectors (SSE2, NEON) the rows are added up column by column, a
//! byte per column, then each tile's columns: one compare and add per pixel,
//! which vectorise. Without them (ARMv5TE, ARMv7 without NEON, Cortex-M) each
//! row's pixels are summed tile by tile, a compare and a conditional add per
//! pixel, which costs less than the column counts' load, add and store.
//! Measured on the 640×480 bench scene's fused detection at k = 11
//! (`qemu-icount`, release): x86-64 8.2 → 5.9 and ARMv7 + NEON 11.2 → 6.4
//! instructions per pixel by columns; ARMv5TE 12.6 by rows, 15.3 by columns.

use crate::fused::add_dark;

/// Whether tile rows are counted column by column (see the module docs).
pub(super) const BY_COLUMNS: bool = cfg!(any(target_feature = "sse2", homing_neon));

/// Writes to `out[0]` the pixels at most `darkest` of the first `lead` of
/// each of `rows`, and to `out[1 + i]` those of its `side` pixels from
/// `lead + i side` (the last tile's may be fewer); `columns` holds a byte per
/// pixel of a row, and `side` is at most 127.
#[cfg_attr(target_arch = "x86_64", inline(always))]
pub(super) fn by_columns<'a>(
    out: &mut [u32],
    rows: impl Iterator<Item = &'a [u8]>,
    lead: usize,
    side: usize,
    darkest: u8,
    columns: &mut [u8],
) {
    columns.fill(0);
    for row in rows {
        add_dark(columns, row, darkest);
    }
    let (before, columns) = columns.split_at(lead.min(columns.len()));
    let (first, tiles) = out.split_at_mut(1);
    if let Some(first) = first.first_mut() {
        *first = sum(before);
    }
    match side {
        3 => tile_sums::<3>(tiles, columns),
        4 => tile_sums::<4>(tiles, columns),
        5 => tile_sums::<5>(tiles, columns),
        6 => tile_sums::<6>(tiles, columns),
        7 => tile_sums::<7>(tiles, columns),
        side => {
            for (g, chunk) in tiles.iter_mut().zip(columns.chunks(side)) {
                *g = sum(chunk);
            }
        }
    }
}

/// The same counts as [`by_columns`], added to `out` row by row.
#[cfg_attr(target_arch = "x86_64", inline(always))]
pub(super) fn by_rows<'a>(
    out: &mut [u32],
    rows: impl Iterator<Item = &'a [u8]>,
    lead: usize,
    side: usize,
    darkest: u8,
) {
    let (first, tiles) = out.split_at_mut(1);
    for row in rows {
        let (before, row) = row.split_at(lead.min(row.len()));
        if let Some(first) = first.first_mut() {
            *first += dark(before, darkest);
        }
        match side {
            3 => add_tiles::<3>(tiles, row, darkest),
            4 => add_tiles::<4>(tiles, row, darkest),
            5 => add_tiles::<5>(tiles, row, darkest),
            6 => add_tiles::<6>(tiles, row, darkest),
            7 => add_tiles::<7>(tiles, row, darkest),
            side => {
                for (g, chunk) in tiles.iter_mut().zip(row.chunks(side)) {
                    *g += dark(chunk, darkest);
                }
            }
        }
    }
}

/// Each tile's sum of the `N` column counts under it, in order (the last
/// tile's may be fewer): a fixed-size sum each, which LLVM unrolls, where a
/// sum of a slice of 5 became a vector loop with its set-up and tail.
#[inline(always)]
fn tile_sums<const N: usize>(tiles: &mut [u32], columns: &[u8]) {
    let (whole, rest) = columns.as_chunks::<N>();
    for (g, c) in tiles.iter_mut().zip(whole) {
        *g = c.iter().map(|&c| u32::from(c)).sum();
    }
    if let Some(g) = tiles.get_mut(whole.len()) {
        *g = sum(rest);
    }
}

/// Adds the pixels at most `darkest` of each `N`-pixel chunk of `row` to
/// `tiles` (the last chunk may be shorter).
#[inline(always)]
fn add_tiles<const N: usize>(tiles: &mut [u32], row: &[u8], darkest: u8) {
    let (whole, rest) = row.as_chunks::<N>();
    for (g, chunk) in tiles.iter_mut().zip(whole) {
        *g += dark(chunk, darkest);
    }
    if let Some(g) = tiles.get_mut(whole.len()) {
        *g += dark(rest, darkest);
    }
}

/// Pixels of `px` at most `darkest`.
#[inline(always)]
fn dark(px: &[u8], darkest: u8) -> u32 {
    px.iter().map(|&v| u32::from(v <= darkest)).sum()
}

/// The sum of `counts`.
#[inline(always)]
fn sum(counts: &[u8]) -> u32 {
    counts.iter().map(|&c| u32::from(c)).sum()
}
