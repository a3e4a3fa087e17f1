//! Tracking: a constant-velocity α-β filter over the object's centroid and
//! size, with the confirm/lost hysteresis of Pixy's blocks.
//!
//! A detection starts a *tentative* track; `confirm` detections in a row
//! make it *confirmed*. A confirmed track that misses a frame *coasts* on
//! its prediction (a single missed frame never stops the robot), and is
//! *lost* once it has not been seen for `lost_ms`. While a track exists the
//! next frame is searched only in a region around its prediction
//! ([`Tracker::region`]); after `full_frame_after` misses in a row, the
//! whole frame again. A tentative track that misses is dropped.
//!
//! Fixed size, no allocation: one [`Tracker`] per object.

use crate::{Error, Rect};

/// The tracker's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackConfig {
    /// Detections in a row that confirm a new track (1 to 255).
    pub confirm: u8,
    /// Misses in a row after which the whole frame is searched again (1 to 255).
    pub full_frame_after: u8,
    /// A track not detected for this long is lost, ms (at least 1).
    pub lost_ms: u32,
    /// Position and size gain, 0 < α ≤ 1 (1: trust the detection alone).
    pub alpha: f32,
    /// Velocity gain, 0 ≤ β < 2 (0: no velocity).
    pub beta: f32,
    /// Search margin around the predicted window on each side, as a
    /// fraction of the object's size (0 to 4).
    pub margin: f32,
}

impl Default for TrackConfig {
    /// Confirm after 3, full frame after 2 misses, lost after 600 ms,
    /// α = 0.6, β = 0.2, margin 0.5.
    fn default() -> Self {
        TrackConfig {
            confirm: 3,
            full_frame_after: 2,
            lost_ms: 600,
            alpha: 0.6,
            beta: 0.2,
            margin: 0.5,
        }
    }
}

impl TrackConfig {
    /// Fails with [`Error::BadTracking`] naming the first setting out of range.
    pub fn check(&self) -> Result<(), Error> {
        let bad = |field: &'static str| Err(Error::BadTracking(field));
        if self.confirm == 0 {
            return bad("confirm");
        }
        if self.full_frame_after == 0 {
            return bad("full_frame_after");
        }
        if self.lost_ms == 0 {
            return bad("lost_ms");
        }
        if !(self.alpha > 0.0 && self.alpha <= 1.0) {
            return bad("alpha");
        }
        if !(self.beta >= 0.0 && self.beta < 2.0) {
            return bad("beta");
        }
        if !(0.0..=4.0).contains(&self.margin) {
            return bad("margin");
        }
        Ok(())
    }
}

/// One detection as the tracker takes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Centroid column, pixels.
    pub x: f32,
    /// Centroid row, pixels.
    pub y: f32,
    /// Apparent width, pixels.
    pub width: f32,
    /// Apparent height, pixels.
    pub height: f32,
    /// Tilt of the best mask, degrees counter-clockwise.
    pub angle: f32,
}

/// Where the track stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// No object seen yet.
    Searching,
    /// Seen in fewer than `confirm` frames in a row.
    Tentative,
    /// Seen in the last frame, and in `confirm` frames in a row before.
    Confirmed,
    /// Confirmed, missed in the last frame(s), not yet lost.
    Coasting,
    /// Not seen for `lost_ms`.
    Lost,
}

impl Status {
    /// Lower-case name, as in telemetry.
    pub const fn name(self) -> &'static str {
        match self {
            Status::Searching => "searching",
            Status::Tentative => "tentative",
            Status::Confirmed => "confirmed",
            Status::Coasting => "coasting",
            Status::Lost => "lost",
        }
    }
}

