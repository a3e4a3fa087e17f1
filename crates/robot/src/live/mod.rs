//! The live view: a small web page that shows what the robot sees and what
//! it makes of it, served by the robot itself (`--serve`).
//!
//! The loop never waits for a viewer. Each frame it offers the frame and its
//! outcome to a fixed slot (`try_lock`: if the encoder is busy with the slot,
//! this frame is not shown), and only when a viewer is waiting for a frame;
//! with none, nothing is copied or encoded. An encoder thread takes the slot
//! (swapping buffers, so nothing is copied twice), draws the annotations and
//! encodes a JPEG, at nice 10 so that on a single-core board the loop comes
//! first; the connection threads hand that JPEG to their viewers. A viewer
//! that is slow only misses frames; one that stops reading is dropped after
//! [`http::WRITE_TIMEOUT`].
//!
//! | path | what |
//! |---|---|
//! | `/` | the page (static HTML and a little JavaScript, in the binary) |
//! | `/stream.mjpeg` | the annotated view, `multipart/x-mixed-replace` |
//! | `/frame.jpg` | the latest annotated frame |
//! | `/telemetry` | the loop's figures as JSON, [`Stats`] |
//! | `/map.png` | the simulator's top-down map (404 on a real robot) |

mod encoder;
mod http;
mod shared;

use std::fmt;
use std::io;
use std::net::{SocketAddr, TcpListener};
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::thread;

use homing_core::{Command, FrameRef};

use crate::pipeline::Outcome;
use crate::target::Masks;
use shared::Shared;

/// Viewers of the stream at once, unless configured.
pub const DEFAULT_VIEWERS: usize = 4;
/// The stream's JPEG quality.
pub const QUALITY: u8 = 80;

/// What the page shows beside the view, updated every frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Stats {
    /// Frames processed.
    pub frames: u64,
    /// Frames per second over the last second.
    pub fps: f64,
    /// Mean processing time per frame over the last second, µs.
    pub process_us: f64,
    /// The median size k of the last frame.
    pub median: usize,
    /// The command of the last frame.
    pub command: Command,
    /// The track's state after the last frame (`confirmed`, ...).
    pub status: &'static str,
    /// The object was found in the last frame.
    pub found: bool,
    /// Frames the source dropped.
    pub dropped: u64,
    /// Corrupt frames skipped.
    pub skipped: u64,
    /// Times the source was unavailable.
    pub faults: u64,
    /// The robot has arrived.
    pub reached: bool,
    /// The run is over (the view stays).
    pub ended: bool,
}

/// The top-down map as PNG bytes, drawn when `/map.png` is asked for.
pub type MapSource = Arc<dyn Fn() -> Vec<u8> + Send + Sync>;

/// `frame` annotated with `outcome` and `command` as the stream shows it,
/// as a JPEG: the encoder thread's work for one frame (`homing bench
/// --stage view` times it). `None` if a side is over 65 535.
pub fn view_jpeg(
    frame: &FrameRef<'_>,
    outcome: &Outcome,
    command: Command,
    masks: &Masks,
) -> Option<Vec<u8>> {
    encoder::render(frame, Some(*outcome), command, Some(masks), QUALITY)
}

/// Why the live view could not start.
#[derive(Debug)]
pub struct ServeError {
    /// The address asked for.
    pub address: SocketAddr,
    /// What binding it said.
    pub cause: io::Error,
}

impl fmt::Display for ServeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "cannot serve the live view on {}: {} (pick another port, or 0 for any free one)",
            self.address, self.cause
        )
    }
}

impl std::error::Error for ServeError {}

/// The loop's handle on a running live view; clones share it.
#[derive(Clone)]
pub struct Live {
    shared: Arc<Shared>,
    address: SocketAddr,
}

impl Live {
    /// Listens on `address` (port 0: any free port) for at most `viewers`
    /// stream viewers at once, and starts the encoder and server threads.
    pub fn serve(address: SocketAddr, viewers: usize) -> Result<Live, ServeError> {
        let listener = TcpListener::bind(address).map_err(|cause| ServeError { address, cause })?;
        let bound = listener
            .local_addr()
            .map_err(|cause| ServeError { address, cause })?;
        let shared = Arc::new(Shared::new(viewers.max(1)));
        let spawn = |name: &str, f: Box<dyn FnOnce() + Send>| {
            thread::Builder::new()
                .name(name.into())
                .spawn(f)
                .map(drop)
                .map_err(|cause| ServeError { address, cause })
        };
        let s = shared.clone();
        spawn(
            "homing-encoder",
            Box::new(move || encoder::run(&s, QUALITY)),
        )?;
        let s = shared.clone();
        spawn("homing-server", Box::new(move || http::serve(listener, s)))?;
        Ok(Live {
            shared,
            address: bound,
        })
    }

    /// The address it listens on (the port chosen, if 0 was asked for).
    pub fn address(&self) -> SocketAddr {
        self.address
    }

    /// Where `/map.png` comes from (the simulator's world).
    pub fn set_map(&self, map: MapSource) {
        *shared::lock(&self.shared.map) = Some(map);
    }

    /// Offers the frame the loop just processed, with its outcome, the
    /// command and the masks it was searched with. Returns at once: nothing
    /// is done unless a viewer waits for a frame and the slot is free; no
    /// allocation once the slot has held a frame of this size.
    pub fn publish(
        &self,
        frame: &FrameRef<'_>,
        outcome: &Outcome,
        command: Command,
        masks: &Arc<Masks>,
    ) {
        let shared = &self.shared;
        if shared.waiting.load(Ordering::Acquire) == 0 {
            return;
        }
        let Ok(mut slot) = shared.slot.try_lock() else {
            return;
        };
        let (w, h) = (frame.width(), frame.height());
        slot.pixels.resize(w * h, 0);
        for (y, row) in slot.pixels.chunks_exact_mut(w.max(1)).enumerate() {
            row.copy_from_slice(&frame.row(y)[..w]);
        }
        slot.width = w;
        slot.height = h;
        slot.outcome = Some(*outcome);
        slot.command = command;
        if !slot.masks.as_ref().is_some_and(|m| Arc::ptr_eq(m, masks)) {
            slot.masks = Some(masks.clone());
        }
        slot.seq += 1;
        drop(slot);
        shared.fresh.notify_one();
    }

    /// The figures beside the view (skipped if a viewer is reading them).
    pub fn update(&self, stats: &Stats) {
        if let Ok(mut s) = self.shared.stats.try_lock() {
            *s = *stats;
        }
    }

    /// Marks the run as over; the view stays.
    pub fn end(&self) {
        shared::lock(&self.shared.stats).ended = true;
    }
}
