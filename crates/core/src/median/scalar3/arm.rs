//! The 3×3 median's pairs loop in ARM assembly (ARM state: ARMv4T to ARMv7
//! without NEON).
//!
//! LLVM's build of the loop in `scalar3.rs` spills and copies: 95
//! instructions per two outputs on ARMv5TE, where the min/max ops need 64.
//! Here every value stays in a register (all fourteen), the two sorted
//! columns a pair of outputs hands on rotate through three register sets
//! (the loop is unrolled three times so that no value is moved), and a
//! compare-exchange without a spare register swaps by three conditional
//! exclusive ors.

use super::Column;

/// Swaps `a` and `b` when `a > b` (unsigned): `a` the min, `b` the max.
#[rustfmt::skip]
macro_rules! ce {
    ($a:literal, $b:literal) => {
        concat!(
            "cmp ", $a, ", ", $b, "\n",
            "eorhi ", $a, ", ", $a, ", ", $b, "\n",
            "eorhi ", $b, ", ", $b, ", ", $a, "\n",
            "eorhi ", $a, ", ", $a, ", ", $b, "\n",
        )
    };
}

/// Loads the column at `r0 + 1` (rows at offsets 0, `r1` and `2 r1`) into
/// `a`, `b`, `c`, advancing `r0`, and sorts it.
#[rustfmt::skip]
macro_rules! load_sorted {
    ($a:literal, $b:literal, $c:literal) => {
        concat!(
            "ldrb ", $a, ", [r0, #1]!\n",
            "ldrb ", $b, ", [r0, r1]\n",
            "ldrb ", $c, ", [r0, r1, lsl #1]\n",
            ce!($a, $b),
            ce!($b, $c),
            ce!($a, $b),
        )
    };
}

/// Stores to `[r2]`, advancing it, the median of `a`, `b`, `c` (clobbered).
#[rustfmt::skip]
macro_rules! med3 {
    ($a:literal, $b:literal, $c:literal) => {
        concat!(
            ce!($a, $b),
            "cmp ", $b, ", ", $c, "\n",
            "movhi ", $b, ", ", $c, "\n",
            "cmp ", $a, ", ", $b, "\n",
            "movcc ", $a, ", ", $b, "\n",
            "strb ", $a, ", [r2], #1\n",
        )
    };
}

/// Takes the max of `a0` and `b0` into `a0` and the min of `a2` and `b2`
/// into `a2`: two columns' max of minima and min of maxima.
#[rustfmt::skip]
macro_rules! outer {
    ($a0:literal, $a2:literal, $b0:literal, $b2:literal) => {
        concat!(
            "cmp ", $a0, ", ", $b0, "\n",
            "movcc ", $a0, ", ", $b0, "\n",
            "cmp ", $a2, ", ", $b2, "\n",
            "movhi ", $a2, ", ", $b2, "\n",
        )
    };
}

/// One pair of outputs from the sorted columns left (`l`) and here (`h`):
/// sorts the next column into `n` and the last into `l`'s registers, so that
/// the next pair's left is `n` and its here is `l`. `lr` holds the max of
/// the two middle medians.
#[rustfmt::skip]
macro_rules! pair {
    ($l0:literal, $l1:literal, $l2:literal,
     $h0:literal, $h1:literal, $h2:literal,
     $n0:literal, $n1:literal, $n2:literal) => {
        concat!(
            load_sorted!($n0, $n1, $n2),
            // Shared by both outputs: max of minima, min of maxima, min and
            // max of medians of the two middle columns (into h, and lr).
            outer!($h0, $h2, $n0, $n2),
            "cmp ", $h1, ", ", $n1, "\n",
            "movhi lr, ", $h1, "\n",
            "movls lr, ", $n1, "\n",
            "movhi ", $h1, ", ", $n1, "\n",
            // The first output, with the left column (into l).
            outer!($l0, $l2, $h0, $h2),
            "cmp ", $l1, ", lr\n",
            "movhi ", $l1, ", lr\n",
            "cmp ", $l1, ", ", $h1, "\n",
            "movcc ", $l1, ", ", $h1, "\n",
            med3!($l0, $l1, $l2),
            // The second output, with the last column (into h, and lr).
            load_sorted!($l0, $l1, $l2),
            outer!($h0, $h2, $l0, $l2),
            "cmp lr, ", $l1, "\n",
            "movhi lr, ", $l1, "\n",
            "cmp ", $h1, ", lr\n",
            "movcc ", $h1, ", lr\n",
            med3!($h0, $h1, $h2),
            "cmp r0, r3\n",
        )
    };
}

