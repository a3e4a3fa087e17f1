//! `homing detect`: one detection result per image file.

use crate::args::{DetectArgs, ModeArg};
use crate::error::CliError;
use crate::{annotate, load};
use homing_core::{mask, Config, Detection, Detector, Error, Mask, MinCount, Mode, Span, Target};
use serde_json::json;
use std::path::Path;
use std::time::Instant;

/// Runs the detector on every image; a bad image is reported and skipped.
pub fn run(a: &DetectArgs) -> Result<(), CliError> {
    let k = load::kernel(a.median)?;
    let target = match &a.mask {
        Some(path) => {
            let img = load::gray(path)?;
            let frame = img.frame();
            let spans = vec![Span::default(); mask::spans_needed(&frame)];
            let mask = Mask::from_frame(&frame, spans)
                .map_err(|e| CliError::Usage(format!("--mask {}: {e}", path.display())))?;
            Target::Mask(mask)
        }
        None => {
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
    let mut slot = None;
    let mut failed = 0;
    for path in &a.images {
        match one(a, path, config, &target, &mut slot) {
            Ok(()) => {}
            Err(CliError::BrokenPipe) => return Err(CliError::BrokenPipe),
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

fn one(
    a: &DetectArgs,
    path: &Path,
    config: Config,
    target: &Target<Vec<Span>>,
    slot: &mut Option<Owned>,
) -> Result<(), CliError> {
    let img = load::gray(path)?;
    let frame = img.frame();
    let in_file = |e: Error| CliError::Runtime(format!("{}: {e}", path.display()));
    let detector = detector(slot, target, config, (img.width, img.height)).map_err(in_file)?;
    let start = Instant::now();
    let found = detector.detect(&frame).map_err(in_file)?;
    let time_us = start.elapsed().as_secs_f64() * 1e6;
    if a.json {
        say!(
            "{}",
            json_line(path, found.as_ref(), config.median, time_us)
        );
    } else {
        say!("{}", text_line(path, found.as_ref(), time_us));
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

fn json_line(path: &Path, d: Option<&Detection>, k: usize, time_us: f64) -> serde_json::Value {
    let time_us = (time_us * 10.0).round() / 10.0;
    match d {
        Some(d) => json!({
            "file": path.display().to_string(), "found": true,
            "x": d.window.x, "y": d.window.y, "width": d.window.width, "height": d.window.height,
            "centroid_x": d.centroid_x, "centroid_y": d.centroid_y, "count": d.count,
            "median": k, "time_us": time_us,
        }),
        None => json!({
            "file": path.display().to_string(), "found": false,
            "x": null, "y": null, "width": null, "height": null,
            "centroid_x": null, "centroid_y": null, "count": null,
            "median": k, "time_us": time_us,
        }),
    }
}

fn text_line(path: &Path, d: Option<&Detection>, time_us: f64) -> String {
    match d {
        Some(d) => format!(
            "{}: object at ({}, {}) {}x{}, centroid ({:.2}, {:.2}), {} bright pixels, {:.0} µs",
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
