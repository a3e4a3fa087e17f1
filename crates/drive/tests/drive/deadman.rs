//! The fail-safe's deadman, fault latch and backend failures, on the recording backend.

use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

use homing_drive::{Command, DriveError, ErrorKind, FailSafe, Motors, Recorder, Recording, Trip};

/// Waits up to 5 s for `f` to hold.
fn eventually(mut f: impl FnMut() -> bool) -> bool {
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(5) {
        if f() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    false
}

fn recorded(deadman_ms: u64) -> (FailSafe, Recording) {
    let (recorder, recording) = Recorder::new();
    let fail_safe = FailSafe::new(Box::new(recorder), Duration::from_millis(deadman_ms)).unwrap();
    (fail_safe, recording)
}

#[test]
fn starts_with_stop() {
    let (_fail_safe, recording) = recorded(300);
    assert_eq!(recording.last(), Some(Command::Stop));
}

#[test]
fn a_stale_command_is_stopped_after_the_deadman_and_the_next_one_drives() {
    let (fail_safe, recording) = recorded(100);
    fail_safe.apply(Command::Forward).unwrap();
    assert!(eventually(|| recording.last() == Some(Command::Stop)));
    let log = recording.entries();
    let n = log.len();
    assert_eq!(log[n - 2].command, Command::Forward);
    assert!(
        log[n - 1].at - log[n - 2].at >= Duration::from_millis(100),
        "STOP came before the deadman: {log:?}"
    );
    assert_eq!(fail_safe.deadman_stops(), 1);
    assert_eq!(fail_safe.tripped(), None);
    // Not a latch: a fresh command drives again.
    fail_safe.apply(Command::SpinLeft).unwrap();
    assert_eq!(recording.last(), Some(Command::SpinLeft));
    assert!(eventually(|| fail_safe.deadman_stops() == 2));
    assert_eq!(recording.last(), Some(Command::Stop));
}

#[test]
fn fresh_commands_keep_the_deadman_quiet() {
    let (fail_safe, recording) = recorded(400);
    let start = Instant::now();
    while start.elapsed() < Duration::from_millis(800) {
        fail_safe.apply(Command::Forward).unwrap();
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(fail_safe.deadman_stops(), 0);
    let log = recording.entries();
    assert!(
        log[1..].iter().all(|e| e.command == Command::Forward),
        "{log:?}"
    );
}

#[test]
fn a_fault_stops_and_latches() {
    let (fail_safe, recording) = recorded(300);
    fail_safe.apply(Command::Forward).unwrap();
    fail_safe.trip(Trip::Fault("camera: /dev/video0 disconnected".into()));
    assert_eq!(recording.last(), Some(Command::Stop));
    let e = fail_safe.apply(Command::Forward).unwrap_err();
    assert!(matches!(e, DriveError::Stopped(Trip::Fault(_))), "{e}");
    assert!(e.to_string().contains("camera: /dev/video0 disconnected"));
    assert_eq!(recording.last(), Some(Command::Stop));
}

/// A backend whose writes fail after the first `ok` ones, counting STOPs.
struct Flaky {
    ok: AtomicU32,
    stops: AtomicU32,
}

impl Motors for &'static Flaky {
    fn apply(&self, command: Command) -> Result<(), DriveError> {
        if command == Command::Stop {
            self.stops.fetch_add(1, Ordering::SeqCst);
            return Ok(());
        }
        if self.ok.load(Ordering::SeqCst) == 0 {
            return Err(DriveError::Write {
                device: "/dev/gpiochip9".into(),
                error: std::io::Error::from_raw_os_error(5), // EIO
            });
        }
        self.ok.fetch_sub(1, Ordering::SeqCst);
        Ok(())
    }
}

#[test]
fn a_failed_write_stops_and_latches() {
    let flaky: &'static Flaky = Box::leak(Box::new(Flaky {
        ok: AtomicU32::new(1),
        stops: AtomicU32::new(0),
    }));
    let fail_safe = FailSafe::new(Box::new(flaky), Duration::from_millis(300)).unwrap();
    fail_safe.apply(Command::Forward).unwrap();
    let stops = flaky.stops.load(Ordering::SeqCst);
    let e = fail_safe.apply(Command::Forward).unwrap_err();
    assert!(matches!(e, DriveError::Write { .. }), "{e}");
    assert_eq!(e.kind(), ErrorKind::Write);
    assert_eq!(
        e.to_string(),
        "cannot set the motor lines: Input/output error (os error 5) on /dev/gpiochip9"
    );
    assert!(flaky.stops.load(Ordering::SeqCst) > stops);
    assert!(matches!(fail_safe.tripped(), Some(Trip::Fault(_))));
    let e = fail_safe.apply(Command::Back).unwrap_err();
    assert!(matches!(e, DriveError::Stopped(_)), "{e}");
    assert_eq!(e.kind(), ErrorKind::Stopped);
}

#[test]
fn a_zero_deadman_is_refused() {
    let (recorder, _) = Recorder::new();
    let e = FailSafe::new(Box::new(recorder), Duration::ZERO)
        .err()
        .unwrap();
    assert!(e.to_string().contains("deadman"), "{e}");
    assert_eq!(e.kind(), ErrorKind::Setup);
}

#[test]
fn dropping_the_fail_safe_writes_stop() {
    let (fail_safe, recording) = recorded(300);
    fail_safe.apply(Command::Back).unwrap();
    drop(fail_safe);
    assert_eq!(recording.last(), Some(Command::Stop));
}

/// A backend whose STOP takes a while, like a slow GPIO write.
struct SlowStop;

impl Motors for SlowStop {
    fn apply(&self, command: Command) -> Result<(), DriveError> {
        if command == Command::Stop {
            std::thread::sleep(Duration::from_millis(20));
        }
        Ok(())
    }
}

#[test]
fn whoever_sees_the_trip_sees_its_reason() {
    let fail_safe =
        std::sync::Arc::new(FailSafe::new(Box::new(SlowStop), Duration::from_secs(60)).unwrap());
    let tripping = fail_safe.clone();
    let thread = std::thread::spawn(move || tripping.trip(Trip::Fault("camera gone".into())));
    // While the STOP is being written, the fail-safe is either not tripped yet
    // or tripped for the fault, never for some other reason.
    let start = Instant::now();
    while start.elapsed() < Duration::from_millis(100) {
        if let Some(trip) = fail_safe.tripped() {
            assert_eq!(trip, Trip::Fault("camera gone".into()));
        }
    }
    thread.join().unwrap();
    assert_eq!(fail_safe.tripped(), Some(Trip::Fault("camera gone".into())));
}
