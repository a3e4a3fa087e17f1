//! `homing detect`: one detection result per image file.

use crate::args::{DetectArgs, ModeArg};
use crate::error::CliError;
use crate::{annotate, load};
use homing_core::{Config, Detection, Detector, Frame, Mask, Mode, Span, Target};
use serde_json::json;
use std::path::Path;
use std::time::Instant;

/// Runs the detector on every image; a bad image is reported and skipped.
pub fn run(a: &DetectArgs) -> Result<(), CliError> {
    let k = load::kernel(a.median)?;
    let mask_img = a.mask.as_deref().map(load::gray).transpose()?;
    let mut spans = Vec::new();
    let mask = match &mask_img {
        Some(m) => {
            let frame = m.frame();
            spans.resize(Mask::spans_needed(&frame), Span::default());
            let mask = Mask::from_frame(&frame, &mut spans).map_err(|e| {
                CliError::Usage(format!(
                    "--mask {}: {e}",
                    a.mask.as_deref().unwrap_or(Path::new("")).display()
                ))
            })?;
            Some(mask)
        }
        None => None,
    };
    let target = match &mask {
        Some(m) => Target::Mask(m),
        None => {
            let (width, height) = load::window(&a.window)?;
            Target::Box { width, height }
        }
    };
    let area = match &target {
        Target::Box { width, height } => (width * height) as u32,
        Target::Mask(m) => m.area(),
    };
    let config = Config {
        median: k,
        bright: a.bright,
        min_count: a.min_count.unwrap_or(area / 2),
        mode: match a.mode {
            ModeArg::First => Mode::First,
            ModeArg::Best => Mode::Best,
        },
    };
    if let Some(dir) = &a.annotate {
        std::fs::create_dir_all(dir)
            .map_err(|e| CliError::Runtime(format!("{}: cannot create: {e}", dir.display())))?;
    }
    let mut storage = Storage::default();
    let mut failed = 0;
    for path in &a.images {
        match one(a, path, &config, &target, &mut storage) {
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

/// Detector storage, grown to the largest image seen so far.
#[derive(Default)]
struct Storage {
    binary: Vec<u8>,
    sums: Vec<u32>,
    size: (usize, usize),
}

impl Storage {
    fn detector(&mut self, width: usize, height: usize) -> Result<Detector<'_>, CliError> {
        let (w, h) = (self.size.0.max(width), self.size.1.max(height));
        self.binary.resize(Detector::binary_len(w, h), 0);
        self.sums.resize(Detector::sums_len(w), 0);
        self.size = (w, h);
        Detector::new(&mut self.binary, &mut self.sums, w, h)
            .map_err(|e| CliError::Runtime(e.to_string()))
    }
}

fn one(
    a: &DetectArgs,
    path: &Path,
    config: &Config,
    target: &Target<'_>,
    storage: &mut Storage,
) -> Result<(), CliError> {
    let img = load::gray(path)?;
    let frame: Frame<'_> = img.frame();
    let mut detector = storage.detector(img.width, img.height)?;
    let start = Instant::now();
    let found = detector
        .detect(&frame, config, target)
        .map_err(|e| CliError::Runtime(format!("{}: {e}", path.display())))?;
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
