//! Every core routine against its naive reference, exactly, on random frames
//! (1..=48 a side, strided rows, all kinds of content, windows beyond the frame).

mod common;

use common::images;
use homing_core::{
    fused, majority, median, negate, negate_in_place, scan, threshold, to_gray, Error, Frame,
    FrameMut, Mask, Mode, PackedFrame, PixelFormat, Span, Target,
};
use proptest::prelude::*;
use reference::Gray;

/// Runs `f` on a strided view of `img` and returns its packed output.
fn run(img: &Gray, pad: usize, f: impl FnOnce(&Frame<'_>, &mut FrameMut<'_>)) -> Vec<u8> {
    let stride = img.width + pad;
    let src = img.strided(stride, 0xA5);
    let frame = Frame::new(&src, img.width, img.height, stride).unwrap();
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
        for k in [1, 3, 5, 7, ks[k_seed.index(ks.len())]] {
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
        let frame = Frame::new(&src, img.width, img.height, stride).unwrap();
        let mut sums = vec![0u32; homing_core::scan::scratch_len(img.width)];
        let mode = if first { Mode::First } else { Mode::Best };
        let got = scan(&frame, bright, &Target::Box { width: mw, height: mh }, min_count, mode, &mut sums).unwrap();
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
        let mframe = Frame::packed(&mask.data, mask.width, mask.height).unwrap();
        let mut spans = vec![Span::default(); Mask::spans_needed(&mframe)];
        let m = match Mask::from_frame(&mframe, &mut spans) {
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
        let frame = Frame::new(&src, img.width, img.height, stride).unwrap();
        let mut sums = vec![0u32; homing_core::scan::scratch_len(img.width)];
        let mode = if first { Mode::First } else { Mode::Best };
        let got = scan(&frame, bright, &Target::Mask(&m), min_count, mode, &mut sums).unwrap();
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
