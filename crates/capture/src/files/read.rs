//! One way from an image file to gray, for every command and the [`Files`](super::Files)
//! source: a baseline JPEG's luma through our decoder (bit-identical to
//! libjpeg's), anything else (PNG, PGM/PPM, BMP, a progressive or CMYK JPEG)
//! through the `image` crate and core's BT.601 conversion. A damaged JPEG is
//! an error, never handed to the `image` crate, which would fill what is
//! missing with gray.

use std::io::Read;
use std::path::Path;

use homing_core::PixelFormat;

use crate::decode::{packed, Decoder};
use crate::error::Corruption;
use crate::jpeg::JpegError;
use crate::CaptureError;

/// Reads image files as gray, reusing its decoder and file buffer across files.
pub struct Reader {
    decoder: Decoder,
    bytes: Vec<u8>,
}

impl Default for Reader {
    fn default() -> Self {
        Reader::new()
    }
}

impl Reader {
    /// A reader with empty buffers.
    pub fn new() -> Self {
        Reader {
            decoder: Decoder::new(),
            bytes: Vec::new(),
        }
    }

    /// Reads the image file at `path` as gray into `out[..width * height]`
    /// (growing `out` if needed); returns (width, height).
    pub fn read(&mut self, path: &Path, out: &mut Vec<u8>) -> Result<(usize, usize), CaptureError> {
        self.bytes.clear();
        std::fs::File::open(path)
            .and_then(|mut f| f.read_to_end(&mut self.bytes))
            .map_err(|e| CaptureError::io(path, e))?;
        decode(&mut self.decoder, &self.bytes, out).map_err(|cause| CaptureError::Corrupt {
            path: path.to_path_buf(),
            frame: None,
            cause,
        })
    }
}

/// Reads the image file at `path` as gray: (pixels, width, height), `width * height` bytes.
pub fn read_gray(path: &Path) -> Result<(Vec<u8>, usize, usize), CaptureError> {
    let mut pixels = Vec::new();
    let (width, height) = Reader::new().read(path, &mut pixels)?;
    pixels.truncate(width * height);
    Ok((pixels, width, height))
}

/// Decodes an image file's bytes to gray in `out`; returns (w, h).
fn decode(
    decoder: &mut Decoder,
    bytes: &[u8],
    out: &mut Vec<u8>,
) -> Result<(usize, usize), Corruption> {
    if bytes.starts_with(&[0xFF, 0xD8]) {
        match decoder.jpeg(bytes, out) {
            Ok(size) => return Ok(size),
            // A kind the camera decoder leaves out: the `image` crate may read
            // it, in builds that have its JPEG decoder (feature `jpeg-files`).
            Err(JpegError::Unsupported(_)) if cfg!(feature = "jpeg-files") => {}
            Err(e) => return Err(Corruption::Jpeg(e)),
        }
    }
    let img = image::load_from_memory(bytes).map_err(Corruption::Image)?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    if w == 0 || h == 0 {
        return Err(Corruption::Empty);
    }
    match img {
        image::DynamicImage::ImageLuma8(g) => packed(g.as_raw(), w, h, w, PixelFormat::Gray8, out),
        other => packed(
            other.into_rgb8().as_raw(),
            w,
            h,
            3 * w,
            PixelFormat::Rgb24,
            out,
        ),
    }
    .map_err(Corruption::Pixels)?;
    Ok((w, h))
}
