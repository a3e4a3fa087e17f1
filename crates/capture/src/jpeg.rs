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
//! [`Jpeg`]; decoding a frame allocates nothing.
//!
//! Progressive, arithmetic-coded, lossless, 12-bit and CMYK JPEGs are refused
//! as [`JpegError::Unsupported`], naming the kind: cameras do not send them, and
//! the file source reads them through the `image` crate instead.

use core::fmt;
use core::num::Wrapping as W;

/// Why a JPEG did not decode.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum JpegError {
    /// A kind of JPEG this decoder leaves out (progressive, lossless,
    /// arithmetic-coded, 12-bit, CMYK); another decoder may read it.
    Unsupported(String),
    /// Damaged, truncated or not a JPEG at all.
    Corrupt(String),
}

impl fmt::Display for JpegError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            JpegError::Unsupported(why) | JpegError::Corrupt(why) => f.write_str(why),
        }
    }
}

impl From<String> for JpegError {
    fn from(why: String) -> Self {
        JpegError::Corrupt(why)
    }
}

impl From<&str> for JpegError {
    fn from(why: &str) -> Self {
        JpegError::Corrupt(why.into())
    }
}

impl From<JpegError> for String {
    fn from(e: JpegError) -> Self {
        e.to_string()
    }
}

/// An [`JpegError::Unsupported`] error naming the kind.
fn unsupported<T>(kind: &str) -> Result<T, JpegError> {
    Err(JpegError::Unsupported(format!(
        "JPEG: {kind}, not supported"
    )))
}

/// Natural (row-major) position of the k-th coefficient in zigzag order.
const ZIGZAG: [u8; 64] = {
    let mut t = [0u8; 64];
    let (mut x, mut y, mut k) = (0usize, 0usize, 0);
    while k < 64 {
        t[k] = (y * 8 + x) as u8;
        if (x + y) % 2 == 0 {
            if x == 7 {
                y += 1;
            } else if y == 0 {
                x += 1;
            } else {
                x += 1;
                y -= 1;
            }
        } else if y == 7 {
            x += 1;
        } else if x == 0 {
            y += 1;
        } else {
            x -= 1;
            y += 1;
        }
        k += 1;
    }
    t
};

/// Bits looked up at once when decoding a Huffman code (longer codes are rare).
const FAST: u32 = 9;

/// One Huffman table: a lookup of the codes up to [`FAST`] bits and the
/// canonical-code limits for the rest.
struct Huffman {
    /// `(length << 8) | symbol` for each [`FAST`]-bit prefix; 0 when the code is longer.
    fast: [u16; 1 << FAST],
    /// `advance << 8 | (length + value bits)` per prefix, to step over a
    /// coefficient with one shift (`advance`: how far it moves an AC index,
    /// 64 for end-of-block); 0 when the code is longer.
    skip: [u16; 1 << FAST],
    /// AC tables: `value << 16 | run << 8 | (length + value bits)` per prefix
    /// whose code and value bits both fit in it (`run` [`EOB`] for
    /// end-of-block); 0 otherwise.
    coef: [i32; 1 << FAST],
    /// Whether the symbols are AC run/size pairs (else DC sizes).
    ac: bool,
    /// Largest code of each length (index 1..=16), −1 when there is none.
    max_code: [i32; 17],
    /// Index into `symbols` minus the first code, per length.
    offset: [i32; 17],
    symbols: [u8; 256],
    defined: bool,
}

impl Huffman {
    const EMPTY: Huffman = Huffman {
        fast: [0; 1 << FAST],
        skip: [0; 1 << FAST],
        coef: [0; 1 << FAST],
        ac: false,
        max_code: [-1; 17],
        offset: [0; 17],
        symbols: [0; 256],
        defined: false,
    };

    /// The number of value bits after `symbol` (at most 16, even in a corrupt table).
    fn size(&self, symbol: u8) -> u32 {
        u32::from(if self.ac { symbol & 15 } else { symbol.min(16) })
    }

    /// Builds the table from the counts of codes of each length 1..=16 and the
    /// symbols; an `ac` table's symbols are run << 4 | size, a DC table's the size.
    fn set(&mut self, ac: bool, counts: &[u8; 16], symbols: &[u8]) -> Result<(), String> {
        let total: usize = counts.iter().map(|&c| usize::from(c)).sum();
        if total > 256 || total != symbols.len() {
            return Err(format!("JPEG: Huffman table of {total} codes"));
        }
        self.ac = ac;
        self.fast = [0; 1 << FAST];
        self.max_code = [-1; 17];
        self.symbols[..total].copy_from_slice(symbols);
        let (mut code, mut index) = (0i32, 0usize);
        for len in 1..=16u32 {
            let n = usize::from(counts[len as usize - 1]);
            self.offset[len as usize] = index as i32 - code;
            for _ in 0..n {
                if code >= 1 << len {
                    return Err("JPEG: Huffman table with too many short codes".into());
                }
                if len <= FAST {
                    let shift = FAST - len;
                    let first = (code as usize) << shift;
                    let entry = (len as u16) << 8 | u16::from(symbols[index]);
                    self.fast[first..first + (1 << shift)].fill(entry);
                }
                code += 1;
                index += 1;
            }
            if n > 0 {
                self.max_code[len as usize] = code - 1;
            }
            code <<= 1;
        }
        for (i, &e) in self.fast.iter().enumerate() {
            let (len, symbol) = (u32::from(e >> 8), e as u8);
            let size = self.size(symbol);
            self.skip[i] = if e == 0 {
                0
            } else {
                u16::from(advance(symbol)) << 8 | (len + size) as u16
            };
            let fits = ac && e != 0 && len + size <= FAST;
            self.coef[i] = match (fits, symbol) {
                (false, _) => 0,
                (true, 0) => EOB << 8 | len as i32,
                (true, _) => {
                    let raw = (i as u32 >> (FAST - len - size)) & ((1 << size) - 1);
                    let value = if size == 0 {
                        0
                    } else {
                        extend(raw as i32, size)
                    };
                    value << 16 | i32::from(symbol >> 4) << 8 | (len + size) as i32
                }
            };
        }
        self.defined = true;
        Ok(())
    }
}

