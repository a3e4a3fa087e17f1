//! One frame's processing: threshold → search (full frame, or around the
//! track's prediction with the angles near its last) → tracker → filter
//! schedule → pilot. All storage is made when the pipeline is built for a
//! frame size; [`Pipeline::process`] allocates nothing.

use std::sync::Arc;

use homing_core::decimate::{self, decimate};
use homing_core::levels::auto_bright;
use homing_core::{
    Decision, Detection, Estimate, Found, FrameMut, FrameRef, Measurement, MinCount, Pilot, Rect,
    Schedule, SearchParams, Searcher, Status, Tracker,
};

use crate::config::{Bright, RobotConfig};
use crate::target::{Masks, Shape};

/// The searcher over owned storage.
type OwnedSearcher = Searcher<Vec<u8>, Vec<u32>, Vec<u32>>;

/// What one frame's processing found and decided.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// The best window in this frame, if any beat its minimum.
    pub found: Option<Found>,
    /// The found mask's angle, degrees.
    pub angle: Option<f32>,
    /// The track after this frame.
    pub status: Status,
    /// The track's estimate (what steering used), if there is a track.
    pub track: Option<Estimate>,
    /// The pilot's decision.
    pub decision: Decision,
    /// The band of the filter schedule this frame was searched with.
    pub band: usize,
    /// That band's median size.
    pub median: usize,
    /// The bright threshold used.
    pub bright: u8,
    /// The part of the frame searched.
    pub region: Rect,
    /// The band's shrink factor: the region was searched at 1/factor size.
    pub factor: usize,
}

/// The per-frame processing for one frame size; see the module docs.
pub struct Pipeline {
    frame: (usize, usize),
    bright: Bright,
    min_count: Option<u32>,
    median: Option<usize>,
    near: usize,
    schedule: Schedule,
    masks: Arc<Masks>,
    searcher: OwnedSearcher,
    shrunk: Vec<u8>,
    tracker: Tracker,
    pilot: Pilot,
    band: usize,
}

/// Why a pipeline could not be built.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PipelineError {
    /// The frame is too small for the target window (frame and window, pixels).
    TargetTooLarge {
        /// The frame, (width, height).
        frame: (usize, usize),
        /// The target, (width, height).
        target: (usize, usize),
    },
    /// A core check failed.
    Core(homing_core::Error),
}

