//! Camera frame decoding at 640×480: our luma-only MJPEG decoder against the
//! `image` crate's full RGB decode plus our RGB → gray, and YUYV → gray.
//!
//!     cargo bench --bench capture

use criterion::{criterion_main, Criterion};
use homing_capture::decode::{packed, Decoder};
use homing_capture::synthetic::Scene;
use homing_core::{to_gray, FrameMut, PackedFrame, PixelFormat};
use std::hint::black_box;

const W: usize = 640;
const H: usize = 480;

/// The synthetic scene with `noise_percent` salt-and-pepper, tinted so chroma is
/// not flat, as a quality-80 JPEG.
fn mjpeg_frame(noise_percent: u8) -> Vec<u8> {
    let mut gray = vec![0u8; W * H];
    let scene = Scene {
        noise_percent,
        ..Scene::default()
    };
    scene.render(&mut FrameMut::packed(&mut gray, W, H).unwrap());
    let rgb: Vec<u8> = gray
        .iter()
        .enumerate()
        .flat_map(|(i, &v)| [v, v / 2 + (i % W / 5) as u8, 255 - v])
        .collect();
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 80)
        .encode(&rgb, W as u32, H as u32, image::ExtendedColorType::Rgb8)
        .unwrap();
    jpeg
}

fn decode(c: &mut Criterion) {
    let mut out = vec![0u8; W * H];
    let mut decoder = Decoder::new();
    let mut buf = Vec::new();
    // 15 % salt-and-pepper is the worst case for JPEG (entropy decoding of the
    // luma dominates); 0 % is closer to what a camera sends.
    for noise in [15u8, 0] {
        let jpeg = mjpeg_frame(noise);
        let mut group = c.benchmark_group(format!("mjpeg-640x480-noise{noise}"));
        group.bench_function("luma-only (homing)", |b| {
            b.iter(|| decoder.jpeg(black_box(&jpeg), &mut buf).unwrap())
        });
        group.bench_function("image rgb + to_gray (baseline)", |b| {
            b.iter(|| {
                let rgb =
                    image::load_from_memory_with_format(black_box(&jpeg), image::ImageFormat::Jpeg)
                        .unwrap()
                        .into_rgb8();
                let src = PackedFrame::new(rgb.as_raw(), W, H, 3 * W, PixelFormat::Rgb24).unwrap();
                to_gray(&src, &mut FrameMut::packed(&mut out, W, H).unwrap()).unwrap()
            })
        });
        group.finish();
    }

    let yuyv: Vec<u8> = (0..W * H * 2).map(|i| (i * 7 % 251) as u8).collect();
    c.bench_function("yuyv-640x480 to gray", |b| {
        b.iter(|| packed(black_box(&yuyv), W, H, 2 * W, PixelFormat::Yuyv, &mut buf).unwrap())
    });
}

// What `criterion_group!` would generate, written out: the macro's function is
// an undocumented `pub fn`, which the workspace's `missing_docs` lint refuses.
/// The benches, with criterion's default settings and the command line's.
fn benches() {
    decode(&mut Criterion::default().configure_from_args());
}

criterion_main!(benches);
