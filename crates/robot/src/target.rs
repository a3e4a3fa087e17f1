//! The object's masks, built once at start: the target's shape (a box or a
//! mask image) at every band's scale and every angle, span-encoded.
//!
//! All angles of one band share one window size (the largest rotated
//! bounding box, cut to the frame), so the masks are centred alike and the
//! window's centre is the same point at every angle.

use std::path::Path;

use homing_core::{mask, FrameRef, Mask, Schedule, Span};

use crate::config::ConfigError;

/// A gray shape: pixels ≥ 128 are the object.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Shape {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width * height` levels, row-major.
    pub pixels: Vec<u8>,
}

impl Shape {
    /// A solid `width`×`height` box.
    pub fn solid(width: usize, height: usize) -> Self {
        Shape {
            width,
            height,
            pixels: vec![255; width * height],
        }
    }

    /// Reads a mask image file (any format the `image` crate reads; colour is made gray).
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let name = path.display().to_string();
        // Read whole, then decoded from memory as `from_bytes` does: one
        // instance of the `image` crate's readers in the robot binary, not
        // a second one for files (24 KB on armv7).
        let bytes =
            std::fs::read(path).map_err(|e| ConfigError::new("mask", format!("{name}: {e}")))?;
        Shape::decode(image::load_from_memory(&bytes), &name)
    }

    /// Decodes a mask image held in memory; `name` is for messages.
    pub fn from_bytes(bytes: &[u8], name: &str) -> Result<Self, ConfigError> {
        Shape::decode(image::load_from_memory(bytes), name)
    }

    fn decode(
        img: image::ImageResult<image::DynamicImage>,
        name: &str,
    ) -> Result<Self, ConfigError> {
        let img = img.map_err(|e| ConfigError::new("mask", format!("{name}: {e}")))?;
        let g = img.into_luma8();
        let shape = Shape {
            width: g.width() as usize,
            height: g.height() as usize,
            pixels: g.into_raw(),
        };
        if !shape.pixels.iter().any(|&p| p >= mask::MASK_ON) {
            return Err(ConfigError::new(
                "mask",
                format!("{name}: no pixel is 128 or brighter, so the mask is empty"),
            ));
        }
        Ok(shape)
    }

    /// Whether the shape has a set pixel at (`x`, `y`); false outside it.
    fn set(&self, x: isize, y: isize) -> bool {
        x >= 0
            && y >= 0
            && (x as usize) < self.width
            && (y as usize) < self.height
            && self.pixels[y as usize * self.width + x as usize] >= mask::MASK_ON
    }
}

/// Every band's masks, one per angle, angles in the given order, each band
/// at its shrink factor (see [`factor`]).
#[derive(Debug)]
pub struct Masks {
    angles: Vec<f32>,
    bands: Vec<Vec<Mask<Vec<Span>>>>,
    factors: Vec<usize>,
}

/// The shrink factor for a band whose objects are at least `smallest`
/// pixels across: 1 below 64 pixels, 2 below 128, 4 above, so an object is
/// searched for at 32 pixels across or more.
pub fn factor(smallest: f32) -> usize {
    if smallest < 64.0 {
        1
    } else if smallest < 128.0 {
        2
    } else {
        4
    }
}

impl Masks {
    /// Builds `shape` at each band of `schedule` (scale ‰ of the shape's size)
    /// at each of `angles` (degrees counter-clockwise), for a `frame` =
    /// (width, height) frame, each band shrunk by [`factor`] of its smallest
    /// object (`decimate: false` keeps every band at full size). A band
    /// whose masks would be empty gets the smallest non-empty ones (a
    /// single pixel at worst).
    pub fn build(
        shape: &Shape,
        schedule: &Schedule,
        angles: &[i32],
        frame: (usize, usize),
        decimate: bool,
    ) -> Self {
        let factors: Vec<usize> = schedule
            .bands()
            .iter()
            .map(|band| match decimate {
                true => factor(band.from as f32 * frame.0 as f32 / 1000.0),
                false => 1,
            })
            .collect();
        let bands = schedule
            .bands()
            .iter()
            .zip(&factors)
            .map(|(band, &f)| {
                let scale = band.scale as f32 / 1000.0 / f as f32;
                let window = window(shape, scale, angles, (frame.0 / f, frame.1 / f));
                angles
                    .iter()
                    .map(|&a| rotated(shape, scale, a as f32, window))
                    .collect()
            })
            .collect();
        Masks {
            angles: angles.iter().map(|&a| a as f32).collect(),
            bands,
            factors,
        }
    }

