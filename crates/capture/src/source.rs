//! One way from a name to frames: which source a name means, opened.

use std::path::Path;

use crate::camera::{Camera, CameraConfig, V4l2};
use crate::{CaptureError, Captured, Files, FrameSource, Video};

/// File extensions read as Motion-JPEG video (lower case).
pub const VIDEO_EXTENSIONS: [&str; 3] = ["avi", "mjpeg", "mjpg"];

/// A frame source opened by name ([`open`]).
#[non_exhaustive]
pub enum Source {
    /// A V4L2 camera.
    Camera(Camera<V4l2>),
    /// A Motion-JPEG video file.
    Video(Video),
    /// One image file, or a folder's images.
    Files(Files),
}

/// Opens what `spec` names: a camera for `/dev/...` or a card name (no such
/// file and no extension), asked for `config`; a video for `.avi`, `.mjpeg`
/// and `.mjpg`; else an image file or a folder of images, started over at
/// the end if `looping`.
pub fn open(spec: &str, config: &CameraConfig, looping: bool) -> Result<Source, CaptureError> {
    let path = Path::new(spec);
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if spec.starts_with("/dev/") || !path.exists() && extension.is_none() {
        return Ok(Source::Camera(Camera::open(spec, config.clone())?));
    }
    if extension.is_some_and(|e| VIDEO_EXTENSIONS.contains(&e.as_str())) {
        return Ok(Source::Video(Video::open(path)?));
    }
    Ok(Source::Files(Files::open(path, looping)?))
}

impl Source {
    /// The camera, if this source is one (to say what it granted).
    pub fn camera(&self) -> Option<&Camera<V4l2>> {
        match self {
            Source::Camera(camera) => Some(camera),
            _ => None,
        }
    }
}

impl FrameSource for Source {
    fn next_frame<'b>(&mut self, buf: &'b mut Vec<u8>) -> Result<Captured<'b>, CaptureError> {
        match self {
            Source::Camera(camera) => camera.next_frame(buf),
            Source::Video(video) => video.next_frame(buf),
            Source::Files(files) => files.next_frame(buf),
        }
    }
}
