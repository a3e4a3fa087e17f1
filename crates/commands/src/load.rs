//! Reading images and masks from files into owned gray buffers, and writing gray images.

use crate::error::CliError;
use homing_capture::files::{read_gray, write_pgm};
use homing_core::median::check_kernel;
use std::io::Write;
use std::path::Path;

/// A packed 8-bit gray image read from a file.
pub struct GrayImage {
    pub width: usize,
    pub height: usize,
    pub data: Vec<u8>,
}

/// Reads an image file (PNG, JPEG, PGM/PPM, BMP) as gray, the way every
/// command and `grab` read it (`homing_capture::files::read_gray`).
pub fn gray(path: &Path) -> Result<GrayImage, CliError> {
    let (data, width, height) = read_gray(path).map_err(|e| CliError::Runtime(e.to_string()))?;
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

/// Writes `width`×`height` packed gray bytes to `path`, in the format its
/// extension names; `.pgm` is binary PGM (P5), which every PGM reader takes.
pub fn save_gray(path: &Path, width: usize, height: usize, data: &[u8]) -> Result<(), CliError> {
    let cannot = |e: &dyn std::fmt::Display| {
        CliError::Runtime(format!("{}: cannot write: {e}", path.display()))
    };
    let is_pgm = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("pgm"));
    if is_pgm {
        let mut out = std::fs::File::create(path)
            .map(std::io::BufWriter::new)
            .map_err(|e| cannot(&e))?;
        return write_pgm(&mut out, width, height, data)
            .and_then(|()| out.flush())
            .map_err(|e| cannot(&e));
    }
    image::ImageBuffer::<image::Luma<u8>, _>::from_raw(width as u32, height as u32, data)
        .ok_or_else(|| {
            CliError::Runtime(format!(
                "{}: {} bytes for a {width}x{height} image",
                path.display(),
                data.len()
            ))
        })?
        .save(path)
        .map_err(|e| cannot(&e))
}
