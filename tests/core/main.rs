//! The core's integration tests, in one binary: every routine against its
//! naive reference (`tests/reference/`), against OpenCV's vectors, on the
//! shipped fixtures, its errors, and the tracking decisions.

mod common;
mod errors;
mod fixtures;
mod opencv;
mod properties;
mod tracking;
