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
    acc: u64,
    n: u32,
}

impl BitWriter<'_> {
    /// Appends the low `len` (at most 32) bits of `bits`.
    fn put(&mut self, bits: u32, len: u32) {
        if len == 0 {
            return;
        }
        self.acc = (self.acc << len) | (bits as u64 & ((1 << len) - 1));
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
    let mut bits = BitWriter { out, acc: 0, n: 0 };
    let mut previous = 0i32;
    let mut block = [0f32; 64];
    for by in (0..height).step_by(8) {
        for bx in (0..width).step_by(8) {
            for (i, b) in block.iter_mut().enumerate() {
                let (x, y) = ((bx + i % 8).min(width - 1), (by + i / 8).min(height - 1));
                *b = pixels[y * width + x] as f32 - 128.0;
            }
            luma.block(&mut bits, &mut block, &mut previous);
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
    // The planes, padded to whole MCUs by repeating the last column and
    // row: Y at full size, Cb and Cr at half size each way (2×2 means).
    let (pw, ph) = (width.div_ceil(16) * 16, height.div_ceil(16) * 16);
    let (cw, ch) = (pw / 2, ph / 2);
    let mut y = vec![0f32; pw * ph];
    let (mut cb, mut cr) = (vec![0f32; cw * ch], vec![0f32; cw * ch]);
    let column: Vec<usize> = (0..pw).map(|x| 3 * x.min(width - 1)).collect();
    for cy in 0..ch {
        let rows = [2 * cy, 2 * cy + 1].map(|r| &pixels[3 * width * r.min(height - 1)..]);
        for cx in 0..cw {
            let (mut sb, mut sr) = (0.0, 0.0);
            for (dy, row) in rows.iter().enumerate() {
                for dx in 0..2 {
                    let p = &row[column[2 * cx + dx]..][..3];
                    let (r, g, b) = (p[0] as f32, p[1] as f32, p[2] as f32);
                    y[(2 * cy + dy) * pw + 2 * cx + dx] = 0.299 * r + 0.587 * g + 0.114 * b - 128.0;
                    sb += -0.168_736 * r - 0.331_264 * g + 0.5 * b;
                    sr += 0.5 * r - 0.418_688 * g - 0.081_312 * b;
                }
            }
            cb[cy * cw + cx] = sb * 0.25;
            cr[cy * cw + cx] = sr * 0.25;
        }
    }
    let mut bits = BitWriter { out, acc: 0, n: 0 };
    let mut previous = [0i32; 3];
    let mut block = [0f32; 64];
    let load = |block: &mut [f32; 64], plane: &[f32], stride: usize, x: usize, y: usize| {
        for (r, row) in block.chunks_exact_mut(8).enumerate() {
            row.copy_from_slice(&plane[(y + r) * stride + x..][..8]);
        }
    };
    for my in (0..ph).step_by(16) {
        for mx in (0..pw).step_by(16) {
            for (ox, oy) in [(0, 0), (8, 0), (0, 8), (8, 8)] {
                load(&mut block, &y, pw, mx + ox, my + oy);
                luma.block(&mut bits, &mut block, &mut previous[0]);
            }
            for (plane, c) in [(&cb, 1), (&cr, 2)] {
                load(&mut block, plane, cw, mx / 2, my / 2);
                chroma.block(&mut bits, &mut block, &mut previous[c]);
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
    /// What multiplies [`fdct`]'s output to give the quantised coefficient.
    divisor: [f32; 64],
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
        let quant: [u16; 64] =
            core::array::from_fn(|i| ((base[i] as u32 * scale + 50) / 100).clamp(1, 255) as u16);
        Component {
            quant,
            divisor: core::array::from_fn(|i| {
                1.0 / (quant[i] as f32 * AAN_SCALE[i / 8] * AAN_SCALE[i % 8] * 8.0)
            }),
            dc: codes(dc),
            ac: codes(ac),
            dc_spec: (&dc.0, &dc.1),
            ac_spec: (&ac.0, &ac.1),
        }
    }

    /// Codes one 8×8 block of level-shifted samples (transformed in place);
    /// `previous` is the component's last DC.
    fn block(&self, bits: &mut BitWriter<'_>, block: &mut [f32; 64], previous: &mut i32) {
        fdct(block);
        // Within the standard tables' categories: AC to 10 bits, DC to 11.
        let z: [i32; 64] = core::array::from_fn(|k| {
            let i = ZIGZAG[k] as usize;
            let limit = if k == 0 { 2047 } else { 1023 };
            let v = block[i] * self.divisor[i];
            // Rounded half away from zero; `as` saturates.
            ((v + 0.5f32.copysign(v)) as i32).clamp(-limit, limit)
        });
        let diff = (z[0] - *previous).clamp(-2047, 2047);
        *previous += diff;
        let (size, value) = category(diff);
        let c = self.dc[size as usize];
        bits.put(
            (c.bits as u32) << size | (value & ((1 << size) - 1)),
            c.len as u32 + size,
        );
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
            // A code is at most 16 bits and its value 10: one put.
            bits.put(
                (c.bits as u32) << size | (value & ((1 << size) - 1)),
                c.len as u32 + size,
            );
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

/// The factors [`fdct`]'s outputs are off by, per row and column (libjpeg's
/// `aanscalefactor`: `cos(k π / 16) √2`, 1 for k = 0).
const AAN_SCALE: [f32; 8] = [
    1.0,
    1.387_039_8,
    1.306_563,
    1.175_875_6,
    1.0,
    0.785_695,
    0.541_196_1,
    0.275_899_38,
];

/// The 8×8 forward DCT of `block` (row-major) in place, rows then columns,
/// by Arai, Agui and Nakajima's factorisation as libjpeg's `jfdctflt.c` has
/// it: 5 multiplications per 8 points. Coefficient (u, v) comes out
/// `8 × AAN_SCALE[v] × AAN_SCALE[u]` times the JPEG DCT's.
fn fdct(block: &mut [f32; 64]) {
    for row in block.chunks_exact_mut(8) {
        fdct8(row, 1);
    }
    for column in 0..8 {
        fdct8(&mut block[column..], 8);
    }
}

/// One 8-point AAN DCT on `d[0]`, `d[step]`, … `d[7 × step]`.
fn fdct8(d: &mut [f32], step: usize) {
    let at = |i: usize| i * step;
    let (t0, t7) = (d[at(0)] + d[at(7)], d[at(0)] - d[at(7)]);
    let (t1, t6) = (d[at(1)] + d[at(6)], d[at(1)] - d[at(6)]);
    let (t2, t5) = (d[at(2)] + d[at(5)], d[at(2)] - d[at(5)]);
    let (t3, t4) = (d[at(3)] + d[at(4)], d[at(3)] - d[at(4)]);
    // The even part.
    let (t10, t13) = (t0 + t3, t0 - t3);
    let (t11, t12) = (t1 + t2, t1 - t2);
    d[at(0)] = t10 + t11;
    d[at(4)] = t10 - t11;
    let z1 = (t12 + t13) * std::f32::consts::FRAC_1_SQRT_2;
    d[at(2)] = t13 + z1;
    d[at(6)] = t13 - z1;
    // The odd part.
    let (t10, t11, t12) = (t4 + t5, t5 + t6, t6 + t7);
    let z5 = (t10 - t12) * 0.382_683_43;
    let z2 = 0.541_196_1 * t10 + z5;
    let z4 = 1.306_563 * t12 + z5;
    let z3 = t11 * std::f32::consts::FRAC_1_SQRT_2;
    let (z11, z13) = (t7 + z3, t7 - z3);
    d[at(5)] = z13 + z2;
    d[at(3)] = z13 - z2;
    d[at(1)] = z11 + z4;
    d[at(7)] = z11 - z4;
}

#[cfg(test)]
mod tests {
    use super::{fdct, AAN_SCALE};

    /// The JPEG DCT by its definition.
    fn naive(block: &[f32; 64]) -> [f32; 64] {
        let c = |k: usize| {
            if k == 0 {
                std::f64::consts::FRAC_1_SQRT_2
            } else {
                1.0
            }
        };
        core::array::from_fn(|i| {
            let (v, u) = (i / 8, i % 8);
            let mut sum = 0.0;
            for y in 0..8 {
                for x in 0..8 {
                    let cx = (((2 * x + 1) * u) as f64 * std::f64::consts::PI / 16.0).cos();
                    let cy = (((2 * y + 1) * v) as f64 * std::f64::consts::PI / 16.0).cos();
                    sum += block[y * 8 + x] as f64 * cx * cy;
                }
            }
            (0.25 * c(u) * c(v) * sum) as f32
        })
    }

    #[test]
    fn the_fast_dct_is_the_dct_scaled() {
        let mut seed = 7u32;
        let blocks = (0..200).map(|n| {
            core::array::from_fn(|i| match n {
                0 => -128.0,
                1 => 127.0,
                2 => {
                    if i % 2 == 0 {
                        -128.0
                    } else {
                        127.0
                    }
                }
                _ => {
                    seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                    (seed >> 24) as f32 - 128.0
                }
            })
        });
        for block in blocks {
            let want = naive(&block);
            let mut got = block;
            fdct(&mut got);
            for i in 0..64 {
                let g = got[i] / (8.0 * AAN_SCALE[i / 8] * AAN_SCALE[i % 8]);
                assert!(
                    (g - want[i]).abs() < 0.01,
                    "coefficient {i}: {g} against {}",
                    want[i]
                );
            }
        }
    }
}
