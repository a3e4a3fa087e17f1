//! The buffers of one stream, and who holds each: written once over any
//! [`Driver`]. The driver owns a buffer from `queue` until `dequeue` hands it
//! back; the only way to read one is a [`Dequeued`] guard, which exists only
//! for a dequeued buffer and queues it again when dropped (like smoltcp's
//! `RxToken`), so no safe code can see a buffer while the driver writes it.

use std::io;
use std::ops::Deref;
use std::time::Duration;

use super::driver::{Driver, Filled};
use super::{CameraConfig, StreamFormat, DEFAULT_FORMATS};
use crate::error::Call;
use crate::CaptureError;

/// The most buffers mapped, whatever the driver grants.
const MAX_BUFFERS: u32 = 32;

/// A device and, while it streams, its mapped buffers; stops on drop.
pub struct Stream<D: Driver> {
    driver: D,
    /// Mapped buffers by index; dropping one unmaps it.
    maps: Vec<D::Map>,
    open: bool,
    requested: bool,
    streaming: bool,
    /// Bit `i` set: the driver holds buffer `i` (queued, not yet dequeued).
    queued: u32,
    /// A buffer a guard failed to give back, kept to report at the next call.
    lost: Option<io::Error>,
    /// CLOCK_MONOTONIC when the stream started.
    started: Duration,
    /// No buffer dequeued since the stream started.
    first: bool,
}

impl<D: Driver> Stream<D> {
    /// A stream over `driver`, not started.
    pub fn new(driver: D) -> Self {
        Stream {
            driver,
            maps: Vec::new(),
            open: false,
            requested: false,
            streaming: false,
            queued: 0,
            lost: None,
            started: Duration::ZERO,
            first: false,
        }
    }

    /// The driver underneath.
    pub fn driver(&self) -> &D {
        &self.driver
    }

    /// Opens the device, negotiates `config`, maps and queues every buffer and
    /// starts streaming; on any failure releases what it had set up.
    pub fn start(&mut self, config: &CameraConfig) -> Result<StreamFormat, CaptureError> {
        self.stop();
        let started = self.set_up(config);
        if started.is_err() {
            self.stop();
        }
        started
    }

    fn set_up(&mut self, config: &CameraConfig) -> Result<StreamFormat, CaptureError> {
        self.driver.open().map_err(|e| self.error(Call::Open, e))?;
        self.open = true;
        let format = self.negotiate(config)?;
        let granted = self
            .driver
            .request_buffers(config.buffers.clamp(2, MAX_BUFFERS))
            .map_err(|e| self.error(Call::RequestBuffers, e))?;
        self.requested = true;
        if granted == 0 {
            let none = io::Error::from_raw_os_error(libc::ENOMEM);
            return Err(self.error(Call::RequestBuffers, none));
        }
        for index in 0..granted.min(MAX_BUFFERS) {
            let placement = self
                .driver
                .query_buffer(index)
                .map_err(|e| self.error(Call::QueryBuffer, e))?;
            let map = self
                .driver
                .map(placement)
                .map_err(|e| self.error(Call::Map, e))?;
            self.maps.push(map);
        }
        for index in 0..self.maps.len() as u32 {
            self.driver
                .queue(index)
                .map_err(|e| self.error(Call::Queue, e))?;
            self.queued |= 1 << index;
        }
        self.started = self
            .driver
            .stream_on()
            .map_err(|e| self.error(Call::StreamOn, e))?;
        self.first = true;
        self.streaming = true;
        Ok(format)
    }

    /// Picks the first format of `config` the device offers and sets it with the size and rate.
    fn negotiate(&mut self, config: &CameraConfig) -> Result<StreamFormat, CaptureError> {
        let offered = self
            .driver
            .formats()
            .map_err(|e| self.error(Call::Formats, e))?;
        let Some(&fourcc) = config.formats.iter().find(|f| offered.contains(f)) else {
            return Err(self.no_format(offered));
        };
        let mut granted = self
            .driver
            .set_format(fourcc, config.width, config.height)
            .map_err(|e| self.error(Call::SetFormat, e))?;
        if !DEFAULT_FORMATS.contains(&granted.fourcc) {
            return Err(self.no_format(offered));
        }
        // Not every driver lets the rate be set or says it: then it is unknown.
        granted.fps = self.driver.set_rate(config.fps).ok().flatten();
        Ok(granted)
    }

    /// Stops streaming, unmaps and frees the buffers and closes the device;
    /// errors are ignored (the device may be gone), so this never fails.
    pub fn stop(&mut self) {
        if self.streaming {
            let _ = self.driver.stream_off();
            self.streaming = false;
        }
        self.queued = 0;
        self.maps.clear();
        if self.requested {
            let _ = self.driver.request_buffers(0);
            self.requested = false;
        }
        if self.open {
            self.driver.close();
            self.open = false;
        }
        self.lost = None;
    }

    /// Whether the stream is running.
    pub fn is_streaming(&self) -> bool {
        self.streaming
    }

