//! The gray JPEG encoder: what it writes decodes, with our decoder (which is
//! bit-identical to libjpeg) and with the `image` crate's, to the frame it
//! was given, within the loss its quality allows.

use homing_capture::decode::Decoder;
use homing_capture::jpeg::{encode_gray, encode_rgb, EncodeError};
use homing_capture::synthetic::{Rng, Scene};
use homing_core::FrameMut;

/// Peak signal-to-noise ratio of `b` against `a`, dB.
fn psnr(a: &[u8], b: &[u8]) -> f64 {
    let mse = a
        .iter()
        .zip(b)
        .map(|(&x, &y)| (x as f64 - y as f64).powi(2))
        .sum::<f64>()
        / a.len() as f64;
    if mse == 0.0 {
        f64::INFINITY
    } else {
        10.0 * (255.0f64 * 255.0 / mse).log10()
    }
}

fn round_trip(pixels: &[u8], w: usize, h: usize, quality: u8) -> Vec<u8> {
    let mut jpeg = Vec::new();
    encode_gray(pixels, w, h, quality, &mut jpeg).unwrap();
    let mut ours = Vec::new();
    let size = Decoder::new().jpeg(&jpeg, &mut ours).unwrap();
    assert_eq!(size, (w, h));
    let theirs = image::load_from_memory(&jpeg).unwrap().into_luma8();
    assert_eq!((theirs.width() as usize, theirs.height() as usize), (w, h));
    // Two decoders, one stream: the same picture within rounding.
    let off = ours[..w * h]
        .iter()
        .zip(theirs.as_raw())
        .map(|(&a, &b)| (a as i32 - b as i32).abs())
        .max()
        .unwrap();
    assert!(off <= 2, "our decoder and image's differ by {off}");
    ours.truncate(w * h);
    ours
}

#[test]
fn a_scene_survives_at_quality_90() {
    let (w, h) = (320, 240);
    let mut pixels = vec![0u8; w * h];
    Scene {
        object_x: 200.0,
        object_y: 120.0,
        noise_percent: 0,
        ..Scene::default()
    }
    .render(&mut FrameMut::packed(&mut pixels, w, h).unwrap());
    let back = round_trip(&pixels, w, h, 90);
    let db = psnr(&pixels, &back);
    assert!(db > 34.0, "{db:.1} dB");
}

#[test]
fn flat_frames_come_back_exactly_and_edges_are_kept() {
    for level in [0u8, 1, 127, 128, 254, 255] {
        for (w, h) in [(1, 1), (8, 8), (9, 7), (17, 1), (1, 17), (640, 3)] {
            let pixels = vec![level; w * h];
            assert_eq!(round_trip(&pixels, w, h, 90), pixels, "{level} at {w}x{h}");
        }
    }
    // A step across a block boundary that is not a block edge of the frame.
    let (w, h) = (13, 11);
    let pixels: Vec<u8> = (0..w * h)
        .map(|i| if i % w < 6 { 20 } else { 220 })
        .collect();
    let back = round_trip(&pixels, w, h, 95);
    assert!(psnr(&pixels, &back) > 25.0);
}

#[test]
fn noise_at_quality_100_stays_close_and_quality_scales_the_size() {
    let (w, h) = (64, 48);
    let mut rng = Rng::new(9);
    let pixels: Vec<u8> = (0..w * h).map(|_| rng.below(256) as u8).collect();
    let back = round_trip(&pixels, w, h, 100);
    let worst = pixels
        .iter()
        .zip(&back)
        .map(|(&a, &b)| (a as i32 - b as i32).abs())
        .max()
        .unwrap();
    assert!(worst <= 8, "worst error {worst} at quality 100");
    let size = |q| {
        let mut out = Vec::new();
        encode_gray(&pixels, w, h, q, &mut out).unwrap();
        out.len()
    };
    assert!(size(20) < size(60) && size(60) < size(100));
}

