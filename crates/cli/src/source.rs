//! Opening a frame source from its command-line name.

use std::path::Path;
use std::time::Duration;

use homing_capture::camera::FourCc;
use homing_capture::{Camera, CameraConfig, Files, FrameSource, Video};

use crate::args::SourceArgs;
use crate::error::CliError;

/// Video file extensions (lower case).
const VIDEO: [&str; 3] = ["avi", "mjpeg", "mjpg"];

/// An open source, and whether it is a live camera (else a file replayed).
pub struct Opened {
    /// The frames.
    pub source: Box<dyn FrameSource>,
    /// A camera: latest frames at its own pace; files are replayed frame by frame.
    pub live: bool,
}

/// What the camera flags ask for.
pub fn camera_config(a: &SourceArgs) -> Result<CameraConfig, CliError> {
    let formats = a
        .format
        .iter()
        .map(|f| fourcc(f))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(CameraConfig {
        width: a.width,
        height: a.height,
        fps: a.fps,
        formats,
        timeout: Duration::from_millis(a.timeout_ms.max(1)),
        ..CameraConfig::default()
    })
}

/// Opens a camera (`/dev/video*` or a card name), a video, an image or a folder;
/// says on stderr what a camera granted.
pub fn open(spec: &str, config: &CameraConfig, looping: bool) -> Result<Opened, CliError> {
    let runtime = |e: homing_capture::CaptureError| CliError::Runtime(e.to_string());
    let path = Path::new(spec);
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if spec.starts_with("/dev/") || !path.exists() && extension.is_none() {
        let camera = Camera::open(spec, config.clone()).map_err(runtime)?;
        if let Some(granted) = camera.format() {
            let formats: Vec<String> = config
                .formats
                .iter()
                .map(|f| String::from_utf8_lossy(f).into_owned())
                .collect();
            eprintln!(
                "camera {}: asked {}x{} at {} fps ({}), granted {granted}",
                camera.path().display(),
                config.width,
                config.height,
                config.fps,
                formats.join(", ")
            );
        }
        return Ok(Opened {
            source: Box::new(camera),
            live: true,
        });
    }
    let source: Box<dyn FrameSource> = if extension.is_some_and(|e| VIDEO.contains(&e.as_str())) {
        Box::new(Video::open(path).map_err(runtime)?)
    } else {
        Box::new(Files::open(path, looping).map_err(runtime)?)
    };
    Ok(Opened {
        source,
        live: false,
    })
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
