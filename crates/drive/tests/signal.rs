//! SIGTERM, SIGINT and SIGHUP stop the motors and latch the fail-safe.
//!
//! Its own test binary, because signals and their handlers are process-wide:
//! the test raises real SIGTERM, SIGINT and SIGHUP at its own process, which
//! reach every fail-safe in it that handles signals, and a tripped fail-safe's
//! signal thread ends the process with `std::process::exit(0)` on a second
//! signal: in a shared binary the other tests would end unreported, and pass.

use std::time::{Duration, Instant};

use homing_drive::{Command, FailSafe, Recorder, Trip};
use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};

#[test]
fn each_termination_signal_stops_and_latches() {
    for signal in [SIGTERM, SIGINT, SIGHUP] {
        let (recorder, recording) = Recorder::new();
        let mut fail_safe = FailSafe::new(Box::new(recorder), Duration::from_secs(60)).unwrap();
        fail_safe.handle_signals().unwrap();
        fail_safe.apply(Command::Forward).unwrap();
        signal_hook::low_level::raise(signal).unwrap();
        let start = Instant::now();
        while fail_safe.tripped().is_none() && start.elapsed() < Duration::from_secs(5) {
            std::thread::sleep(Duration::from_millis(5));
        }
        assert_eq!(fail_safe.tripped(), Some(Trip::Signal(signal)));
        assert_eq!(recording.last(), Some(Command::Stop));
        assert!(fail_safe.apply(Command::Forward).is_err());
        assert_eq!(recording.last(), Some(Command::Stop));
        // Dropping closes this fail-safe's signal thread before the next one starts.
    }
}
