//! Every core routine against its naive reference, exactly, on random frames
//! (1..=48 a side, strided rows, all kinds of content, windows beyond the frame).

mod common;

use common::{images, wide_images};
use homing_core::{
    fused, majority, mask, median, negate, negate_in_place, scan, threshold, to_gray, Error,
    FrameMut, FrameRef, Mask, Mode, PackedFrame, PixelFormat, Rect, Scan, Span, Steer, Target,
};
use proptest::prelude::*;
use reference::Gray;

/// Runs `f` on a strided view of `img` and returns its packed output.
fn run(img: &Gray, pad: usize, f: impl FnOnce(&FrameRef<'_>, &mut FrameMut<'_>)) -> Vec<u8> {
    let stride = img.width + pad;
    let src = img.strided(stride, 0xA5);
    let frame = FrameRef::new(&src, img.width, img.height, stride).unwrap();
    let mut out = vec![0xEEu8; stride * img.height];
    let mut dst = FrameMut::new(&mut out, img.width, img.height, stride).unwrap();
    f(&frame, &mut dst);
    (0..img.height)
        .flat_map(|y| out[y * stride..y * stride + img.width].to_vec())
        .collect()
}

fn mask_bits(mask: &Gray) -> Vec<bool> {
    mask.data
        .iter()
        .map(|&v| v >= homing_core::mask::MASK_ON)
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn median_equals_reference((img, pad) in images(48), k_seed in any::<proptest::sample::Index>()) {
        let ks: Vec<usize> = (0..=(2 * img.width.max(img.height) + 3).min(255) / 2).map(|i| 2 * i + 1).collect();
        for k in [1, 3, 5, 7, 9, ks[k_seed.index(ks.len())]] {
            let got = run(&img, pad, |s, d| {
                let mut scratch = vec![0u8; homing_core::median::scratch_len(img.width, k)];
                median(s, d, k, &mut scratch).unwrap();
            });
            prop_assert_eq!(got, reference::median(&img, k).data, "k={}", k);
        }
    }

    #[test]
    fn fused_equals_median_negate_threshold((img, pad) in images(48), bright in any::<u8>(), k_seed in any::<proptest::sample::Index>()) {
        let ks: Vec<usize> = (0..=(2 * img.width.max(img.height) + 3).min(255) / 2).map(|i| 2 * i + 1).collect();
        for k in [1, 3, 11, ks[k_seed.index(ks.len())]] {
            let got = run(&img, pad, |s, d| {
                let mut sums = vec![0u32; fused::scratch_len(img.width)];
                majority(s, d, k, bright, &mut sums).unwrap();
            });
            let want = reference::threshold(&reference::negate(&reference::median(&img, k)), bright);
            prop_assert_eq!(got, want.data, "k={} bright={}", k, bright);
        }
    }

    #[test]
    fn negate_and_threshold_equal_reference((img, pad) in images(48), t in any::<u8>()) {
        prop_assert_eq!(run(&img, pad, |s, d| negate(s, d).unwrap()), reference::negate(&img).data);
        let in_place = run(&img, pad, |s, d| {
            for y in 0..s.height() {
                d.row_mut(y).copy_from_slice(s.row(y));
            }
            negate_in_place(d);
        });
        prop_assert_eq!(in_place, reference::negate(&img).data);
        prop_assert_eq!(run(&img, pad, |s, d| threshold(s, d, t).unwrap()), reference::threshold(&img, t).data);
    }

    #[test]
    fn box_scan_equals_reference(
        (img, pad) in images(40),
        (mw, mh) in (1usize..=12, 1usize..=12),
        bright in any::<u8>(),
        min_count in 0u32..40,
        first in any::<bool>(),
    ) {
        prop_assume!(mw <= img.width && mh <= img.height);
        let stride = img.width + pad;
        let src = img.strided(stride, 0xFF);
        let frame = FrameRef::new(&src, img.width, img.height, stride).unwrap();
        let mut sums = vec![0u32; homing_core::scan::scratch_len(img.width)];
        let mode = if first { Mode::First } else { Mode::Best };
        let params = Scan { bright, target: Target::Box { width: mw, height: mh }, min_count, mode };
        let got = scan(&frame, &params, &mut sums).unwrap();
        let want = reference::scan(&img, bright, &vec![true; mw * mh], mw, mh, min_count, first);
        check_detection(got, want, mw, mh)?;
    }

    #[test]
    fn mask_scan_equals_reference(
        (img, pad) in images(40),
        (mask, _) in images(10),
        bright in any::<u8>(),
        min_count in 0u32..30,
        first in any::<bool>(),
    ) {
        prop_assume!(mask.width <= img.width && mask.height <= img.height);
        let bits = mask_bits(&mask);
        let mframe = FrameRef::packed(&mask.data, mask.width, mask.height).unwrap();
        let mut spans = vec![Span::default(); mask::spans_needed(&mframe)];
        let m = match Mask::from_frame(&mframe, &mut spans[..]) {
            Ok(m) => m,
            Err(e) => {
                prop_assert_eq!(e, Error::EmptyWindow);
                prop_assert!(!bits.contains(&true));
                return Ok(());
            }
        };
        prop_assert_eq!(m.area() as usize, bits.iter().filter(|b| **b).count());
        let stride = img.width + pad;
        let src = img.strided(stride, 0xFF);
        let frame = FrameRef::new(&src, img.width, img.height, stride).unwrap();
        let mut sums = vec![0u32; homing_core::scan::scratch_len(img.width)];
        let mode = if first { Mode::First } else { Mode::Best };
        let params = Scan { bright, target: Target::Mask(m.view()), min_count, mode };
        let got = scan(&frame, &params, &mut sums).unwrap();
        let want = reference::scan(&img, bright, &bits, mask.width, mask.height, min_count, first);
        check_detection(got, want, mask.width, mask.height)?;
    }

    #[test]
    fn gray_equals_formula(w in 1usize..=20, h in 1usize..=6, pad in 0usize..=5, seed in any::<u64>()) {
        let mut rng = reference::Rng::new(seed);
        for format in [PixelFormat::Gray8, PixelFormat::Rgb24, PixelFormat::Bgr24, PixelFormat::Rgba32, PixelFormat::Yuyv, PixelFormat::Uyvy] {
            let bpp = format.bytes_per_pixel();
            let stride = w * bpp + pad;
            let bytes: Vec<u8> = (0..stride * h).map(|_| rng.below(256) as u8).collect();
            let src = PackedFrame::new(&bytes, w, h, stride, format).unwrap();
            let mut out = vec![0u8; w * h];
            to_gray(&src, &mut FrameMut::packed(&mut out, w, h).unwrap()).unwrap();
            for y in 0..h {
                for x in 0..w {
                    let p = &bytes[y * stride + x * bpp..];
                    let luma = |r: u8, g: u8, b: u8| ((9798 * r as u32 + 19235 * g as u32 + 3735 * b as u32 + 16384) >> 15) as u8;
                    let want = match format {
                        PixelFormat::Gray8 => p[0],
                        PixelFormat::Rgb24 | PixelFormat::Rgba32 => luma(p[0], p[1], p[2]),
                        PixelFormat::Bgr24 => luma(p[2], p[1], p[0]),
                        PixelFormat::Yuyv => p[0],
                        PixelFormat::Uyvy => p[1],
                    };
                    prop_assert_eq!(out[y * w + x], want, "{:?} at {},{}", format, x, y);
                }
            }
        }
    }

    #[test]
    fn steer_equals_reference(
        width in 1usize..=2000,
        cx_frac in 0.0f64..=1.0,
        bbox_frac in 0.0f64..=1.0,
        lost in proptest::bool::weighted(0.1),
        bands in (0u16..=500, 0u16..=500, 1u16..=1000),
    ) {
        let (a, b, arrive) = bands;
        let (dead, spin) = (a.min(b), a.max(b));
        let steer = Steer::new(dead, spin, arrive).unwrap();
        // Centroids on a 1/64-pixel grid, as exact in f32 as in the reference.
        let cx_64ths = (cx_frac * 64.0 * (width - 1) as f64).round() as i64;
        let bbox_width = ((bbox_frac * width as f64).round() as usize).max(1);
        let detection = homing_core::Detection {
            window: Rect { x: 0, y: 0, width: bbox_width, height: 1 },
            count: 1,
            centroid_x: cx_64ths as f32 / 64.0,
            centroid_y: 0.0,
            bbox: Rect { x: 0, y: 0, width: bbox_width, height: 1 },
        };
        let found = (!lost).then_some(detection);
        let want = reference::steer((!lost).then_some((cx_64ths, bbox_width)), width, dead, spin, arrive);
        prop_assert_eq!(steer.command(found.as_ref(), width), want);
    }
}