/// Writes the first `2n` outputs of a row, `n = (w − 1) / 2` for rows `w`
/// long, from the rows above (`a`), at (`b`) and below (`c`) and the sorted
/// columns −1 and 0; returns `n` and the sorted columns `2n − 1` and `2n`.
/// `None` (nothing written) when `n` is 0 or `b` and `c` are not the same
/// distance apart as `a` and `b`, which the loop's addressing needs.
pub(super) fn pairs(
    a: &[u8],
    b: &[u8],
    c: &[u8],
    out: &mut [u8],
    left: Column,
    here: Column,
) -> Option<(usize, Column, Column)> {
    let w = out.len();
    let n = w.saturating_sub(1) / 2;
    let stride = (b.as_ptr() as usize).wrapping_sub(a.as_ptr() as usize);
    let equal = (c.as_ptr() as usize).wrapping_sub(b.as_ptr() as usize) == stride;
    if n == 0 || !equal || a.len() < w || b.len() < w || c.len() < w {
        return None;
    }
    let start = a.as_ptr() as usize;
    let mut state = [
        start,
        stride,
        out.as_mut_ptr() as usize,
        start + 2 * n,
        left.0 as usize,
        left.1 as usize,
        left.2 as usize,
        here.0 as usize,
        here.1 as usize,
        here.2 as usize,
    ];
    #[allow(
        unsafe_code,
        reason = "the 3×3 median on ARM without NEON: 37.4 instead of 47.7 instructions \
                  per pixel (ARMv5TE, release build, qemu-arm -cpu arm926)"
    )]
    // SAFETY: the loop reads a[1..=2n] and, at the checked equal distances
    // `stride` and `2 stride` from them, b[1..=2n] and c[1..=2n], all inside
    // the slices (2n ≤ w − 1 and each row is at least w long); it writes
    // out[..2n] (2n ≤ w), and `state`, which it reads and writes through the
    // pointer in r0. It saves and restores every register it uses but r0 to
    // r3 and r12 (declared clobbered) and the stack pointer, and pushes 40
    // bytes below it.
    unsafe {
        core::arch::asm!(
            "push {{r4-r11, lr}}",
            "push {{r0}}",
            "mov lr, r0",
            "ldm lr, {{r0-r9}}",
            "2:",
            pair!("r4", "r5", "r6", "r7", "r8", "r9", "r10", "r11", "r12"),
            "beq 5f",
            pair!("r10", "r11", "r12", "r4", "r5", "r6", "r7", "r8", "r9"),
            "beq 6f",
            pair!("r7", "r8", "r9", "r10", "r11", "r12", "r4", "r5", "r6"),
            "bne 2b",
            // Left in r4-r6, here in r7-r9.
            "ldr r0, [sp]",
            "add r0, r0, #16",
            "stm r0, {{r4-r9}}",
            "b 7f",
            // Left in r10-r12, here in r4-r6.
            "5:",
            "ldr r0, [sp]",
            "str r10, [r0, #16]",
            "str r11, [r0, #20]",
            "str r12, [r0, #24]",
            "str r4, [r0, #28]",
            "str r5, [r0, #32]",
            "str r6, [r0, #36]",
            "b 7f",
            // Left in r7-r9, here in r10-r12.
            "6:",
            "ldr r0, [sp]",
            "add r0, r0, #16",
            "stm r0, {{r7-r12}}",
            "7:",
            "add sp, sp, #4",
            "pop {{r4-r11, lr}}",
            inout("r0") state.as_mut_ptr() => _,
            out("r1") _,
            out("r2") _,
            out("r3") _,
            out("r12") _,
        );
    }
    let [.., l0, l1, l2, h0, h1, h2] = state;
    Some((
        n,
        (l0 as u32, l1 as u32, l2 as u32),
        (h0 as u32, h1 as u32, h2 as u32),
    ))
}
