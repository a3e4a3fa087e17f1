//! `homing bench`: the median time of each pipeline stage on this machine.

use crate::args::BenchArgs;
use crate::error::CliError;
use crate::load;
use homing_capture::synthetic::Scene;
use homing_core::{
    majority, median, negate, scan, to_gray, Config, Detector, FrameMut, FrameRef, MinCount, Mode,
    PackedFrame, PixelFormat, Scan, Target, TargetRef,
};
use serde_json::json;
use std::hint::black_box;
use std::time::Instant;

/// The object window every scan and detect stage uses.
const WINDOW: TargetRef<'static> = Target::Box {
    width: 41,
    height: 41,
};

/// Times every stage and prints a table (or JSON Lines).
pub fn run(a: &BenchArgs) -> Result<(), CliError> {
    let ks = a
        .median
        .iter()
        .map(|&k| load::kernel(k))
        .collect::<Result<Vec<_>, _>>()?;
    if a.reps == 0 {
        return Err(CliError::Usage("--reps must be at least 1".into()));
    }
    let (w, h, gray) = match &a.input {
        Some(p) => {
            let img = load::gray(p)?;
            (img.width, img.height, img.data)
        }
        None => {
            if a.width < 41 || a.height < 41 {
                return Err(CliError::Usage(
                    "--width and --height must be at least 41".into(),
                ));
            }
            let mut data = vec![0u8; a.width * a.height];
            let mut f = FrameMut::packed(&mut data, a.width, a.height).map_err(rt)?;
            Scene {
                object_x: a.width as f32 * 0.6,
                object_y: a.height as f32 * 0.55,
                ..Scene::default()
            }
            .render(&mut f);
            if let Some(p) = &a.save_scene {
                load::save_gray(p, a.width, a.height, &data)?;
            }
            (a.width, a.height, data)
        }
    };
    if w < 41 || h < 41 {
        return Err(CliError::Usage(format!(
            "the bench image is {w}x{h}; it must be at least 41x41"
        )));
    }
    let frame = FrameRef::packed(&gray, w, h).map_err(rt)?;
    let rgb: Vec<u8> = gray.iter().flat_map(|&v| [v, v, v]).collect();
    let rgb_frame = PackedFrame::new(&rgb, w, h, 3 * w, PixelFormat::Rgb24).map_err(rt)?;
    let mut out = vec![0u8; w * h];
    let mut sums = vec![0u32; Detector::sums_len(w)];
    let mut report = Report {
        json: a.json,
        width: w,
        height: h,
    };
    if !a.json {
        say!(
            "{w}x{h}, {} repetitions per stage, median time; median on {}",
            a.reps,
            homing_core::median::instruction_set()
        );
        say!("{:<8} {:>4} {:>12} {:>10}", "stage", "k", "µs", "fps");
    }

    let t = time(a.reps, || {
        to_gray(&rgb_frame, &mut packed(&mut out, w, h)).map_err(rt)
    })?;
    report.line("gray", None, t)?;
    let t = time(a.reps, || {
        negate(&frame, &mut packed(&mut out, w, h)).map_err(rt)
    })?;
    report.line("negate", None, t)?;
    for &k in &ks {
        let mut scratch = vec![0u8; homing_core::median::scratch_len(w, k)];
        let t = time(a.reps, || {
            median(&frame, &mut packed(&mut out, w, h), k, &mut scratch).map_err(rt)
        })?;
        report.line("median", Some(k), t)?;
    }
    majority(
        &frame,
        &mut packed(&mut out, w, h),
        ks.first().copied().unwrap_or(5),
        160,
        &mut sums,
    )
    .map_err(rt)?;
    let bin = FrameRef::packed(&out, w, h).map_err(rt)?;
    let t = time(a.reps, || {
        let params = Scan {
            bright: 1,
            target: WINDOW,
            min_count: 0,
            mode: Mode::Best,
        };
        scan(&bin, &params, &mut sums)
            .map(black_box)
            .map(drop)
            .map_err(rt)
    })?;
    report.line("scan", None, t)?;
    let mut gray_out = vec![0u8; w * h];
    let mut binary = vec![0u8; Detector::binary_len(w, h)];
    for &k in &ks {
        let config = Config {
            median: k,
            min_count: MinCount::Pixels(0),
            ..Config::default()
        };
        let mut detector =
            Detector::new(&mut binary, &mut sums, (w, h), config, WINDOW).map_err(rt)?;
        let t = time(a.reps, || {
            detector.detect(&frame).map(black_box).map(drop).map_err(rt)
        })?;
        report.line("detect", Some(k), t)?;
        let t = time(a.reps, || {
            to_gray(&rgb_frame, &mut packed(&mut gray_out, w, h)).map_err(rt)?;
            let g = FrameRef::packed(&gray_out, w, h).map_err(rt)?;
            detector.detect(&g).map(black_box).map(drop).map_err(rt)
        })?;
        report.line("frame", Some(k), t)?;
    }
    Ok(())
}

fn rt(e: homing_core::Error) -> CliError {
    CliError::Runtime(e.to_string())
}

fn packed(buf: &mut [u8], w: usize, h: usize) -> FrameMut<'_> {
    FrameMut::packed(buf, w, h).expect("bench buffers are allocated for w x h")
}

/// Runs `f` `reps` times and returns the median duration in µs.
fn time(reps: usize, mut f: impl FnMut() -> Result<(), CliError>) -> Result<f64, CliError> {
    f()?;
    let mut samples = Vec::with_capacity(reps);
    for _ in 0..reps {
        let start = Instant::now();
        f()?;
        samples.push(start.elapsed().as_secs_f64() * 1e6);
    }
    samples.sort_by(f64::total_cmp);
    Ok(samples[reps / 2])
}

struct Report {
    json: bool,
    width: usize,
    height: usize,
}

impl Report {
    fn line(&mut self, stage: &str, k: Option<usize>, us: f64) -> Result<(), CliError> {
        let fps = if us > 0.0 { 1e6 / us } else { f64::INFINITY };
        if self.json {
            let mut v = json!({"stage": stage, "width": self.width, "height": self.height,
                "median_us": (us * 10.0).round() / 10.0, "fps": (fps * 10.0).round() / 10.0});
            if let Some(k) = k {
                v["k"] = json!(k);
            }
            say!("{v}");
        } else {
            let k = k.map(|k| k.to_string()).unwrap_or_else(|| "-".into());
            say!("{stage:<8} {k:>4} {us:>12.1} {fps:>10.1}");
        }
        Ok(())
    }
}
