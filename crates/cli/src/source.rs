//! Opening a frame source from its command-line name.

use std::path::Path;
use std::time::Duration;

use homing_capture::camera::FourCc;
use homing_capture::{Camera, CameraConfig, Files, FrameSource, Video};

use crate::args::SourceArgs;
use crate::error::CliError;

/// Video file extensions (lower case).
const VIDEO: [&str; 3] = ["avi", "mjpeg", "mjpg"];

/// Opens a camera (`/dev/video*` or a card name), a video, an image or a folder;
/// says on stderr what a camera granted.
pub fn open(a: &SourceArgs) -> Result<Box<dyn FrameSource>, CliError> {
    let runtime = |e: homing_capture::CaptureError| CliError::Runtime(e.to_string());
    let path = Path::new(&a.source);
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if a.source.starts_with("/dev/") || !path.exists() && extension.is_none() {
        let formats = a
            .format
            .iter()
            .map(|f| fourcc(f))
            .collect::<Result<Vec<_>, _>>()?;
        let config = CameraConfig {
            width: a.width,
            height: a.height,
            fps: a.fps,
            formats,
            timeout: Duration::from_millis(a.timeout_ms.max(1)),
            ..CameraConfig::default()
        };
        let camera = Camera::open(&a.source, config).map_err(runtime)?;
        if let Some(granted) = camera.format() {
            eprintln!(
                "camera {}: asked {}x{} at {} fps ({}), granted {granted}",
                camera.path().display(),
                a.width,
                a.height,
                a.fps,
                a.format.join(", ")
            );
        }
        return Ok(Box::new(camera));
    }
    if extension.is_some_and(|e| VIDEO.contains(&e.as_str())) {
        return Ok(Box::new(Video::open(path).map_err(runtime)?));
    }
    Ok(Box::new(Files::open(path, a.looping).map_err(runtime)?))
}

/// `"YUYV"` → its code; a usage error names the bad value.
fn fourcc(name: &str) -> Result<FourCc, CliError> {
    let code: FourCc = name
        .as_bytes()
        .try_into()
        .map_err(|_| CliError::Usage(format!("--format {name}: a pixel format is 4 letters")))?;
    if !homing_capture::camera::DEFAULT_FORMATS.contains(&code) {
        return Err(CliError::Usage(format!(
            "--format {name}: homing reads GREY, YUYV, UYVY and MJPG"
        )));
    }
    Ok(code)
}
