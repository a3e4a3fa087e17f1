//! Median filter with an odd k×k window, border replicate (clamp to edge).
//!
//! Output is the exact median of the clamped window, the same as OpenCV's
//! `medianBlur` on 8-bit images, for every odd k from 1 to 255 and any frame
//! size down to 1×1 (windows larger than the frame included). Each k runs the
//! algorithm that is fastest for it:
//!
//! * k = 1 copies;
//! * k = 3: a pruned selection network on 16 pixels at a time (`network.rs`),
//!   the window's columns sorted once per row and shared by neighbouring
//!   pixels; without vector min/max, the same one pixel at a time with the
//!   sorted columns in registers (`scalar3.rs`, its loop in assembly on ARM);
//! * k = 5, 7, 9 where the CPU has vector min/max (SSE2 or NEON), and k = 11
//!   in the AVX2 build: generated merge networks (`network5.rs` …
//!   `network11.rs`) that share the work of two neighbouring windows on their
//!   common columns;
//! * every other k: Perreault–Hébert constant-time median (`histogram.rs`),
//!   with the counts in vector registers on x86-64 and tracked in 32-bit words
//!   elsewhere.
//!
//! On x86-64 the whole median also has an AVX2 build, chosen at run time when
//! the CPU has AVX2 (`cpufeatures`: CPUID and the OS's saved register state).
//! It halves the networks' instructions per pixel, and the histogram's `u16`
//! window counts (k > 15) take one 256-bit register instead of two 128-bit
//! ones: 63 instead of 85 instructions per pixel at k = 17 (release build).

mod histogram;
mod network;
mod network11;
mod network5;
mod network7;
mod network9;
mod scalar3;

use crate::frame::same_size;
use crate::{Error, FrameMut, FrameRef};

/// Whether k = 3 to 9 run their vector networks, which need vector min/max:
/// without them (ARMv7 without NEON, ARMv5TE, Cortex-M) k = 3 is 37.4 ARMv5TE
/// instructions per pixel one pixel at a time against the network's 67 (robot
/// binary), and k = 5, 7 and 9 cost 222, 536 and 1 380 against the
/// histogram's 154, 144 and 136 (`qemu-arm -cpu arm926` icount).
/// `homing_neon` is set by `build.rs`.
const NETWORKS: bool = cfg!(any(target_feature = "sse2", homing_neon));

/// Most pixels a vector of the networks holds (32 with AVX2, else 16): k = 3
/// works in tiles of it, and k = 5 to 11 on rows a whole number of it long.
const MAX_LANES: usize = 32;

/// Largest median window side supported.
pub const MAX_KERNEL: usize = 255;

/// Checks that `k` is an odd window side from 1 to [`MAX_KERNEL`].
pub fn check_kernel(k: usize) -> Result<(), Error> {
    if k % 2 == 1 && k <= MAX_KERNEL {
        Ok(())
    } else {
        Err(Error::BadKernel(k))
    }
}

/// Bytes of scratch [`median`] needs for frames up to `width` pixels wide at window `k`.
pub const fn scratch_len(width: usize, k: usize) -> usize {
    match k {
        0..=2 => 0,
        3 if NETWORKS => network::scratch_len(width, k),
        3 => 0,
        5 | 7 | 9 if NETWORKS => network::scratch_len(width, k),
        // The network in the AVX2 build, the histogram in the SSE2 one.
        11 if cfg!(target_arch = "x86_64") => {
            let (net, hist) = (
                network::scratch_len(width, k),
                histogram::scratch_len(width, k),
            );
            if net > hist {
                net
            } else {
                hist
            }
        }
        _ => histogram::scratch_len(width, k),
    }
}

/// Writes the k×k median of `src` into `dst` (same size), border replicate.
///
/// Cost per pixel: about 17 byte min/max ops at k = 3 (16 without vectors),
/// 59 at k = 5, 158 at k = 7 and 369 at k = 9 (on 16 pixels at once, 32 with
/// AVX2), and in the AVX2 build 732 at k = 11 (45.5 instructions); then, the
/// histogram, about 67 x86-64 (SSE2) instructions at k = 11, 75 at 17 and 71
/// at 63 (54 and 52 at 17 and 63 with AVX2; release build).
/// `scratch` must hold [`scratch_len`]`(width, k)` bytes.
pub fn median(
    src: &FrameRef<'_>,
    dst: &mut FrameMut<'_>,
    k: usize,
    scratch: &mut [u8],
) -> Result<(), Error> {
    check_kernel(k)?;
    same_size(src, dst)?;
    let needed = scratch_len(src.width(), k);
    if scratch.len() < needed {
        return Err(Error::ScratchTooSmall {
            needed,
            got: scratch.len(),
        });
    }
    #[cfg(target_arch = "x86_64")]
    if avx2::get() {
        #[allow(
            unsafe_code,
            reason = "enters the median's AVX2 build once CPUID reported AVX2: measured half \
                      the networks' instructions per pixel (7.4 against 13.8 at k = 5, \
                      qemu-x86_64)"
        )]
        // SAFETY: `median_avx2` only needs AVX2, which CPUID just reported,
        // together with the OS saving the 256-bit registers (`cpufeatures`).
        unsafe {
            median_avx2(src, dst, k, scratch)
        };
        return Ok(());
    }
    run::<16, histogram::Baseline>(src, dst, k, scratch);
    Ok(())
}

#[cfg(target_arch = "x86_64")]
cpufeatures::new!(avx2, "avx2");

/// Whether this CPU runs AVX2 code (CPUID and the OS's saved register state).
#[cfg(target_arch = "x86_64")]
pub(crate) fn has_avx2() -> bool {
    avx2::get()
}

/// The vector instructions [`median`] uses on this CPU: `"AVX2"`, `"SSE2"`,
/// `"NEON"` or `"scalar"`.
pub fn instruction_set() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    if avx2::get() {
        return "AVX2";
    }
    if cfg!(target_feature = "sse2") {
        "SSE2"
    } else if cfg!(homing_neon) {
        "NEON"
    } else {
        "scalar"
    }
}

/// [`run`] compiled for AVX2: every vectorised loop below it is inlined, so
/// it runs on 32 pixels per instruction instead of SSE2's 16.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn median_avx2(src: &FrameRef<'_>, dst: &mut FrameMut<'_>, k: usize, scratch: &mut [u8]) {
    run::<32, histogram::Avx2>(src, dst, k, scratch);
}

/// The median at `k` after the checks, with `L` pixels per k = 3 vector and
/// `H` the histogram's build.
#[inline(always)]
fn run<const L: usize, H: histogram::Build>(
    src: &FrameRef<'_>,
    dst: &mut FrameMut<'_>,
    k: usize,
    scratch: &mut [u8],
) {
    match k {
        1 => {
            for y in 0..src.height() {
                dst.row_mut(y).copy_from_slice(src.row(y));
            }
        }
        3 if NETWORKS => network::median3::<L>(src, dst, scratch),
        3 => scalar3::median3(src, dst),
        5 if NETWORKS => network::shared::<5, 10, 2, network5::Median5>(src, dst, scratch),
        7 if NETWORKS => network::shared::<7, 14, 3, network7::Median7>(src, dst, scratch),
        9 if NETWORKS => network::shared::<9, 18, 4, network9::Median9>(src, dst, scratch),
        // AVX2 only: 45.5 instead of the histogram's 57.0 instructions per
        // pixel, 0.71 times the time; with SSE2 110.1 against 67.0 (release build).
        11 if L == 32 => network::shared::<11, 22, 5, network11::Median11>(src, dst, scratch),
        _ => H::median(src, dst, k, scratch),
    }
}
