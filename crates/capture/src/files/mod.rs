//! Image files: as a frame source (one file, a folder sorted by name, or a
//! list), read as gray one at a time ([`Reader`], [`read_gray`]), and gray
//! images written as PGM ([`write_pgm`]).
//!
//! JPEG files decode their luma plane directly, like camera MJPEG frames;
//! other formats (PNG, PGM/PPM, BMP) go through the `image` crate and core's
//! BT.601 conversion, which allocates per frame (files are for replay and
//! tests, not the robot's hot loop).

mod pgm;
mod read;

use std::path::{Path, PathBuf};
use std::time::Instant;

pub use pgm::write_pgm;
pub use read::{read_gray, Reader};

use crate::{CaptureError, Captured, Corruption, FrameInfo, FrameSource};

/// File extensions a folder source picks up (lower case).
pub const IMAGE_EXTENSIONS: [&str; 7] = ["png", "jpg", "jpeg", "pgm", "ppm", "pnm", "bmp"];

/// Frames from image files, in order, optionally looping.
pub struct Files {
    paths: Vec<PathBuf>,
    next: usize,
    looping: bool,
    sequence: u64,
    start: Instant,
    reader: Reader,
}

impl Files {
    /// The files in `paths`, in that order (at least one).
    pub fn new(paths: Vec<PathBuf>, looping: bool) -> Result<Self, CaptureError> {
        if paths.is_empty() {
            return Err(CaptureError::NoFiles);
        }
        Ok(Files {
            paths,
            next: 0,
            looping,
            sequence: 0,
            start: Instant::now(),
            reader: Reader::new(),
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
            return Err(CaptureError::EmptyFolder {
                path: path.to_path_buf(),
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
    fn next_frame<'b>(&mut self, buf: &'b mut Vec<u8>) -> Result<Captured<'b>, CaptureError> {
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

        let (width, height) = self.reader.read(path, buf)?;
        let info = FrameInfo {
            sequence,
            timestamp,
            dropped: 0,
            width,
            height,
        };
        Captured::new(buf, info).map_err(|e| CaptureError::Corrupt {
            path: path.clone(),
            frame: None,
            cause: Corruption::Pixels(e),
        })
    }
}
