//! Unit tests of the decoder's parts: the tables and the IDCT builds.

use super::tables::*;
use super::Jpeg;

#[test]
fn zigzag_is_the_standard_order() {
    assert_eq!(
        ZIGZAG[..16],
        [0, 1, 8, 16, 9, 2, 3, 10, 17, 24, 32, 25, 18, 11, 4, 5]
    );
    assert_eq!(ZIGZAG[63], 63);
    let mut seen = [false; 64];
    ZIGZAG.iter().for_each(|&i| seen[usize::from(i)] = true);
    assert!(seen.iter().all(|&s| s));
}

#[cfg(target_arch = "x86_64")]
#[test]
fn avx2_idct_equals_the_scalar_one() {
    use super::idct::scalar::Scalar;
    use super::idct::Transform;
    let Some(avx2) = super::idct::avx2::Avx2::detect() else {
        return;
    };
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    for case in 0..20_000 {
        // Sparse and dense blocks; values a valid JPEG gives, and extreme ones.
        let range = [64, 2048, 1 << 16][case % 3];
        let density = [4, 16, 64][case / 3 % 3];
        let coef: [i32; 64] = core::array::from_fn(|_| {
            let r = next();
            if r % 64 < density {
                (r >> 8) as i32 % range
            } else {
                0
            }
        });
        let fast = avx2.samples(&coef);
        let slow = Scalar.samples(&coef);
        // Where the arithmetic wraps (corrupt data only), libjpeg's
        // shortcuts and the full arithmetic part ways: no equality there.
        if range <= 2048 {
            assert_eq!(fast, slow, "{coef:?}");
        }
    }
}

#[test]
fn standard_tables_are_complete_prefix_codes() {
    for (counts, n) in [
        (DC_LUMA.0, 12),
        (DC_CHROMA.0, 12),
        (AC_LUMA.0, 162),
        (AC_CHROMA.0, 162),
    ] {
        assert_eq!(counts.iter().map(|&c| usize::from(c)).sum::<usize>(), n);
    }
    Jpeg::default().standard_tables().unwrap();
}
