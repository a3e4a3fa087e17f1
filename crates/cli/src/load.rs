//! Reading images and masks from files into owned gray buffers, and writing gray images.

use crate::error::CliError;
use homing_core::median::check_kernel;
use std::path::Path;

/// A packed 8-bit gray image read from a file.
pub struct GrayImage {
    pub width: usize,
    pub height: usize,
    pub data: Vec<u8>,
}

/// Reads any image the `image` crate decodes (PNG, JPEG, PGM/PPM, BMP) as gray.
///
/// Colour images are converted with the BT.601 weights of `homing_core::to_gray`.
pub fn gray(path: &Path) -> Result<GrayImage, CliError> {
    let img = image::ImageReader::open(path)
        .map_err(|e| CliError::Runtime(format!("{}: cannot open: {e}", path.display())))?
        .with_guessed_format()
        .map_err(|e| CliError::Runtime(format!("{}: cannot read: {e}", path.display())))?
        .decode()
        .map_err(|e| CliError::Runtime(format!("{}: {e}", path.display())))?;
    let (width, height) = (img.width() as usize, img.height() as usize);
    if width == 0 || height == 0 {
        return Err(CliError::Runtime(format!(
            "{}: image has no pixels",
            path.display()
        )));
    }
    let data = match img {
        image::DynamicImage::ImageLuma8(g) => g.into_raw(),
        other => {
            let mut data = Vec::new();
            homing_capture::decode::packed(
                other.into_rgb8().as_raw(),
                width,
                height,
                3 * width,
                homing_core::PixelFormat::Rgb24,
                &mut data,
            )
            .map_err(|e| CliError::Runtime(format!("{}: {e}", path.display())))?;
            data
        }
    };
    Ok(GrayImage {
        width,
        height,
        data,
    })
}

impl GrayImage {
    /// A core view of the pixels.
    pub fn frame(&self) -> homing_core::FrameRef<'_> {
        homing_core::FrameRef::packed(&self.data, self.width, self.height)
            .expect("gray() only returns non-empty images with matching buffers")
    }
}

/// Checks a `--median` value, as a usage error.
pub fn kernel(k: usize) -> Result<usize, CliError> {
    check_kernel(k).map_err(|e| CliError::Usage(format!("--median: {e}")))?;
    Ok(k)
}

/// Parses `WIDTHxHEIGHT` (both at least 1).
pub fn window(s: &str) -> Result<(usize, usize), CliError> {
    let bad = || CliError::Usage(format!("--window {s:?}: expected WIDTHxHEIGHT, e.g. 41x41"));
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (usize, usize) = (
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    );
    if w == 0 || h == 0 {
        return Err(bad());
    }
    Ok((w, h))
}

/// Writes `width`×`height` packed gray bytes to `path`, in the format its extension names.
pub fn save_gray(path: &Path, width: usize, height: usize, data: &[u8]) -> Result<(), CliError> {
    image::ImageBuffer::<image::Luma<u8>, _>::from_raw(width as u32, height as u32, data)
        .ok_or_else(|| {
            CliError::Runtime(format!(
                "{}: {} bytes for a {width}x{height} image",
                path.display(),
                data.len()
            ))
        })?
        .save(path)
        .map_err(|e| CliError::Runtime(format!("{}: cannot write: {e}", path.display())))
}