/// The `run` of an end-of-block entry in [`Huffman::coef`].
const EOB: i32 = 0xFF;

/// How far an AC symbol moves the coefficient index: its run and the
/// coefficient itself, 16 for a run of 16 zeros, 64 (past the end) for end-of-block.
fn advance(symbol: u8) -> u8 {
    if symbol == 0 {
        64
    } else {
        (symbol >> 4) + 1
    }
}

/// Sign-extends the `s`-bit coefficient `v` (JPEG's EXTEND).
#[inline(always)]
fn extend(v: i32, s: u32) -> i32 {
    if v < 1 << (s - 1) {
        v - (1 << s) + 1
    } else {
        v
    }
}

/// Reads the entropy-coded bits of a scan, most significant first, removing
/// the 0x00 stuffed after each 0xFF. At a marker (or the end of the data) it
/// feeds zero bytes and counts them, so running past the data is detected
/// rather than read out of bounds.
struct Bits<'a> {
    data: &'a [u8],
    pos: usize,
    /// Buffered bits, left-aligned.
    buf: u64,
    count: u32,
    /// Zero bytes fed past a marker or the end.
    padding: u32,
}

impl<'a> Bits<'a> {
    fn new(data: &'a [u8], pos: usize) -> Self {
        Bits {
            data,
            pos,
            buf: 0,
            count: 0,
            padding: 0,
        }
    }

    /// Tops the buffer up to at least 57 bits.
    #[inline(always)]
    fn refill(&mut self) {
        if self.count > 56 {
            return;
        }
        // Fast path: the next 8 bytes hold no 0xFF (so no stuffing and no
        // marker): append as many whole bytes as fit at once.
        if let Some(&next) = self.data.get(self.pos..).and_then(|d| d.first_chunk::<8>()) {
            let word = u64::from_be_bytes(next);
            let inverted = !word;
            let has_ff =
                inverted.wrapping_sub(0x0101_0101_0101_0101) & word & 0x8080_8080_8080_8080 != 0;
            if !has_ff && self.padding == 0 {
                let n = (64 - self.count) / 8;
                self.buf |= (word >> (64 - 8 * n)) << (64 - 8 * n - self.count);
                self.count += 8 * n;
                self.pos += n as usize;
                return;
            }
        }
        while self.count <= 56 {
            let mut byte = 0;
            match self.data.get(self.pos..self.pos + 2) {
                Some(&[0xFF, 0x00]) => {
                    byte = 0xFF;
                    self.pos += 2;
                }
                Some(&[0xFF, _]) => self.padding += 1,
                _ => match self.data.get(self.pos) {
                    Some(&b) if b != 0xFF => {
                        byte = b;
                        self.pos += 1;
                    }
                    _ => self.padding += 1,
                },
            }
            self.buf |= u64::from(byte) << (56 - self.count);
            self.count += 8;
        }
    }

    /// Whether bits fed as padding have been consumed: the data ran out.
    fn overrun(&self) -> bool {
        8 * self.padding > self.count
    }

    #[inline(always)]
    fn consume(&mut self, n: u32) {
        self.buf <<= n;
        self.count -= n;
    }

    /// The next [`FAST`] bits.
    #[inline(always)]
    fn peek(&self) -> usize {
        (self.buf >> (64 - FAST)) as usize
    }

    /// Steps over one symbol and its value bits; returns its [`advance`].
    /// The buffer must hold at least 32 bits.
    #[inline(always)]
    fn step(&mut self, h: &Huffman) -> Result<usize, String> {
        let e = h.skip[self.peek()];
        if e != 0 {
            self.consume(u32::from(e & 0xFF));
            return Ok(usize::from(e >> 8));
        }
        let symbol = self.symbol(h)?;
        self.consume(h.size(symbol));
        Ok(usize::from(advance(symbol)))
    }

    /// Decodes one Huffman symbol; the buffer must hold at least 16 bits.
    #[inline(always)]
    fn symbol(&mut self, h: &Huffman) -> Result<u8, String> {
        let entry = h.fast[self.peek()];
        if entry != 0 {
            self.consume(u32::from(entry >> 8));
            return Ok(entry as u8);
        }
        let mut len = FAST + 1;
        let mut code = (self.buf >> (64 - len)) as i32;
        while code > h.max_code[len as usize] {
            len += 1;
            if len > 16 {
                return Err("JPEG: bad Huffman code".into());
            }
            code = (self.buf >> (64 - len)) as i32;
        }
        self.consume(len);
        let index = (h.offset[len as usize] + code) as usize;
        Ok(h.symbols[index & 0xFF])
    }

    /// Reads an `s`-bit coefficient (s ≤ 16) and sign-extends it (JPEG's EXTEND).
    #[inline(always)]
    fn value(&mut self, s: u32) -> i32 {
        if s == 0 {
            return 0;
        }
        let v = (self.buf >> (64 - s)) as i32;
        self.consume(s);
        extend(v, s)
    }

