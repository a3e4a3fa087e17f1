//! Colour and YUV frames to 8-bit luma.
//!
//! RGB-family inputs use BT.601 weights in OpenCV's fixed point
//! (`cvtColor(..., COLOR_RGB2GRAY)`): `(9798 R + 19235 G + 3735 B + 16384) >> 15`,
//! so results are bit-identical. YUV 4:2:2 inputs keep their Y bytes.

use crate::frame::required_len;
use crate::{Error, FrameMut};

/// Byte layout of one packed input pixel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PixelFormat {
    /// One byte of gray per pixel.
    Gray8,
    /// R, G, B bytes per pixel.
    Rgb24,
    /// B, G, R bytes per pixel.
    Bgr24,
    /// R, G, B, A bytes per pixel (alpha ignored).
    Rgba32,
    /// YUYV 4:2:2: Y0 U Y1 V per two pixels (Y at even bytes).
    Yuyv,
    /// UYVY 4:2:2: U Y0 V Y1 per two pixels (Y at odd bytes).
    Uyvy,
}

impl PixelFormat {
    /// Bytes one pixel occupies (2 for the 4:2:2 formats).
    pub const fn bytes_per_pixel(self) -> usize {
        match self {
            PixelFormat::Gray8 => 1,
            PixelFormat::Yuyv | PixelFormat::Uyvy => 2,
            PixelFormat::Rgb24 | PixelFormat::Bgr24 => 3,
            PixelFormat::Rgba32 => 4,
        }
    }
}

/// A read-only packed frame in any [`PixelFormat`], borrowed from caller memory.
#[derive(Debug, Clone, Copy)]
pub struct PackedFrame<'a> {
    data: &'a [u8],
    width: usize,
    height: usize,
    stride: usize,
    format: PixelFormat,
}

impl<'a> PackedFrame<'a> {
    /// Wraps `data` as `width`×`height` pixels of `format`, rows `stride` bytes apart.
    pub fn new(
        data: &'a [u8],
        width: usize,
        height: usize,
        stride: usize,
        format: PixelFormat,
    ) -> Result<Self, Error> {
        required_len(width, height, stride, format.bytes_per_pixel(), data.len())?;
        Ok(PackedFrame {
            data,
            width,
            height,
            stride,
            format,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The pixel layout.
    pub fn format(&self) -> PixelFormat {
        self.format
    }

    fn row(&self, y: usize) -> &'a [u8] {
        let start = y * self.stride;
        &self.data[start..start + self.width * self.format.bytes_per_pixel()]
    }
}

/// BT.601 luma of one RGB pixel in OpenCV's 15-bit fixed point.
#[inline(always)]
pub const fn luma(r: u8, g: u8, b: u8) -> u8 {
    ((9798 * r as u32 + 19235 * g as u32 + 3735 * b as u32 + 16384) >> 15) as u8
}

/// Converts `src` to gray into `dst` (same size); about 5 integer ops per pixel.
pub fn to_gray(src: &PackedFrame<'_>, dst: &mut FrameMut<'_>) -> Result<(), Error> {
    if src.width != dst.width() || src.height != dst.height() {
        return Err(Error::SizeMismatch {
            src: (src.width, src.height),
            dst: (dst.width(), dst.height()),
        });
    }
    for y in 0..src.height {
        let s = src.row(y);
        let d = dst.row_mut(y);
        match src.format {
            PixelFormat::Gray8 => d.copy_from_slice(s),
            // Pixels as arrays, not `chunks_exact`: with chunks, fat LTO left
            // the last 32 pixels of a 640-pixel row to a scalar loop in the
            // ARMv7 + NEON robot binary (2.6 against 2.3 instructions per pixel).
            PixelFormat::Rgb24 => {
                let (px, _) = s.as_chunks::<3>();
                for (o, p) in d.iter_mut().zip(px) {
                    *o = luma(p[0], p[1], p[2]);
                }
            }
            PixelFormat::Bgr24 => {
                let (px, _) = s.as_chunks::<3>();
                for (o, p) in d.iter_mut().zip(px) {
                    *o = luma(p[2], p[1], p[0]);
                }
            }
            PixelFormat::Rgba32 => {
                let (px, _) = s.as_chunks::<4>();
                for (o, p) in d.iter_mut().zip(px) {
                    *o = luma(p[0], p[1], p[2]);
                }
            }
            PixelFormat::Yuyv => {
                for (o, p) in d.iter_mut().zip(s.chunks_exact(2)) {
                    *o = p[0];
                }
            }
            PixelFormat::Uyvy => {
                for (o, p) in d.iter_mut().zip(s.chunks_exact(2)) {
                    *o = p[1];
                }
            }
        }
    }
    Ok(())
}
