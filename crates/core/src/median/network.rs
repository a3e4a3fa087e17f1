//! Sorting-network medians for k = 3 and k = 5.
//!
//! Per output row, each window column is sorted once into `k` rank rows
//! (`ranks[i][x]` is the i-th smallest of column x), padded by `k / 2`
//! replicated columns on each side. The median then only combines sorted
//! columns: for k = 3 the median of (max of minima, median of medians, min of
//! maxima), which is exact; for k = 5 a selection network generated from
//! per-rank sorts and an odd–even merge network, pruned to the one output
//! (144 min/max ops, exhaustively checked on all 0–1 inputs with sorted
//! columns). Both run on [`LANES`] pixels at once as fixed-size arrays that
//! the compiler turns into vector min/max instructions.

use crate::{Frame, FrameMut};

/// Pixels processed together by one vector of min/max operations.
const LANES: usize = 16;
type V = [u8; LANES];

/// Bytes of scratch for `k` rank rows of a frame `width` pixels wide.
pub(super) const fn scratch_len(width: usize, k: usize) -> usize {
    k * row_len(width, k)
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

/// 5×5 median; 144 min/max ops per pixel plus 18 for the column sort.
pub(super) fn median5(src: &Frame<'_>, dst: &mut FrameMut<'_>, scratch: &mut [u8]) {
    let w = src.width();
    let len = row_len(w, 5);
    let mut ranks = scratch[..5 * len].chunks_exact_mut(len);
    let (Some(s0), Some(s1), Some(s2), Some(s3), Some(s4)) = (
        ranks.next(),
        ranks.next(),
        ranks.next(),
        ranks.next(),
        ranks.next(),
    ) else {
        return;
    };
    for y in 0..src.height() {
        let y = y as isize;
        let rows = [-2, -1, 0, 1, 2].map(|d| src.row_clamped(y + d));
        for x in 0..w {
            let mut v = rows.map(|r| r[x]);
            sort5(&mut v);
            s0[x + 2] = v[0];
            s1[x + 2] = v[1];
            s2[x + 2] = v[2];
            s3[x + 2] = v[3];
            s4[x + 2] = v[4];
        }
        for s in [&mut *s0, &mut *s1, &mut *s2, &mut *s3, &mut *s4] {
            pad(s, w, 2);
        }
        let ranks = [&*s0, &*s1, &*s2, &*s3, &*s4];
        store_row(dst, y as usize, |x| {
            let column = |c: usize| ranks.map(|r| load(r, x + c));
            median25(column(0), column(1), column(2), column(3), column(4))
        });
    }
}

/// Median of 25 values given as five sorted columns `cN[rank]`.
#[inline(always)]
fn median25(c0: [V; 5], c1: [V; 5], c2: [V; 5], c3: [V; 5], c4: [V; 5]) -> V {
    let t0 = vmin(c0[0], c1[0]);
    let t1 = vmax(c0[0], c1[0]);
    let t2 = vmin(c3[0], c4[0]);
    let t3 = vmax(c3[0], c4[0]);
    let t4 = vmin(c2[0], t3);
    let t5 = vmax(c2[0], t3);
    let t6 = vmax(t4, t2);
    let t7 = vmax(t6, t0);
    let t8 = vmin(t1, t5);
    let t9 = vmax(t1, t5);
    let t10 = vmax(t7, t8);
    let t11 = vmin(c0[1], c1[1]);
    let t12 = vmax(c0[1], c1[1]);
    let t13 = vmin(c3[1], c4[1]);
    let t14 = vmax(c3[1], c4[1]);
    let t15 = vmin(c2[1], t14);
    let t16 = vmax(c2[1], t14);
    let t17 = vmin(t15, t13);
    let t18 = vmax(t15, t13);
    let t19 = vmin(t18, t11);
    let t20 = vmax(t18, t11);
    let t21 = vmax(t19, t17);
    let t22 = vmin(t12, t16);
    let t23 = vmax(t12, t16);
    let t24 = vmin(t20, t22);
    let t25 = vmax(t20, t22);
    let t26 = vmax(t21, t24);
    let t27 = vmin(c0[2], c1[2]);
    let t28 = vmax(c0[2], c1[2]);
    let t29 = vmin(c3[2], c4[2]);
    let t30 = vmax(c3[2], c4[2]);
    let t31 = vmin(c2[2], t30);
    let t32 = vmax(c2[2], t30);
    let t33 = vmin(t31, t29);
    let t34 = vmax(t31, t29);
    let t35 = vmin(t34, t27);
    let t36 = vmax(t34, t27);
    let t37 = vmax(t35, t33);
    let t38 = vmin(t28, t32);
    let t39 = vmin(t36, t38);
    let t40 = vmax(t36, t38);
    let t41 = vmin(t37, t39);
    let t42 = vmax(t37, t39);
    let t43 = vmin(c0[3], c1[3]);
    let t44 = vmax(c0[3], c1[3]);
    let t45 = vmin(c3[3], c4[3]);
    let t46 = vmax(c3[3], c4[3]);
    let t47 = vmin(c2[3], t46);
    let t48 = vmax(c2[3], t46);
    let t49 = vmin(t47, t45);
    let t50 = vmax(t47, t45);
    let t51 = vmin(t50, t43);
    let t52 = vmax(t50, t43);
    let t53 = vmin(t51, t49);
    let t54 = vmax(t51, t49);
    let t55 = vmin(t44, t48);
    let t56 = vmin(t52, t55);
    let t57 = vmin(t54, t56);
    let t58 = vmax(t54, t56);
    let t59 = vmin(c0[4], c1[4]);
    let t60 = vmax(c0[4], c1[4]);
    let t61 = vmin(c3[4], c4[4]);
    let t62 = vmax(c3[4], c4[4]);
    let t63 = vmin(c2[4], t62);
    let t64 = vmax(c2[4], t62);
    let t65 = vmin(t63, t61);
    let t66 = vmax(t63, t61);
    let t67 = vmin(t66, t59);
    let t68 = vmax(t66, t59);
    let t69 = vmin(t67, t65);
    let t70 = vmax(t67, t65);
    let t71 = vmin(t60, t64);
    let t72 = vmin(t68, t71);
    let t73 = vmin(t70, t72);
    let t74 = vmin(t9, t10);
    let t75 = vmax(t9, t10);
    let t76 = vmin(t25, t26);
    let t77 = vmax(t25, t26);
    let t78 = vmin(t23, t41);
    let t79 = vmax(t23, t41);
    let t80 = vmin(t40, t42);
    let t81 = vmax(t40, t42);
    let t82 = vmin(t57, t53);
    let t83 = vmax(t57, t53);
    let t84 = vmin(t58, t69);
    let t85 = vmax(t58, t69);
    let t86 = vmin(t74, t76);
    let t87 = vmax(t74, t76);
    let t88 = vmin(t75, t77);
    let t89 = vmax(t75, t77);
    let t90 = vmin(t78, t80);
    let t91 = vmax(t78, t80);
    let t92 = vmin(t79, t81);
    let t93 = vmax(t79, t81);
    let t94 = vmin(t84, t82);
    let t95 = vmax(t84, t82);
    let t96 = vmin(t85, t83);
    let t97 = vmax(t85, t83);
    let t98 = vmin(t87, t88);
    let t99 = vmax(t87, t88);
    let t100 = vmin(t91, t92);
    let t101 = vmax(t91, t92);
    let t102 = vmin(t95, t96);
    let t103 = vmax(t95, t96);
    let t104 = vmin(t86, t90);
    let t105 = vmax(t86, t90);
    let t106 = vmin(t98, t100);
    let t107 = vmax(t98, t100);
    let t108 = vmin(t99, t101);
    let t109 = vmax(t99, t101);
    let t110 = vmin(t89, t93);
    let t111 = vmax(t89, t93);
    let t112 = vmin(t102, t73);
    let t113 = vmax(t102, t73);
    let t114 = vmin(t105, t108);
    let t115 = vmax(t105, t108);
    let t116 = vmin(t107, t110);
    let t117 = vmax(t107, t110);
    let t118 = vmin(t103, t94);
    let t119 = vmax(t103, t94);
    let t120 = vmin(t97, t113);
    let t121 = vmax(t97, t113);
    let t122 = vmin(t114, t106);
    let t123 = vmax(t114, t106);
    let t124 = vmin(t115, t116);
    let t125 = vmax(t115, t116);
    let t126 = vmin(t109, t117);
    let t127 = vmax(t109, t117);
    let t128 = vmin(t118, t112);
    let t129 = vmax(t118, t112);
    let t130 = vmin(t119, t120);
    let t131 = vmax(t119, t120);
    let t132 = vmax(t128, t122);
    let t133 = vmax(t129, t123);
    let t134 = vmax(t130, t124);
    let t135 = vmin(t131, t125);
    let t136 = vmin(t121, t126);
    let t137 = vmax(t135, t104);
    let t138 = vmax(t132, t136);
    let t139 = vmin(t127, t133);
    let t140 = vmin(t111, t134);
    let t141 = vmax(t137, t139);
    let t142 = vmin(t138, t140);
    vmin(t141, t142)
}
