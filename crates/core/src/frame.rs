//! Borrowed 8-bit grayscale frames: checked views over caller memory.
//!
//! A frame is `height` rows of `width` bytes, row `y` starting at byte
//! `y * stride`. The constructors check the buffer once; after that no method
//! panics, and row accessors clamp out-of-range rows to the nearest edge row
//! (the replicate border every filter here uses).

use crate::Error;

/// Checks dimensions and returns the bytes a frame of them needs.
pub(crate) fn required_len(
    width: usize,
    height: usize,
    stride: usize,
    bytes_per_pixel: usize,
    len: usize,
) -> Result<(), Error> {
    if width == 0 || height == 0 {
        return Err(Error::ZeroSize { width, height });
    }
    let row = width.checked_mul(bytes_per_pixel).ok_or(Error::TooLarge)?;
    if stride < row {
        return Err(Error::StrideTooSmall { stride, min: row });
    }
    let needed = (height - 1)
        .checked_mul(stride)
        .and_then(|n| n.checked_add(row))
        .ok_or(Error::TooLarge)?;
    if len < needed {
        return Err(Error::BufferTooSmall { needed, got: len });
    }
    Ok(())
}

/// A read-only 8-bit grayscale frame borrowed from caller memory.
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a> {
    data: &'a [u8],
    width: usize,
    height: usize,
    stride: usize,
}

impl<'a> Frame<'a> {
    /// Wraps `data` as `width`×`height` pixels with rows `stride` bytes apart.
    pub fn new(data: &'a [u8], width: usize, height: usize, stride: usize) -> Result<Self, Error> {
        required_len(width, height, stride, 1, data.len())?;
        Ok(Frame {
            data,
            width,
            height,
            stride,
        })
    }

    /// Wraps tightly packed rows (`stride == width`).
    pub fn packed(data: &'a [u8], width: usize, height: usize) -> Result<Self, Error> {
        Self::new(data, width, height, width)
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Distance between row starts, in bytes.
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// Row `y` (`width` bytes); `y` past the last row gives the last row.
    pub fn row(&self, y: usize) -> &'a [u8] {
        let start = y.min(self.height - 1) * self.stride;
        &self.data[start..start + self.width]
    }

    /// Row `y` for a signed `y`, clamped into the frame (replicate border).
    pub fn row_clamped(&self, y: isize) -> &'a [u8] {
        self.row(y.max(0) as usize)
    }

    /// The pixel at (`x`, `y`), coordinates clamped into the frame.
    pub fn get(&self, x: usize, y: usize) -> u8 {
        self.row(y)[x.min(self.width - 1)]
    }
}

/// A writable 8-bit grayscale frame borrowed from caller memory.
#[derive(Debug)]
pub struct FrameMut<'a> {
    data: &'a mut [u8],
    width: usize,
    height: usize,
    stride: usize,
}

impl<'a> FrameMut<'a> {
    /// Wraps `data` as `width`×`height` pixels with rows `stride` bytes apart.
    pub fn new(
        data: &'a mut [u8],
        width: usize,
        height: usize,
        stride: usize,
    ) -> Result<Self, Error> {
        required_len(width, height, stride, 1, data.len())?;
        Ok(FrameMut {
            data,
            width,
            height,
            stride,
        })
    }

    /// Wraps tightly packed rows (`stride == width`).
    pub fn packed(data: &'a mut [u8], width: usize, height: usize) -> Result<Self, Error> {
        Self::new(data, width, height, width)
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Distance between row starts, in bytes.
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// Row `y` (`width` bytes); `y` past the last row gives the last row.
    pub fn row(&self, y: usize) -> &[u8] {
        let start = y.min(self.height - 1) * self.stride;
        &self.data[start..start + self.width]
    }

    /// Mutable row `y` (`width` bytes); `y` past the last row gives the last row.
    pub fn row_mut(&mut self, y: usize) -> &mut [u8] {
        let start = y.min(self.height - 1) * self.stride;
        &mut self.data[start..start + self.width]
    }

    /// A read-only view of the same pixels.
    pub fn as_frame(&self) -> Frame<'_> {
        Frame {
            data: self.data,
            width: self.width,
            height: self.height,
            stride: self.stride,
        }
    }
}

/// Fails unless `a` and `b` have the same width and height.
pub(crate) fn same_size(a: &Frame<'_>, b: &FrameMut<'_>) -> Result<(), Error> {
    if a.width() == b.width() && a.height() == b.height() {
        Ok(())
    } else {
        Err(Error::SizeMismatch {
            src: (a.width(), a.height()),
            dst: (b.width(), b.height()),
        })
    }
}
