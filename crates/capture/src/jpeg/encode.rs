//! A baseline JPEG encoder for 8-bit gray frames: what `homing record`
//! stores and any JPEG reader (ours, libjpeg) decodes.
//!
//! One component, the standard luminance quantisation table scaled by the
//! quality as libjpeg scales it, the standard Huffman tables (Annex K.3), a
//! separable floating-point DCT. Edge blocks repeat the last column and row.
//! Everything goes into the caller's `Vec`, which only grows.

use super::tables::{AC_LUMA, DC_LUMA, ZIGZAG};

/// The standard luminance quantisation table (Annex K.1), natural order.
const LUMA_QUANT: [u16; 64] = [
    16, 11, 10, 16, 24, 40, 51, 61, 12, 12, 14, 19, 26, 58, 60, 55, 14, 13, 16, 24, 40, 57, 69, 56,
    14, 17, 22, 29, 51, 87, 80, 62, 18, 22, 37, 56, 68, 109, 103, 77, 24, 35, 55, 64, 81, 104, 113,
    92, 49, 64, 78, 87, 103, 121, 120, 101, 72, 92, 95, 98, 112, 100, 103, 99,
];

/// Why a frame could not be encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EncodeError {
    /// Width or height is 0 or above 65 535 (what a JPEG header holds).
    BadSize {
        /// Width in pixels.
        width: usize,
        /// Height in pixels.
        height: usize,
    },
    /// Fewer pixels than width × height.
    Short {
        /// Bytes given.
        got: usize,
        /// Bytes needed.
        needed: usize,
    },
}

impl std::fmt::Display for EncodeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EncodeError::BadSize { width, height } => write!(
                f,
                "cannot encode a {width}x{height} frame as JPEG: each side must be 1 to 65535"
            ),
            EncodeError::Short { got, needed } => write!(
                f,
                "cannot encode: {got} bytes of pixels where the frame has {needed}"
            ),
        }
    }
}

impl std::error::Error for EncodeError {}

/// A code: its bits (right-aligned) and their number.
#[derive(Debug, Clone, Copy, Default)]
struct Code {
    bits: u16,
    len: u8,
}

/// The codes of a Huffman table given as counts per length and symbols.
fn codes<const N: usize>(table: &([u8; 16], [u8; N])) -> [Code; 256] {
    let mut out = [Code::default(); 256];
    let (counts, symbols) = table;
    let (mut code, mut k) = (0u16, 0usize);
    for (len, &count) in counts.iter().enumerate() {
        for _ in 0..count {
            out[symbols[k] as usize] = Code {
                bits: code,
                len: len as u8 + 1,
            };
            code += 1;
            k += 1;
        }
        code <<= 1;
    }
    out
}

/// Entropy-coded bits, with 0xFF bytes stuffed.
struct BitWriter<'a> {
    out: &'a mut Vec<u8>,
    acc: u32,
    n: u32,
}

impl BitWriter<'_> {
    fn put(&mut self, bits: u32, len: u32) {
        if len == 0 {
            return;
        }
        self.acc = (self.acc << len) | (bits & ((1 << len) - 1));
        self.n += len;
        while self.n >= 8 {
            self.n -= 8;
            let byte = (self.acc >> self.n) as u8;
            self.out.push(byte);
            if byte == 0xFF {
                self.out.push(0);
            }
        }
        self.acc &= (1 << self.n) - 1;
    }

    /// Pads the last byte with 1 bits.
    fn finish(&mut self) {
        if self.n > 0 {
            let pad = 8 - self.n;
            self.put((1 << pad) - 1, pad);
        }
    }
}

/// The number of bits of `v`'s magnitude, and its JPEG value bits.
fn category(v: i32) -> (u32, u32) {
    let size = 32 - v.unsigned_abs().leading_zeros();
    let bits = if v < 0 { (v - 1) as u32 } else { v as u32 };
    (size, bits)
}

