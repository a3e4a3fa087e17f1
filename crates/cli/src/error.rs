//! CLI errors: usage mistakes (exit 2) and runtime failures (exit 1).

use std::fmt;

/// What went wrong, as one line for stderr.
#[derive(Debug)]
pub enum CliError {
    /// The command line asks for something invalid.
    Usage(String),
    /// Something failed while running (a file, an image, the pipeline).
    Runtime(String),
    /// Whoever read stdout has gone (`homing ... | head`): stop quietly.
    BrokenPipe,
}

/// Writes one line to stdout (see the `say!` macro).
pub fn say(args: fmt::Arguments<'_>) -> Result<(), CliError> {
    use std::io::Write;
    writeln!(std::io::stdout().lock(), "{args}").map_err(|e| match e.kind() {
        std::io::ErrorKind::BrokenPipe => CliError::BrokenPipe,
        _ => CliError::Runtime(format!("cannot write to stdout: {e}")),
    })
}

impl CliError {
    /// The process exit code: 2 for usage errors, 1 for runtime errors.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Usage(_) => 2,
            CliError::Runtime(_) => 1,
            CliError::BrokenPipe => 0,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Usage(m) | CliError::Runtime(m) => f.write_str(m),
            CliError::BrokenPipe => f.write_str("stdout closed"),
        }
    }
}

impl std::error::Error for CliError {}
