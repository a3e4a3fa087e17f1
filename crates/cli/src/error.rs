//! CLI errors: usage mistakes (exit 2) and runtime failures (exit 1).

use std::fmt;

/// What went wrong, as one line for stderr.
#[derive(Debug)]
pub enum CliError {
    /// The command line asks for something invalid.
    Usage(String),
    /// Something failed while running (a file, an image, the pipeline).
    Runtime(String),
}

impl CliError {
    /// The process exit code: 2 for usage errors, 1 for runtime errors.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Usage(_) => 2,
            CliError::Runtime(_) => 1,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Usage(m) | CliError::Runtime(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for CliError {}