proptest! {
    // Wide frames are costly for the naive reference (and under qemu in CI).
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn median_equals_reference_across_strips((img, pad) in wide_images(), k_seed in 6usize..=12) {
        for k in [5, 7, 9, 11, 2 * k_seed + 1] {
            let got = run(&img, pad, |s, d| {
                let mut scratch = vec![0u8; homing_core::median::scratch_len(img.width, k)];
                median(s, d, k, &mut scratch).unwrap();
            });
            prop_assert_eq!(got, reference::median(&img, k).data, "k={}", k);
        }
    }
}

fn check_detection(
    got: Option<homing_core::Detection>,
    want: Option<reference::Found>,
    mw: usize,
    mh: usize,
) -> Result<(), TestCaseError> {
    match (got, want) {
        (None, None) => {}
        (Some(g), Some(w)) => {
            prop_assert_eq!((g.window.x, g.window.y, g.count), (w.x, w.y, w.count));
            prop_assert_eq!((g.window.width, g.window.height), (mw, mh));
            prop_assert!((g.centroid_x as f64 - w.centroid_x).abs() < 1e-3);
            prop_assert!((g.centroid_y as f64 - w.centroid_y).abs() < 1e-3);
            let b = g.bbox;
            prop_assert_eq!((b.x, b.y, b.x + b.width - 1, b.y + b.height - 1), w.bbox);
        }
        (g, w) => prop_assert!(false, "core found {:?}, reference found {:?}", g, w),
    }
    Ok(())
}