    /// Waits up to `timeout` for a filled buffer; `Ok(false)` on timeout.
    pub fn poll(&mut self, timeout: Duration) -> Result<bool, CaptureError> {
        self.check()?;
        self.driver
            .poll(timeout)
            .map_err(|e| self.error(Call::Poll, e))
    }

    /// Takes a filled buffer without waiting; `None` when the driver has none.
    pub fn dequeue(&mut self) -> Result<Option<Dequeued<'_, D>>, CaptureError> {
        self.check()?;
        Ok(self.take()?.map(|filled| Dequeued {
            stream: self,
            filled,
        }))
    }

    /// Reports a buffer a guard could not give back, and refuses a stopped stream.
    fn check(&mut self) -> Result<(), CaptureError> {
        if let Some(e) = self.lost.take() {
            return Err(self.error(Call::Queue, e));
        }
        if !self.streaming {
            return Err(self.error(Call::Dequeue, io::Error::from_raw_os_error(libc::ENODEV)));
        }
        Ok(())
    }

    /// VIDIOC_DQBUF, checked: the driver can only hand over a buffer it held.
    /// The first buffer after the start, if stamped before it, holds an old
    /// picture, not a new frame (v4l2loopback hands out the last frame
    /// written before a restart): it goes straight back. Only the first, so a
    /// driver whose clock is not CLOCK_MONOTONIC loses one frame per start.
    fn take(&mut self) -> Result<Option<Filled>, CaptureError> {
        loop {
            let filled = match self.driver.dequeue() {
                Ok(Some(filled)) if self.held(filled.index) => filled,
                other => return self.unheld(other),
            };
            self.queued &= !(1 << filled.index);
            let first = std::mem::take(&mut self.first);
            if !(first && filled.monotonic && filled.timestamp < self.started) {
                return Ok(Some(filled));
            }
            self.give_back(filled.index);
        }
    }

    /// What `take` makes of a DQBUF that gave no buffer the driver held.
    fn unheld(&self, dequeued: io::Result<Option<Filled>>) -> Result<Option<Filled>, CaptureError> {
        match dequeued {
            Ok(Some(filled)) => {
                let bad = io::Error::new(
                    io::ErrorKind::InvalidData,
                    format!(
                        "the driver handed over buffer {}, which it did not hold",
                        filled.index
                    ),
                );
                Err(self.error(Call::Dequeue, bad))
            }
            Ok(None) => Ok(None),
            Err(e) => Err(self.error(Call::Dequeue, e)),
        }
    }

    /// Whether the driver holds buffer `index`.
    fn held(&self, index: usize) -> bool {
        index < self.maps.len() && self.queued & (1 << index) != 0
    }

    /// Gives buffer `index` back to the driver; a failure is kept for the next call.
    fn give_back(&mut self, index: usize) {
        match self.driver.queue(index as u32) {
            Ok(()) => self.queued |= 1 << index,
            Err(e) => {
                self.lost.get_or_insert(e);
            }
        }
    }

    fn error(&self, call: Call, e: io::Error) -> CaptureError {
        CaptureError::driver(self.driver.path(), call, e)
    }

    fn no_format(&self, offered: Vec<super::FourCc>) -> CaptureError {
        CaptureError::NoFormat {
            device: self.driver.path().to_path_buf(),
            offered,
        }
    }
}

impl<D: Driver> Drop for Stream<D> {
    fn drop(&mut self) {
        self.stop();
    }
}

/// A filled buffer the driver has handed over: derefs to its `bytesused`
/// bytes, and goes back to the driver when dropped (a failure to give it back
/// is reported by the stream's next `poll` or `dequeue`).
pub struct Dequeued<'s, D: Driver> {
    stream: &'s mut Stream<D>,
    filled: Filled,
}

impl<D: Driver> Dequeued<'_, D> {
    /// What the driver said about the frame.
    pub fn info(&self) -> &Filled {
        &self.filled
    }

    /// Moves on to the newest filled buffer, if the driver has newer ones,
    /// giving each older one straight back.
    pub fn newest(&mut self) -> Result<(), CaptureError> {
        while let Some(newer) = self.stream.take()? {
            let older = std::mem::replace(&mut self.filled, newer);
            self.stream.give_back(older.index);
        }
        Ok(())
    }
}

impl<D: Driver> Deref for Dequeued<'_, D> {
    type Target = [u8];

    fn deref(&self) -> &[u8] {
        let Some(map) = self.stream.maps.get(self.filled.index) else {
            return &[];
        };
        #[allow(
            unsafe_code,
            reason = "V4L2 kernel interface: reads a mapped buffer, which the guard owns \
                      (not queued) while the slice lives"
        )]
        // SAFETY: a `Dequeued` holds only a buffer the driver held and handed
        // over (`take` checks `queued`), and gives it back only in `newest` or
        // `drop`, which take `&mut self`: while this `&self` slice lives, the
        // buffer is not queued.
        let bytes = unsafe { self.stream.driver.bytes(map) };
        &bytes[..self.filled.bytesused.min(bytes.len())]
    }
}

impl<D: Driver> Drop for Dequeued<'_, D> {
    fn drop(&mut self) {
        self.stream.give_back(self.filled.index);
    }
}
