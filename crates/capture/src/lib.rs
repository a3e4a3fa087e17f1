//! # homing-capture
//!
//! Where frames come from. So far: [`synthetic`], a deterministic rendered
//! scene used by the benchmarks, the tests and `homing bench`.

pub mod synthetic;
