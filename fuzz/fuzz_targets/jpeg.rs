//! The luma-only JPEG decoder on any bytes: an error or a picture of a
//! bounded size, never a panic, and decoding the same bytes again gives the
//! same picture (no state leaks from one frame into the next).
#![no_main]

use homing_capture::decode::Decoder;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut decoder = Decoder::new();
    let mut first = Vec::new();
    let Ok((w, h)) = decoder.jpeg(data, &mut first) else {
        return;
    };
    assert!(w >= 1 && h >= 1 && w <= 8192 && h <= 8192, "{w}x{h}");
    assert!(first.len() >= w * h);
    let mut second = Vec::new();
    assert_eq!(decoder.jpeg(data, &mut second).unwrap(), (w, h));
    assert_eq!(first[..w * h], second[..w * h]);
});
