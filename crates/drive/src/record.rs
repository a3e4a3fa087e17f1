//! The recording backend: remembers every command written, with its time, for
//! tests and the simulator.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::{Command, DriveError, Motors};

/// One write to the motors: when (since the recorder was made) and what.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Entry {
    /// Time since [`Recorder::new`].
    pub at: Duration,
    /// The command written.
    pub command: Command,
}

/// A [`Motors`] backend that appends every write to a shared [`Recording`].
pub struct Recorder {
    log: Arc<Mutex<Vec<Entry>>>,
    start: Instant,
}

/// The reading end of a [`Recorder`]; cheap to clone.
#[derive(Clone)]
pub struct Recording {
    log: Arc<Mutex<Vec<Entry>>>,
}

impl Recorder {
    /// A recorder and the handle to read what it records.
    pub fn new() -> (Recorder, Recording) {
        let log = Arc::new(Mutex::new(Vec::new()));
        let recording = Recording { log: log.clone() };
        (
            Recorder {
                log,
                start: Instant::now(),
            },
            recording,
        )
    }
}

impl Motors for Recorder {
    fn apply(&self, command: Command) -> Result<(), DriveError> {
        let at = self.start.elapsed();
        let mut log = self.log.lock().unwrap_or_else(|e| e.into_inner());
        log.push(Entry { at, command });
        Ok(())
    }
}

impl Recording {
    /// Every write so far, oldest first.
    pub fn entries(&self) -> Vec<Entry> {
        self.log.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// The last command written, if any.
    pub fn last(&self) -> Option<Command> {
        self.entries().last().map(|e| e.command)
    }
}
