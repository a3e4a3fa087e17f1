//! The systemd service protocol (`sd_notify`): `READY=1` once the loop runs,
//! `WATCHDOG=1` while it does (the unit's `WatchdogSec` restarts a loop that
//! hangs), `STOPPING=1` at the end. Without `$NOTIFY_SOCKET` (not started by
//! systemd) every call does nothing.

use std::os::linux::net::SocketAddrExt;
use std::os::unix::net::{SocketAddr, UnixDatagram};
use std::time::{Duration, Instant};

/// How often the loop tells systemd it is alive.
const EVERY: Duration = Duration::from_millis(500);

/// The connection to systemd, if it started us.
pub struct Notifier {
    socket: Option<UnixDatagram>,
    last: Option<Instant>,
}

impl Notifier {
    /// Connects to `$NOTIFY_SOCKET` if it is set (a path, or `@name` for the
    /// abstract namespace); a socket that cannot be reached is ignored.
    pub fn from_env() -> Self {
        let socket = std::env::var_os("NOTIFY_SOCKET").and_then(|path| {
            let path = path.to_str()?.to_owned();
            let addr = match path.strip_prefix('@') {
                Some(name) => SocketAddr::from_abstract_name(name).ok()?,
                None => SocketAddr::from_pathname(&path).ok()?,
            };
            let socket = UnixDatagram::unbound().ok()?;
            socket.connect_addr(&addr).ok()?;
            Some(socket)
        });
        Notifier { socket, last: None }
    }

    /// Whether systemd is listening.
    pub fn active(&self) -> bool {
        self.socket.is_some()
    }

    fn send(&self, message: &[u8]) {
        if let Some(s) = &self.socket {
            let _ = s.send(message);
        }
    }

    /// The loop is running.
    pub fn ready(&mut self) {
        self.send(b"READY=1");
    }

    /// The loop is alive (sent at most every 500 ms).
    pub fn alive(&mut self) {
        if self.socket.is_some() && self.last.is_none_or(|t| t.elapsed() >= EVERY) {
            self.send(b"WATCHDOG=1");
            self.last = Some(Instant::now());
        }
    }

    /// The loop is ending.
    pub fn stopping(&mut self) {
        self.send(b"STOPPING=1");
    }
}
