//! Image files as a frame source: one file, a folder (sorted by name) or a list.
//!
//! JPEG files decode their luma plane directly, like camera MJPEG frames;
//! other formats (PNG, PGM/PPM, BMP) go through the `image` crate and core's
//! BT.601 conversion, which allocates per frame (files are for replay and
//! tests, not the robot's hot loop).

use std::io::Read;
use std::path::{Path, PathBuf};
use std::time::Instant;

use homing_core::PixelFormat;

use crate::decode::{packed, Decoder, JpegError};
use crate::{CaptureError, FrameInfo, FrameSource};

/// File extensions a folder source picks up (lower case).
pub const IMAGE_EXTENSIONS: [&str; 7] = ["png", "jpg", "jpeg", "pgm", "ppm", "pnm", "bmp"];

/// Frames from image files, in order, optionally looping.
pub struct Files {
    paths: Vec<PathBuf>,
    next: usize,
    looping: bool,
    sequence: u64,
    start: Instant,
    decoder: Decoder,
    bytes: Vec<u8>,
}

impl Files {
    /// The files in `paths`, in that order (at least one).
    pub fn new(paths: Vec<PathBuf>, looping: bool) -> Result<Self, CaptureError> {
        if paths.is_empty() {
            return Err(CaptureError::NotFound {
                path: PathBuf::from("(no files given)"),
            });
        }
        Ok(Files {
            paths,
            next: 0,
            looping,
            sequence: 0,
            start: Instant::now(),
            decoder: Decoder::new(),
            bytes: Vec::new(),
        })
    }

    /// One image file, or every image in a folder sorted by name.
    pub fn open(path: &Path, looping: bool) -> Result<Self, CaptureError> {
        let meta = std::fs::metadata(path).map_err(|e| CaptureError::io(path, e))?;
        if !meta.is_dir() {
            return Files::new(vec![path.to_path_buf()], looping);
        }
        let mut paths: Vec<PathBuf> = std::fs::read_dir(path)
            .map_err(|e| CaptureError::io(path, e))?
            .filter_map(|entry| entry.ok().map(|e| e.path()))
            .filter(|p| is_image(p))
            .collect();
        paths.sort();
        if paths.is_empty() {
            return Err(CaptureError::Unsupported {
                path: path.to_path_buf(),
                reason: format!("the folder holds no {} files", IMAGE_EXTENSIONS.join("/")),
            });
        }
        Files::new(paths, looping)
    }

    /// The files this source reads, in order.
    pub fn paths(&self) -> &[PathBuf] {
        &self.paths
    }
}

fn is_image(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| IMAGE_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

impl FrameSource for Files {
    fn next_frame(&mut self, buf: &mut Vec<u8>) -> Result<FrameInfo, CaptureError> {
        if self.next == self.paths.len() {
            if !self.looping {
                return Err(CaptureError::End);
            }
            self.next = 0;
        }
        let path = &self.paths[self.next];
        self.next += 1;
        let sequence = self.sequence;
        self.sequence += 1;
        let timestamp = self.start.elapsed();

        self.bytes.clear();
        std::fs::File::open(path)
            .and_then(|mut f| f.read_to_end(&mut self.bytes))
            .map_err(|e| CaptureError::io(path, e))?;
        let (width, height) =
            decode_image(&mut self.decoder, &self.bytes, buf).map_err(|reason| {
                CaptureError::Corrupt {
                    source: path.display().to_string(),
                    reason,
                }
            })?;
        Ok(FrameInfo {
            sequence,
            timestamp,
            dropped: 0,
            width,
            height,
        })
    }
}

/// Decodes an image file's bytes to gray in `out`: a baseline JPEG's luma
/// directly, anything else (a progressive or CMYK JPEG included) through the
/// `image` crate and core's BT.601 conversion. Returns (w, h).
pub fn decode_image(
    decoder: &mut Decoder,
    bytes: &[u8],
    out: &mut Vec<u8>,
) -> Result<(usize, usize), String> {
    if bytes.starts_with(&[0xFF, 0xD8]) {
        match decoder.jpeg(bytes, out) {
            Ok(size) => return Ok(size),
            // A kind the camera decoder leaves out: the `image` crate may read it.
            Err(JpegError::Unsupported(_)) => {}
            Err(corrupt) => return Err(corrupt.to_string()),
        }
    }
    gray(
        image::load_from_memory(bytes).map_err(|e| e.to_string())?,
        out,
    )
}

/// Converts a decoded image to gray in `out`; returns (w, h).
fn gray(img: image::DynamicImage, out: &mut Vec<u8>) -> Result<(usize, usize), String> {
    let (w, h) = (img.width() as usize, img.height() as usize);
    if w == 0 || h == 0 {
        return Err("the image has no pixels".into());
    }
    match img {
        image::DynamicImage::ImageLuma8(g) => packed(g.as_raw(), w, h, w, PixelFormat::Gray8, out)?,
        other => packed(
            other.into_rgb8().as_raw(),
            w,
            h,
            3 * w,
            PixelFormat::Rgb24,
            out,
        )?,
    }
    Ok((w, h))
}
