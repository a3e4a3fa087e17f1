//! The robot crate's integration tests, in one binary: the loop in the
//! simulator with its config and scenario files, and the loop's faults with
//! a scripted source. (The allocation count has a binary of its own.)

mod faults;
mod sim;