    /// Skips to after the restart marker `RSTn` expected next.
    fn restart(&mut self, n: u8) -> Result<(), String> {
        if self.overrun() {
            return Err("JPEG: entropy data runs past a restart marker".into());
        }
        if self.data.get(self.pos..self.pos + 2) != Some(&[0xFF, 0xD0 + n]) {
            return Err(format!("JPEG: missing restart marker RST{n}"));
        }
        self.pos += 2;
        (self.buf, self.count, self.padding) = (0, 0, 0);
        Ok(())
    }
}

/// A frame component: its sampling factors and quantisation table.
#[derive(Clone, Copy, Default)]
struct Component {
    id: u8,
    h: usize,
    v: usize,
    quant: usize,
}

/// Decoding tables, kept so that a frame allocates nothing: each frame defines
/// its own (it inherits none from the frame before).
pub struct Jpeg {
    /// Whether the CPU has AVX2 (x86-64), for the IDCT.
    avx2: bool,
    quant: [[u16; 64]; 4],
    quant_defined: [bool; 4],
    dc: [Huffman; 4],
    ac: [Huffman; 4],
}

impl Default for Jpeg {
    fn default() -> Self {
        Jpeg {
            #[cfg(target_arch = "x86_64")]
            avx2: std::is_x86_feature_detected!("avx2"),
            #[cfg(not(target_arch = "x86_64"))]
            avx2: false,
            quant: [[0; 64]; 4],
            quant_defined: [false; 4],
            dc: [Huffman::EMPTY; 4],
            ac: [Huffman::EMPTY; 4],
        }
    }
}

/// The frame header's facts the scan needs.
struct Header {
    width: usize,
    height: usize,
    components: [Component; 4],
    count: usize,
}

