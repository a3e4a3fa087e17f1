//! The `Detector` with any configuration and target on any frame: built only
//! from valid settings, and then its answer is the reference's (median →
//! negate → threshold, then a brute-force scan of the window).
#![no_main]

use homing_core::{mask, Config, Detector, FrameRef, Mask, MinCount, Mode, Span, Target};
use libfuzzer_sys::arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;
use reference::Gray;

fn case(u: &mut Unstructured<'_>) -> Result<()> {
    let (w, h) = (u.int_in_range(1..=36usize)?, u.int_in_range(1..=36usize)?);
    let data: Vec<u8> = (0..w * h).map(|_| u.arbitrary::<u8>().unwrap_or(0)).collect();
    let img = Gray { width: w, height: h, data };
    let config = Config {
        median: u.int_in_range(0..=17usize)?,
        bright: u.arbitrary()?,
        min_count: if u.arbitrary()? {
            MinCount::Pixels(u.int_in_range(0..=200u32)?)
        } else {
            MinCount::Fraction(u.int_in_range(0..=1000u16)?)
        },
        mode: if u.arbitrary()? { Mode::First } else { Mode::Best },
    };
    let (target, bits, mw, mh) = if u.arbitrary()? {
        let (mw, mh) = (u.int_in_range(0..=12usize)?, u.int_in_range(0..=12usize)?);
        (Target::<Vec<Span>>::Box { width: mw, height: mh }, vec![true; mw * mh], mw, mh)
    } else {
        let (mw, mh) = (u.int_in_range(1..=10usize)?, u.int_in_range(1..=10usize)?);
        let pixels: Vec<u8> = (0..mw * mh).map(|_| if u.arbitrary().unwrap_or(false) { 255 } else { 0 }).collect();
        let mf = FrameRef::packed(&pixels, mw, mh).unwrap();
        let Ok(m) = Mask::from_frame(&mf, vec![Span::default(); mask::spans_needed(&mf)]) else {
            return Ok(());
        };
        (Target::Mask(m), pixels.iter().map(|&p| p >= 128).collect(), mw, mh)
    };
    let area = target.area();
    let detector = Detector::new(
        vec![0u8; Detector::binary_len(w, h)],
        vec![0u32; Detector::sums_len(w)],
        (w, h),
        config,
        target,
    );
    let Ok(mut detector) = detector else {
        // Refused only for a bad median, an empty window or one larger than the frame.
        assert!(config.median % 2 == 0 || config.median > 255 || mw == 0 || mh == 0 || mw > w || mh > h || area == 0);
        return Ok(());
    };
    let frame = FrameRef::packed(&img.data, w, h).unwrap();
    let got = detector.detect(&frame).unwrap();
    let binary = reference::threshold(&reference::negate(&reference::median(&img, config.median)), config.bright);
    let min = config.min_count.resolve(area);
    let want = reference::scan(&binary, 1, &bits, mw, mh, min, config.mode == Mode::First);
    assert_eq!(got.map(|d| (d.window.x, d.window.y, d.count)), want.map(|f| (f.x, f.y, f.count)));
    Ok(())
}

fuzz_target!(|data: &[u8]| {
    let _ = case(&mut Unstructured::new(data));
});
