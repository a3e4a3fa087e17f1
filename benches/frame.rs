//! Per-stage cost of the frame pipeline at 640×480 on the synthetic scene, with
//! `imageproc`'s median and the naive reference as baselines in the same run.
//!
//!     cargo bench --bench frame

use criterion::{criterion_main, BenchmarkId, Criterion};

mod common;
use homing_capture::synthetic::Scene;
use homing_core::{
    majority, mask, median, negate, scan, to_gray, Config, Detector, FrameMut, FrameRef, Mask,
    MinCount, Mode, PackedFrame, PixelFormat, Scan, Span, Target, TargetRef,
};
use std::hint::black_box;

const W: usize = 640;
const H: usize = 480;

fn scene() -> Vec<u8> {
    let mut buf = vec![0u8; W * H];
    Scene::default().render(&mut FrameMut::packed(&mut buf, W, H).unwrap());
    buf
}

fn disc(size: usize) -> Vec<u8> {
    let c = (size / 2) as isize;
    (0..size * size)
        .map(|i| {
            let (x, y) = ((i % size) as isize - c, (i / size) as isize - c);
            if x * x + y * y <= c * c {
                255
            } else {
                0
            }
        })
        .collect()
}

fn stages(c: &mut Criterion) {
    let gray = scene();
    let frame = FrameRef::packed(&gray, W, H).unwrap();
    let rgb: Vec<u8> = gray.iter().flat_map(|&v| [v, v / 2, 255 - v]).collect();
    let mut out = vec![0u8; W * H];

    c.bench_function("gray/rgb24", |b| {
        let src = PackedFrame::new(&rgb, W, H, 3 * W, PixelFormat::Rgb24).unwrap();
        b.iter(|| to_gray(&src, &mut FrameMut::packed(&mut out, W, H).unwrap()).unwrap())
    });
    c.bench_function("negate", |b| {
        b.iter(|| negate(&frame, &mut FrameMut::packed(&mut out, W, H).unwrap()).unwrap())
    });

    let mut group = c.benchmark_group("median");
    group.sample_size(20);
    let img = image::GrayImage::from_raw(W as u32, H as u32, gray.clone()).unwrap();
    for k in [3usize, 5, 7, 11, 15, 21, 31] {
        let mut scratch = vec![0u8; homing_core::median::scratch_len(W, k)];
        group.bench_with_input(BenchmarkId::new("homing", k), &k, |b, &k| {
            b.iter(|| {
                let mut dst = FrameMut::packed(&mut out, W, H).unwrap();
                median(&frame, &mut dst, k, &mut scratch).unwrap()
            })
        });
        let r = (k / 2) as u32;
        group.bench_with_input(BenchmarkId::new("imageproc", k), &k, |b, _| {
            b.iter(|| black_box(imageproc::filter::median_filter(&img, r, r)))
        });
    }
    group.finish();

    let mut group = c.benchmark_group("median-naive");
    group.sample_size(10);
    let reference_img = reference::Gray {
        width: W,
        height: H,
        data: gray.clone(),
    };
    for k in [3usize, 11] {
        group.bench_with_input(BenchmarkId::new("reference", k), &k, |b, &k| {
            b.iter(|| black_box(reference::median(&reference_img, k)))
        });
    }
    group.finish();

    let mut binary = vec![0u8; W * H];
    let mut sums = vec![0u32; Detector::sums_len(W)];
    majority(
        &frame,
        &mut FrameMut::packed(&mut binary, W, H).unwrap(),
        11,
        160,
        &mut sums,
    )
    .unwrap();
    let bin = FrameRef::packed(&binary, W, H).unwrap();
    let disc_img = disc(41);
    let disc_frame = FrameRef::packed(&disc_img, 41, 41).unwrap();
    let spans = vec![Span::default(); mask::spans_needed(&disc_frame)];
    let disc_mask = Mask::from_frame(&disc_frame, spans).unwrap();
    let params = |target| Scan {
        bright: 1,
        target,
        min_count: 0,
        mode: Mode::Best,
    };
    const BOX: TargetRef<'static> = Target::Box {
        width: 41,
        height: 41,
    };
    c.bench_function("scan/box41", |b| {
        b.iter(|| black_box(scan(&bin, &params(BOX), &mut sums).unwrap()))
    });
    c.bench_function("scan/disc41", |b| {
        let t = Target::Mask(disc_mask.view());
        b.iter(|| black_box(scan(&bin, &params(t), &mut sums).unwrap()))
    });

    let config = Config {
        median: 11,
        bright: 160,
        min_count: MinCount::Pixels(400),
        mode: Mode::Best,
    };
    let mut det = Detector::new(
        vec![0u8; Detector::binary_len(W, H)],
        vec![0u32; Detector::sums_len(W)],
        (W, H),
        config,
        BOX,
    )
    .unwrap();
    c.bench_function("detect/fused-k11", |b| {
        b.iter(|| black_box(det.detect(&frame).unwrap()))
    });
    c.bench_function("frame/rgb24-k11", |b| {
        let src = PackedFrame::new(&rgb, W, H, 3 * W, PixelFormat::Rgb24).unwrap();
        b.iter(|| {
            to_gray(&src, &mut FrameMut::packed(&mut out, W, H).unwrap()).unwrap();
            let g = FrameRef::packed(&out, W, H).unwrap();
            black_box(det.detect(&g).unwrap())
        })
    });
}

// What `criterion_group!` would generate, written out: the macro's function is
// an undocumented `pub fn`, which the workspace's `missing_docs` lint refuses.
/// The benches, with the settings they share.
fn benches() {
    stages(&mut common::criterion());
}

criterion_main!(benches);