/// Steering exactly on and one 1/64 pixel either side of every band edge, where
/// random centroids almost never land.
#[test]
fn steer_band_edges_equal_reference() {
    for width in [1usize, 2, 500, 640, 1000, 2000] {
        for (dead, spin, arrive) in [
            (0, 0, 1000),
            (100, 350, 500),
            (250, 500, 1),
            (500, 500, 1000),
        ] {
            let steer = Steer::new(dead, spin, arrive).unwrap();
            let centre = 32 * (width as i64 - 1);
            let mut cases = vec![];
            for band in [dead, spin] {
                let edge = band as i64 * 64 * width as i64 / 1000;
                for d in [-1, 0, 1] {
                    cases.extend([centre + edge + d, centre - edge + d]);
                }
            }
            let arrive_px = arrive as usize * width / 1000;
            for cx_64ths in cases {
                for bbox_width in [
                    arrive_px.saturating_sub(1).max(1),
                    arrive_px.max(1),
                    arrive_px + 1,
                ] {
                    let r = Rect {
                        x: 0,
                        y: 0,
                        width: bbox_width,
                        height: 1,
                    };
                    let d = homing_core::Detection {
                        window: r,
                        count: 1,
                        centroid_x: cx_64ths as f32 / 64.0,
                        centroid_y: 0.0,
                        bbox: r,
                    };
                    let want =
                        reference::steer(Some((cx_64ths, bbox_width)), width, dead, spin, arrive);
                    assert_eq!(steer.command(Some(&d), width), want, "width {width}, bands {dead}/{spin}/{arrive}, cx {cx_64ths}/64, bbox {bbox_width}");
                }
            }
        }
    }
}
