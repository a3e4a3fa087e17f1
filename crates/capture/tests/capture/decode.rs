//! Frame decoding against fixtures made by OpenCV (`fixtures/capture/make.py`).

use homing_capture::decode::{packed, Decoder};
use homing_capture::jpeg::{JpegError, Scan, Unsupported};
use homing_core::PixelFormat;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/capture/");

fn fixture(name: &str) -> Vec<u8> {
    std::fs::read(format!("{DIR}{name}")).unwrap()
}

fn pgm(name: &str) -> (usize, usize, Vec<u8>) {
    let img = image::open(format!("{DIR}{name}")).unwrap().into_luma8();
    (img.width() as usize, img.height() as usize, img.into_raw())
}

#[test]
fn jpeg_luma_is_libjpeg_grayscale_exactly() {
    let (w, h, want) = pgm("frame.pgm");
    let mut out = Vec::new();
    assert_eq!(
        Decoder::new()
            .jpeg(&fixture("frame.jpg"), &mut out)
            .unwrap(),
        (w, h)
    );
    // The same integer IDCT as libjpeg's: bit-identical.
    assert_eq!(out[..w * h], want);
}

#[test]
fn every_jpeg_layout_is_libjpeg_grayscale_exactly() {
    // 4:2:0, 4:2:2 at 61x37, 4:4:4, restart markers, one gray component.
    let mut decoder = Decoder::new();
    for name in [
        "frame",
        "layouts/s422",
        "layouts/s444",
        "layouts/restart",
        "layouts/gray",
    ] {
        let (w, h, want) = pgm(&format!("{name}.pgm"));
        let mut out = Vec::new();
        assert_eq!(
            decoder.jpeg(&fixture(&format!("{name}.jpg")), &mut out),
            Ok((w, h)),
            "{name}"
        );
        assert_eq!(out[..w * h], want, "{name}");
    }
}

#[test]
fn corrupt_jpegs_are_errors_never_panics() {
    let mut decoder = Decoder::new();
    let mut out = Vec::new();
    for name in [
        "frame.jpg",
        "layouts/restart.jpg",
        "layouts/s422.jpg",
        "layouts/gray.jpg",
    ] {
        let good = fixture(name);
        // Every truncation: the headers or the entropy data end early.
        let mut truncated_errors = 0;
        for len in 0..good.len() - 2 {
            truncated_errors += usize::from(decoder.jpeg(&good[..len], &mut out).is_err());
        }
        // At least everything cut before the scan data's last bytes fails.
        assert!(
            truncated_errors > good.len() / 2,
            "{name}: {truncated_errors}"
        );
        // Random byte damage anywhere: an error or some picture, never a panic.
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..2000 {
            let mut bad = good.clone();
            for _ in 0..1 + seed % 4 {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                let at = (seed >> 16) as usize % bad.len();
                bad[at] = (seed >> 8) as u8;
            }
            let _ = decoder.jpeg(&bad, &mut out);
        }
    }
    // The decoder still decodes a good frame exactly after all that.
    let (w, h, want) = pgm("frame.pgm");
    decoder.jpeg(&fixture("frame.jpg"), &mut out).unwrap();
    assert_eq!(out[..w * h], want);
}

#[test]
fn unsupported_and_damaged_jpegs_say_what_is_wrong() {
    let mut decoder = Decoder::new();
    let mut out = Vec::new();
    let good = fixture("layouts/restart.jpg");
    let sof = good.windows(2).position(|m| m == [0xFF, 0xC0]).unwrap();
    let with = |at: usize, bytes: &[u8]| {
        let mut b = good.clone();
        b[at..at + bytes.len()].copy_from_slice(bytes);
        b
    };
    let progressive = decoder.jpeg(&with(sof, &[0xFF, 0xC2]), &mut out);
    assert_eq!(
        progressive,
        Err(JpegError::Unsupported(Unsupported::Progressive))
    );
    assert_eq!(
        progressive.unwrap_err().to_string(),
        "JPEG: progressive, not supported"
    );
    let truncated = decoder.jpeg(&good[..good.len() / 2], &mut out);
    assert!(
        matches!(truncated, Err(JpegError::Truncated { rows: 0, of: 3 })),
        "{truncated:?}"
    );
    assert_eq!(
        truncated.unwrap_err().to_string(),
        "JPEG: data ends after 0 of 3 MCU rows"
    );
    let sos = good.windows(2).position(|m| m == [0xFF, 0xDA]).unwrap();
    assert_eq!(
        decoder.jpeg(&with(sos + 4, &[9]), &mut out),
        Err(JpegError::BadScan(Scan::Components(9)))
    );
    let mut err = |b: &[u8]| decoder.jpeg(b, &mut out).unwrap_err().to_string();
    // A header claiming 60000x60000 is refused before any allocation.
    let huge = err(&with(sof + 5, &[0xEA, 0x60, 0xEA, 0x60]));
    assert!(huge.contains("60000x60000"), "{huge}");
    assert!(err(&with(sos + 4, &[9])).contains("scan of 9 components"));

    let rst = good.windows(2).position(|m| m == [0xFF, 0xD0]).unwrap();
    assert!(err(&with(rst, &[0xFF, 0xD3])).contains("restart"));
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
    assert!(e.to_string().contains("JPEG"), "{e}");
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