impl Jpeg {
    /// Decodes the luma plane of the JPEG `b` into `out[..width * height]`
    /// (grown if shorter, never shrunk); returns (width, height) in pixels.
    pub fn luma(&mut self, b: &[u8], out: &mut Vec<u8>) -> Result<(usize, usize), JpegError> {
        if b.len() < 4 || b[0] != 0xFF || b[1] != 0xD8 {
            return Err("not a JPEG (no SOI marker)".into());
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
                0xC2 | 0xC6 | 0xCA | 0xCE => return unsupported("progressive"),
                0xC3 | 0xC7 | 0xCB | 0xCF => return unsupported("lossless"),
                0xC5 | 0xC9 | 0xCD => return unsupported("arithmetic coding"),
                0xC4 => self.tables(body)?,
                0xDB => self.quantisation(body)?,
                0xDD => {
                    let r = body.get(..2).ok_or("JPEG: short DRI segment")?;
                    restart = usize::from(u16::from_be_bytes([r[0], r[1]]));
                }
                0xDA => {
                    let f = frame.as_ref().ok_or("JPEG: scan before the frame header")?;
                    return self.scan(b, body, next, f, restart, out);
                }
                0xD9 => return Err("JPEG: no scan before the end of the image".into()),
                _ => {}
            }
            i = next;
        }
    }

    /// Reads DHT tables.
    fn tables(&mut self, mut body: &[u8]) -> Result<(), String> {
        while !body.is_empty() {
            let head = body.get(..17).ok_or("JPEG: short DHT segment")?;
            let (class, id) = (head[0] >> 4, usize::from(head[0] & 15));
            let counts: [u8; 16] = head[1..17].try_into().unwrap_or([0; 16]);
            let n: usize = counts.iter().map(|&c| usize::from(c)).sum();
            let symbols = body.get(17..17 + n).ok_or("JPEG: short DHT segment")?;
            let table = match class {
                0 => self.dc.get_mut(id),
                1 => self.ac.get_mut(id),
                _ => None,
            }
            .ok_or_else(|| format!("JPEG: Huffman table class {class} id {id}"))?;
            table.set(class == 1, &counts, symbols)?;
            body = &body[17 + n..];
        }
        Ok(())
    }

    /// Reads DQT tables (8- or 16-bit entries, in zigzag order).
    fn quantisation(&mut self, mut body: &[u8]) -> Result<(), String> {
        while let Some(&head) = body.first() {
            let (wide, id) = (head >> 4, usize::from(head & 15));
            let len = if wide == 0 { 64 } else { 128 };
            let values = body.get(1..1 + len).ok_or("JPEG: short DQT segment")?;
            let table = self
                .quant
                .get_mut(id)
                .ok_or_else(|| format!("JPEG: quantisation table id {id}"))?;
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

    /// Decodes the first scan, which must hold the luma.
    fn scan(
        &mut self,
        b: &[u8],
        body: &[u8],
        data: usize,
        f: &Header,
        restart: usize,
        out: &mut Vec<u8>,
    ) -> Result<(usize, usize), JpegError> {
        let n = usize::from(*body.first().ok_or("JPEG: short SOS segment")?);
        if n == 0 || n > f.count {
            return Err(format!("JPEG: scan of {n} components").into());
        }
        let spec = body
            .get(1..1 + 2 * n + 3)
            .ok_or("JPEG: short SOS segment")?;
        if spec[2 * n..] != [0, 63, 0] {
            return Err("JPEG: not a baseline scan".into());
        }
        // (frame component, DC table, AC table) of each scan component.
        let mut members = [(0usize, 0usize, 0usize); 4];
        for (j, m) in members.iter_mut().enumerate().take(n) {
            let id = spec[2 * j];
            let c = f.components[..f.count]
                .iter()
                .position(|c| c.id == id)
                .ok_or_else(|| format!("JPEG: scan names component {id}"))?;
            let (dc, ac) = (
                usize::from(spec[2 * j + 1] >> 4),
                usize::from(spec[2 * j + 1] & 15),
            );
            let ok = |j: &Jpeg| {
                j.dc.get(dc).is_some_and(|t| t.defined) && j.ac.get(ac).is_some_and(|t| t.defined)
            };
            if !ok(self) && !self.dc.iter().chain(&self.ac).any(|t| t.defined) {
                self.standard_tables()?;
            }
            if !ok(self) {
                return Err(format!("JPEG: scan uses undefined Huffman tables {dc}/{ac}").into());
            }
            *m = (c, dc, ac);
        }
        let members = &members[..n];
        if !members.iter().any(|m| m.0 == 0) {
            return Err("JPEG: the first scan does not hold the luma".into());
        }
        let (w, h) = (f.width, f.height);
        let luma = &f.components[0];
        let hmax = f.components[..f.count]
            .iter()
            .map(|c| c.h)
            .max()
            .unwrap_or(1);
        let vmax = f.components[..f.count]
            .iter()
            .map(|c| c.v)
            .max()
            .unwrap_or(1);
        if luma.h != hmax || luma.v != vmax {
            return unsupported("luma sampled below a chroma component");
        }
        if !self.quant_defined[luma.quant] {
            return Err(format!("JPEG: undefined quantisation table {}", luma.quant).into());
        }
        if out.len() < w * h {
            out.resize(w * h, 0);
        }
        let plane = &mut out[..w * h];
        // One component alone is coded block by block; several interleave MCUs.
        let (mcus_x, mcus_y, blocks) = if n == 1 {
            (w.div_ceil(8), h.div_ceil(8), (1, 1))
        } else {
            (w.div_ceil(8 * hmax), h.div_ceil(8 * vmax), (hmax, vmax))
        };
        let quant = self.quant[luma.quant];
        let mut bits = Bits::new(b, data);
        let mut pred = [0i32; 4];
        let mut coef = [0i32; 64];
        let mut since = 0;
        let mut marker = 0u8;
        for my in 0..mcus_y {
            for mx in 0..mcus_x {
                if restart > 0 && since == restart {
                    bits.restart(marker)?;
                    marker = (marker + 1) & 7;
                    pred = [0; 4];
                    since = 0;
                }
                since += 1;
                for (j, &(c, dc, ac)) in members.iter().enumerate() {
                    let comp = &f.components[c];
                    let (bh, bv) = if n == 1 { (1, 1) } else { (comp.h, comp.v) };
                    for by in 0..bv {
                        for bx in 0..bh {
                            let (dc, ac) = (&self.dc[dc], &self.ac[ac]);
                            if c != 0 {
                                skip_block(&mut bits, dc, ac)?;
                                continue;
                            }
                            let x = (mx * blocks.0 + bx) * 8;
                            let y = (my * blocks.1 + by) * 8;
                            let last =
                                luma_block(&mut bits, dc, ac, &mut pred[j], &quant, &mut coef)?;
                            if x < w && y < h {
                                store(&idct(&coef, last, self.avx2), plane, w, h, x, y);
                            }
                        }
                    }
                }
            }
            if bits.overrun() {
                return Err(format!("JPEG: data ends after {my} of {mcus_y} MCU rows").into());
            }
        }
        Ok((w, h))
    }

    /// Installs the standard Huffman tables (JPEG Annex K.3): DC/AC 0 luma, 1 chroma.
    fn standard_tables(&mut self) -> Result<(), String> {
        self.dc[0].set(false, &DC_LUMA.0, &DC_LUMA.1)?;
        self.dc[1].set(false, &DC_CHROMA.0, &DC_CHROMA.1)?;
        self.ac[0].set(true, &AC_LUMA.0, &AC_LUMA.1)?;
        self.ac[1].set(true, &AC_CHROMA.0, &AC_CHROMA.1)
    }
}

/// The marker at `b[i..]`, its segment body and where the next marker starts
/// (for SOS, where its entropy-coded data starts).
fn segment(b: &[u8], mut i: usize) -> Result<(u8, &[u8], usize), String> {
    while b.get(i) == Some(&0xFF) && b.get(i + 1) == Some(&0xFF) {
        i += 1; // fill bytes
    }
    match (b.get(i), b.get(i + 1)) {
        (Some(0xFF), Some(&m)) => {
            if m == 0xD9 || (0xD0..=0xD7).contains(&m) {
                return Ok((m, &[], i + 2));
            }
            let len = b
                .get(i + 2..i + 4)
                .map(|l| usize::from(u16::from_be_bytes([l[0], l[1]])))
                .ok_or("JPEG: truncated in the headers")?;
            let body = b
                .get(i + 4..i + 2 + len.max(2))
                .ok_or("JPEG: truncated in the headers")?;
            Ok((m, body, i + 2 + len.max(2)))
        }
        (None, _) | (_, None) => Err("JPEG: truncated in the headers".into()),
        _ => Err(format!("JPEG: bad marker at byte {i}")),
    }
}

/// The largest frame side accepted, in pixels: a corrupt header cannot make
/// the decoder ask for more than 64 MiB.
pub const MAX_SIDE: usize = 8192;

/// Reads an SOF0/SOF1 frame header.
fn parse_frame(body: &[u8]) -> Result<Header, JpegError> {
    let head = body.get(..6).ok_or("JPEG: short frame header")?;
    if head[0] != 8 {
        return unsupported(&format!("{}-bit samples", head[0]));
    }
    let height = usize::from(u16::from_be_bytes([head[1], head[2]]));
    let width = usize::from(u16::from_be_bytes([head[3], head[4]]));
    let count = usize::from(head[5]);
    if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
        return Err(
            format!("JPEG: frame of {width}x{height} (at most {MAX_SIDE} pixels a side)").into(),
        );
    }
    if count != 1 && count != 3 {
        return unsupported(&format!("{count} components (only 1 or 3)"));
    }
    let spec = body
        .get(6..6 + 3 * count)
        .ok_or("JPEG: short frame header")?;
    let mut components = [Component::default(); 4];
    for (c, s) in components.iter_mut().zip(spec.chunks_exact(3)) {
        let (h, v) = (usize::from(s[1] >> 4), usize::from(s[1] & 15));
        if !(1..=4).contains(&h) || !(1..=4).contains(&v) || s[2] > 3 {
            return Err("JPEG: bad component in the frame header".into());
        }
        *c = Component {
            id: s[0],
            h,
            v,
            quant: usize::from(s[2]),
        };
    }
    Ok(Header {
        width,
        height,
        components,
        count,
    })
}

