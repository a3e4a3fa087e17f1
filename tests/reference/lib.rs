//! Naive, obviously-correct reference implementations of the core routines and
//! the generator of random test images, shared by the integration tests and the benches.
//! Everything here is slow on purpose: it follows the definitions literally.

/// A packed gray image owned by the tests.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Gray {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width * height` bytes, row-major.
    pub data: Vec<u8>,
}

impl Gray {
    /// Pixel (x, y) with both coordinates clamped into the image.
    pub fn clamped(&self, x: isize, y: isize) -> u8 {
        let x = x.clamp(0, self.width as isize - 1) as usize;
        let y = y.clamp(0, self.height as isize - 1) as usize;
        self.data[y * self.width + x]
    }

    /// A copy of the image with rows `stride` bytes apart, padding filled with `fill`.
    pub fn strided(&self, stride: usize, fill: u8) -> Vec<u8> {
        let mut out = vec![fill; stride * self.height];
        for y in 0..self.height {
            out[y * stride..y * stride + self.width]
                .copy_from_slice(&self.data[y * self.width..(y + 1) * self.width]);
        }
        out
    }
}

/// Median of the clamped k×k window at every pixel: sort the window, take the middle.
pub fn median(img: &Gray, k: usize) -> Gray {
    let r = (k / 2) as isize;
    let mut data = Vec::with_capacity(img.data.len());
    let mut window = Vec::with_capacity(k * k);
    for y in 0..img.height as isize {
        for x in 0..img.width as isize {
            window.clear();
            for dy in -r..=r {
                for dx in -r..=r {
                    window.push(img.clamped(x + dx, y + dy));
                }
            }
            window.sort_unstable();
            data.push(window[window.len() / 2]);
        }
    }
    Gray {
        width: img.width,
        height: img.height,
        data,
    }
}

/// `255 - x` at every pixel.
pub fn negate(img: &Gray) -> Gray {
    Gray {
        data: img.data.iter().map(|v| 255 - v).collect(),
        ..img.clone()
    }
}

/// 1 where the pixel is `>= t`, else 0.
pub fn threshold(img: &Gray, t: u8) -> Gray {
    Gray {
        data: img.data.iter().map(|&v| u8::from(v >= t)).collect(),
        ..img.clone()
    }
}

/// What the brute-force scan found.
#[derive(Debug, Clone, PartialEq)]
pub struct Found {
    /// Window top-left column.
    pub x: usize,
    /// Window top-left row.
    pub y: usize,
    /// Bright pixels under the mask.
    pub count: u32,
    /// Mean column of those pixels.
    pub centroid_x: f64,
    /// Mean row of those pixels.
    pub centroid_y: f64,
    /// (x_min, y_min, x_max, y_max) of those pixels, inclusive.
    pub bbox: (usize, usize, usize, usize),
}

/// Brute-force scan: count `>= bright` pixels under `mask` (mw×mh, true = set) at
/// every position in raster order; `first` stops at the first count above
/// `min_count`, otherwise the highest count wins (ties: first).
pub fn scan(
    img: &Gray,
    bright: u8,
    mask: &[bool],
    mw: usize,
    mh: usize,
    min_count: u32,
    first: bool,
) -> Option<Found> {
    let mut best: Option<Found> = None;
    for y in 0..=img.height - mh {
        for x in 0..=img.width - mw {
            let mut pts = Vec::new();
            for my in 0..mh {
                for mx in 0..mw {
                    if mask[my * mw + mx] && img.data[(y + my) * img.width + x + mx] >= bright {
                        pts.push((x + mx, y + my));
                    }
                }
            }
            let count = pts.len() as u32;
            let beats = best.as_ref().map_or(min_count, |b| b.count);
            if count > beats {
                let n = count as f64;
                best = Some(Found {
                    x,
                    y,
                    count,
                    centroid_x: pts.iter().map(|p| p.0 as f64).sum::<f64>() / n,
                    centroid_y: pts.iter().map(|p| p.1 as f64).sum::<f64>() / n,
                    bbox: (
                        pts.iter().map(|p| p.0).min().unwrap(),
                        pts.iter().map(|p| p.1).min().unwrap(),
                        pts.iter().map(|p| p.0).max().unwrap(),
                        pts.iter().map(|p| p.1).max().unwrap(),
                    ),
                });
                if first {
                    return best;
                }
            }
        }
    }
    best
}

