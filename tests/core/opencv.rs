//! The median and the grayscale conversion are bit-identical to OpenCV's
//! `medianBlur` and `cvtColor(RGB2GRAY)`: vectors made by
//! `fixtures/opencv/generate.py` (OpenCV 5.1.0), checked packed and strided.

use homing_core::{median, to_gray, FrameMut, FrameRef, PackedFrame, PixelFormat};

fn le16(b: &[u8]) -> usize {
    u16::from_le_bytes([b[0], b[1]]) as usize
}

#[test]
fn median_matches_opencv() {
    let data = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/fixtures/opencv/median.bin"
    ))
    .unwrap();
    let mut at = 0;
    let mut cases = 0;
    while at < data.len() {
        let (w, h, k) = (
            le16(&data[at..]),
            le16(&data[at + 2..]),
            le16(&data[at + 4..]),
        );
        at += 6;
        let src = &data[at..at + w * h];
        let want = &data[at + w * h..at + 2 * w * h];
        at += 2 * w * h;
        for stride in [w, w + 3] {
            let mut padded = vec![7u8; stride * h];
            for y in 0..h {
                padded[y * stride..y * stride + w].copy_from_slice(&src[y * w..(y + 1) * w]);
            }
            let frame = FrameRef::new(&padded, w, h, stride).unwrap();
            let mut out = vec![0u8; w * h];
            let mut scratch = vec![0u8; homing_core::median::scratch_len(w, k)];
            median(
                &frame,
                &mut FrameMut::packed(&mut out, w, h).unwrap(),
                k,
                &mut scratch,
            )
            .unwrap();
            assert_eq!(out, want, "{w}x{h} k={k} stride={stride}");
        }
        cases += 1;
    }
    assert_eq!(cases, 252);
}

#[test]
fn gray_matches_opencv() {
    let data = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/fixtures/opencv/gray.bin"
    ))
    .unwrap();
    let n = u32::from_le_bytes(data[..4].try_into().unwrap()) as usize;
    let rgb = &data[4..4 + 3 * n];
    let want = &data[4 + 3 * n..4 + 4 * n];
    let bgr: Vec<u8> = rgb.chunks(3).flat_map(|p| [p[2], p[1], p[0]]).collect();
    let rgba: Vec<u8> = rgb.chunks(3).flat_map(|p| [p[0], p[1], p[2], 9]).collect();
    for (bytes, format) in [
        (rgb, PixelFormat::Rgb24),
        (&bgr[..], PixelFormat::Bgr24),
        (&rgba[..], PixelFormat::Rgba32),
    ] {
        let src = PackedFrame::new(bytes, n, 1, bytes.len(), format).unwrap();
        let mut out = vec![0u8; n];
        to_gray(&src, &mut FrameMut::packed(&mut out, n, 1).unwrap()).unwrap();
        assert_eq!(out, want, "{format:?}");
    }
}
