//! libjpeg's integer `islow` IDCT (jidctint.c), one module per instruction
//! set: [`scalar`] everywhere, [`avx2`] on x86-64 CPUs that have it. Which
//! one runs is chosen once, when the decoder is made ([`Idct::detect`]); the
//! scan is then compiled for it, so no block tests for the CPU.

#[cfg(target_arch = "x86_64")]
pub(super) mod avx2;
pub(super) mod scalar;

// 13-bit fixed-point constants, two extra bits of precision between the passes.
const CONST_BITS: u32 = 13;
const PASS1_BITS: u32 = 2;
const F0_298: i32 = 2446;
const F0_390: i32 = 3196;
const F0_541: i32 = 4433;
const F0_765: i32 = 6270;
const F0_899: i32 = 7373;
const F1_175: i32 = 9633;
const F1_501: i32 = 12299;
const F1_847: i32 = 15137;
const F1_961: i32 = 16069;
const F2_053: i32 = 16819;
const F2_562: i32 = 20995;
const F3_072: i32 = 25172;

/// One build of the IDCT: the samples of a dequantised natural-order block, row by row.
pub(super) trait Transform: Copy {
    /// The samples of `coef`, which has AC terms (DC-only blocks never get here).
    fn samples(self, coef: &[i32; 64]) -> [[u8; 8]; 8];
}

/// The IDCT build this CPU runs.
#[derive(Clone, Copy)]
pub(super) enum Idct {
    /// Portable Rust.
    Scalar(scalar::Scalar),
    /// AVX2, on x86-64 CPUs that reported it.
    #[cfg(target_arch = "x86_64")]
    Avx2(avx2::Avx2),
}

impl Idct {
    /// The fastest build this CPU can run.
    pub(super) fn detect() -> Idct {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = avx2::Avx2::detect() {
            return Idct::Avx2(avx2);
        }
        Idct::Scalar(scalar::Scalar)
    }
}

/// The samples of the block `coef` (natural order, dequantised) whose last
/// coefficient in zigzag order is `last`.
#[inline(always)]
pub(super) fn block<T: Transform>(idct: T, coef: &[i32; 64], last: usize) -> [[u8; 8]; 8] {
    if last == 0 {
        // DC only: both passes reduce to one rounding shift.
        return [[sample(descale(coef[0] << PASS1_BITS, PASS1_BITS + 3)); 8]; 8];
    }
    idct.samples(coef)
}

/// Rounding right shift (libjpeg's DESCALE).
#[inline(always)]
fn descale(x: i32, n: u32) -> i32 {
    x.wrapping_add(1 << (n - 1)) >> n
}

/// An IDCT output, level-shifted by 128 and clamped to a byte (as
/// libjpeg-turbo's SIMD code does; its C code wraps outputs beyond ±512, which
/// only corrupt data gives, modulo 1024 first).
#[inline(always)]
fn sample(x: i32) -> u8 {
    (x + 128).clamp(0, 255) as u8
}
