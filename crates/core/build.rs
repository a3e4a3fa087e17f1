//! Sets `cfg(homing_neon)` when the build targets 32-bit ARM with NEON, and
//! `cfg(homing_arm_state)` when it targets 32-bit ARM in ARM (not Thumb) state.
//!
//! On stable rustc, ARM target features are unstable, so `cfg(target_feature =
//! "neon")` is never set on 32-bit ARM, not even for `thumbv7neon-*`
//! (`rustc --print cfg` lists none), and neither is `thumb-mode` on Thumb
//! targets. LLVM still vectorises for NEON there, so the median's vector-only
//! paths are worth running: this names the build that has it, from the
//! target's name or a `+neon` in the target features. The k = 3 median's
//! assembly is ARM-state code (conditional instructions outside IT blocks),
//! so it is built only for `arm*` targets without a `+thumb-mode`.

fn main() {
    println!("cargo::rustc-check-cfg=cfg(homing_neon)");
    println!("cargo::rustc-check-cfg=cfg(homing_arm_state)");
    println!("cargo::rerun-if-env-changed=CARGO_ENCODED_RUSTFLAGS");
    let arch = std::env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_default();
    let target = std::env::var("TARGET").unwrap_or_default();
    let flags = std::env::var("CARGO_ENCODED_RUSTFLAGS").unwrap_or_default();
    if arch == "arm" && (target.contains("neon") || flags.contains("+neon")) {
        println!("cargo::rustc-cfg=homing_neon");
    }
    if arch == "arm" && target.starts_with("arm") && !flags.contains("+thumb-mode") {
        println!("cargo::rustc-cfg=homing_arm_state");
    }
}
