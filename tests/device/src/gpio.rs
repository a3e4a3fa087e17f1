//! The motor lines as the kernel sees them: gpio-sim's sysfs shows the level
//! our process drives on every line. A sampler thread reads them every
//! millisecond and keeps each change with its time.

use std::fs;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread;
use std::time::{Duration, Instant};

/// The lines of the test wiring: left forward, left back, right forward, right back.
pub const LINES: [u32; 4] = [0, 1, 2, 3];

/// What the four levels mean for the wheels (the H-bridge table of
/// `homing_drive::wiring`, lines in [`LINES`] order).
pub fn command(levels: [u8; 4]) -> &'static str {
    match levels {
        [0, 0, 0, 0] => "stop",
        [1, 0, 1, 0] => "forward",
        [0, 1, 0, 1] => "back",
        [0, 0, 1, 0] => "turn-left",
        [1, 0, 0, 0] => "turn-right",
        [0, 1, 1, 0] => "spin-left",
        [1, 0, 0, 1] => "spin-right",
        _ => "invalid",
    }
}

/// Reads one line's level from gpio-sim's sysfs directory for the chip.
fn level(dir: &std::path::Path, line: u32) -> u8 {
    match fs::read_to_string(dir.join(format!("sim_gpio{line}/value"))) {
        Ok(s) if s.trim() == "1" => 1,
        _ => 0,
    }
}

/// A change of the motor lines: when, and what they mean.
#[derive(Debug, Clone)]
pub struct Change {
    /// When the sampler saw it.
    pub at: Instant,
    /// The command the levels mean.
    pub command: &'static str,
}

/// The sampler thread and the changes it saw.
pub struct Sampler {
    changes: Arc<Mutex<Vec<Change>>>,
    quit: Arc<AtomicBool>,
    thread: Option<thread::JoinHandle<()>>,
}

impl Sampler {
    /// Starts sampling the lines under `dir` (gpio-sim's `.../gpiochipN`).
    pub fn start(dir: PathBuf) -> Sampler {
        let changes = Arc::new(Mutex::new(Vec::new()));
        let quit = Arc::new(AtomicBool::new(false));
        let (c, q) = (changes.clone(), quit.clone());
        let thread = thread::spawn(move || {
            let mut last = "";
            while !q.load(Ordering::SeqCst) {
                let command = command(LINES.map(|l| level(&dir, l)));
                if command != last {
                    c.lock().unwrap().push(Change {
                        at: Instant::now(),
                        command,
                    });
                    last = command;
                }
                thread::sleep(Duration::from_millis(1));
            }
        });
        Sampler {
            changes,
            quit,
            thread: Some(thread),
        }
    }

    /// Every change so far.
    pub fn changes(&self) -> Vec<Change> {
        self.changes.lock().unwrap().clone()
    }

    /// The current command.
    pub fn now(&self) -> &'static str {
        self.changes().last().map_or("stop", |c| c.command)
    }

    /// What the lines meant at `t`.
    pub fn at(&self, t: Instant) -> &'static str {
        let changes = self.changes();
        changes
            .iter()
            .rev()
            .find(|c| c.at <= t)
            .map_or("stop", |c| c.command)
    }

    /// Waits until the lines mean `command` (after `since`); when they did.
    pub fn wait_for(&self, command: &str, since: Instant, timeout: Duration) -> Option<Instant> {
        let end = Instant::now() + timeout;
        loop {
            let changes = self.changes();
            // The latest change at or before `since` counts too: it still holds.
            let from = changes.iter().rposition(|c| c.at <= since).unwrap_or(0);
            if let Some(c) = changes[from..].iter().find(|c| c.command == command) {
                return Some(c.at.max(since));
            }
            if Instant::now() > end {
                return None;
            }
            thread::sleep(Duration::from_millis(5));
        }
    }
}

impl Drop for Sampler {
    fn drop(&mut self) {
        self.quit.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Another process's hold on a motor line (as a second program would).
pub fn hold(chip: &str, line: u32, consumer: &str) -> Result<gpio_cdev::LineHandle, String> {
    gpio_cdev::Chip::new(chip)
        .and_then(|mut c| c.get_line(line))
        .and_then(|l| l.request(gpio_cdev::LineRequestFlags::OUTPUT, 0, consumer))
        .map_err(|e| format!("holding line {line} of {chip}: {e}"))
}
