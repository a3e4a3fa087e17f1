//! The packed-format decoders (GREY, YUYV, UYVY and the RGB family) with any
//! size, stride and bytes: an error or exactly the formula's luma.
#![no_main]

use homing_capture::decode::packed;
use homing_core::PixelFormat;
use libfuzzer_sys::arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;

fn case(u: &mut Unstructured<'_>) -> Result<()> {
    let format = *u.choose(&[
        PixelFormat::Gray8,
        PixelFormat::Rgb24,
        PixelFormat::Bgr24,
        PixelFormat::Rgba32,
        PixelFormat::Yuyv,
        PixelFormat::Uyvy,
    ])?;
    let w = u.int_in_range(0..=70usize)?;
    let h = u.int_in_range(0..=40usize)?;
    let stride = u.int_in_range(0..=300usize)?;
    let bytes = u.bytes(u.len())?;
    let mut out = Vec::new();
    if packed(bytes, w, h, stride, format, &mut out).is_err() {
        return Ok(());
    }
    let bpp = format.bytes_per_pixel();
    let luma = |r: u8, g: u8, b: u8| ((9798 * r as u32 + 19235 * g as u32 + 3735 * b as u32 + 16384) >> 15) as u8;
    for y in 0..h {
        for x in 0..w {
            let p = &bytes[y * stride + x * bpp..];
            let want = match format {
                PixelFormat::Gray8 | PixelFormat::Yuyv => p[0],
                PixelFormat::Uyvy => p[1],
                PixelFormat::Rgb24 | PixelFormat::Rgba32 => luma(p[0], p[1], p[2]),
                PixelFormat::Bgr24 => luma(p[2], p[1], p[0]),
            };
            assert_eq!(out[y * w + x], want, "{format:?} {w}x{h} stride {stride} at {x},{y}");
        }
    }
    Ok(())
}

fuzz_target!(|data: &[u8]| {
    let _ = case(&mut Unstructured::new(data));
});