/// Decodes one luma block into dequantised natural-order `coef`; returns the
/// zigzag index of its last coefficient (0: only DC).
#[inline(always)]
fn luma_block(
    bits: &mut Bits<'_>,
    dc: &Huffman,
    ac: &Huffman,
    pred: &mut i32,
    quant: &[u16; 64],
    coef: &mut [i32; 64],
) -> Result<usize, String> {
    *coef = [0; 64];
    bits.refill();
    let s = bits.symbol(dc)?;
    if s > 11 {
        return Err(format!("JPEG: DC difference of {s} bits"));
    }
    *pred = pred.wrapping_add(bits.value(u32::from(s)));
    coef[0] = pred.wrapping_mul(i32::from(quant[0]));
    let (mut k, mut last) = (1, 0);
    while k < 64 {
        if bits.count < 32 {
            bits.refill();
        }
        let fast = ac.coef[bits.peek()];
        // Short codes in one lookup, with their own copy of the store below:
        // sharing it cost 10 % more instructions on the noisy bench frame.
        if fast != 0 {
            bits.consume((fast & 0xFF) as u32);
            let run = (fast >> 8) & 0xFF;
            if run == EOB {
                break;
            }
            k += run as usize;
            if k > 63 {
                return Err("JPEG: coefficient past the end of a block".into());
            }
            coef[usize::from(ZIGZAG[k])] = (fast >> 16) * i32::from(quant[k]);
            last = k;
            k += 1;
            continue;
        }
        let rs = bits.symbol(ac)?;
        let (run, size) = (usize::from(rs >> 4), u32::from(rs & 15));
        if size == 0 {
            if run != 15 {
                break;
            }
            k += 16;
            continue;
        }
        k += run;
        if k > 63 {
            return Err("JPEG: coefficient past the end of a block".into());
        }
        coef[usize::from(ZIGZAG[k])] = bits.value(size).wrapping_mul(i32::from(quant[k]));
        last = k;
        k += 1;
    }
    Ok(last)
}

/// Steps over one chroma block's bits.
#[inline(always)]
fn skip_block(bits: &mut Bits<'_>, dc: &Huffman, ac: &Huffman) -> Result<(), String> {
    bits.refill();
    bits.step(dc)?;
    let mut k = 1;
    while k < 64 {
        if bits.count < 32 {
            bits.refill();
        }
        k += bits.step(ac)?;
    }
    Ok(())
}

// libjpeg's islow IDCT (jidctint.c): 13-bit fixed-point constants, two extra
// bits of precision between the passes.
const CONST_BITS: u32 = 13;
const PASS1_BITS: u32 = 2;
const F0_298: i32 = 2446;
const F0_390: i32 = 3196;
const F0_541: i32 = 4433;
const F0_765: i32 = 6270;
const F0_899: i32 = 7373;
const F1_175: i32 = 9633;
const F1_501: i32 = 12299;
const F1_847: i32 = 15137;
const F1_961: i32 = 16069;
const F2_053: i32 = 16819;
const F2_562: i32 = 20995;
const F3_072: i32 = 25172;

/// Rounding right shift (libjpeg's DESCALE).
#[inline(always)]
fn descale(x: i32, n: u32) -> i32 {
    x.wrapping_add(1 << (n - 1)) >> n
}

/// An IDCT output, level-shifted by 128 and clamped to a byte (as
/// libjpeg-turbo's SIMD code does; its C code wraps outputs beyond ±512, which
/// only corrupt data gives, modulo 1024 first).
#[inline(always)]
fn sample(x: i32) -> u8 {
    (x + 128).clamp(0, 255) as u8
}