impl std::fmt::Display for PipelineError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PipelineError::TargetTooLarge { frame, target } => write!(
                f,
                "the target ({}x{}) is larger than the {}x{} frame: use a smaller [target] window or mask",
                target.0, target.1, frame.0, frame.1
            ),
            PipelineError::Core(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for PipelineError {}

impl From<homing_core::Error> for PipelineError {
    fn from(e: homing_core::Error) -> Self {
        PipelineError::Core(e)
    }
}

impl Pipeline {
    /// The pipeline for `frame` = (width, height) frames looking for `shape`
    /// (`None`: the configured window, or a square 1/16 of the frame width),
    /// with the schedule, tracker and pilot of `config`.
    pub fn new(
        config: &RobotConfig,
        shape: Option<&Shape>,
        frame: (usize, usize),
    ) -> Result<Self, PipelineError> {
        let (fw, fh) = frame;
        let default_shape;
        let shape = match shape {
            Some(s) => s,
            None => {
                let (w, h) = config
                    .window()
                    .unwrap_or((fw.div_ceil(16).max(1), fw.div_ceil(16).max(1)));
                default_shape = Shape::solid(w, h);
                &default_shape
            }
        };
        if shape.width > fw || shape.height > fh {
            return Err(PipelineError::TargetTooLarge {
                frame,
                target: (shape.width, shape.height),
            });
        }
        let bands = config.bands();
        let schedule = if bands.is_empty() {
            Schedule::derived(frame, (shape.width, shape.height))
        } else {
            Schedule::new(&bands, config.detect.hysteresis)?
        };
        let masks = Masks::build(shape, &schedule, &config.target.angles, frame, true);
        let searcher = Searcher::new(
            vec![0u8; Searcher::binary_len(fw, fh)],
            vec![0u32; Searcher::integral_len(fw, fh)],
            vec![0u32; Searcher::sums_len(fw)],
            frame,
        )?;
        Ok(Pipeline {
            frame,
            bright: config.detect.bright,
            min_count: None,
            median: None,
            near: config.target.near,
            schedule,
            masks: Arc::new(masks),
            searcher,
            shrunk: vec![0u8; (fw / 2).max(1) * (fh / 2).max(1)],
            tracker: Tracker::new(config.track_config())?,
            pilot: Pilot {
                steer: config.steer(),
                search: config.search(),
                search_ms: config.track.search_ms,
            },
            band: 0,
        })
    }

    /// Forgets the track: the next frame is searched whole, from the first band.
    pub fn reset(&mut self) -> Result<(), homing_core::Error> {
        self.tracker = Tracker::new(self.tracker.config())?;
        self.band = 0;
        Ok(())
    }

    /// Uses `pixels` as every band's minimum count instead of its fill fraction.
    pub fn with_min_count(mut self, pixels: Option<u32>) -> Self {
        self.min_count = pixels;
        self
    }

    /// Uses `k` as every band's median size.
    pub fn with_median(mut self, k: Option<usize>) -> Self {
        self.median = k;
        self
    }

    /// The frame size this pipeline was built for.
    pub fn frame(&self) -> (usize, usize) {
        self.frame
    }

    /// The filter schedule in use.
    pub fn schedule(&self) -> &Schedule {
        &self.schedule
    }

    /// The masks, per band and angle.
    pub fn masks(&self) -> &Arc<Masks> {
        &self.masks
    }

    /// The binary image of the region searched last (1 = object).
    pub fn binary(&self) -> (FrameRef<'_>, Rect) {
        (self.searcher.binary(), self.searcher.region())
    }

    /// Processes one gray frame taken at `t_ms`; the frame must be the
    /// pipeline's size.
    pub fn process(
        &mut self,
        gray: &FrameRef<'_>,
        t_ms: u64,
    ) -> Result<Outcome, homing_core::Error> {
        if (gray.width(), gray.height()) != self.frame {
            return Err(homing_core::Error::SizeMismatch {
                src: (gray.width(), gray.height()),
                dst: self.frame,
            });
        }
        let bright = match self.bright {
            Bright::Auto => auto_bright(gray),
            Bright::Level(b) => b,
        };
        let band = self.schedule.band(self.band);
        let median = self.median.unwrap_or(band.median);
        let window = self.masks.window(self.band);
        let region = self.tracker.region(t_ms, window, self.frame);
        let all = self.masks.band(self.band);
        let tracking = region.width < self.frame.0 || region.height < self.frame.1;
        let (lo, hi) = match self.tracker.estimate() {
            Some(e) if tracking => {
                let i = self.masks.nearest(e.angle);
                (
                    i.saturating_sub(self.near),
                    (i + self.near).min(all.len() - 1),
                )
            }
            _ => (0, all.len() - 1),
        };
        let f = self.masks.factor(self.band);
        let (shrunk, region_used) = shrink(&mut self.shrunk, self.frame, gray, region, f)?;
        let params = SearchParams {
            region: Rect {
                x: 0,
                y: 0,
                width: shrunk.width(),
                height: shrunk.height(),
            },
            median: odd_at_least_1(median / f),
            bright,
            min_count: match self.min_count {
                Some(n) => MinCount::Pixels(n / (f * f) as u32),
                None => MinCount::Fraction(band.min_fill),
            },
        };
        let found = match f {
            1 => self
                .searcher
                .search(gray, &SearchParams { region, ..params }, &all[lo..=hi])?,
            _ => self.searcher.search(&shrunk, &params, &all[lo..=hi])?,
        }
        .map(|found| Found {
            mask: lo + found.mask,
            detection: match f {
                1 => found.detection,
                _ => enlarge(found.detection, region_used, f),
            },
        });
        let angle = found.map(|f| self.masks.angles()[f.mask]);
        let measurement = found.map(|f| Measurement {
            x: f.detection.centroid_x,
            y: f.detection.centroid_y,
            width: f.detection.bbox.width as f32,
            height: f.detection.bbox.height as f32,
            angle: angle.unwrap_or(0.0),
        });
        let status = self.tracker.update(t_ms, measurement);
        let searched = self.band;
        self.band = match (status, self.tracker.estimate()) {
            (Status::Tentative | Status::Confirmed | Status::Coasting, Some(e)) => {
                let size = e.width.max(e.height) * 1000.0 / self.frame.0 as f32;
                self.schedule
                    .select(self.band, size.clamp(0.0, u16::MAX as f32) as u16)
            }
            _ => 0,
        };
        let decision = self.pilot.decide(&self.tracker, t_ms, self.frame.0);
        Ok(Outcome {
            found,
            angle,
            status,
            track: self.tracker.estimate(),
            decision,
            band: searched,
            median,
            bright,
            region,
            factor: f,
        })
    }
}

/// `region` of `gray` shrunk by `f` into `buf` (`f` = 1:
/// an empty view, the region is searched in place), and the region of the
/// full frame the shrunk frame covers (whole blocks only).
fn shrink<'b>(
    buf: &'b mut [u8],
    frame: (usize, usize),
    gray: &FrameRef<'_>,
    region: Rect,
    f: usize,
) -> Result<(FrameRef<'b>, Rect), homing_core::Error> {
    if f == 1 {
        return Ok((FrameRef::packed(&buf[..1], 1, 1)?, region));
    }
    let x = region.x / f * f;
    let y = region.y / f * f;
    let width = ((region.x + region.width - x) / f * f).max(f.min(frame.0 / f * f));
    let height = ((region.y + region.height - y) / f * f).max(f.min(frame.1 / f * f));
    let covered = Rect {
        x: x.min(frame.0 - width),
        y: y.min(frame.1 - height),
        width,
        height,
    };
    let (w, h) = decimate::size(covered, f);
    let mut out = FrameMut::packed(&mut buf[..w * h], w, h)?;
    decimate(gray, covered, f, &mut out)?;
    Ok((FrameRef::packed(&buf[..w * h], w, h)?, covered))
}

/// The largest odd number not above `k`, 1 at least.
fn odd_at_least_1(k: usize) -> usize {
    if k <= 1 {
        1
    } else {
        (k - 1) | 1
    }
}

/// A detection in a frame shrunk by `f` from `covered`, in full-frame pixels.
fn enlarge(d: Detection, covered: Rect, f: usize) -> Detection {
    let rect = |r: Rect| Rect {
        x: covered.x + r.x * f,
        y: covered.y + r.y * f,
        width: r.width * f,
        height: r.height * f,
    };
    // A shrunk pixel's centre is the centre of its block.
    let at = |c: f32, origin: usize| origin as f32 + (c + 0.5) * f as f32 - 0.5;
    Detection {
        window: rect(d.window),
        bbox: rect(d.bbox),
        centroid_x: at(d.centroid_x, covered.x),
        centroid_y: at(d.centroid_y, covered.y),
        count: d.count,
    }
}
