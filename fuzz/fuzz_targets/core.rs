//! Every core routine on any frame (sizes 1 to 40 a side, any stride, any
//! content) with any parameters, against the naive references of
//! `tests/reference/`, exactly: the median, the fused front end (whole and
//! on a region), shrinking, the mask scan and the multi-mask search.
#![no_main]

use homing_core::{
    decimate, fused, majority, majority_region, mask, median, scan, FrameMut, FrameRef, Mask,
    MinCount, Mode, Rect, Scan, SearchParams, Searcher, Span, Target,
};
use libfuzzer_sys::arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;
use reference::Gray;

fn gray(u: &mut Unstructured<'_>, max: usize) -> Result<Gray> {
    let width = u.int_in_range(1..=max)?;
    let height = u.int_in_range(1..=max)?;
    let mut data = vec![0u8; width * height];
    // Few distinct levels make ties, where the order of results is tested.
    let palette: [u8; 4] = u.arbitrary()?;
    for v in data.iter_mut() {
        *v = palette[u.int_in_range(0..=3usize)?];
    }
    Ok(Gray { width, height, data })
}

fn region(u: &mut Unstructured<'_>, w: usize, h: usize) -> Result<Rect> {
    let x = u.int_in_range(0..=w - 1)?;
    let y = u.int_in_range(0..=h - 1)?;
    Ok(Rect {
        x,
        y,
        width: u.int_in_range(1..=w - x)?,
        height: u.int_in_range(1..=h - y)?,
    })
}

fn case(u: &mut Unstructured<'_>) -> Result<()> {
    let img = gray(u, 40)?;
    let (w, h) = (img.width, img.height);
    let pad = u.int_in_range(0..=4usize)?;
    let src = img.strided(w + pad, 0xA5);
    let frame = FrameRef::new(&src, w, h, w + pad).unwrap();
    // Windows larger than the frame on small frames; up to 15 on larger ones
    // (the naive median costs k² per pixel).
    let most = if w.max(h) <= 12 { w.max(h) + 2 } else { 7 };
    let k = 2 * u.int_in_range(0..=most)? + 1;
    let bright: u8 = u.arbitrary()?;
    match u.int_in_range(0..=4u8)? {
        0 => {
            let mut out = vec![0u8; w * h];
            let mut scratch = vec![0u8; homing_core::median::scratch_len(w, k)];
            median(&frame, &mut FrameMut::packed(&mut out, w, h).unwrap(), k, &mut scratch).unwrap();
            assert_eq!(out, reference::median(&img, k).data, "median k={k}");
        }
        1 => {
            let r = region(u, w, h)?;
            let want = reference::threshold(&reference::negate(&reference::median(&img, k)), bright);
            let mut sums = vec![0u32; fused::scratch_len(w)];
            let mut out = vec![0u8; r.width * r.height];
            majority_region(&frame, r, &mut FrameMut::packed(&mut out, r.width, r.height).unwrap(), k, bright, &mut sums).unwrap();
            for y in 0..r.height {
                let row = &want.data[(r.y + y) * w + r.x..][..r.width];
                assert_eq!(&out[y * r.width..][..r.width], row, "region {r:?} k={k}");
            }
            let mut whole = vec![0u8; w * h];
            majority(&frame, &mut FrameMut::packed(&mut whole, w, h).unwrap(), k, bright, &mut sums).unwrap();
            assert_eq!(whole, want.data);
        }
        2 => {
            let r = region(u, w, h)?;
            let factor = u.int_in_range(1..=5usize)?;
            let (dw, dh) = homing_core::decimate::size(r, factor);
            let mut out = vec![0u8; dw.max(1) * dh.max(1)];
            let result = decimate(&frame, r, factor, &mut FrameMut::packed(&mut out, dw.max(1), dh.max(1)).unwrap());
            if dw > 0 && dh > 0 {
                result.unwrap();
                assert_eq!(out, reference::decimate(&img, (r.x, r.y, r.width, r.height), factor).data);
            } else {
                assert!(result.is_err());
            }
        }
        3 => {
            let m = gray(u, 9)?;
            let bits: Vec<bool> = m.data.iter().map(|&v| v >= mask::MASK_ON).collect();
            let mf = FrameRef::packed(&m.data, m.width, m.height).unwrap();
            let Ok(built) = Mask::from_frame(&mf, vec![Span::default(); mask::spans_needed(&mf)]) else {
                assert!(!bits.contains(&true));
                return Ok(());
            };
            if m.width > w || m.height > h {
                return Ok(());
            }
            let min_count = u.int_in_range(0..=30u32)?;
            let first: bool = u.arbitrary()?;
            let params = Scan {
                bright,
                target: Target::Mask(built.view()),
                min_count,
                mode: if first { Mode::First } else { Mode::Best },
            };
            let mut sums = vec![0u32; homing_core::scan::scratch_len(w)];
            let got = scan(&frame, &params, &mut sums).unwrap();
            let want = reference::scan(&img, bright, &bits, m.width, m.height, min_count, first);
            assert_eq!(got.map(|d| (d.window.x, d.window.y, d.count)), want.map(|f| (f.x, f.y, f.count)));
        }
        _ => {
            let n = u.int_in_range(1..=3usize)?;
            let fill = u.int_in_range(0..=1000u16)?;
            let r = region(u, w, h)?;
            let mut built = Vec::new();
            let mut bits = Vec::new();
            for _ in 0..n {
                let m = gray(u, 8)?;
                let mf = FrameRef::packed(&m.data, m.width, m.height).unwrap();
                if let Ok(b) = Mask::from_frame(&mf, vec![Span::default(); mask::spans_needed(&mf)]) {
                    bits.push(reference::MaskBits {
                        bits: m.data.iter().map(|&v| v >= mask::MASK_ON).collect(),
                        width: m.width,
                        height: m.height,
                        min_count: MinCount::Fraction(fill).resolve(b.area()),
                    });
                    built.push(b);
                }
            }
            let mut searcher = Searcher::new(
                vec![0u8; Searcher::binary_len(w, h)],
                vec![0u32; Searcher::integral_len(w, h)],
                vec![0u32; Searcher::sums_len(w)],
                (w, h),
            )
            .unwrap();
            let k = 2 * u.int_in_range(0..=3usize)? + 1;
            let params = SearchParams {
                region: r,
                median: k,
                bright,
                min_count: MinCount::Fraction(fill),
            };
            let got = searcher.search(&frame, &params, &built).unwrap();
            let binary = reference::threshold(&reference::negate(&reference::median(&img, k)), bright);
            let want = reference::search(&binary, (r.x, r.y, r.width, r.height), &bits);
            assert_eq!(
                got.map(|f| (f.mask, f.detection.window.x, f.detection.window.y, f.detection.count)),
                want.map(|(m, f)| (m, f.x, f.y, f.count)),
                "search {r:?} k={k}"
            );
        }
    }
    Ok(())
}

fuzz_target!(|data: &[u8]| {
    let _ = case(&mut Unstructured::new(data));
});