/// One mask for [`search`]: its pixels (`width`×`height`, true = set) and the
/// count a window must exceed.
pub struct MaskBits {
    /// Set pixels, row-major.
    pub bits: Vec<bool>,
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// A count must exceed this.
    pub min_count: u32,
}

/// Brute-force multi-mask search of `region` (x, y, w, h) of the binary image
/// `binary` (1 = bright): every mask at every position in raster order, the
/// masks in order at each position; the highest count over its mask's
/// minimum wins, ties going to the first. Returns the mask index and the
/// detection in frame coordinates.
pub fn search(
    binary: &Gray,
    region: (usize, usize, usize, usize),
    masks: &[MaskBits],
) -> Option<(usize, Found)> {
    let (rx, ry, rw, rh) = region;
    let crop = Gray {
        width: rw,
        height: rh,
        data: (0..rh)
            .flat_map(|y| {
                binary.data[(ry + y) * binary.width + rx..(ry + y) * binary.width + rx + rw]
                    .to_vec()
            })
            .collect(),
    };
    let mut best: Option<(usize, Found)> = None;
    for y in 0..rh {
        for x in 0..rw {
            for (m, mask) in masks.iter().enumerate() {
                if x + mask.width > rw || y + mask.height > rh {
                    continue;
                }
                let at = Gray {
                    width: mask.width,
                    height: mask.height,
                    data: (0..mask.height)
                        .flat_map(|my| {
                            crop.data[(y + my) * rw + x..(y + my) * rw + x + mask.width].to_vec()
                        })
                        .collect(),
                };
                let Some(f) = scan(
                    &at,
                    1,
                    &mask.bits,
                    mask.width,
                    mask.height,
                    mask.min_count,
                    true,
                ) else {
                    continue;
                };
                if best.as_ref().is_none_or(|(_, b)| f.count > b.count) {
                    let (bx0, by0, bx1, by1) = f.bbox;
                    let found = Found {
                        x: rx + x,
                        y: ry + y,
                        count: f.count,
                        centroid_x: f.centroid_x + (rx + x) as f64,
                        centroid_y: f.centroid_y + (ry + y) as f64,
                        bbox: (bx0 + rx + x, by0 + ry + y, bx1 + rx + x, by1 + ry + y),
                    };
                    best = Some((m, found));
                }
            }
        }
    }
    best
}

/// `region` (x, y, w, h) of `img` shrunk by `factor`: each pixel the mean,
/// rounded half up, of its factor × factor block (partial blocks dropped).
pub fn decimate(img: &Gray, region: (usize, usize, usize, usize), factor: usize) -> Gray {
    let (rx, ry, rw, rh) = region;
    let (w, h) = (rw / factor, rh / factor);
    let cells = (factor * factor) as u32;
    let mut data = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let mut sum = 0u32;
            for dy in 0..factor {
                for dx in 0..factor {
                    sum +=
                        img.data[(ry + y * factor + dy) * img.width + rx + x * factor + dx] as u32;
                }
            }
            data.push(((sum + cells / 2) / cells) as u8);
        }
    }
    Gray {
        width: w,
        height: h,
        data,
    }
}

/// The deterministic generator the test images are made with.
pub use homing_capture::synthetic::Rng;

/// The drive command for a centroid `cx_64ths / 64` and a bbox `bbox_width` wide in a
/// frame `width` wide, in exact integer arithmetic: stop when lost or arrived, else
/// compare the centroid's distance from the centre with the bands (‰ of the width).
pub fn steer(
    found: Option<(i64, usize)>,
    width: usize,
    dead_band: u16,
    spin_band: u16,
    arrive_width: u16,
) -> homing_core::Command {
    use homing_core::Command;
    let Some((cx_64ths, bbox_width)) = found else {
        return Command::Stop;
    };
    let width = width as i128;
    if bbox_width as i128 * 1000 >= arrive_width as i128 * width {
        return Command::Stop;
    }
    // Distance from the centre (width - 1) / 2, in 1/128 pixel.
    let twice = 2 * cx_64ths as i128 - 64 * (width - 1);
    let inside = |band: u16| twice.abs() * 1000 <= band as i128 * 2 * 64 * width;
    match (inside(dead_band), inside(spin_band), twice < 0) {
        (true, _, _) => Command::Forward,
        (false, true, true) => Command::TurnLeft,
        (false, true, false) => Command::TurnRight,
        (false, false, true) => Command::SpinLeft,
        (false, false, false) => Command::SpinRight,
    }
}
