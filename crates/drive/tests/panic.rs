//! A panic in any thread writes STOP before anything else runs.
//!
//! Its own test binary, because the panic hook is process-wide and this test
//! replaces it for good: its hook (which does not call the default one) and
//! the fail-safe's, chained on it, stay installed and run on every panic in
//! the process. In a shared binary another test's panic (any failing assert)
//! would trip this test's fail-safe and overwrite what its hook saw, and its
//! message would not be printed.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use homing_drive::{Command, FailSafe, Recorder, Trip};

#[test]
fn a_panicking_thread_stops_the_motors_first() {
    let (recorder, recording) = Recorder::new();
    // What the previous hook saw when it ran: the motors must already be stopped.
    let seen = Arc::new(Mutex::new(None));
    let (seen_hook, reader) = (seen.clone(), recording.clone());
    std::panic::set_hook(Box::new(move |_| {
        *seen_hook.lock().unwrap() = reader.last();
    }));
    let fail_safe = Arc::new(FailSafe::new(Box::new(recorder), Duration::from_secs(60)).unwrap());
    fail_safe.install_panic_hook();
    fail_safe.apply(Command::Forward).unwrap();

    let worker = fail_safe.clone();
    let result = std::thread::spawn(move || {
        worker.apply(Command::SpinRight).unwrap();
        panic!("a worker thread fails");
    })
    .join();
    assert!(result.is_err());

    let seen = *seen.lock().unwrap();
    assert_eq!(seen, Some(Command::Stop));
    assert_eq!(recording.last(), Some(Command::Stop));
    assert_eq!(fail_safe.tripped(), Some(Trip::Panic));
    assert!(fail_safe.apply(Command::Forward).is_err());
}
