//! 8-bit grayscale frames: one checked view over any byte storage.
//!
//! A [`Frame<T>`] is `height` rows of `width` bytes, row `y` starting at byte
//! `y * stride` of `T`, which may be borrowed (`&[u8]`, `&mut [u8]`) or owned
//! by the caller (a heap buffer on the robot, a static array on a
//! microcontroller; core itself never allocates), in the
//! manner of smoltcp's `Packet<T: AsRef<[u8]>>`. The constructors check the
//! storage once; after that no method panics, and row accessors clamp
//! out-of-range rows to the nearest edge row (the replicate border every
//! filter here uses). The routines of this crate take the borrowed forms
//! [`FrameRef`] and [`FrameMut`]; [`Frame::view`] and [`Frame::view_mut`]
//! give them from any storage.

use crate::{Error, Rect};

/// A read-only frame borrowed from caller memory.
pub type FrameRef<'a> = Frame<&'a [u8]>;

/// A writable frame borrowed from caller memory.
pub type FrameMut<'a> = Frame<&'a mut [u8]>;

/// Checks dimensions against a buffer of `len` bytes.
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

/// An 8-bit grayscale frame over the bytes of `T`.
#[derive(Debug, Clone, Copy)]
pub struct Frame<T> {
    data: T,
    width: usize,
    height: usize,
    stride: usize,
}

impl<T: AsRef<[u8]>> Frame<T> {
    /// Wraps `data` as `width`×`height` pixels with rows `stride` bytes apart.
    pub fn new(data: T, width: usize, height: usize, stride: usize) -> Result<Self, Error> {
        required_len(width, height, stride, 1, data.as_ref().len())?;
        Ok(Frame {
            data,
            width,
            height,
            stride,
        })
    }

    /// Wraps tightly packed rows (`stride == width`).
    pub fn packed(data: T, width: usize, height: usize) -> Result<Self, Error> {
        Self::new(data, width, height, width)
    }

    /// Wraps `data` whose size the caller has already checked with
    /// [`required_len`]; a wrong size makes later row accesses panic, never UB.
    pub(crate) fn checked_before(data: T, width: usize, height: usize, stride: usize) -> Self {
        debug_assert!(required_len(width, height, stride, 1, data.as_ref().len()).is_ok());
        Frame {
            data,
            width,
            height,
            stride,
        }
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
        &self.data.as_ref()[start..start + self.width]
    }

    /// Row `y` for a signed `y`, clamped into the frame (replicate border).
    pub fn row_clamped(&self, y: isize) -> &[u8] {
        self.row(y.max(0) as usize)
    }

    /// The pixel at (`x`, `y`), coordinates clamped into the frame.
    pub fn get(&self, x: usize, y: usize) -> u8 {
        self.row(y)[x.min(self.width - 1)]
    }

    /// A borrowed read-only view of the same pixels.
    pub fn view(&self) -> FrameRef<'_> {
        Frame {
            data: self.data.as_ref(),
            width: self.width,
            height: self.height,
            stride: self.stride,
        }
    }

    /// The pixels of `rect` as a frame of their own (same stride); fails
    /// with [`Error::WindowTooLarge`] unless `rect` lies inside the frame and
    /// with [`Error::ZeroSize`] when it is empty.
    pub fn region(&self, rect: Rect) -> Result<FrameRef<'_>, Error> {
        if rect.width == 0 || rect.height == 0 {
            return Err(Error::ZeroSize {
                width: rect.width,
                height: rect.height,
            });
        }
        let fits = |start: usize, len: usize, limit: usize| {
            start.checked_add(len).is_some_and(|end| end <= limit)
        };
        if !fits(rect.x, rect.width, self.width) || !fits(rect.y, rect.height, self.height) {
            return Err(Error::WindowTooLarge {
                window: (
                    rect.x.saturating_add(rect.width),
                    rect.y.saturating_add(rect.height),
                ),
                frame: (self.width, self.height),
            });
        }
        let start = rect.y * self.stride + rect.x;
        FrameRef::new(
            &self.data.as_ref()[start..],
            rect.width,
            rect.height,
            self.stride,
        )
    }

    /// The storage, given back.
    pub fn into_inner(self) -> T {
        self.data
    }
}

impl<T: AsRef<[u8]> + AsMut<[u8]>> Frame<T> {
    /// Mutable row `y` (`width` bytes); `y` past the last row gives the last row.
    pub fn row_mut(&mut self, y: usize) -> &mut [u8] {
        let start = y.min(self.height - 1) * self.stride;
        &mut self.data.as_mut()[start..start + self.width]
    }

    /// A borrowed writable view of the same pixels.
    pub fn view_mut(&mut self) -> FrameMut<'_> {
        Frame {
            data: self.data.as_mut(),
            width: self.width,
            height: self.height,
            stride: self.stride,
        }
    }
}

/// Fails unless `a` and `b` have the same width and height.
pub(crate) fn same_size<A: AsRef<[u8]>, B: AsRef<[u8]>>(
    a: &Frame<A>,
    b: &Frame<B>,
) -> Result<(), Error> {
    if a.width() == b.width() && a.height() == b.height() {
        Ok(())
    } else {
        Err(Error::SizeMismatch {
            src: (a.width(), a.height()),
            dst: (b.width(), b.height()),
        })
    }
}