/// Appends `pixels` (`width`×`height`, rows `width` bytes apart) as a
/// baseline gray JPEG of `quality` (1 to 100, clamped; 90 is typical) to `out`.
pub fn encode_gray(
    pixels: &[u8],
    width: usize,
    height: usize,
    quality: u8,
    out: &mut Vec<u8>,
) -> Result<(), EncodeError> {
    if width == 0 || height == 0 || width > 65_535 || height > 65_535 {
        return Err(EncodeError::BadSize { width, height });
    }
    let needed = width * height;
    if pixels.len() < needed {
        return Err(EncodeError::Short {
            got: pixels.len(),
            needed,
        });
    }
    // libjpeg's scaling of the table by quality.
    let q = quality.clamp(1, 100) as u32;
    let scale = if q < 50 { 5000 / q } else { 200 - 2 * q };
    let quant: [u16; 64] =
        core::array::from_fn(|i| ((LUMA_QUANT[i] as u32 * scale + 50) / 100).clamp(1, 255) as u16);
    header(out, width, height, &quant);
    let (dc, ac) = (codes(&DC_LUMA), codes(&AC_LUMA));
    let cos = dct_table();
    let mut bits = BitWriter { out, acc: 0, n: 0 };
    let mut previous = 0i32;
    let mut block = [0f32; 64];
    for by in (0..height).step_by(8) {
        for bx in (0..width).step_by(8) {
            for (i, b) in block.iter_mut().enumerate() {
                let (x, y) = ((bx + i % 8).min(width - 1), (by + i / 8).min(height - 1));
                *b = pixels[y * width + x] as f32 - 128.0;
            }
            let coef = fdct(&block, &cos);
            // Within the standard tables' categories: AC to 10 bits, DC to 11.
            let z: [i32; 64] = core::array::from_fn(|k| {
                let i = ZIGZAG[k] as usize;
                let limit = if k == 0 { 2047 } else { 1023 };
                ((coef[i] / quant[i] as f32).round() as i32).clamp(-limit, limit)
            });
            let diff = (z[0] - previous).clamp(-2047, 2047);
            previous += diff;
            let (size, value) = category(diff);
            let c = dc[size as usize];
            bits.put(c.bits as u32, c.len as u32);
            bits.put(value, size);
            let mut run = 0;
            for &v in &z[1..] {
                if v == 0 {
                    run += 1;
                    continue;
                }
                while run >= 16 {
                    let zrl = ac[0xF0];
                    bits.put(zrl.bits as u32, zrl.len as u32);
                    run -= 16;
                }
                let (size, value) = category(v);
                let c = ac[(run << 4 | size) as usize];
                bits.put(c.bits as u32, c.len as u32);
                bits.put(value, size);
                run = 0;
            }
            if run > 0 {
                let eob = ac[0];
                bits.put(eob.bits as u32, eob.len as u32);
            }
        }
    }
    bits.finish();
    out.extend_from_slice(&[0xFF, 0xD9]);
    Ok(())
}

/// SOI, DQT, SOF0 (one component), DHT (the standard luma tables), SOS.
fn header(out: &mut Vec<u8>, width: usize, height: usize, quant: &[u16; 64]) {
    out.extend_from_slice(&[0xFF, 0xD8]);
    out.extend_from_slice(&[0xFF, 0xDB, 0, 67, 0]);
    out.extend(ZIGZAG.iter().map(|&i| quant[i as usize] as u8));
    let (w, h) = ((width as u16).to_be_bytes(), (height as u16).to_be_bytes());
    out.extend_from_slice(&[0xFF, 0xC0, 0, 11, 8, h[0], h[1], w[0], w[1], 1, 1, 0x11, 0]);
    for (class, counts, symbols) in [
        (0x00, &DC_LUMA.0, &DC_LUMA.1[..]),
        (0x10, &AC_LUMA.0, &AC_LUMA.1[..]),
    ] {
        let len = (2 + 1 + 16 + symbols.len()) as u16;
        out.extend_from_slice(&[0xFF, 0xC4]);
        out.extend_from_slice(&len.to_be_bytes());
        out.push(class);
        out.extend_from_slice(counts);
        out.extend_from_slice(symbols);
    }
    out.extend_from_slice(&[0xFF, 0xDA, 0, 8, 1, 1, 0x00, 0, 63, 0]);
}

/// `cos((2x + 1) u π / 16)` scaled by the DCT's `c(u) / 2`, as [u][x].
fn dct_table() -> [[f32; 8]; 8] {
    core::array::from_fn(|u| {
        let c = if u == 0 {
            std::f32::consts::FRAC_1_SQRT_2
        } else {
            1.0
        };
        core::array::from_fn(|x| {
            0.5 * c * (((2 * x + 1) as f32) * u as f32 * std::f32::consts::PI / 16.0).cos()
        })
    })
}

/// The 8×8 forward DCT of `block` (row-major), separably: rows, then columns.
fn fdct(block: &[f32; 64], cos: &[[f32; 8]; 8]) -> [f32; 64] {
    let mut rows = [0f32; 64];
    for y in 0..8 {
        for u in 0..8 {
            rows[y * 8 + u] = (0..8).map(|x| cos[u][x] * block[y * 8 + x]).sum();
        }
    }
    let mut out = [0f32; 64];
    for v in 0..8 {
        for u in 0..8 {
            out[v * 8 + u] = (0..8).map(|y| cos[v][y] * rows[y * 8 + u]).sum();
        }
    }
    out
}
