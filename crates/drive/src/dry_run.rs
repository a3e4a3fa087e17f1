//! The dry-run backend: no hardware, one log line per command change.

use std::io::Write;
use std::sync::Mutex;

use crate::wiring::wheels;
use crate::{Command, DriveError, Motors};

/// Logs `motors: forward (left forward, right forward)` whenever the command changes.
pub struct DryRun {
    state: Mutex<(Box<dyn Write + Send>, Option<Command>)>,
}

impl DryRun {
    /// A dry-run backend writing its log to `out` (stderr in the CLI).
    pub fn new(out: Box<dyn Write + Send>) -> Self {
        DryRun {
            state: Mutex::new((out, None)),
        }
    }
}

impl Motors for DryRun {
    fn apply(&self, command: Command) -> Result<(), DriveError> {
        // A poisoned lock only means another thread panicked while logging: go on.
        let mut state = self.state.lock().unwrap_or_else(|e| e.into_inner());
        let (out, last) = &mut *state;
        if *last != Some(command) {
            *last = Some(command);
            let (left, right) = wheels(command);
            let _ = writeln!(
                out,
                "motors: {command} (left {}, right {})",
                left.name(),
                right.name()
            );
        }
        Ok(())
    }
}