/// The 1-D islow IDCT of `s`, descaled by `shift` bits. Corrupt data can
/// overflow `i32`; the arithmetic wraps, as the AVX2 lanes do.
#[inline(always)]
fn idct8(s: [i32; 8], shift: u32) -> [i32; 8] {
    let s = s.map(W);
    let c = W;
    // Even part.
    let z1 = (s[2] + s[6]) * c(F0_541);
    let tmp2 = z1 - s[6] * c(F1_847);
    let tmp3 = z1 + s[2] * c(F0_765);
    let tmp0 = (s[0] + s[4]) << CONST_BITS as usize;
    let tmp1 = (s[0] - s[4]) << CONST_BITS as usize;
    let (t10, t13) = (tmp0 + tmp3, tmp0 - tmp3);
    let (t11, t12) = (tmp1 + tmp2, tmp1 - tmp2);
    // Odd part.
    let (o0, o1, o2, o3) = (s[7], s[5], s[3], s[1]);
    let (z1, z2, z3, z4) = (o0 + o3, o1 + o2, o0 + o2, o1 + o3);
    let z5 = (z3 + z4) * c(F1_175);
    let (z1, z2) = (z1 * c(-F0_899), z2 * c(-F2_562));
    let (z3, z4) = (z3 * c(-F1_961) + z5, z4 * c(-F0_390) + z5);
    let o0 = o0 * c(F0_298) + z1 + z3;
    let o1 = o1 * c(F2_053) + z2 + z4;
    let o2 = o2 * c(F3_072) + z2 + z3;
    let o3 = o3 * c(F1_501) + z1 + z4;
    [
        t10 + o3,
        t11 + o2,
        t12 + o1,
        t13 + o0,
        t13 - o0,
        t12 - o1,
        t11 - o2,
        t10 - o3,
    ]
    .map(|v| descale(v.0, shift))
}

/// The samples of the block `coef` (natural order, dequantised), row by row.
///
/// libjpeg skips the arithmetic for columns and rows whose AC terms are all
/// zero; the full arithmetic gives the same values there, so the shortcuts
/// are only taken where they pay.
fn idct(coef: &[i32; 64], last: usize, avx2: bool) -> [[u8; 8]; 8] {
    if last == 0 {
        // DC only: both passes reduce to one rounding shift.
        return [[sample(descale(coef[0] << PASS1_BITS, PASS1_BITS + 3)); 8]; 8];
    }
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        #[allow(unsafe_code)]
        // SAFETY: `avx2` is set only where the CPU reported AVX2 at run time.
        return unsafe { idct_avx2(coef) };
    }
    let _ = avx2;
    idct_scalar(coef)
}

/// The islow IDCT with AVX2: each pass runs on eight columns (then rows) at
/// once as eight `i32` lanes, with 8×8 transposes between; the same arithmetic
/// as [`idct8`], so the same samples as [`idct_scalar`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn idct_avx2(coef: &[i32; 64]) -> [[u8; 8]; 8] {
    use core::arch::x86_64::*;
    let (rows, _) = coef.as_chunks::<8>();
    let rows: [__m256i; 8] = core::array::from_fn(|r| {
        let c = rows[r];
        _mm256_setr_epi32(c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7])
    });
    let ws = transpose(idct8_avx2::<{ (CONST_BITS - PASS1_BITS) as i32 }>(rows));
    let out = transpose(idct8_avx2::<{ (CONST_BITS + PASS1_BITS + 3) as i32 }>(ws));
    // Level shift, then saturate to bytes: i32 → i16 → u8, rows back in order.
    let o = out.map(|v| _mm256_add_epi32(v, _mm256_set1_epi32(128)));
    let order = _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7);
    let pack = |a: [__m256i; 4]| {
        let bytes = _mm256_packus_epi16(
            _mm256_packs_epi32(a[0], a[1]),
            _mm256_packs_epi32(a[2], a[3]),
        );
        let v = _mm256_permutevar8x32_epi32(bytes, order);
        [
            _mm256_extract_epi64::<0>(v),
            _mm256_extract_epi64::<1>(v),
            _mm256_extract_epi64::<2>(v),
            _mm256_extract_epi64::<3>(v),
        ]
    };
    let (top, bottom) = (
        pack([o[0], o[1], o[2], o[3]]),
        pack([o[4], o[5], o[6], o[7]]),
    );
    core::array::from_fn(|r| if r < 4 { top[r] } else { bottom[r - 4] }.to_le_bytes())
}

/// [`idct8`] on eight lanes at once, descaled by `SHIFT` bits.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn idct8_avx2<const SHIFT: i32>(
    s: [core::arch::x86_64::__m256i; 8],
) -> [core::arch::x86_64::__m256i; 8] {
    use core::arch::x86_64::*;
    let add = |a, b| _mm256_add_epi32(a, b);
    let sub = |a, b| _mm256_sub_epi32(a, b);
    let times = |a, c| _mm256_mullo_epi32(a, _mm256_set1_epi32(c));
    let round = _mm256_set1_epi32(1 << (SHIFT - 1));
    let descale = |a| _mm256_srai_epi32::<SHIFT>(_mm256_add_epi32(a, round));
    // Even part.
    let z1 = times(add(s[2], s[6]), F0_541);
    let tmp2 = sub(z1, times(s[6], F1_847));
    let tmp3 = add(z1, times(s[2], F0_765));
    let tmp0 = _mm256_slli_epi32::<{ CONST_BITS as i32 }>(add(s[0], s[4]));
    let tmp1 = _mm256_slli_epi32::<{ CONST_BITS as i32 }>(sub(s[0], s[4]));
    let (t10, t13) = (add(tmp0, tmp3), sub(tmp0, tmp3));
    let (t11, t12) = (add(tmp1, tmp2), sub(tmp1, tmp2));
    // Odd part.
    let (o0, o1, o2, o3) = (s[7], s[5], s[3], s[1]);
    let (z1, z2, z3, z4) = (add(o0, o3), add(o1, o2), add(o0, o2), add(o1, o3));
    let z5 = times(add(z3, z4), F1_175);
    let (z1, z2) = (times(z1, -F0_899), times(z2, -F2_562));
    let (z3, z4) = (add(times(z3, -F1_961), z5), add(times(z4, -F0_390), z5));
    let o0 = add(add(times(o0, F0_298), z1), z3);
    let o1 = add(add(times(o1, F2_053), z2), z4);
    let o2 = add(add(times(o2, F3_072), z2), z3);
    let o3 = add(add(times(o3, F1_501), z1), z4);
    [
        descale(add(t10, o3)),
        descale(add(t11, o2)),
        descale(add(t12, o1)),
        descale(add(t13, o0)),
        descale(sub(t13, o0)),
        descale(sub(t12, o1)),
        descale(sub(t11, o2)),
        descale(sub(t10, o3)),
    ]
}

