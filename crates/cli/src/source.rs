//! Flags → what to ask a camera for, and the source they name, opened.

use std::time::Duration;

use homing_capture::camera::parse_format;
use homing_capture::{CameraConfig, Source};

use crate::args::SourceArgs;
use crate::error::CliError;

/// Opens the source `a` names (see `homing_capture::open`); says on stderr
/// what a camera granted.
pub fn open(a: &SourceArgs) -> Result<Source, CliError> {
    let formats = a
        .format
        .iter()
        .map(|f| parse_format(f).map_err(|e| CliError::Usage(format!("--format {e}"))))
        .collect::<Result<Vec<_>, _>>()?;
    let config = CameraConfig {
        width: a.width,
        height: a.height,
        fps: a.fps,
        formats,
        timeout: Duration::from_millis(a.timeout_ms.max(1)),
        ..CameraConfig::default()
    };
    let source = homing_capture::open(&a.source, &config, a.looping)
        .map_err(|e| CliError::Runtime(e.to_string()))?;
    if let Some(camera) = source.camera() {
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
    }
    Ok(source)
}