    /// Band `band`'s shrink factor.
    pub fn factor(&self, band: usize) -> usize {
        self.factors[band.min(self.factors.len() - 1)]
    }

    /// The angles, degrees.
    pub fn angles(&self) -> &[f32] {
        &self.angles
    }

    /// Band `band`'s masks, one per angle (the last band past the end).
    pub fn band(&self, band: usize) -> &[Mask<Vec<Span>>] {
        &self.bands[band.min(self.bands.len() - 1)]
    }

    /// Band `band`'s window size, (width, height) pixels of the full frame.
    pub fn window(&self, band: usize) -> (usize, usize) {
        let m = &self.band(band)[0];
        let f = self.factor(band);
        (m.width() * f, m.height() * f)
    }

    /// The index of the angle nearest to `angle` degrees.
    pub fn nearest(&self, angle: f32) -> usize {
        let mut best = 0;
        for (i, a) in self.angles.iter().enumerate() {
            if (a - angle).abs() < (self.angles[best] - angle).abs() {
                best = i;
            }
        }
        best
    }
}

/// The window of one band: the largest rotated bounding box of the scaled
/// shape over `angles`, at least 1×1, at most the frame.
fn window(shape: &Shape, scale: f32, angles: &[i32], frame: (usize, usize)) -> (usize, usize) {
    let (w, h) = (shape.width as f32 * scale, shape.height as f32 * scale);
    let (mut ww, mut wh) = (1usize, 1usize);
    for &a in angles {
        let (s, c) = (a as f32).to_radians().sin_cos();
        let bw = (w * c.abs() + h * s.abs()).round() as usize;
        let bh = (w * s.abs() + h * c.abs()).round() as usize;
        ww = ww.max(bw);
        wh = wh.max(bh);
    }
    (ww.min(frame.0).max(1), wh.min(frame.1).max(1))
}

/// `shape` scaled by `scale` and turned `angle` degrees counter-clockwise
/// (as seen in the image, rows going down), centred in a `window`, sampled
/// at pixel centres from the nearest source pixel.
fn rotated(shape: &Shape, scale: f32, angle: f32, window: (usize, usize)) -> Mask<Vec<Span>> {
    let (ww, wh) = window;
    let (s, c) = angle.to_radians().sin_cos();
    let (cx, cy) = (ww as f32 / 2.0, wh as f32 / 2.0);
    let (sx, sy) = (shape.width as f32 / 2.0, shape.height as f32 / 2.0);
    let mut pixels = vec![0u8; ww * wh];
    for y in 0..wh {
        for x in 0..ww {
            let (dx, dy) = (x as f32 + 0.5 - cx, y as f32 + 0.5 - cy);
            // Counter-clockwise on screen is clockwise in row-down coordinates:
            // undo it by turning the other way, then unscale.
            let u = (c * dx - s * dy) / scale + sx;
            let v = (s * dx + c * dy) / scale + sy;
            if shape.set(u.floor() as isize, v.floor() as isize) {
                pixels[y * ww + x] = 255;
            }
        }
    }
    if !pixels.iter().any(|&p| p >= mask::MASK_ON) {
        pixels[(wh / 2) * ww + ww / 2] = 255;
    }
    let frame = FrameRef::packed(&pixels, ww, wh).expect("the window has ww * wh pixels");
    let spans = vec![Span::default(); mask::spans_needed(&frame)];
    Mask::from_frame(&frame, spans).expect("the mask has a set pixel and room for its spans")
}
