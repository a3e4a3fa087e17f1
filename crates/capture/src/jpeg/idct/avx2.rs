//! The IDCT with AVX2 (x86-64): eight columns, then eight rows, at once.

use core::arch::x86_64::*;

use super::*;

/// Proof that this CPU has AVX2: only [`Avx2::detect`] makes one.
#[derive(Clone, Copy)]
pub(in crate::jpeg) struct Avx2(());

impl Avx2 {
    /// `Some` if the CPU reports AVX2 at run time.
    pub(in crate::jpeg) fn detect() -> Option<Avx2> {
        std::is_x86_feature_detected!("avx2").then_some(Avx2(()))
    }
}

impl Transform for Avx2 {
    #[inline]
    fn samples(self, coef: &[i32; 64]) -> [[u8; 8]; 8] {
        #[allow(
            unsafe_code,
            reason = "calls the AVX2 IDCT (a target_feature fn) behind the token only run-time \
                      detection makes: measured 1.0 against 1.4 ms per clean 640x480 MJPEG frame \
                      and 2.5 against 2.9 ms per noisy one with the scalar IDCT (bench capture)"
        )]
        // SAFETY: an `Avx2` exists only once `detect` saw the CPU report AVX2,
        // the one requirement of this `target_feature` function.
        unsafe {
            idct(coef)
        }
    }
}

/// The islow IDCT with AVX2: each pass runs on eight columns (then rows) at
/// once as eight `i32` lanes, with 8×8 transposes between; the same arithmetic
/// as [`scalar`](super::scalar), so the same samples.
#[target_feature(enable = "avx2")]
fn idct(coef: &[i32; 64]) -> [[u8; 8]; 8] {
    let (rows, _) = coef.as_chunks::<8>();
    let rows: [__m256i; 8] = core::array::from_fn(|r| {
        let c = rows[r];
        _mm256_setr_epi32(c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7])
    });
    let ws = transpose(idct8_avx2::<{ (CONST_BITS - PASS1_BITS) as i32 }>(rows));
    let out = transpose(idct8_avx2::<{ (CONST_BITS + PASS1_BITS + 3) as i32 }>(ws));
    // Level shift, then saturate to bytes: i32 → i16 → u8, rows back in order.
    let o = out.map(|v| _mm256_add_epi32(v, _mm256_set1_epi32(128)));
    let order = _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7);
    let pack = |a: [__m256i; 4]| {
        let bytes = _mm256_packus_epi16(
            _mm256_packs_epi32(a[0], a[1]),
            _mm256_packs_epi32(a[2], a[3]),
        );
        let v = _mm256_permutevar8x32_epi32(bytes, order);
        [
            _mm256_extract_epi64::<0>(v),
            _mm256_extract_epi64::<1>(v),
            _mm256_extract_epi64::<2>(v),
            _mm256_extract_epi64::<3>(v),
        ]
    };
    let (top, bottom) = (
        pack([o[0], o[1], o[2], o[3]]),
        pack([o[4], o[5], o[6], o[7]]),
    );
    core::array::from_fn(|r| if r < 4 { top[r] } else { bottom[r - 4] }.to_le_bytes())
}

/// The scalar build's 1-D IDCT on eight lanes at once, descaled by `SHIFT` bits.
#[target_feature(enable = "avx2")]
fn idct8_avx2<const SHIFT: i32>(s: [__m256i; 8]) -> [__m256i; 8] {
    let add = |a, b| _mm256_add_epi32(a, b);
    let sub = |a, b| _mm256_sub_epi32(a, b);
    let times = |a, c| _mm256_mullo_epi32(a, _mm256_set1_epi32(c));
    let round = _mm256_set1_epi32(1 << (SHIFT - 1));
    let descale = |a| _mm256_srai_epi32::<SHIFT>(_mm256_add_epi32(a, round));
    // Even part.
    let z1 = times(add(s[2], s[6]), F0_541);
    let tmp2 = sub(z1, times(s[6], F1_847));
    let tmp3 = add(z1, times(s[2], F0_765));
    let tmp0 = _mm256_slli_epi32::<{ CONST_BITS as i32 }>(add(s[0], s[4]));
    let tmp1 = _mm256_slli_epi32::<{ CONST_BITS as i32 }>(sub(s[0], s[4]));
    let (t10, t13) = (add(tmp0, tmp3), sub(tmp0, tmp3));
    let (t11, t12) = (add(tmp1, tmp2), sub(tmp1, tmp2));
    // Odd part.
    let (o0, o1, o2, o3) = (s[7], s[5], s[3], s[1]);
    let (z1, z2, z3, z4) = (add(o0, o3), add(o1, o2), add(o0, o2), add(o1, o3));
    let z5 = times(add(z3, z4), F1_175);
    let (z1, z2) = (times(z1, -F0_899), times(z2, -F2_562));
    let (z3, z4) = (add(times(z3, -F1_961), z5), add(times(z4, -F0_390), z5));
    let o0 = add(add(times(o0, F0_298), z1), z3);
    let o1 = add(add(times(o1, F2_053), z2), z4);
    let o2 = add(add(times(o2, F3_072), z2), z3);
    let o3 = add(add(times(o3, F1_501), z1), z4);
    [
        descale(add(t10, o3)),
        descale(add(t11, o2)),
        descale(add(t12, o1)),
        descale(add(t13, o0)),
        descale(sub(t13, o0)),
        descale(sub(t12, o1)),
        descale(sub(t11, o2)),
        descale(sub(t10, o3)),
    ]
}

/// Transposes an 8×8 block of `i32` held as eight rows.
#[target_feature(enable = "avx2")]
fn transpose(r: [__m256i; 8]) -> [__m256i; 8] {
    let t = [
        _mm256_unpacklo_epi32(r[0], r[1]),
        _mm256_unpackhi_epi32(r[0], r[1]),
        _mm256_unpacklo_epi32(r[2], r[3]),
        _mm256_unpackhi_epi32(r[2], r[3]),
        _mm256_unpacklo_epi32(r[4], r[5]),
        _mm256_unpackhi_epi32(r[4], r[5]),
        _mm256_unpacklo_epi32(r[6], r[7]),
        _mm256_unpackhi_epi32(r[6], r[7]),
    ];
    let u = [
        _mm256_unpacklo_epi64(t[0], t[2]),
        _mm256_unpackhi_epi64(t[0], t[2]),
        _mm256_unpacklo_epi64(t[1], t[3]),
        _mm256_unpackhi_epi64(t[1], t[3]),
        _mm256_unpacklo_epi64(t[4], t[6]),
        _mm256_unpackhi_epi64(t[4], t[6]),
        _mm256_unpacklo_epi64(t[5], t[7]),
        _mm256_unpackhi_epi64(t[5], t[7]),
    ];
    [
        _mm256_permute2x128_si256::<0x20>(u[0], u[4]),
        _mm256_permute2x128_si256::<0x20>(u[1], u[5]),
        _mm256_permute2x128_si256::<0x20>(u[2], u[6]),
        _mm256_permute2x128_si256::<0x20>(u[3], u[7]),
        _mm256_permute2x128_si256::<0x31>(u[0], u[4]),
        _mm256_permute2x128_si256::<0x31>(u[1], u[5]),
        _mm256_permute2x128_si256::<0x31>(u[2], u[6]),
        _mm256_permute2x128_si256::<0x31>(u[3], u[7]),
    ]
}
