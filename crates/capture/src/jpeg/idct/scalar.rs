//! The portable IDCT: one column, then one row, at a time.

use core::num::Wrapping as W;

use super::*;

/// The portable build, which every CPU runs.
#[derive(Clone, Copy)]
pub(in crate::jpeg) struct Scalar;

impl Transform for Scalar {
    #[inline]
    fn samples(self, coef: &[i32; 64]) -> [[u8; 8]; 8] {
        idct(coef)
    }
}

/// The 1-D islow IDCT of `s`, descaled by `shift` bits. Corrupt data can
/// overflow `i32`; the arithmetic wraps, as the AVX2 lanes do.
#[inline(always)]
fn idct8(s: [i32; 8], shift: u32) -> [i32; 8] {
    let s = s.map(W);
    let c = W;
    // Even part.
    let z1 = (s[2] + s[6]) * c(F0_541);
    let tmp2 = z1 - s[6] * c(F1_847);
    let tmp3 = z1 + s[2] * c(F0_765);
    let tmp0 = (s[0] + s[4]) << CONST_BITS as usize;
    let tmp1 = (s[0] - s[4]) << CONST_BITS as usize;
    let (t10, t13) = (tmp0 + tmp3, tmp0 - tmp3);
    let (t11, t12) = (tmp1 + tmp2, tmp1 - tmp2);
    // Odd part.
    let (o0, o1, o2, o3) = (s[7], s[5], s[3], s[1]);
    let (z1, z2, z3, z4) = (o0 + o3, o1 + o2, o0 + o2, o1 + o3);
    let z5 = (z3 + z4) * c(F1_175);
    let (z1, z2) = (z1 * c(-F0_899), z2 * c(-F2_562));
    let (z3, z4) = (z3 * c(-F1_961) + z5, z4 * c(-F0_390) + z5);
    let o0 = o0 * c(F0_298) + z1 + z3;
    let o1 = o1 * c(F2_053) + z2 + z4;
    let o2 = o2 * c(F3_072) + z2 + z3;
    let o3 = o3 * c(F1_501) + z1 + z4;
    [
        t10 + o3,
        t11 + o2,
        t12 + o1,
        t13 + o0,
        t13 - o0,
        t12 - o1,
        t11 - o2,
        t10 - o3,
    ]
    .map(|v| descale(v.0, shift))
}

/// One column (then one row) at a time, skipping those without AC terms.
fn idct(coef: &[i32; 64]) -> [[u8; 8]; 8] {
    let mut ws = [[0i32; 8]; 8];
    for c in 0..8 {
        let col: [i32; 8] = core::array::from_fn(|r| coef[r * 8 + c]);
        if col[1..].iter().all(|&v| v == 0) {
            // A DC-only column is constant (and an all-zero one stays 0).
            if col[0] != 0 {
                ws.iter_mut().for_each(|row| row[c] = col[0] << PASS1_BITS);
            }
            continue;
        }
        let out = idct8(col, CONST_BITS - PASS1_BITS);
        for (row, v) in ws.iter_mut().zip(out) {
            row[c] = v;
        }
    }
    let mut block = [[0u8; 8]; 8];
    for (out, row) in block.iter_mut().zip(&ws) {
        if row[1..].iter().all(|&v| v == 0) {
            *out = [sample(descale(row[0], PASS1_BITS + 3)); 8];
        } else {
            *out = idct8(*row, CONST_BITS + PASS1_BITS + 3).map(sample);
        }
    }
    block
}
