//! The entropy-coded bit stream of a scan.

use super::error::Data;
use super::huffman::{advance, extend, Huffman, FAST};

/// Reads the entropy-coded bits of a scan, most significant first, removing
/// the 0x00 stuffed after each 0xFF. At a marker (or the end of the data) it
/// feeds zero bytes and counts them, so running past the data is detected
/// rather than read out of bounds.
pub(super) struct Bits<'a> {
    data: &'a [u8],
    pos: usize,
    /// Buffered bits, left-aligned.
    buf: u64,
    pub(super) count: u32,
    /// Zero bytes fed past a marker or the end.
    padding: u32,
}

impl<'a> Bits<'a> {
    #[inline]
    pub(super) fn new(data: &'a [u8], pos: usize) -> Self {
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
    pub(super) fn refill(&mut self) {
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
    #[inline]
    pub(super) fn overrun(&self) -> bool {
        8 * self.padding > self.count
    }

    #[inline(always)]
    pub(super) fn consume(&mut self, n: u32) {
        self.buf <<= n;
        self.count -= n;
    }

    /// The next [`FAST`] bits.
    #[inline(always)]
    pub(super) fn peek(&self) -> usize {
        (self.buf >> (64 - FAST)) as usize
    }

    /// Steps over one symbol and its value bits; returns its [`advance`].
    /// The buffer must hold at least 32 bits.
    #[inline(always)]
    pub(super) fn step(&mut self, h: &Huffman) -> Result<usize, Data> {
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
    pub(super) fn symbol(&mut self, h: &Huffman) -> Result<u8, Data> {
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
                return Err(Data::BadCode);
            }
            code = (self.buf >> (64 - len)) as i32;
        }
        self.consume(len);
        let index = (h.offset[len as usize] + code) as usize;
        Ok(h.symbols[index & 0xFF])
    }

    /// Reads an `s`-bit coefficient (s ≤ 16) and sign-extends it (JPEG's EXTEND).
    #[inline(always)]
    pub(super) fn value(&mut self, s: u32) -> i32 {
        if s == 0 {
            return 0;
        }
        let v = (self.buf >> (64 - s)) as i32;
        self.consume(s);
        extend(v, s)
    }

    /// Skips to after the restart marker `RSTn` expected next.
    pub(super) fn restart(&mut self, n: u8) -> Result<(), Data> {
        if self.overrun() {
            return Err(Data::PastRestart);
        }
        if self.data.get(self.pos..self.pos + 2) != Some(&[0xFF, 0xD0 + n]) {
            return Err(Data::MissingRestart(n));
        }
        self.pos += 2;
        (self.buf, self.count, self.padding) = (0, 0, 0);
        Ok(())
    }
}
