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

use homing_robot::live::view_jpeg;
use homing_robot::{Pipeline, RobotConfig};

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
    let (w, h, gray) = match &a.input {
        Some(p) => {
            let img = load::gray(p)?;
            (img.width, img.height, img.data)
        }
        None => {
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
    let mut b = Bench {
        json: a.json,
        width: w,
        height: h,
        reps: a.reps as usize,
        stages: a.stage.clone(),
    };
    if !a.json {
        say!(
            "{w}x{h}, {} repetitions per stage, median time; median on {}",
            a.reps,
            homing_core::median::instruction_set()
        );
        say!("{:<8} {:>4} {:>12} {:>10}", "stage", "k", "µs", "fps");
    }
    b.stage("gray", None, || {
        to_gray(&rgb_frame, &mut packed(&mut out, w, h)).map_err(rt)
    })?;
    b.stage("negate", None, || {
        negate(&frame, &mut packed(&mut out, w, h)).map_err(rt)
    })?;
    for &k in &ks {
        let mut scratch = vec![0u8; homing_core::median::scratch_len(w, k)];
        b.stage("median", Some(k), || {
            median(&frame, &mut packed(&mut out, w, h), k, &mut scratch).map_err(rt)
        })?;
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
    let params = Scan {
        bright: 1,
        target: WINDOW,
        min_count: 0,
        mode: Mode::Best,
    };
    b.stage("scan", None, || {
        scan(&bin, &params, &mut sums)
            .map(black_box)
            .map(drop)
            .map_err(rt)
    })?;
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
        b.stage("detect", Some(k), || {
            detector.detect(&frame).map(black_box).map(drop).map_err(rt)
        })?;
        b.stage("frame", Some(k), || {
            to_gray(&rgb_frame, &mut packed(&mut gray_out, w, h)).map_err(rt)?;
            let g = FrameRef::packed(&gray_out, w, h).map_err(rt)?;
            detector.detect(&g).map(black_box).map(drop).map_err(rt)
        })?;
    }
    robot_stages(&mut b, &frame)
}

/// The robot loop's processing (the default config: seven angles, the
/// derived filter schedule): `search`, the whole frame with no track yet;
/// `track`, the steady state of a confirmed track (a region, three angles).
fn robot_stages(b: &mut Bench, frame: &FrameRef<'_>) -> Result<(), CliError> {
    if !b.wants("search") && !b.wants("track") && !b.wants("view") {
        return Ok(());
    }
    let size = (frame.width(), frame.height());
    let mut pipeline = Pipeline::new(&RobotConfig::default(), None, size)
        .map_err(|e| CliError::Runtime(e.to_string()))?;
    b.stage("search", None, || {
        pipeline.reset().map_err(rt)?;
        pipeline
            .process(frame, 0)
            .map(black_box)
            .map(drop)
            .map_err(rt)
    })?;
    let mut t = 0;
    for _ in 0..20 {
        pipeline.process(frame, t).map_err(rt)?;
        t += 33;
    }
    b.stage("track", None, || {
        t += 33;
        pipeline
            .process(frame, t)
            .map(black_box)
            .map(drop)
            .map_err(rt)
    })?;
    let outcome = pipeline.process(frame, t + 33).map_err(rt)?;
    b.stage("view", None, || {
        view_jpeg(frame, &outcome, outcome.decision.command, pipeline.masks())
            .map(black_box)
            .map(drop)
            .ok_or_else(|| CliError::Runtime("the frame is too large for a JPEG".into()))
    })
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

/// The stages asked for, and how to report them.
struct Bench {
    json: bool,
    width: usize,
    height: usize,
    reps: usize,
    /// Only these stages (all when empty).
    stages: Vec<String>,
}

impl Bench {
    fn wants(&self, stage: &str) -> bool {
        self.stages.is_empty() || self.stages.iter().any(|s| s == stage)
    }

    /// Times `f` as `stage` (at median size `k`) if it was asked for.
    fn stage(
        &mut self,
        stage: &str,
        k: Option<usize>,
        f: impl FnMut() -> Result<(), CliError>,
    ) -> Result<(), CliError> {
        if !self.wants(stage) {
            return Ok(());
        }
        let us = time(self.reps, f)?;
        self.line(stage, k, us)
    }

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
