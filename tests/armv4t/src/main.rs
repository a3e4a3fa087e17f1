//! Runs median, fused majority and grayscale conversion on the OpenCV vectors
//! and exits 0 only if every output matches; prints one line per check.
#![no_std]
#![no_main]

use core::arch::asm;
use homing_core::{
    majority, median, negate_in_place, threshold, to_gray, FrameMut, FrameRef, PackedFrame,
    PixelFormat,
};

static MEDIAN: &[u8] = include_bytes!("../../../fixtures/opencv/median.bin");
static GRAY: &[u8] = include_bytes!("../../../fixtures/opencv/gray.bin");

/// The largest fixture frame is 64×48.
const MAX: usize = 64 * 48;

fn write(fd: u32, bytes: &[u8]) {
    // SAFETY: Linux EABI `write` (r7 = 4) reads `len` bytes from a live slice.
    unsafe {
        asm!("svc 0", in("r7") 4, inlateout("r0") fd => _, in("r1") bytes.as_ptr(), in("r2") bytes.len());
    }
}

fn exit(code: u32) -> ! {
    // SAFETY: Linux EABI `exit` (r7 = 1) ends the process and never returns.
    unsafe { asm!("svc 0", in("r7") 1, in("r0") code, options(noreturn)) }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    write(2, b"armv4t-check: panic\n");
    exit(101)
}

// Personality routines the ARM exception tables name; with panic = "abort"
// nothing unwinds, so they are never called.
#[no_mangle]
extern "C" fn __aeabi_unwind_cpp_pr0() {}
#[no_mangle]
extern "C" fn __aeabi_unwind_cpp_pr1() {}

fn le16(b: &[u8]) -> usize {
    b[0] as usize | (b[1] as usize) << 8
}

fn number(mut n: usize, out: &mut [u8; 20]) -> &[u8] {
    let mut i = out.len();
    loop {
        i -= 1;
        out[i] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            return &out[i..];
        }
    }
}

/// Median of every case equals OpenCV; fused majority equals median→negate→threshold.
fn check_median() -> (usize, usize) {
    let mut scratch = [0u8; homing_core::median::scratch_len(64, 255)];
    let mut sums = [0u32; homing_core::fused::scratch_len(64)];
    let (mut out, mut bin, mut fused) = ([0u8; MAX], [0u8; MAX], [0u8; MAX]);
    let (mut at, mut cases, mut bad) = (0, 0, 0);
    while at + 6 <= MEDIAN.len() {
        let (w, h, k) = (
            le16(&MEDIAN[at..]),
            le16(&MEDIAN[at + 2..]),
            le16(&MEDIAN[at + 4..]),
        );
        let n = w * h;
        let src = &MEDIAN[at + 6..at + 6 + n];
        let want = &MEDIAN[at + 6 + n..at + 6 + 2 * n];
        at += 6 + 2 * n;
        cases += 1;
        let ok = (|| {
            let frame = FrameRef::packed(src, w, h).ok()?;
            let mut dst = FrameMut::packed(&mut out[..n], w, h).ok()?;
            median(&frame, &mut dst, k, &mut scratch).ok()?;
            negate_in_place(&mut dst);
            threshold(
                &dst.view(),
                &mut FrameMut::packed(&mut bin[..n], w, h).ok()?,
                100,
            )
            .ok()?;
            negate_in_place(&mut dst);
            let mut f = FrameMut::packed(&mut fused[..n], w, h).ok()?;
            majority(&frame, &mut f, k, 100, &mut sums).ok()?;
            Some(&out[..n] == want && bin[..n] == fused[..n])
        })();
        if ok != Some(true) {
            bad += 1;
        }
    }
    (cases, bad)
}

fn check_gray() -> bool {
    let n = GRAY[0] as usize | (GRAY[1] as usize) << 8 | (GRAY[2] as usize) << 16;
    let (rgb, want) = (&GRAY[4..4 + 3 * n], &GRAY[4 + 3 * n..4 + 4 * n]);
    let mut out = [0u8; 1 << 14];
    let Ok(src) = PackedFrame::new(rgb, n, 1, 3 * n, PixelFormat::Rgb24) else {
        return false;
    };
    let Ok(mut dst) = FrameMut::packed(&mut out[..n], n, 1) else {
        return false;
    };
    to_gray(&src, &mut dst).is_ok() && &out[..n] == want
}

#[no_mangle]
pub extern "C" fn _start() -> ! {
    let mut buf = [0u8; 20];
    let (cases, bad) = check_median();
    write(1, b"median + fused: ");
    write(1, number(cases - bad, &mut buf));
    write(1, b" of ");
    write(1, number(cases, &mut buf));
    write(1, b" cases match OpenCV\n");
    let gray = check_gray();
    write(
        1,
        if gray {
            b"gray: matches OpenCV\n"
        } else {
            b"gray: MISMATCH\n"
        },
    );
    exit(if bad == 0 && cases > 0 && gray { 0 } else { 1 })
}
