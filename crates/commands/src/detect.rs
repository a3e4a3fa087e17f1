//! `homing detect`: one detection result per image file.

use crate::args::{DetectArgs, ModeArg};
use crate::error::CliError;
use crate::{annotate, load};
use homing_core::{
    mask, Band, Config, Detection, Detector, Error, FrameRef, Mask, MinCount, Mode, Rect, Schedule,
    SearchParams, Searcher, Span, Target,
};
use homing_robot::config::check_angles;
use homing_robot::target::{Masks, Shape};
use serde_json::json;
use std::path::Path;
use std::time::Instant;

/// Runs the detector on every image; a bad image is reported and skipped.
pub fn run(a: &DetectArgs) -> Result<(), CliError> {
    let k = load::kernel(a.median)?;
    let mask_img = a.mask.as_deref().map(load::gray).transpose()?;
    let target = match (&mask_img, &a.mask) {
        (Some(img), Some(path)) => {
            let frame = img.frame();
            let spans = vec![Span::default(); mask::spans_needed(&frame)];
            let mask = Mask::from_frame(&frame, spans)
                .map_err(|e| CliError::Usage(format!("--mask {}: {e}", path.display())))?;
            Target::Mask(mask)
        }
        _ => {
            let (width, height) = load::window(&a.window)?;
            Target::Box { width, height }
        }
    };
    let config = Config {
        median: k,
        bright: a.bright,
        min_count: a.min_count.map(MinCount::Pixels).unwrap_or_default(),
        mode: match a.mode {
            ModeArg::First => Mode::First,
            ModeArg::Best => Mode::Best,
        },
    };
    if let Some(dir) = &a.annotate {
        std::fs::create_dir_all(dir)
            .map_err(|e| CliError::Runtime(format!("{}: cannot create: {e}", dir.display())))?;
    }
    let mut finder = match &a.angles {
        None => Finder::Upright {
            config,
            target,
            slot: None,
        },
        Some(angles) => {
            check_angles(angles)
                .map_err(|e| CliError::Usage(format!("--angles: {}", e.problem)))?;
            if matches!(a.mode, ModeArg::First) {
                return Err(CliError::Usage(
                    "--mode first is the paper's upright rule: it takes no --angles".into(),
                ));
            }
            let shape = match (mask_img, target) {
                (Some(img), _) => Shape {
                    width: img.width,
                    height: img.height,
                    pixels: img.data,
                },
                (None, t) => {
                    let (w, h) = t.size();
                    Shape::solid(w, h)
                }
            };
            Finder::Tilted {
                shape,
                angles: angles.clone(),
                config,
            }
        }
    };
    let mut failed = 0;
    for path in &a.images {
        match one(a, path, &mut finder, config) {
            Ok(()) => {}
            Err(CliError::BrokenPipe) => return Err(CliError::BrokenPipe),
            // One image: its error is the one line.
            Err(e) if a.images.len() == 1 => return Err(e),
            Err(e) => {
                eprintln!("homing: {e}");
                failed += 1;
            }
        }
    }
    match failed {
        0 => Ok(()),
        n => Err(CliError::Runtime(format!(
            "{n} of {} images failed",
            a.images.len()
        ))),
    }
}

/// The detector over owned storage.
type Owned = Detector<Vec<u8>, Vec<u32>, Vec<Span>>;

/// The detector for a `width`×`height` image: `slot`'s if it was built for
/// that size, else a new one over the old one's storage.
fn detector<'d>(
    slot: &'d mut Option<Owned>,
    target: &Target<Vec<Span>>,
    config: Config,
    (width, height): (usize, usize),
) -> Result<&'d mut Owned, Error> {
    if let Some(d) = slot.take().filter(|d| d.max() == (width, height)) {
        return Ok(slot.insert(d));
    }
    let (mut binary, mut sums) = slot
        .take()
        .map(|d| {
            let (b, s, _) = d.into_storage();
            (b, s)
        })
        .unwrap_or_default();
    binary.resize(Detector::binary_len(width, height), 0);
    sums.resize(Detector::sums_len(width), 0);
    let d = Detector::new(binary, sums, (width, height), config, target.clone())?;
    Ok(slot.insert(d))
}

/// How `detect` finds the object in one image.
// One per run: the size of the larger variant does not matter.
#[allow(clippy::large_enum_variant)]
enum Finder {
    /// The paper's upright window, with its `first` rule: core's `Detector`.
    Upright {
        config: Config,
        target: Target<Vec<Span>>,
        slot: Option<Owned>,
    },
    /// The target at each of `angles`, the best of them: the robot's search.
    Tilted {
        shape: Shape,
        angles: Vec<i32>,
        config: Config,
    },
}

