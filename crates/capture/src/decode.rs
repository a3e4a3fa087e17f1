//! Camera and file bytes → 8-bit gray frames in a caller buffer.
//!
//! Packed YUYV/UYVY/GREY take the luma bytes (core's [`to_gray`], honouring
//! the row stride); JPEG decodes the luma plane only (see [`crate::jpeg`]).

use crate::jpeg::{Jpeg, JpegError};
use homing_core::{to_gray, FrameMut, PackedFrame, PixelFormat};

/// Reusable decoding state: after the first frame of a size, nothing allocates.
#[derive(Default)]
pub struct Decoder {
    jpeg: Box<Jpeg>,
}

/// Grows `out` to hold `len` bytes (never shrinks, so steady state allocates nothing).
fn fit(out: &mut Vec<u8>, len: usize) {
    if out.len() < len {
        out.resize(len, 0);
    }
}

impl Decoder {
    /// A decoder with its tables (one allocation, reused for every frame).
    pub fn new() -> Self {
        Decoder::default()
    }

    /// Decodes the luma of the JPEG in `bytes` into `out[..w*h]`; returns (w, h) in pixels.
    pub fn jpeg(&mut self, bytes: &[u8], out: &mut Vec<u8>) -> Result<(usize, usize), JpegError> {
        self.jpeg.luma(bytes, out)
    }
}

/// Converts one packed `format` frame (rows `stride` bytes apart) to gray in
/// `out[..w*h]`; core's error says what does not fit (size, stride, buffer).
pub fn packed(
    bytes: &[u8],
    width: usize,
    height: usize,
    stride: usize,
    format: PixelFormat,
    out: &mut Vec<u8>,
) -> Result<(), homing_core::Error> {
    let src = PackedFrame::new(bytes, width, height, stride, format)?;
    fit(out, width * height);
    let mut dst = FrameMut::packed(&mut out[..width * height], width, height)?;
    to_gray(&src, &mut dst)
}
