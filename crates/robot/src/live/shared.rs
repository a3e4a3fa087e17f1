//! What the loop, the encoder and the connection threads share: the frame
//! slot, the latest JPEG, the figures and the viewer counts.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::time::Duration;

use homing_core::Command;

use super::{MapSource, Stats};
use crate::pipeline::Outcome;
use crate::target::Masks;

/// Locks `m`, whether or not a thread panicked holding it (the data is
/// plain values, valid at every point).
pub(super) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// The frame slot: the latest frame offered, and what goes with it.
#[derive(Default)]
pub(super) struct Slot {
    /// Bumped by each frame put in.
    pub seq: u64,
    /// Width, height, pixels.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// `width × height` gray pixels, packed.
    pub pixels: Vec<u8>,
    /// The frame's outcome.
    pub outcome: Option<Outcome>,
    /// The command sent for it.
    pub command: Command,
    /// The masks it was searched with.
    pub masks: Option<Arc<Masks>>,
}

/// The latest JPEG.
#[derive(Default)]
pub(super) struct Latest {
    /// Bumped by each JPEG encoded.
    pub seq: u64,
    /// The JPEG, once there is one.
    pub jpeg: Option<Arc<Vec<u8>>>,
}

/// See the module docs.
pub(super) struct Shared {
    /// Most stream viewers at once.
    pub max_viewers: usize,
    /// Stream viewers now.
    pub viewers: AtomicUsize,
    /// Connections being served now.
    pub connections: AtomicUsize,
    /// Viewers waiting for the next JPEG: the loop offers frames only then.
    pub waiting: AtomicUsize,
    /// The frame slot and its signal to the encoder.
    pub slot: Mutex<Slot>,
    pub fresh: Condvar,
    /// The latest JPEG and its signal to the viewers.
    pub latest: Mutex<Latest>,
    pub encoded: Condvar,
    /// The loop's figures.
    pub stats: Mutex<Stats>,
    /// The simulator's map.
    pub map: Mutex<Option<MapSource>>,
}

impl Shared {
    /// Nothing yet, for at most `max_viewers` stream viewers.
    pub fn new(max_viewers: usize) -> Self {
        Shared {
            max_viewers,
            viewers: AtomicUsize::new(0),
            connections: AtomicUsize::new(0),
            waiting: AtomicUsize::new(0),
            slot: Mutex::new(Slot::default()),
            fresh: Condvar::new(),
            latest: Mutex::new(Latest::default()),
            encoded: Condvar::new(),
            stats: Mutex::new(Stats::default()),
            map: Mutex::new(None),
        }
    }

    /// A viewer's side: the first JPEG newer than `after`, waiting at most
    /// `timeout` for one (and meanwhile asking the loop for frames); after
    /// that the latest there is, if any.
    pub fn next_jpeg(&self, after: u64, timeout: Duration) -> Option<(u64, Arc<Vec<u8>>)> {
        self.waiting.fetch_add(1, Ordering::AcqRel);
        let latest = lock(&self.latest);
        let (latest, _) = self
            .encoded
            .wait_timeout_while(latest, timeout, |l| l.seq <= after)
            .unwrap_or_else(PoisonError::into_inner);
        self.waiting.fetch_sub(1, Ordering::AcqRel);
        latest.jpeg.clone().map(|j| (latest.seq, j))
    }
}
