//! The fail-safe: whatever goes wrong, the motors stop.
//!
//! [`FailSafe`] wraps a [`Motors`] backend and writes STOP when
//! - a SIGINT, SIGTERM or SIGHUP arrives ([`FailSafe::handle_signals`]): STOP is
//!   written from a signal thread at once and the fail-safe latches; the loop
//!   sees [`FailSafe::tripped`], returns, and dropping the fail-safe releases the
//!   lines, so the process exits 0. A second signal exits the process at once;
//! - any thread panics ([`FailSafe::install_panic_hook`]): the hook writes STOP
//!   before the previous hook prints anything (with `panic = "abort"` the process
//!   then ends, closing the lines);
//! - no command arrives for the deadman timeout: a watchdog thread writes STOP;
//!   the next command drives again (a dead-man's handle, not a latch);
//! - the backend fails, or the caller reports a fault ([`FailSafe::trip`], e.g.
//!   the camera died): STOP, latched.
//!
//! Software cannot cover SIGKILL, power loss or a kernel crash: once the file
//! descriptor closes the line levels are undefined, so the H-bridge inputs need
//! pull-down resistors that make a released line mean STOP.

use std::fmt;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
use signal_hook::iterator::{Handle, Signals};

use crate::error::FailSafeStep;
use crate::{Command, DriveError, Motors};

/// The deadman timeout used when the config names none: 300 ms.
pub const DEFAULT_DEADMAN: Duration = Duration::from_millis(300);

/// Why the fail-safe stopped the motors for good.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Trip {
    /// A termination signal (its number) arrived.
    Signal(i32),
    /// A thread panicked.
    Panic,
    /// The backend or the caller reported a fault (what it was).
    Fault(String),
}

impl fmt::Display for Trip {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Trip::Signal(SIGINT) => write!(f, "interrupted (SIGINT)"),
            Trip::Signal(SIGTERM) => write!(f, "terminated (SIGTERM)"),
            Trip::Signal(SIGHUP) => write!(f, "hung up (SIGHUP)"),
            Trip::Signal(n) => write!(f, "signal {n}"),
            Trip::Panic => write!(f, "a thread panicked"),
            Trip::Fault(what) => write!(f, "fault: {what}"),
        }
    }
}

/// A [`Motors`] backend behind the fail-safe's watchdog, signal thread and panic hook.
pub struct FailSafe {
    shared: Arc<Shared>,
    watchdog: Option<JoinHandle<()>>,
    signals: Option<(Handle, JoinHandle<()>)>,
}

struct Shared {
    motors: Box<dyn Motors>,
    deadman: Duration,
    /// Latched once tripped; read without a lock (the panic hook may not take one).
    stopped: AtomicBool,
    trip: Mutex<Option<Trip>>,
    feed: Mutex<Feed>,
    wake: Condvar,
    deadman_stops: AtomicU32,
}

/// The watchdog's view of the last command.
struct Feed {
    at: Instant,
    command: Command,
    /// The deadman already wrote STOP for this command.
    expired: bool,
    quit: bool,
}

/// Locks `m`, going on after another thread's panic: the data stays consistent
/// (every critical section here is a few plain stores).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

impl Shared {
    fn trip(&self, trip: Trip) {
        // The reason first, so that whoever sees the latch also sees why (it
        // used to be read as "a thread panicked" in between); then the latch,
        // so that an `apply` racing with this either sees it or is overwritten
        // by the STOP below.
        lock(&self.trip).get_or_insert(trip);
        self.stopped.store(true, Ordering::SeqCst);
        let _ = self.motors.stop();
        self.wake.notify_all();
    }

    fn stopped_error(&self) -> DriveError {
        let trip = lock(&self.trip).clone();
        DriveError::Stopped(trip.unwrap_or(Trip::Panic))
    }

    fn watch(&self) {
        let mut feed = lock(&self.feed);
        while !feed.quit {
            let deadline = feed.at + self.deadman;
            let now = Instant::now();
            if now < deadline {
                feed = self
                    .wake
                    .wait_timeout(feed, deadline - now)
                    .unwrap_or_else(PoisonError::into_inner)
                    .0;
                continue;
            }
            if !feed.expired && feed.command != Command::Stop {
                let _ = self.motors.stop();
                self.deadman_stops.fetch_add(1, Ordering::SeqCst);
            }
            feed.expired = true;
            feed = self.wake.wait(feed).unwrap_or_else(PoisonError::into_inner);
        }
    }
}

