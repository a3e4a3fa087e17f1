//! A baseline JPEG encoder for 8-bit gray frames (what `homing record`
//! stores and any JPEG reader, ours or libjpeg, decodes) and for RGB frames
//! as YCbCr 4:2:0 (the live view's stream).
//!
//! The standard quantisation tables scaled by the quality as libjpeg scales
//! them, the standard Huffman tables (Annex K.3), a
//! separable floating-point DCT. Edge blocks repeat the last column and row.
//! Everything goes into the caller's `Vec`, which only grows.

use super::tables::{AC_CHROMA, AC_LUMA, DC_CHROMA, DC_LUMA, ZIGZAG};

/// The standard luminance quantisation table (Annex K.1), natural order.
const LUMA_QUANT: [u16; 64] = [
    16, 11, 10, 16, 24, 40, 51, 61, 12, 12, 14, 19, 26, 58, 60, 55, 14, 13, 16, 24, 40, 57, 69, 56,
    14, 17, 22, 29, 51, 87, 80, 62, 18, 22, 37, 56, 68, 109, 103, 77, 24, 35, 55, 64, 81, 104, 113,
    92, 49, 64, 78, 87, 103, 121, 120, 101, 72, 92, 95, 98, 112, 100, 103, 99,
];

/// The standard chrominance quantisation table (Annex K.1), natural order.
const CHROMA_QUANT: [u16; 64] = {
    let mut t = [99u16; 64];
    let top = [
        [17, 18, 24, 47],
        [18, 21, 26, 66],
        [24, 26, 56, 99],
        [47, 66, 99, 99],
    ];
    let mut i = 0;
    while i < 16 {
        t[(i / 4) * 8 + i % 4] = top[i / 4][i % 4];
        i += 1;
    }
    t
};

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
    check(pixels, width, height, 1)?;
    let luma = Component::new(&LUMA_QUANT, quality, &DC_LUMA, &AC_LUMA);
    header(out, width, height, &[&luma], &[(0x11, 0)]);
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
            luma.block(&mut bits, &block, &cos, &mut previous);
        }
    }
    bits.finish();
    out.extend_from_slice(&[0xFF, 0xD9]);
    Ok(())
}

/// Appends `pixels` (`width`×`height` RGB, 3 bytes a pixel, rows `3 × width`
/// bytes apart) as a baseline YCbCr 4:2:0 JPEG of `quality` (1 to 100,
/// clamped) to `out`: what a browser shows.
pub fn encode_rgb(
    pixels: &[u8],
    width: usize,
    height: usize,
    quality: u8,
    out: &mut Vec<u8>,
) -> Result<(), EncodeError> {
    check(pixels, width, height, 3)?;
    let luma = Component::new(&LUMA_QUANT, quality, &DC_LUMA, &AC_LUMA);
    let chroma = Component::new(&CHROMA_QUANT, quality, &DC_CHROMA, &AC_CHROMA);
    header(
        out,
        width,
        height,
        &[&luma, &chroma],
        &[(0x22, 0), (0x11, 1), (0x11, 1)],
    );
    let cos = dct_table();
    let mut bits = BitWriter { out, acc: 0, n: 0 };
    let mut previous = [0i32; 3];
    // One 16×16 MCU as Y, Cb, Cr planes, edges repeating the last pixel.
    let (mut y, mut cb, mut cr) = ([0f32; 256], [0f32; 256], [0f32; 256]);
    let mut block = [0f32; 64];
    for my in (0..height).step_by(16) {
        for mx in (0..width).step_by(16) {
            for i in 0..256 {
                let (px, py) = ((mx + i % 16).min(width - 1), (my + i / 16).min(height - 1));
                let p = &pixels[3 * (py * width + px)..][..3];
                let (r, g, b) = (p[0] as f32, p[1] as f32, p[2] as f32);
                y[i] = 0.299 * r + 0.587 * g + 0.114 * b - 128.0;
                cb[i] = -0.168_736 * r - 0.331_264 * g + 0.5 * b;
                cr[i] = 0.5 * r - 0.418_688 * g - 0.081_312 * b;
            }
            for (ox, oy) in [(0, 0), (8, 0), (0, 8), (8, 8)] {
                for (i, v) in block.iter_mut().enumerate() {
                    *v = y[(oy + i / 8) * 16 + ox + i % 8];
                }
                luma.block(&mut bits, &block, &cos, &mut previous[0]);
            }
            for (plane, c) in [(&cb, 1), (&cr, 2)] {
                for (i, v) in block.iter_mut().enumerate() {
                    let (x, y) = (2 * (i % 8), 2 * (i / 8));
                    let at = |dx: usize, dy: usize| plane[(y + dy) * 16 + x + dx];
                    *v = (at(0, 0) + at(1, 0) + at(0, 1) + at(1, 1)) * 0.25;
                }
                chroma.block(&mut bits, &block, &cos, &mut previous[c]);
            }
        }
    }
    bits.finish();
    out.extend_from_slice(&[0xFF, 0xD9]);
    Ok(())
}

