//! Sets `cfg(homing_neon)` when the build targets 32-bit ARM with NEON.
//!
//! On stable rustc, ARM target features are unstable, so `cfg(target_feature =
//! "neon")` is never set on 32-bit ARM, not even for `thumbv7neon-*`
//! (`rustc --print cfg` lists none). LLVM still vectorises for NEON there, so
//! the median's vector-only paths are worth running: this names the build that
//! has it, from the target's name or a `+neon` in the target features.

fn main() {
    println!("cargo::rustc-check-cfg=cfg(homing_neon)");
    println!("cargo::rerun-if-env-changed=CARGO_ENCODED_RUSTFLAGS");
    let arch = std::env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_default();
    let target = std::env::var("TARGET").unwrap_or_default();
    let flags = std::env::var("CARGO_ENCODED_RUSTFLAGS").unwrap_or_default();
    if arch == "arm" && (target.contains("neon") || flags.contains("+neon")) {
        println!("cargo::rustc-cfg=homing_neon");
    }
}