impl FailSafe {
    /// Wraps `motors`, writes STOP, and starts the deadman watchdog (`deadman` > 0).
    pub fn new(motors: Box<dyn Motors>, deadman: Duration) -> Result<Self, DriveError> {
        if deadman.is_zero() {
            return Err(DriveError::ZeroDeadman);
        }
        motors.stop()?;
        let shared = Arc::new(Shared {
            motors,
            deadman,
            stopped: AtomicBool::new(false),
            trip: Mutex::new(None),
            feed: Mutex::new(Feed {
                at: Instant::now(),
                command: Command::Stop,
                expired: true,
                quit: false,
            }),
            wake: Condvar::new(),
            deadman_stops: AtomicU32::new(0),
        });
        let watched = shared.clone();
        let watchdog = std::thread::Builder::new()
            .name("homing-deadman".into())
            .spawn(move || watched.watch())
            .map_err(|error| DriveError::FailSafe {
                step: FailSafeStep::Watchdog,
                error,
            })?;
        Ok(FailSafe {
            shared,
            watchdog: Some(watchdog),
            signals: None,
        })
    }

    /// Stops the motors on SIGINT, SIGTERM and SIGHUP (see the module docs).
    pub fn handle_signals(&mut self) -> Result<(), DriveError> {
        let mut signals =
            Signals::new([SIGINT, SIGTERM, SIGHUP]).map_err(|error| DriveError::FailSafe {
                step: FailSafeStep::Signals,
                error,
            })?;
        let handle = signals.handle();
        let shared = self.shared.clone();
        let thread = std::thread::Builder::new()
            .name("homing-signals".into())
            .spawn(move || {
                for signal in signals.forever() {
                    if shared.stopped.load(Ordering::SeqCst) && lock(&shared.trip).is_some() {
                        // Asked twice: the motors are stopped; do not wait for the loop.
                        let _ = shared.motors.stop();
                        std::process::exit(0);
                    }
                    shared.trip(Trip::Signal(signal));
                }
            })
            .map_err(|error| DriveError::FailSafe {
                step: FailSafeStep::SignalThread,
                error,
            })?;
        self.signals = Some((handle, thread));
        Ok(())
    }

    /// Installs a panic hook that writes STOP first, then runs the previous hook.
    pub fn install_panic_hook(&self) {
        let shared = Arc::downgrade(&self.shared);
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if let Some(shared) = shared.upgrade() {
                shared.stopped.store(true, Ordering::SeqCst);
                let _ = shared.motors.stop();
                // The panicking thread may hold this lock: never wait for it here.
                if let Ok(mut trip) = shared.trip.try_lock() {
                    trip.get_or_insert(Trip::Panic);
                }
            }
            previous(info);
        }));
    }

    /// Drives `command` and feeds the deadman; refused once the fail-safe has tripped.
    pub fn apply(&self, command: Command) -> Result<(), DriveError> {
        let shared = &*self.shared;
        let mut feed = lock(&shared.feed);
        if shared.stopped.load(Ordering::SeqCst) {
            return Err(shared.stopped_error());
        }
        let written = shared.motors.apply(command);
        // A trip that raced with this write (a panic hook takes no lock) wins.
        if shared.stopped.load(Ordering::SeqCst) {
            let _ = shared.motors.stop();
            return Err(shared.stopped_error());
        }
        if let Err(e) = written {
            drop(feed);
            shared.trip(Trip::Fault(e.to_string()));
            return Err(e);
        }
        feed.at = Instant::now();
        feed.command = command;
        feed.expired = false;
        shared.wake.notify_all();
        Ok(())
    }

    /// Writes STOP and latches: no command is accepted afterwards.
    pub fn trip(&self, trip: Trip) {
        self.shared.trip(trip);
    }

    /// Why the fail-safe tripped, if it has.
    pub fn tripped(&self) -> Option<Trip> {
        if !self.shared.stopped.load(Ordering::SeqCst) {
            return None;
        }
        Some(lock(&self.shared.trip).clone().unwrap_or(Trip::Panic))
    }

    /// How many times the deadman has written STOP.
    pub fn deadman_stops(&self) -> u32 {
        self.shared.deadman_stops.load(Ordering::SeqCst)
    }

    /// The deadman timeout.
    pub fn deadman(&self) -> Duration {
        self.shared.deadman
    }
}

impl Drop for FailSafe {
    fn drop(&mut self) {
        let _ = self.shared.motors.stop();
        lock(&self.shared.feed).quit = true;
        self.shared.wake.notify_all();
        if let Some(watchdog) = self.watchdog.take() {
            let _ = watchdog.join();
        }
        if let Some((handle, thread)) = self.signals.take() {
            handle.close();
            let _ = thread.join();
        }
    }
}