impl Finder {
    /// The object in `frame` and the angle it was found at, degrees.
    fn find(&mut self, frame: &FrameRef<'_>) -> Result<Option<(Detection, f32)>, Error> {
        let size = (frame.width(), frame.height());
        match self {
            Finder::Upright {
                config,
                target,
                slot,
            } => {
                let d = detector(slot, target, *config, size)?;
                Ok(d.detect(frame)?.map(|d| (d, 0.0)))
            }
            Finder::Tilted {
                shape,
                angles,
                config,
            } => {
                if shape.width > size.0 || shape.height > size.1 {
                    return Err(Error::WindowTooLarge {
                        window: (shape.width, shape.height),
                        frame: size,
                    });
                }
                let band = Band {
                    from: 0,
                    median: config.median,
                    scale: 1000,
                    min_fill: 0,
                };
                let masks = Masks::build(shape, &Schedule::new(&[band], 0)?, angles, size, false);
                let mut searcher = Searcher::new(
                    vec![0u8; Searcher::binary_len(size.0, size.1)],
                    vec![0u32; Searcher::integral_len(size.0, size.1)],
                    vec![0u32; Searcher::sums_len(size.0)],
                    size,
                )?;
                let params = SearchParams {
                    region: Rect {
                        x: 0,
                        y: 0,
                        width: size.0,
                        height: size.1,
                    },
                    median: config.median,
                    bright: config.bright,
                    min_count: config.min_count,
                };
                let found = searcher.search(frame, &params, masks.band(0))?;
                Ok(found.map(|f| (f.detection, masks.angles()[f.mask])))
            }
        }
    }
}

fn one(a: &DetectArgs, path: &Path, finder: &mut Finder, config: Config) -> Result<(), CliError> {
    let img = load::gray(path)?;
    let frame = img.frame();
    let in_file = |e: Error| CliError::Runtime(format!("{}: {e}", path.display()));
    let start = Instant::now();
    let result = finder.find(&frame).map_err(in_file)?;
    let time_us = start.elapsed().as_secs_f64() * 1e6;
    let found = result.map(|(d, _)| d);
    let angle = result.map_or(0.0, |(_, a)| a);
    if a.json {
        say!(
            "{}",
            json_line(path, found.as_ref(), angle, config.median, time_us)
        );
    } else {
        say!("{}", text_line(path, found.as_ref(), angle, time_us));
    }
    if let Some(dir) = &a.annotate {
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let out = dir.join(format!("{name}.png"));
        annotate::draw(&img, found.as_ref())
            .save(&out)
            .map_err(|e| CliError::Runtime(format!("{}: cannot write: {e}", out.display())))?;
    }
    Ok(())
}

fn json_line(
    path: &Path,
    d: Option<&Detection>,
    angle: f32,
    k: usize,
    time_us: f64,
) -> serde_json::Value {
    let time_us = (time_us * 10.0).round() / 10.0;
    match d {
        Some(d) => json!({
            "file": path.display().to_string(), "found": true,
            "x": d.window.x, "y": d.window.y, "width": d.window.width, "height": d.window.height,
            "angle": angle, "centroid_x": d.centroid_x, "centroid_y": d.centroid_y, "count": d.count,
            "median": k, "time_us": time_us,
        }),
        None => json!({
            "file": path.display().to_string(), "found": false,
            "x": null, "y": null, "width": null, "height": null, "angle": null,
            "centroid_x": null, "centroid_y": null, "count": null,
            "median": k, "time_us": time_us,
        }),
    }
}

fn text_line(path: &Path, d: Option<&Detection>, angle: f32, time_us: f64) -> String {
    let tilt = if angle == 0.0 {
        String::new()
    } else {
        format!(" at {angle:+.0}°")
    };
    match d {
        Some(d) => format!(
            "{}: object at ({}, {}) {}x{}{tilt}, centroid ({:.2}, {:.2}), {} bright pixels, {:.0} µs",
            path.display(),
            d.window.x,
            d.window.y,
            d.window.width,
            d.window.height,
            d.centroid_x,
            d.centroid_y,
            d.count,
            time_us
        ),
        None => format!("{}: no object, {:.0} µs", path.display(), time_us),
    }
}
