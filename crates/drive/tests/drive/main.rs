//! The drive's integration tests that can share a process, in one binary: the
//! `[motors]` config section, the fail-safe's deadman and fault latch, and the
//! command → line-level table. The panic hook and signal tests (`panic.rs`,
//! `signal.rs`) change process-wide state and stay binaries of their own.

mod config;
mod deadman;
mod levels;