/// Transposes an 8×8 block of `i32` held as eight rows.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn transpose(r: [core::arch::x86_64::__m256i; 8]) -> [core::arch::x86_64::__m256i; 8] {
    use core::arch::x86_64::*;
    let t = [
        _mm256_unpacklo_epi32(r[0], r[1]),
        _mm256_unpackhi_epi32(r[0], r[1]),
        _mm256_unpacklo_epi32(r[2], r[3]),
        _mm256_unpackhi_epi32(r[2], r[3]),
        _mm256_unpacklo_epi32(r[4], r[5]),
        _mm256_unpackhi_epi32(r[4], r[5]),
        _mm256_unpacklo_epi32(r[6], r[7]),
        _mm256_unpackhi_epi32(r[6], r[7]),
    ];
    let u = [
        _mm256_unpacklo_epi64(t[0], t[2]),
        _mm256_unpackhi_epi64(t[0], t[2]),
        _mm256_unpacklo_epi64(t[1], t[3]),
        _mm256_unpackhi_epi64(t[1], t[3]),
        _mm256_unpacklo_epi64(t[4], t[6]),
        _mm256_unpackhi_epi64(t[4], t[6]),
        _mm256_unpacklo_epi64(t[5], t[7]),
        _mm256_unpackhi_epi64(t[5], t[7]),
    ];
    [
        _mm256_permute2x128_si256::<0x20>(u[0], u[4]),
        _mm256_permute2x128_si256::<0x20>(u[1], u[5]),
        _mm256_permute2x128_si256::<0x20>(u[2], u[6]),
        _mm256_permute2x128_si256::<0x20>(u[3], u[7]),
        _mm256_permute2x128_si256::<0x31>(u[0], u[4]),
        _mm256_permute2x128_si256::<0x31>(u[1], u[5]),
        _mm256_permute2x128_si256::<0x31>(u[2], u[6]),
        _mm256_permute2x128_si256::<0x31>(u[3], u[7]),
    ]
}

/// One column (then one row) at a time, skipping those without AC terms.
fn idct_scalar(coef: &[i32; 64]) -> [[u8; 8]; 8] {
    let mut ws = [[0i32; 8]; 8];
    for c in 0..8 {
        let col: [i32; 8] = core::array::from_fn(|r| coef[r * 8 + c]);
        if col[1..].iter().all(|&v| v == 0) {
            // A DC-only column is constant (and an all-zero one stays 0).
            if col[0] != 0 {
                ws.iter_mut().for_each(|row| row[c] = col[0] << PASS1_BITS);
            }
            continue;
        }
        let out = idct8(col, CONST_BITS - PASS1_BITS);
        for (row, v) in ws.iter_mut().zip(out) {
            row[c] = v;
        }
    }
    let mut block = [[0u8; 8]; 8];
    for (out, row) in block.iter_mut().zip(&ws) {
        if row[1..].iter().all(|&v| v == 0) {
            *out = [sample(descale(row[0], PASS1_BITS + 3)); 8];
        } else {
            *out = idct8(*row, CONST_BITS + PASS1_BITS + 3).map(sample);
        }
    }
    block
}

/// Writes the part of `block` inside the `w`×`h` plane at (x, y).
fn store(block: &[[u8; 8]; 8], plane: &mut [u8], w: usize, h: usize, x: usize, y: usize) {
    let cols = (w - x).min(8);
    for (r, src) in block.iter().take((h - y).min(8)).enumerate() {
        let at = (y + r) * w + x;
        if cols == 8 {
            plane[at..at + 8].copy_from_slice(src);
        } else {
            plane[at..at + cols].copy_from_slice(&src[..cols]);
        }
    }
}

