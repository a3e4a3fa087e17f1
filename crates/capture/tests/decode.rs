//! Frame decoding against fixtures made by OpenCV (`fixtures/capture/make.py`).

use homing_capture::decode::{packed, Decoder};
use homing_core::PixelFormat;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/capture/");

fn fixture(name: &str) -> Vec<u8> {
    std::fs::read(format!("{DIR}{name}")).unwrap()
}

fn pgm(name: &str) -> (usize, usize, Vec<u8>) {
    let img = image::open(format!("{DIR}{name}")).unwrap().into_luma8();
    (img.width() as usize, img.height() as usize, img.into_raw())
}

/// Largest and mean absolute difference.
fn diff(a: &[u8], b: &[u8]) -> (u8, f64) {
    assert_eq!(a.len(), b.len());
    let d: Vec<u8> = a.iter().zip(b).map(|(x, y)| x.abs_diff(*y)).collect();
    let max = d.iter().copied().max().unwrap_or(0);
    (
        max,
        d.iter().map(|&x| x as f64).sum::<f64>() / d.len() as f64,
    )
}

#[test]
fn jpeg_luma_matches_libjpeg_grayscale() {
    let (w, h, want) = pgm("frame.pgm");
    let mut out = Vec::new();
    assert_eq!(
        Decoder::new()
            .jpeg(&fixture("frame.jpg"), &mut out)
            .unwrap(),
        (w, h)
    );
    // Two IDCTs may round differently; a wrong plane or colour would be far off.
    let (max, mean) = diff(&out[..w * h], &want);
    assert!(max <= 2 && mean < 0.5, "max {max}, mean {mean}");
}

#[test]
fn jpeg_without_huffman_tables_uses_the_standard_ones() {
    let mut with = Vec::new();
    let mut without = Vec::new();
    let mut decoder = Decoder::new();
    decoder.jpeg(&fixture("frame.jpg"), &mut with).unwrap();
    decoder.jpeg(&fixture("nodht.jpg"), &mut without).unwrap();
    assert_eq!(with, without);
}

#[test]
fn truncated_and_foreign_bytes_are_errors() {
    let mut out = Vec::new();
    let mut decoder = Decoder::new();
    let e = decoder
        .jpeg(&fixture("truncated.jpg"), &mut out)
        .unwrap_err();
    assert!(e.contains("JPEG"), "{e}");
    assert!(decoder.jpeg(b"not a jpeg at all", &mut out).is_err());
    assert!(decoder.jpeg(&[], &mut out).is_err());
    // The decoder still works after errors.
    decoder.jpeg(&fixture("frame.jpg"), &mut out).unwrap();
}

#[test]
fn packed_formats_take_the_luma_bytes_with_strides() {
    let (w, h, stride) = (3usize, 2usize, 10usize);
    // YUYV rows: Y0 U Y1 V Y2 U, then 4 padding bytes.
    let mut yuyv = vec![0xEE; stride * h];
    for y in 0..h {
        for x in 0..w {
            yuyv[y * stride + 2 * x] = (10 * y + x) as u8;
            yuyv[y * stride + 2 * x + 1] = 200;
        }
    }
    let mut out = Vec::new();
    packed(&yuyv, w, h, stride, PixelFormat::Yuyv, &mut out).unwrap();
    assert_eq!(&out[..w * h], &[0, 1, 2, 10, 11, 12]);
    // Shorter than the last row needs: an error, not a panic.
    assert!(packed(
        &yuyv[..stride + 2 * w - 1],
        w,
        h,
        stride,
        PixelFormat::Yuyv,
        &mut out
    )
    .is_err());
}

#[test]
fn buffers_are_reused_not_regrown() {
    let mut out = Vec::new();
    let mut decoder = Decoder::new();
    decoder.jpeg(&fixture("frame.jpg"), &mut out).unwrap();
    let (ptr, cap) = (out.as_ptr(), out.capacity());
    for _ in 0..10 {
        decoder.jpeg(&fixture("nodht.jpg"), &mut out).unwrap();
    }
    assert_eq!((out.as_ptr(), out.capacity()), (ptr, cap));
}