/// The track's state: position and size with their rates of change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Centroid column, pixels.
    pub x: f32,
    /// Centroid row, pixels.
    pub y: f32,
    /// Column velocity, pixels per second.
    pub vx: f32,
    /// Row velocity, pixels per second.
    pub vy: f32,
    /// Apparent width, pixels.
    pub width: f32,
    /// Apparent height, pixels.
    pub height: f32,
    /// Tilt, degrees counter-clockwise.
    pub angle: f32,
}

/// The tracker; see the module docs.
#[derive(Debug, Clone)]
pub struct Tracker {
    config: TrackConfig,
    status: Status,
    state: Option<Estimate>,
    /// Time of the state, ms.
    at_ms: u64,
    hits: u32,
    misses: u32,
    last_seen_ms: u64,
    lost_at_ms: u64,
    last_seen_x: Option<f32>,
}

impl Tracker {
    /// A tracker with no track yet; fails on a setting out of range.
    pub fn new(config: TrackConfig) -> Result<Self, Error> {
        config.check()?;
        Ok(Tracker {
            config,
            status: Status::Searching,
            state: None,
            at_ms: 0,
            hits: 0,
            misses: 0,
            last_seen_ms: 0,
            lost_at_ms: 0,
            last_seen_x: None,
        })
    }

    /// The settings.
    pub fn config(&self) -> TrackConfig {
        self.config
    }

    /// Where the track stands.
    pub fn status(&self) -> Status {
        self.status
    }

    /// Detections in a row (tentative or confirmed tracks).
    pub fn hits(&self) -> u32 {
        self.hits
    }

    /// Misses in a row.
    pub fn misses(&self) -> u32 {
        self.misses
    }

    /// The filtered state at the last update, if there is a track.
    pub fn estimate(&self) -> Option<Estimate> {
        self.state
    }

    /// The state extrapolated to `t_ms` at constant velocity (the size held).
    pub fn predict(&self, t_ms: u64) -> Option<Estimate> {
        let s = self.state?;
        let dt = t_ms.saturating_sub(self.at_ms) as f32 / 1000.0;
        Some(Estimate {
            x: s.x + s.vx * dt,
            y: s.y + s.vy * dt,
            ..s
        })
    }

    /// When the track was last lost (or the tracker started), ms.
    pub fn lost_at_ms(&self) -> u64 {
        self.lost_at_ms
    }

    /// The centroid column the object was last detected at, if ever.
    pub fn last_seen_x(&self) -> Option<f32> {
        self.last_seen_x
    }

    /// The part of a `frame` = (width, height) frame to search at `t_ms` for a
    /// `window` = (width, height) mask: around the prediction while there is a
    /// track that has not missed `full_frame_after` frames in a row, else the
    /// whole frame. The region is at least the window's size (when the frame is).
    pub fn region(&self, t_ms: u64, window: (usize, usize), frame: (usize, usize)) -> Rect {
        let whole = Rect {
            x: 0,
            y: 0,
            width: frame.0,
            height: frame.1,
        };
        let tracking = matches!(
            self.status,
            Status::Tentative | Status::Confirmed | Status::Coasting
        );
        if !tracking || self.misses >= self.config.full_frame_after as u32 {
            return whole;
        }
        let Some(p) = self.predict(t_ms) else {
            return whole;
        };
        let m = self.config.margin;
        let dt = t_ms.saturating_sub(self.at_ms) as f32 / 1000.0;
        // Every window position that could hold the object: the window's half
        // plus the object's size × margin, plus the distance it may have moved.
        let span = |centre: f32, speed: f32, size: f32, win: usize, len: usize| {
            let half = win as f32 * 0.5 + size * m + (speed * dt).abs() + 2.0;
            // Truncation floors the (non-negative) start; the end rounds up.
            let lo = (centre - half).max(0.0) as usize;
            let end = (centre + half).max(0.0);
            let hi = ((end as usize) + usize::from((end as usize as f32) < end)).min(len);
            let (lo, hi) = (lo.min(len), hi.max(lo.min(len)));
            // At least the window, shifted inside the frame at its edges.
            let need = win.min(len);
            if hi - lo >= need {
                (lo, hi - lo)
            } else if lo + need <= len {
                (lo, need)
            } else {
                (len - need, need)
            }
        };
        if !(p.x.is_finite() && p.y.is_finite()) {
            return whole;
        }
        let (x, width) = span(p.x, p.vx, p.width, window.0, frame.0);
        let (y, height) = span(p.y, p.vy, p.height, window.1, frame.1);
        Rect {
            x,
            y,
            width,
            height,
        }
    }