#[test]
fn bad_sizes_are_refused() {
    let mut out = Vec::new();
    assert_eq!(
        encode_gray(&[], 0, 4, 90, &mut out),
        Err(EncodeError::BadSize {
            width: 0,
            height: 4
        })
    );
    assert_eq!(
        encode_gray(&[0; 10], 4, 4, 90, &mut out),
        Err(EncodeError::Short {
            got: 10,
            needed: 16
        })
    );
    assert!(encode_gray(&[0; 1], 70_000, 1, 90, &mut out).is_err());
    assert!(out.is_empty());
}

/// `pixels` (RGB) through the colour encoder and back through `image`'s
/// decoder, and through ours (its luma).
fn round_trip_rgb(pixels: &[u8], w: usize, h: usize, quality: u8) -> (Vec<u8>, Vec<u8>) {
    let mut jpeg = Vec::new();
    encode_rgb(pixels, w, h, quality, &mut jpeg).unwrap();
    let rgb = image::load_from_memory(&jpeg).unwrap().into_rgb8();
    assert_eq!((rgb.width() as usize, rgb.height() as usize), (w, h));
    let mut luma = Vec::new();
    assert_eq!(Decoder::new().jpeg(&jpeg, &mut luma).unwrap(), (w, h));
    luma.truncate(w * h);
    (rgb.into_raw(), luma)
}

#[test]
fn colour_frames_come_back_in_colour() {
    // Flat colours at odd sizes: every pixel within a few levels, each channel.
    for colour in [
        [0u8, 0, 0],
        [255, 255, 255],
        [230, 0, 0],
        [0, 200, 0],
        [0, 200, 255],
    ] {
        for (w, h) in [(1, 1), (15, 17), (33, 8), (1, 40)] {
            let pixels: Vec<u8> = colour.iter().copied().cycle().take(3 * w * h).collect();
            let (back, luma) = round_trip_rgb(&pixels, w, h, 90);
            let worst = pixels
                .iter()
                .zip(&back)
                .map(|(&a, &b)| (a as i32 - b as i32).abs())
                .max()
                .unwrap();
            assert!(worst <= 6, "{colour:?} at {w}x{h}: off by {worst}");
            let y = 0.299 * colour[0] as f64 + 0.587 * colour[1] as f64 + 0.114 * colour[2] as f64;
            assert!(
                luma.iter().all(|&v| (v as f64 - y).abs() <= 2.0),
                "{colour:?} luma"
            );
        }
    }
    // A gray scene with coloured lines (what the live view draws) keeps its
    // picture, and its lines stay coloured.
    let (w, h) = (160, 120);
    let mut gray = vec![0u8; w * h];
    Scene {
        object_x: 100.0,
        object_y: 60.0,
        noise_percent: 0,
        ..Scene::default()
    }
    .render(&mut FrameMut::packed(&mut gray, w, h).unwrap());
    let mut pixels: Vec<u8> = gray.iter().flat_map(|&v| [v, v, v]).collect();
    for x in 0..w {
        for y in 40..42 {
            pixels[3 * (y * w + x)..][..3].copy_from_slice(&[0, 200, 0]);
        }
    }
    let (back, luma) = round_trip_rgb(&pixels, w, h, 90);
    assert!(
        psnr(&pixels, &back) > 28.0,
        "{:.1} dB",
        psnr(&pixels, &back)
    );
    let (r, g, b) = (
        back[3 * (40 * w + 50)],
        back[3 * (40 * w + 50) + 1],
        back[3 * (40 * w + 50) + 2],
    );
    assert!(
        g as i32 > r as i32 + 60 && g as i32 > b as i32 + 60,
        "line is ({r}, {g}, {b})"
    );
    let y: Vec<u8> = pixels
        .chunks(3)
        .map(|p| (0.299 * p[0] as f64 + 0.587 * p[1] as f64 + 0.114 * p[2] as f64).round() as u8)
        .collect();
    assert!(psnr(&y, &luma) > 30.0, "luma {:.1} dB", psnr(&y, &luma));
}

#[test]
fn colour_sizes_are_checked() {
    let mut out = Vec::new();
    assert_eq!(
        encode_rgb(&[0; 47], 4, 4, 90, &mut out),
        Err(EncodeError::Short {
            got: 47,
            needed: 48
        })
    );
    assert!(encode_rgb(&[], 0, 1, 90, &mut out).is_err());
    assert!(out.is_empty());
}
