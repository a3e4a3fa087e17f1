//! Every core routine against its naive reference, exactly, on random frames
//! (1..=48 a side, strided rows, all kinds of content, windows beyond the frame).

use crate::common::{self, images, wide_images, wider_images, widest_images};
use homing_core::{
    fused, majority, majority_region, mask, median, negate, negate_in_place, scan, threshold,
    to_gray, Config, Detector, Error, FrameMut, FrameRef, Mask, MinCount, Mode, PackedFrame,
    PixelFormat, Rect, Scan, SearchParams, Searcher, Sighting, Span, Steer, Target,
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
    fn median_equals_reference(
        (img, pad) in images(48),
        k_seed in any::<proptest::sample::Index>(),
        skew in 0usize..32,
    ) {
        let ks: Vec<usize> = (0..=(2 * img.width.max(img.height) + 3).min(255) / 2).map(|i| 2 * i + 1).collect();
        for k in [1, 3, 5, 7, 9, 11, ks[k_seed.index(ks.len())]] {
            let got = run(&img, pad, |s, d| {
                // Scratch at any alignment, holding junk.
                let mut scratch = vec![0x5Au8; skew + homing_core::median::scratch_len(img.width, k)];
                median(s, d, k, &mut scratch[skew..]).unwrap();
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
    fn detector_equals_median_negate_threshold_scan(
        (img, pad) in images(40),
        (mw, mh) in (1usize..=12, 1usize..=12),
        (mask, _) in images(8),
        use_mask in any::<bool>(),
        k in (0usize..=6).prop_map(|i| 2 * i + 1),
        bright in prop_oneof![Just(160u8), any::<u8>()],
        min_count in 0u32..40,
        first in any::<bool>(),
    ) {
        let mframe = FrameRef::packed(&mask.data, mask.width, mask.height).unwrap();
        let mut spans = vec![Span::default(); mask::spans_needed(&mframe)];
        let (target, bits, (tw, th)) = match Mask::from_frame(&mframe, &mut spans[..]) {
            Ok(m) if use_mask => (Target::Mask(m), mask_bits(&mask), (mask.width, mask.height)),
            _ => (Target::Box { width: mw, height: mh }, vec![true; mw * mh], (mw, mh)),
        };
        prop_assume!(tw <= img.width && th <= img.height);
        let stride = img.width + pad;
        let src = img.strided(stride, 0x11);
        let frame = FrameRef::new(&src, img.width, img.height, stride).unwrap();
        let mode = if first { Mode::First } else { Mode::Best };
        let config = Config { median: k, bright, min_count: MinCount::Pixels(min_count), mode };
        let (w, h) = (img.width, img.height);
        let mut detector = Detector::new(
            vec![0xEEu8; Detector::binary_len(w, h)],
            vec![0u32; Detector::sums_len(w)],
            (w, h),
            config,
            target,
        ).unwrap();
        let got = detector.detect(&frame).unwrap();
        let binary = reference::threshold(&reference::negate(&reference::median(&img, k)), bright);
        prop_assert_eq!(detector.binary().row(0).len(), w);
        let kept: Vec<u8> = (0..h).flat_map(|y| detector.binary().row(y).to_vec()).collect();
        prop_assert_eq!(kept, binary.data.clone(), "k={} bright={}", k, bright);
        let want = reference::scan(&binary, 1, &bits, tw, th, min_count, first);
        check_detection(got, want, tw, th)?;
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
        prop_assert_eq!(steer.command(found.as_ref().map(Sighting::from), width), want);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn majority_region_equals_the_full_frame_cropped(
        (img, pad) in images(40),
        bright in any::<u8>(),
        k in (0usize..=12).prop_map(|i| 2 * i + 1),
        f in (0.0f64..1.0, 0.0f64..1.0, 0.0f64..=1.0, 0.0f64..=1.0),
    ) {
        let region = region_of(img.width, img.height, f);
        let stride = img.width + pad;
        let src = img.strided(stride, 0x5A);
        let frame = FrameRef::new(&src, img.width, img.height, stride).unwrap();
        let mut out = vec![0xEEu8; region.width * region.height];
        let mut dst = FrameMut::packed(&mut out, region.width, region.height).unwrap();
        let mut sums = vec![0u32; fused::scratch_len(region.width)];
        majority_region(&frame, region, &mut dst, k, bright, &mut sums).unwrap();
        let full = reference::threshold(&reference::negate(&reference::median(&img, k)), bright);
        let want: Vec<u8> = (0..region.height)
            .flat_map(|y| {
                let start = (region.y + y) * img.width + region.x;
                full.data[start..start + region.width].to_vec()
            })
            .collect();
        prop_assert_eq!(out, want, "region {:?} k={}", region, k);
    }

    #[test]
    fn decimate_equals_reference(
        (img, pad) in images(48),
        factor in 1usize..=5,
        f in (0.0f64..1.0, 0.0f64..1.0, 0.0f64..=1.0, 0.0f64..=1.0),
    ) {
        let region = region_of(img.width, img.height, f);
        let (w, h) = homing_core::decimate::size(region, factor);
        let stride = img.width + pad;
        let src = img.strided(stride, 0x5A);
        let frame = FrameRef::new(&src, img.width, img.height, stride).unwrap();
        let mut out = vec![0xEEu8; (w * h).max(1)];
        if w == 0 || h == 0 {
            let mut dst = FrameMut::packed(&mut out, 1, 1).unwrap();
            prop_assert!(homing_core::decimate(&frame, region, factor, &mut dst).is_err());
            return Ok(());
        }
        let mut dst = FrameMut::packed(&mut out, w, h).unwrap();
        homing_core::decimate(&frame, region, factor, &mut dst).unwrap();
        let want = reference::decimate(&img, (region.x, region.y, region.width, region.height), factor);
        prop_assert_eq!(out, want.data);
    }

    #[test]
    fn search_equals_reference(
        (img, pad) in images(40),
        masks in proptest::collection::vec(images(9).prop_map(|(m, _)| m), 1..=4),
        twin in any::<bool>(),
        bright in any::<u8>(),
        k in (0usize..=3).prop_map(|i| 2 * i + 1),
        fill in 0u16..=1000,
        f in (0.0f64..1.0, 0.0f64..1.0, 0.0f64..=1.0, 0.0f64..=1.0),
    ) {
        // A copy of the first mask last ties with it everywhere: the first must win.
        let mut masks = masks;
        if twin {
            masks.push(masks[0].clone());
        }
        let region = region_of(img.width, img.height, f);
        check_search(&img, pad, &masks, region, k, bright, fill)?;
    }

    #[test]
    fn search_equals_reference_with_more_masks_than_a_chunk(
        (img, pad) in images(24),
        masks in proptest::collection::vec(images(6).prop_map(|(m, _)| m), 9..=18),
        bright in any::<u8>(),
        k in (0usize..=1).prop_map(|i| 2 * i + 1),
        fill in 0u16..=1000,
    ) {
        // The search builds its masks' candidates eight at a time; a copy of
        // the first mask in a later chunk ties with it everywhere, and the
        // first must still win.
        let mut masks = masks;
        masks.push(masks[0].clone());
        let all = Rect { x: 0, y: 0, width: img.width, height: img.height };
        check_search(&img, pad, &masks, all, k, bright, fill)?;
    }
}

proptest! {
    // Frames wider than a superblock of positions (32) plus the mask, so the
    // block bounds and their pruning are crossed; costly for the reference.
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

    #[test]
    fn search_equals_reference_across_superblocks(
        seed in any::<u64>(),
        (w, h) in (40usize..=110, 40usize..=80),
        masks in proptest::collection::vec(images(12).prop_map(|(m, _)| m), 1..=3),
        k in (0usize..=2).prop_map(|i| 2 * i + 1),
        fill in 0u16..=600,
    ) {
        // Blobs on a bright background, so that pruning has something to skip.
        let mut img = common::make(w, h, common::Kind::SaltPepper, seed);
        let mut rng = reference::Rng::new(seed ^ 0x9E37);
        for _ in 0..3 {
            let (cx, cy, r) = (rng.below(w as u64) as isize, rng.below(h as u64) as isize, 2 + rng.below(8) as isize);
            for y in 0..h as isize {
                for x in 0..w as isize {
                    if (x - cx).pow(2) + (y - cy).pow(2) <= r * r {
                        img.data[y as usize * w + x as usize] = 10;
                    }
                }
            }
        }
        let all = Rect { x: 0, y: 0, width: w, height: h };
        check_search(&img, 3, &masks, all, k, 160, fill)?;
    }
}

proptest! {
    // Wide frames are costly for the naive reference (and under qemu in CI).
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn decimate_equals_reference_on_rows_wider_than_its_chunk((img, pad) in wide_images(), factor in 1usize..=2) {
        // Output rows of more than 256 pixels are shrunk in chunks.
        let region = Rect { x: 0, y: 0, width: img.width, height: img.height };
        let (w, h) = homing_core::decimate::size(region, factor);
        prop_assume!(w > 0 && h > 0);
        let stride = img.width + pad;
        let src = img.strided(stride, 0x5A);
        let frame = FrameRef::new(&src, img.width, img.height, stride).unwrap();
        let mut out = vec![0u8; w * h];
        homing_core::decimate(&frame, region, factor, &mut FrameMut::packed(&mut out, w, h).unwrap()).unwrap();
        prop_assert_eq!(out, reference::decimate(&img, (0, 0, img.width, img.height), factor).data);
    }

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

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn median_equals_reference_across_strips_at_large_k((img, pad) in wider_images(), k_seed in 32usize..=50) {
        let k = 2 * k_seed + 1;
        let got = run(&img, pad, |s, d| {
            let mut scratch = vec![0u8; homing_core::median::scratch_len(img.width, k)];
            median(s, d, k, &mut scratch).unwrap();
        });
        prop_assert_eq!(got, reference::median(&img, k).data, "k={}", k);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    #[test]
    fn median_equals_reference_across_x86_strips((img, pad) in widest_images(), k_seed in 5usize..=15) {
        // The byte window counts (k ≤ 15) and the u16 ones.
        for k in [11, 2 * k_seed + 1] {
            let got = run(&img, pad, |s, d| {
                let mut scratch = vec![0u8; homing_core::median::scratch_len(img.width, k)];
                median(s, d, k, &mut scratch).unwrap();
            });
            prop_assert_eq!(got, reference::median(&img, k).data, "k={}", k);
        }
    }
}

/// A random region of a `w`×`h` frame from four fractions.
fn region_of(w: usize, h: usize, f: (f64, f64, f64, f64)) -> Rect {
    let x = ((f.0 * w as f64) as usize).min(w - 1);
    let y = ((f.1 * h as f64) as usize).min(h - 1);
    let width = (((f.2 * (w - x) as f64).ceil() as usize).max(1)).min(w - x);
    let height = (((f.3 * (h - y) as f64).ceil() as usize).max(1)).min(h - y);
    Rect {
        x,
        y,
        width,
        height,
    }
}

/// The search against the brute-force reference on `img` with `masks` (as gray images).
fn check_search(
    img: &Gray,
    pad: usize,
    masks: &[Gray],
    region: Rect,
    k: usize,
    bright: u8,
    fill: u16,
) -> Result<(), TestCaseError> {
    let stride = img.width + pad;
    let src = img.strided(stride, 0x5A);
    let frame = FrameRef::new(&src, img.width, img.height, stride).unwrap();
    let built: Vec<Mask<Vec<Span>>> = masks
        .iter()
        .filter_map(|m| {
            let f = FrameRef::packed(&m.data, m.width, m.height).unwrap();
            Mask::from_frame(&f, vec![Span::default(); mask::spans_needed(&f)]).ok()
        })
        .collect();
    let (w, h) = (img.width, img.height);
    let mut searcher = Searcher::new(
        vec![0u8; Searcher::binary_len(w, h)],
        vec![0u32; Searcher::integral_len(w, h)],
        vec![0u32; Searcher::sums_len(w)],
        (w, h),
    )
    .unwrap();
    let params = SearchParams {
        region,
        median: k,
        bright,
        min_count: MinCount::Fraction(fill),
    };
    let got = searcher.search(&frame, &params, &built).unwrap();
    let binary = reference::threshold(&reference::negate(&reference::median(img, k)), bright);
    let bits: Vec<reference::MaskBits> = built
        .iter()
        .zip(masks.iter().filter(|m| mask_bits(m).contains(&true)))
        .map(|(b, m)| reference::MaskBits {
            bits: mask_bits(m),
            width: m.width,
            height: m.height,
            min_count: MinCount::Fraction(fill).resolve(b.area()),
        })
        .collect();
    let want = reference::search(
        &binary,
        (region.x, region.y, region.width, region.height),
        &bits,
    );
    match (got, want) {
        (None, None) => {}
        (Some(g), Some((m, w))) => {
            prop_assert_eq!(g.mask, m);
            check_detection(Some(g.detection), Some(w), bits[m].width, bits[m].height)?;
        }
        (g, w) => prop_assert!(false, "core found {:?}, reference found {:?}", g, w),
    }
    // The binary image it keeps is the region's.
    let kept = searcher.binary();
    prop_assert_eq!((kept.width(), kept.height()), (region.width, region.height));
    Ok(())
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
                    assert_eq!(steer.command(Some(Sighting::from(&d)), width), want, "width {width}, bands {dead}/{spin}/{arrive}, cx {cx_64ths}/64, bbox {bbox_width}");
                }
            }
        }
    }
}

/// A window wider than the region on both sides, the scratch exactly what
/// `scratch_len` says for the region: the column counts span `width + 2r`.
#[test]
fn majority_region_with_a_window_wider_than_the_scratch_margin() {
    let img = common::make(280, 3, common::Kind::Noise, 7);
    let frame = FrameRef::packed(&img.data, img.width, img.height).unwrap();
    let (k, bright) = (131, 120);
    let region = Rect {
        x: 135,
        y: 1,
        width: 10,
        height: 2,
    };
    let mut out = vec![0u8; region.width * region.height];
    let mut dst = FrameMut::packed(&mut out, region.width, region.height).unwrap();
    let mut sums = vec![0u32; fused::scratch_len(region.width)];
    majority_region(&frame, region, &mut dst, k, bright, &mut sums).unwrap();
    let full = reference::threshold(&reference::negate(&reference::median(&img, k)), bright);
    let want: Vec<u8> = (1..3)
        .flat_map(|y| full.data[y * 280 + 135..y * 280 + 145].to_vec())
        .collect();
    assert_eq!(out, want);
}