/// Standard Huffman tables (JPEG Annex K.3): code counts per length, symbols.
const DC_LUMA: ([u8; 16], [u8; 12]) = (
    [0, 1, 5, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0],
    [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11],
);
const DC_CHROMA: ([u8; 16], [u8; 12]) = (
    [0, 3, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0],
    [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11],
);
const AC_LUMA: ([u8; 16], [u8; 162]) = (
    [0, 2, 1, 3, 3, 2, 4, 3, 5, 5, 4, 4, 0, 0, 1, 0x7d],
    [
        0x01, 0x02, 0x03, 0x00, 0x04, 0x11, 0x05, 0x12, 0x21, 0x31, 0x41, 0x06, 0x13, 0x51, 0x61,
        0x07, 0x22, 0x71, 0x14, 0x32, 0x81, 0x91, 0xa1, 0x08, 0x23, 0x42, 0xb1, 0xc1, 0x15, 0x52,
        0xd1, 0xf0, 0x24, 0x33, 0x62, 0x72, 0x82, 0x09, 0x0a, 0x16, 0x17, 0x18, 0x19, 0x1a, 0x25,
        0x26, 0x27, 0x28, 0x29, 0x2a, 0x34, 0x35, 0x36, 0x37, 0x38, 0x39, 0x3a, 0x43, 0x44, 0x45,
        0x46, 0x47, 0x48, 0x49, 0x4a, 0x53, 0x54, 0x55, 0x56, 0x57, 0x58, 0x59, 0x5a, 0x63, 0x64,
        0x65, 0x66, 0x67, 0x68, 0x69, 0x6a, 0x73, 0x74, 0x75, 0x76, 0x77, 0x78, 0x79, 0x7a, 0x83,
        0x84, 0x85, 0x86, 0x87, 0x88, 0x89, 0x8a, 0x92, 0x93, 0x94, 0x95, 0x96, 0x97, 0x98, 0x99,
        0x9a, 0xa2, 0xa3, 0xa4, 0xa5, 0xa6, 0xa7, 0xa8, 0xa9, 0xaa, 0xb2, 0xb3, 0xb4, 0xb5, 0xb6,
        0xb7, 0xb8, 0xb9, 0xba, 0xc2, 0xc3, 0xc4, 0xc5, 0xc6, 0xc7, 0xc8, 0xc9, 0xca, 0xd2, 0xd3,
        0xd4, 0xd5, 0xd6, 0xd7, 0xd8, 0xd9, 0xda, 0xe1, 0xe2, 0xe3, 0xe4, 0xe5, 0xe6, 0xe7, 0xe8,
        0xe9, 0xea, 0xf1, 0xf2, 0xf3, 0xf4, 0xf5, 0xf6, 0xf7, 0xf8, 0xf9, 0xfa,
    ],
);
const AC_CHROMA: ([u8; 16], [u8; 162]) = (
    [0, 2, 1, 2, 4, 4, 3, 4, 7, 5, 4, 4, 0, 1, 2, 0x77],
    [
        0x00, 0x01, 0x02, 0x03, 0x11, 0x04, 0x05, 0x21, 0x31, 0x06, 0x12, 0x41, 0x51, 0x07, 0x61,
        0x71, 0x13, 0x22, 0x32, 0x81, 0x08, 0x14, 0x42, 0x91, 0xa1, 0xb1, 0xc1, 0x09, 0x23, 0x33,
        0x52, 0xf0, 0x15, 0x62, 0x72, 0xd1, 0x0a, 0x16, 0x24, 0x34, 0xe1, 0x25, 0xf1, 0x17, 0x18,
        0x19, 0x1a, 0x26, 0x27, 0x28, 0x29, 0x2a, 0x35, 0x36, 0x37, 0x38, 0x39, 0x3a, 0x43, 0x44,
        0x45, 0x46, 0x47, 0x48, 0x49, 0x4a, 0x53, 0x54, 0x55, 0x56, 0x57, 0x58, 0x59, 0x5a, 0x63,
        0x64, 0x65, 0x66, 0x67, 0x68, 0x69, 0x6a, 0x73, 0x74, 0x75, 0x76, 0x77, 0x78, 0x79, 0x7a,
        0x82, 0x83, 0x84, 0x85, 0x86, 0x87, 0x88, 0x89, 0x8a, 0x92, 0x93, 0x94, 0x95, 0x96, 0x97,
        0x98, 0x99, 0x9a, 0xa2, 0xa3, 0xa4, 0xa5, 0xa6, 0xa7, 0xa8, 0xa9, 0xaa, 0xb2, 0xb3, 0xb4,
        0xb5, 0xb6, 0xb7, 0xb8, 0xb9, 0xba, 0xc2, 0xc3, 0xc4, 0xc5, 0xc6, 0xc7, 0xc8, 0xc9, 0xca,
        0xd2, 0xd3, 0xd4, 0xd5, 0xd6, 0xd7, 0xd8, 0xd9, 0xda, 0xe2, 0xe3, 0xe4, 0xe5, 0xe6, 0xe7,
        0xe8, 0xe9, 0xea, 0xf2, 0xf3, 0xf4, 0xf5, 0xf6, 0xf7, 0xf8, 0xf9, 0xfa,
    ],
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zigzag_is_the_standard_order() {
        assert_eq!(
            ZIGZAG[..16],
            [0, 1, 8, 16, 9, 2, 3, 10, 17, 24, 32, 25, 18, 11, 4, 5]
        );
        assert_eq!(ZIGZAG[63], 63);
        let mut seen = [false; 64];
        ZIGZAG.iter().for_each(|&i| seen[usize::from(i)] = true);
        assert!(seen.iter().all(|&s| s));
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_idct_equals_the_scalar_one() {
        if !std::is_x86_feature_detected!("avx2") {
            return;
        }
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for case in 0..20_000 {
            // Sparse and dense blocks; values a valid JPEG gives, and extreme ones.
            let range = [64, 2048, 1 << 16][case % 3];
            let density = [4, 16, 64][case / 3 % 3];
            let coef: [i32; 64] = core::array::from_fn(|_| {
                let r = next();
                if r % 64 < density {
                    (r >> 8) as i32 % range
                } else {
                    0
                }
            });
            #[allow(unsafe_code)]
            // SAFETY: AVX2 was detected above.
            let fast = unsafe { idct_avx2(&coef) };
            let slow = idct_scalar(&coef);
            // Where the arithmetic wraps (corrupt data only), libjpeg's
            // shortcuts and the full arithmetic part ways: no equality there.
            if range <= 2048 {
                assert_eq!(fast, slow, "{coef:?}");
            }
        }
    }

    #[test]
    fn standard_tables_are_complete_prefix_codes() {
        for (counts, n) in [
            (DC_LUMA.0, 12),
            (DC_CHROMA.0, 12),
            (AC_LUMA.0, 162),
            (AC_CHROMA.0, 162),
        ] {
            assert_eq!(counts.iter().map(|&c| usize::from(c)).sum::<usize>(), n);
        }
        Jpeg::default().standard_tables().unwrap();
    }
}
