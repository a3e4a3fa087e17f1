//! Baseline JPEG → its luma plane, with no allocation.
//!
//! A camera's MJPEG frame is a baseline (sequential, Huffman-coded, 8-bit)
//! JPEG, usually YCbCr 4:2:2 or 4:2:0. The tracker needs only the luma, so
//! this decoder entropy-decodes the chroma blocks only to step over their bits
//! (no dequantisation, no IDCT, no upsampling, no colour conversion) and runs
//! the IDCT on the luma blocks alone, straight into the caller's frame. The
//! IDCT is libjpeg's integer `islow`, so the plane is bit-identical to what
//! libjpeg (and OpenCV's `IMREAD_GRAYSCALE`) decodes. Frames without Huffman
//! tables, as many UVC cameras send, get the standard tables of the JPEG
//! specification (Annex K.3). All state lives in fixed-size tables inside
//! the decoder ([`crate::decode::Decoder`]); decoding a frame allocates nothing.
//!
//! Progressive, arithmetic-coded, lossless, 12-bit and CMYK JPEGs are refused
//! as [`JpegError::Unsupported`], naming the kind: cameras do not send them, and
//! the file source reads them through the `image` crate instead.
//!
//! | module | what it does |
//! |---|---|
//! | `markers` | finds the marker segments, reads the frame header |
//! | `huffman` | Huffman tables as one-load lookups |
//! | `bits` | the entropy-coded bit stream |
//! | `scan` | the MCUs: luma blocks decoded, chroma blocks stepped over |
//! | `idct` | the IDCT, one module per instruction set, chosen once |
//! | `tables` | the zigzag order and the standard Huffman tables |
//! | `error` | what went wrong, as values |

mod bits;
mod encode;
mod error;
mod huffman;
mod idct;
mod markers;
mod scan;
mod tables;
#[cfg(test)]
mod tests;

pub use encode::{encode_gray, encode_rgb, EncodeError};
pub use error::{Data, JpegError, Scan, Segment, Table, Unsupported};
use huffman::Huffman;
use idct::Idct;
use markers::{parse_frame, segment};
use tables::{AC_CHROMA, AC_LUMA, DC_CHROMA, DC_LUMA};

/// The largest frame side accepted, in pixels: a corrupt header cannot make
/// the decoder ask for more than 64 MiB.
pub const MAX_SIDE: usize = 8192;

/// Decoding tables, kept so that a frame allocates nothing: each frame defines
/// its own (it inherits none from the frame before).
pub(crate) struct Jpeg {
    /// The IDCT build this CPU runs, chosen once.
    idct: Idct,
    quant: [[u16; 64]; 4],
    quant_defined: [bool; 4],
    dc: [Huffman; 4],
    ac: [Huffman; 4],
}

impl Default for Jpeg {
    fn default() -> Self {
        Jpeg {
            idct: Idct::detect(),
            quant: [[0; 64]; 4],
            quant_defined: [false; 4],
            dc: [Huffman::EMPTY; 4],
            ac: [Huffman::EMPTY; 4],
        }
    }
}

impl Jpeg {
    /// Decodes the luma plane of the JPEG `b` into `out[..width * height]`
    /// (grown if shorter, never shrunk); returns (width, height) in pixels.
    pub(crate) fn luma(
        &mut self,
        b: &[u8],
        out: &mut Vec<u8>,
    ) -> Result<(usize, usize), JpegError> {
        if b.len() < 4 || b[0] != 0xFF || b[1] != 0xD8 {
            return Err(JpegError::NotJpeg);
        }
        self.quant_defined = [false; 4];
        self.dc.iter_mut().for_each(|t| t.defined = false);
        self.ac.iter_mut().for_each(|t| t.defined = false);
        let mut frame = None;
        let mut restart = 0;
        let mut i = 2;
        loop {
            let (marker, body, next) = segment(b, i)?;
            match marker {
                0xC0 | 0xC1 => frame = Some(parse_frame(body)?),
                0xC2 | 0xC6 | 0xCA | 0xCE => return Err(Unsupported::Progressive.into()),
                0xC3 | 0xC7 | 0xCB | 0xCF => return Err(Unsupported::Lossless.into()),
                0xC5 | 0xC9 | 0xCD => return Err(Unsupported::Arithmetic.into()),
                0xC4 => self.tables(body)?,
                0xDB => self.quantisation(body)?,
                0xDD => {
                    let r = body.get(..2).ok_or(JpegError::ShortSegment(Segment::Dri))?;
                    restart = usize::from(u16::from_be_bytes([r[0], r[1]]));
                }
                0xDA => {
                    let f = frame.as_ref().ok_or(Scan::BeforeFrame)?;
                    return self.scan(b, body, next, f, restart, out);
                }
                0xD9 => return Err(Scan::Missing.into()),
                _ => {}
            }
            i = next;
        }
    }

    /// Reads DHT tables.
    fn tables(&mut self, mut body: &[u8]) -> Result<(), JpegError> {
        let short = JpegError::ShortSegment(Segment::Dht);
        while !body.is_empty() {
            let head = body.get(..17).ok_or(short)?;
            let (class, id) = (head[0] >> 4, usize::from(head[0] & 15));
            let counts: [u8; 16] = head[1..17].try_into().unwrap_or([0; 16]);
            let n: usize = counts.iter().map(|&c| usize::from(c)).sum();
            let symbols = body.get(17..17 + n).ok_or(short)?;
            let table = match class {
                0 => self.dc.get_mut(id),
                1 => self.ac.get_mut(id),
                _ => None,
            }
            .ok_or(Table::HuffmanId {
                class,
                id: id as u8,
            })?;
            table.set(class == 1, &counts, symbols)?;
            body = &body[17 + n..];
        }
        Ok(())
    }

    /// Reads DQT tables (8- or 16-bit entries, in zigzag order).
    fn quantisation(&mut self, mut body: &[u8]) -> Result<(), JpegError> {
        while let Some(&head) = body.first() {
            let (wide, id) = (head >> 4, usize::from(head & 15));
            let len = if wide == 0 { 64 } else { 128 };
            let values = body
                .get(1..1 + len)
                .ok_or(JpegError::ShortSegment(Segment::Dqt))?;
            let table = self
                .quant
                .get_mut(id)
                .ok_or(Table::QuantisationId(id as u8))?;
            for (k, q) in table.iter_mut().enumerate() {
                *q = if wide == 0 {
                    u16::from(values[k])
                } else {
                    u16::from_be_bytes([values[2 * k], values[2 * k + 1]])
                };
            }
            self.quant_defined[id] = true;
            body = &body[1 + len..];
        }
        Ok(())
    }

    /// Installs the standard Huffman tables (JPEG Annex K.3): DC/AC 0 luma, 1 chroma.
    pub(super) fn standard_tables(&mut self) -> Result<(), Table> {
        self.dc[0].set(false, &DC_LUMA.0, &DC_LUMA.1)?;
        self.dc[1].set(false, &DC_CHROMA.0, &DC_CHROMA.1)?;
        self.ac[0].set(true, &AC_LUMA.0, &AC_LUMA.1)?;
        self.ac[1].set(true, &AC_CHROMA.0, &AC_CHROMA.1)
    }
}
