//! Flags → what to ask a camera for, and the source a name means, opened.

use std::time::Duration;

use homing_capture::camera::parse_format;
use homing_capture::{CameraConfig, Captured, ErrorKind, FrameSource, Source};

use crate::args::SourceArgs;
use crate::error::CliError;

/// What the camera flags ask for.
pub fn camera_config(a: &SourceArgs) -> Result<CameraConfig, CliError> {
    let formats = a
        .format
        .iter()
        .map(|f| parse_format(f).map_err(|e| CliError::Usage(format!("--format {e}"))))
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

/// Opens the source `spec` names (see `homing_capture::open`); says on
/// stderr what a camera granted.
pub fn open(spec: &str, config: &CameraConfig, looping: bool) -> Result<Source, CliError> {
    let source = homing_capture::open(spec, config, looping)
        .map_err(|e| CliError::Runtime(e.to_string()))?;
    if let Some(camera) = source.camera() {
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
    }
    Ok(source)
}

/// The next frame of a source, for the commands that read frames one by one.
pub enum Next<'b> {
    /// A frame.
    Frame(Captured<'b>),
    /// A frame was lost (corrupt, a timeout, the camera away): what happened.
    Missed(String),
    /// The source has no more frames.
    End,
}

/// Reads the next frame of `source` into `buf`; an error that ends the source
/// is a runtime error.
pub fn next<'b, S: FrameSource + ?Sized>(
    source: &mut S,
    buf: &'b mut Vec<u8>,
) -> Result<Next<'b>, CliError> {
    match source.next_frame(buf) {
        Ok(captured) => Ok(Next::Frame(captured)),
        Err(e) => match e.kind() {
            ErrorKind::End => Ok(Next::End),
            // Retry: the source waits with backoff itself before trying again.
            ErrorKind::Skip => Ok(Next::Missed(format!("{e}; skipped"))),
            ErrorKind::Retry => Ok(Next::Missed(e.to_string())),
            _ => Err(CliError::Runtime(e.to_string())),
        },
    }
}

/// Lost frames, said on stderr as they come once a frame has been read;
/// until then the first is held, so that a source that gives nothing fails
/// with one line saying why.
#[derive(Default)]
pub struct Misses {
    held: Option<String>,
    more: u64,
    read: bool,
}

impl Misses {
    /// A frame was lost.
    pub fn missed(&mut self, message: String) {
        if self.read {
            eprintln!("homing: {message}");
        } else if self.held.is_none() {
            self.held = Some(message);
        } else {
            self.more += 1;
        }
    }

    /// A frame was read: what was held is said now.
    pub fn read(&mut self) {
        if self.read {
            return;
        }
        self.read = true;
        if let Some(m) = self.held.take() {
            eprintln!("homing: {m}");
        }
        if self.more > 0 {
            eprintln!("homing: and {} more lost frames", self.more);
        }
    }

    /// The error when `source` gave no frame at all.
    pub fn nothing_read(self, source: &str) -> CliError {
        let why = match (self.held, self.more) {
            (None, _) => String::new(),
            (Some(m), 0) => format!(": {m}"),
            (Some(m), n) => format!(": {m} (and {n} more lost frames)"),
        };
        CliError::Runtime(format!("{source}: no frame read{why}"))
    }
}