    /// Takes this frame's detection (or its absence) at `t_ms`; returns the new status.
    pub fn update(&mut self, t_ms: u64, seen: Option<Measurement>) -> Status {
        let Some(m) = seen.filter(|m| {
            m.x.is_finite() && m.y.is_finite() && m.width.is_finite() && m.height.is_finite()
        }) else {
            return self.miss(t_ms);
        };
        self.last_seen_x = Some(m.x);
        self.last_seen_ms = t_ms;
        self.misses = 0;
        match (self.status, self.predict(t_ms)) {
            (Status::Tentative | Status::Confirmed | Status::Coasting, Some(p))
                if self.near(&p, &m) =>
            {
                self.filter(t_ms, p, &m);
                self.hits = self.hits.saturating_add(1);
                if self.hits >= self.config.confirm as u32 {
                    self.status = Status::Confirmed;
                }
            }
            _ => {
                // A new object (or one found far from the prediction): start over.
                self.state = Some(Estimate {
                    x: m.x,
                    y: m.y,
                    vx: 0.0,
                    vy: 0.0,
                    width: m.width,
                    height: m.height,
                    angle: m.angle,
                });
                self.at_ms = t_ms;
                self.hits = 1;
                self.status = if self.config.confirm == 1 {
                    Status::Confirmed
                } else {
                    Status::Tentative
                };
            }
        }
        self.status
    }

    /// Whether `m` is the tracked object: within two sizes of the prediction.
    fn near(&self, p: &Estimate, m: &Measurement) -> bool {
        let reach = 2.0 * p.width.max(p.height).max(m.width).max(m.height) + 4.0;
        (m.x - p.x).abs() <= reach && (m.y - p.y).abs() <= reach
    }

    /// The α-β update of the prediction `p` with `m`.
    fn filter(&mut self, t_ms: u64, p: Estimate, m: &Measurement) {
        let (a, b) = (self.config.alpha, self.config.beta);
        let dt = t_ms.saturating_sub(self.at_ms) as f32 / 1000.0;
        let (rx, ry) = (m.x - p.x, m.y - p.y);
        let rate = |r: f32| if dt > 0.0 { b * r / dt } else { 0.0 };
        self.state = Some(Estimate {
            x: p.x + a * rx,
            y: p.y + a * ry,
            vx: p.vx + rate(rx),
            vy: p.vy + rate(ry),
            width: p.width + a * (m.width - p.width),
            height: p.height + a * (m.height - p.height),
            angle: p.angle + a * (m.angle - p.angle),
        });
        self.at_ms = t_ms;
    }

    fn miss(&mut self, t_ms: u64) -> Status {
        self.misses = self.misses.saturating_add(1);
        self.status = match self.status {
            Status::Searching => Status::Searching,
            Status::Lost => Status::Lost,
            Status::Tentative => {
                self.state = None;
                self.hits = 0;
                self.lost_at_ms = t_ms;
                if self.last_seen_x.is_some() {
                    Status::Lost
                } else {
                    Status::Searching
                }
            }
            Status::Confirmed | Status::Coasting => {
                if t_ms.saturating_sub(self.last_seen_ms) >= self.config.lost_ms as u64 {
                    self.state = None;
                    self.hits = 0;
                    self.lost_at_ms = t_ms;
                    Status::Lost
                } else {
                    Status::Coasting
                }
            }
        };
        self.status
    }
}
