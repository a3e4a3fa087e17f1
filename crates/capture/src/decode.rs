//! Camera and file bytes → 8-bit gray frames in a caller buffer.
//!
//! Packed YUYV/UYVY/GREY take the luma bytes (core's [`to_gray`], honouring
//! the row stride); JPEG decodes the luma plane only (`zune-jpeg` with a Luma
//! output colour space), skipping the colour conversion a full decode does.
//! UVC cameras often send MJPEG frames without Huffman tables, relying on the
//! standard ones: such frames get an `AVI1` APP0 marker spliced in (into a
//! reused scratch buffer), which makes the decoder use the standard tables.

use homing_core::{to_gray, FrameMut, PackedFrame, PixelFormat};
use zune_core::bytestream::ZCursor;
use zune_core::colorspace::ColorSpace;
use zune_core::options::DecoderOptions;
use zune_jpeg::JpegDecoder;

/// The APP0 segment that marks a JPEG as an AVI MJPEG frame: standard Huffman tables apply.
const AVI1_APP0: [u8; 9] = [0xFF, 0xE0, 0x00, 0x07, b'A', b'V', b'I', b'1', 0x00];

/// Reusable decoding state: after the first frame of a size, nothing allocates.
#[derive(Default)]
pub struct Decoder {
    scratch: Vec<u8>,
}

/// Grows `out` to hold `len` bytes (never shrinks, so steady state allocates nothing).
fn fit(out: &mut Vec<u8>, len: usize) {
    if out.len() < len {
        out.resize(len, 0);
    }
}

impl Decoder {
    /// A decoder with no scratch yet.
    pub fn new() -> Self {
        Decoder::default()
    }

    /// Decodes the luma of the JPEG in `bytes` into `out[..w*h]`; returns (w, h) in pixels.
    pub fn jpeg(&mut self, bytes: &[u8], out: &mut Vec<u8>) -> Result<(usize, usize), String> {
        let data = match scan_tables(bytes)? {
            Tables::Present => bytes,
            Tables::Missing => {
                self.scratch.clear();
                self.scratch.extend_from_slice(&bytes[..2]);
                self.scratch.extend_from_slice(&AVI1_APP0);
                self.scratch.extend_from_slice(&bytes[2..]);
                &self.scratch
            }
        };
        let options = DecoderOptions::default()
            .jpeg_set_out_colorspace(ColorSpace::Luma)
            .set_strict_mode(true);
        let mut decoder = JpegDecoder::new_with_options(ZCursor::new(data), options);
        decoder
            .decode_headers()
            .map_err(|e| format!("JPEG: {e:?}"))?;
        let (w, h) = decoder
            .dimensions()
            .ok_or_else(|| "JPEG: no frame header".to_owned())?;
        let len = decoder
            .output_buffer_size()
            .ok_or_else(|| "JPEG: no frame header".to_owned())?;
        if len != w * h {
            return Err(format!("JPEG: {len} luma bytes for {w}x{h}"));
        }
        fit(out, len);
        decoder
            .decode_into(&mut out[..len])
            .map_err(|e| format!("JPEG: {e:?}"))?;
        Ok((w, h))
    }
}

/// Converts one packed `format` frame (rows `stride` bytes apart) to gray in `out[..w*h]`.
pub fn packed(
    bytes: &[u8],
    width: usize,
    height: usize,
    stride: usize,
    format: PixelFormat,
    out: &mut Vec<u8>,
) -> Result<(), String> {
    let src = PackedFrame::new(bytes, width, height, stride, format).map_err(|e| e.to_string())?;
    fit(out, width * height);
    let mut dst =
        FrameMut::packed(&mut out[..width * height], width, height).map_err(|e| e.to_string())?;
    to_gray(&src, &mut dst).map_err(|e| e.to_string())
}

/// Whether a JPEG brings its Huffman tables.
#[derive(Debug, PartialEq, Eq)]
enum Tables {
    /// DHT segments (or an AVI1 marker, which means the standard tables).
    Present,
    /// Neither before the first scan: the standard tables are meant.
    Missing,
}

/// Walks the marker segments up to the first scan.
fn scan_tables(b: &[u8]) -> Result<Tables, String> {
    if b.len() < 4 || b[0] != 0xFF || b[1] != 0xD8 {
        return Err("not a JPEG (no SOI marker)".into());
    }
    let mut i = 2;
    while i + 4 <= b.len() {
        if b[i] != 0xFF {
            return Err(format!("JPEG: bad marker at byte {i}"));
        }
        let marker = b[i + 1];
        if marker == 0xFF {
            i += 1; // fill byte
            continue;
        }
        let len = u16::from_be_bytes([b[i + 2], b[i + 3]]) as usize;
        match marker {
            0xC4 => return Ok(Tables::Present),
            0xE0 if b.get(i + 4..i + 9) == Some(b"AVI1\0") => return Ok(Tables::Present),
            0xDA => return Ok(Tables::Missing),
            _ => {}
        }
        if len < 2 {
            return Err(format!("JPEG: segment length {len} at byte {i}"));
        }
        i += 2 + len;
    }
    Err("JPEG: truncated before the first scan".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_tables_and_their_absence() {
        let dht = [0xFF, 0xD8, 0xFF, 0xC4, 0x00, 0x02, 0xFF, 0xDA, 0x00, 0x02];
        assert_eq!(scan_tables(&dht), Ok(Tables::Present));
        let none = [0xFF, 0xD8, 0xFF, 0xDB, 0x00, 0x02, 0xFF, 0xDA, 0x00, 0x02];
        assert_eq!(scan_tables(&none), Ok(Tables::Missing));
        let mut avi = vec![0xFF, 0xD8];
        avi.extend_from_slice(&AVI1_APP0);
        avi.extend_from_slice(&[0xFF, 0xDA, 0x00, 0x02]);
        assert_eq!(scan_tables(&avi), Ok(Tables::Present));
        assert!(scan_tables(&[0x89, b'P', b'N', b'G']).is_err());
        assert!(scan_tables(&[0xFF, 0xD8, 0xFF, 0xDB, 0x00]).is_err());
        assert!(scan_tables(&[0xFF, 0xD8, 0xFF, 0xDB, 0x00, 0x00, 0, 0]).is_err());
    }
}