/// Checks the size and that `pixels` holds `channels` bytes a pixel.
fn check(pixels: &[u8], width: usize, height: usize, channels: usize) -> Result<(), EncodeError> {
    if width == 0 || height == 0 || width > 65_535 || height > 65_535 {
        return Err(EncodeError::BadSize { width, height });
    }
    let needed = width * height * channels;
    if pixels.len() < needed {
        return Err(EncodeError::Short {
            got: pixels.len(),
            needed,
        });
    }
    Ok(())
}

/// One component's quantisation and Huffman tables.
struct Component<'t> {
    quant: [u16; 64],
    dc: [Code; 256],
    ac: [Code; 256],
    dc_spec: (&'t [u8; 16], &'t [u8]),
    ac_spec: (&'t [u8; 16], &'t [u8]),
}

impl<'t> Component<'t> {
    /// `base` scaled by `quality` as libjpeg scales it, with these Huffman tables.
    fn new<const D: usize, const A: usize>(
        base: &[u16; 64],
        quality: u8,
        dc: &'t ([u8; 16], [u8; D]),
        ac: &'t ([u8; 16], [u8; A]),
    ) -> Self {
        let q = quality.clamp(1, 100) as u32;
        let scale = if q < 50 { 5000 / q } else { 200 - 2 * q };
        Component {
            quant: core::array::from_fn(|i| {
                ((base[i] as u32 * scale + 50) / 100).clamp(1, 255) as u16
            }),
            dc: codes(dc),
            ac: codes(ac),
            dc_spec: (&dc.0, &dc.1),
            ac_spec: (&ac.0, &ac.1),
        }
    }

    /// Codes one 8×8 block of level-shifted samples; `previous` is the
    /// component's last DC.
    fn block(&self, bits: &mut BitWriter<'_>, block: &[f32; 64], cos: &Cos, previous: &mut i32) {
        let coef = fdct(block, cos);
        // Within the standard tables' categories: AC to 10 bits, DC to 11.
        let z: [i32; 64] = core::array::from_fn(|k| {
            let i = ZIGZAG[k] as usize;
            let limit = if k == 0 { 2047 } else { 1023 };
            ((coef[i] / self.quant[i] as f32).round() as i32).clamp(-limit, limit)
        });
        let diff = (z[0] - *previous).clamp(-2047, 2047);
        *previous += diff;
        let (size, value) = category(diff);
        let c = self.dc[size as usize];
        bits.put(c.bits as u32, c.len as u32);
        bits.put(value, size);
        let mut run = 0;
        for &v in &z[1..] {
            if v == 0 {
                run += 1;
                continue;
            }
            while run >= 16 {
                let zrl = self.ac[0xF0];
                bits.put(zrl.bits as u32, zrl.len as u32);
                run -= 16;
            }
            let (size, value) = category(v);
            let c = self.ac[(run << 4 | size) as usize];
            bits.put(c.bits as u32, c.len as u32);
            bits.put(value, size);
            run = 0;
        }
        if run > 0 {
            let eob = self.ac[0];
            bits.put(eob.bits as u32, eob.len as u32);
        }
    }
}

/// SOI, DQT and DHT for `tables` (numbered from 0), SOF0 and SOS for
/// `components` (numbered from 1), each its sampling factors (`0xHV`) and
/// the number of its tables.
fn header(
    out: &mut Vec<u8>,
    width: usize,
    height: usize,
    tables: &[&Component<'_>],
    components: &[(u8, u8)],
) {
    out.extend_from_slice(&[0xFF, 0xD8]);
    for (t, c) in tables.iter().enumerate() {
        out.extend_from_slice(&[0xFF, 0xDB, 0, 67, t as u8]);
        out.extend(ZIGZAG.iter().map(|&i| c.quant[i as usize] as u8));
    }
    let (w, h) = ((width as u16).to_be_bytes(), (height as u16).to_be_bytes());
    let n = components.len() as u8;
    out.extend_from_slice(&[0xFF, 0xC0, 0, 8 + 3 * n, 8, h[0], h[1], w[0], w[1], n]);
    for (id, &(sampling, table)) in (1..).zip(components) {
        out.extend_from_slice(&[id, sampling, table]);
    }
    for (t, c) in tables.iter().enumerate() {
        for (class, (counts, symbols)) in [(0x00, c.dc_spec), (0x10, c.ac_spec)] {
            let len = (2 + 1 + 16 + symbols.len()) as u16;
            out.extend_from_slice(&[0xFF, 0xC4]);
            out.extend_from_slice(&len.to_be_bytes());
            out.push(class | t as u8);
            out.extend_from_slice(counts);
            out.extend_from_slice(symbols);
        }
    }
    out.extend_from_slice(&[0xFF, 0xDA, 0, 6 + 2 * n, n]);
    for (id, &(_, table)) in (1..).zip(components) {
        out.extend_from_slice(&[id, table << 4 | table]);
    }
    out.extend_from_slice(&[0, 63, 0]);
}

/// The DCT's basis, as [u][x].
type Cos = [[f32; 8]; 8];

/// `cos((2x + 1) u π / 16)` scaled by the DCT's `c(u) / 2`, as [u][x].
fn dct_table() -> Cos {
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
fn fdct(block: &[f32; 64], cos: &Cos) -> [f32; 64] {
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
