//! Where `--telemetry` writes: a file, or stdout for `-`.

use std::io::Write;
use std::path::Path;

use crate::error::CliError;

/// The writer for `--telemetry PATH` (`-` is stdout).
pub fn open(path: &Path) -> Result<Box<dyn Write + Send>, CliError> {
    if path == Path::new("-") {
        return Ok(Box::new(std::io::stdout()));
    }
    let file = std::fs::File::create(path).map_err(|e| {
        CliError::Runtime(format!("{}: cannot write telemetry: {e}", path.display()))
    })?;
    Ok(Box::new(file))
}
