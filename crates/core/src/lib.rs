//! # homing-core
//!
//! The image processing of the homing tracker, `#![no_std]` and allocation-free:
//! every routine reads borrowed frames ([`Frame`]), writes into borrowed frames
//! ([`FrameMut`]) and takes caller-provided scratch, returning [`Error`] instead
//! of panicking on bad arguments.
//!
//! Per frame: [`to_gray`] → [`median()`] → [`negate()`] → threshold → [`scan()`],
//! or the fused equivalent [`majority`] → [`scan()`] that the [`Detector`] runs.
//!
//! | module | what it does |
//! |---|---|
//! | [`frame`] | checked views over caller memory |
//! | [`gray`] | RGB/BGR/RGBA/YUYV/UYVY to 8-bit luma |
//! | [`median`](mod@median) | k×k median, border replicate, OpenCV-identical |
//! | [`decimate`](mod@decimate) | a region shrunk by an integer factor (block means) |
//! | [`negate`](mod@negate) | `255 - x`, and thresholding |
//! | [`fused`] | median → negate → threshold in one pass |
//! | [`mask`] | object masks: boxes and span-encoded shapes |
//! | [`scan`](mod@scan) | the correlation scan, centroid and bounding box |
//! | [`detect`] | the per-frame detector over borrowed storage |
//! | [`search`](mod@search) | the best of several masks (angles) in a region, exactly, with block bounds |
//! | [`levels`] | the bright threshold from the frame's own levels |
//! | [`track`] | α-β tracking with confirm/lost hysteresis |
//! | [`schedule`] | the adaptive filter: median, window and threshold by apparent size |
//! | [`steer`] | from the tracked object to a drive [`Command`] |
//!
//! No `unsafe` except on x86-64: the median's window counts in SSE2 registers
//! (`median/histogram/sse2.rs`; SSE2 is in the x86-64 baseline) and the call
//! into the median's AVX2 build once the CPU has reported AVX2
//! (`median/mod.rs`).
#![no_std]

pub mod decimate;
pub mod detect;
mod error;
pub mod frame;
pub mod fused;
pub mod gray;
pub mod levels;
pub mod mask;
pub mod median;
pub mod negate;
pub mod scan;
pub mod schedule;
pub mod search;
pub mod steer;
pub mod track;

pub use decimate::decimate;
pub use detect::{Config, Detector, MinCount};
pub use error::Error;
pub use frame::{Frame, FrameMut, FrameRef};
pub use fused::{majority, majority_region};
pub use gray::{to_gray, PackedFrame, PixelFormat};
pub use mask::{Mask, MaskRef, Rect, Span};
pub use median::median;
pub use negate::{negate, negate_in_place, threshold};
pub use scan::{scan, Detection, Mode, Scan, Target, TargetRef};
pub use schedule::{Band, Schedule};
pub use search::{Found, SearchParams, Searcher};
pub use steer::{Command, Decision, Pilot, Search, Sighting, Steer};
pub use track::{Estimate, Measurement, Status, TrackConfig, Tracker};
