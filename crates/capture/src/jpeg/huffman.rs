//! Huffman tables: built from a DHT segment into lookups that decode a short
//! code (and, for AC tables, its coefficient) with one load.

use super::error::Table;

/// Bits looked up at once when decoding a Huffman code (longer codes are rare).
pub(super) const FAST: u32 = 9;

/// The `run` of an end-of-block entry in [`Huffman::coef`].
pub(super) const EOB: i32 = 0xFF;

/// One Huffman table: a lookup of the codes up to [`FAST`] bits and the
/// canonical-code limits for the rest.
pub(super) struct Huffman {
    /// `(length << 8) | symbol` for each [`FAST`]-bit prefix; 0 when the code is longer.
    pub(super) fast: [u16; 1 << FAST],
    /// `advance << 8 | (length + value bits)` per prefix, to step over a
    /// coefficient with one shift (`advance`: how far it moves an AC index,
    /// 64 for end-of-block); 0 when the code is longer.
    pub(super) skip: [u16; 1 << FAST],
    /// AC tables: `value << 16 | run << 8 | (length + value bits)` per prefix
    /// whose code and value bits both fit in it (`run` [`EOB`] for
    /// end-of-block); 0 otherwise.
    pub(super) coef: [i32; 1 << FAST],
    /// Whether the symbols are AC run/size pairs (else DC sizes).
    ac: bool,
    /// Largest code of each length (index 1..=16), −1 when there is none.
    pub(super) max_code: [i32; 17],
    /// Index into `symbols` minus the first code, per length.
    pub(super) offset: [i32; 17],
    pub(super) symbols: [u8; 256],
    pub(super) defined: bool,
}

impl Huffman {
    /// A table that defines no code.
    pub(super) const EMPTY: Huffman = Huffman {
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
    #[inline(always)]
    pub(super) fn size(&self, symbol: u8) -> u32 {
        u32::from(if self.ac { symbol & 15 } else { symbol.min(16) })
    }

    /// Builds the table from the counts of codes of each length 1..=16 and the
    /// symbols; an `ac` table's symbols are run << 4 | size, a DC table's the size.
    pub(super) fn set(&mut self, ac: bool, counts: &[u8; 16], symbols: &[u8]) -> Result<(), Table> {
        let total: usize = counts.iter().map(|&c| usize::from(c)).sum();
        if total > 256 || total != symbols.len() {
            return Err(Table::HuffmanCodes(total as u16));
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
                    return Err(Table::HuffmanOverfull);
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

/// How far an AC symbol moves the coefficient index: its run and the
/// coefficient itself, 16 for a run of 16 zeros, 64 (past the end) for end-of-block.
#[inline(always)]
pub(super) fn advance(symbol: u8) -> u8 {
    if symbol == 0 {
        64
    } else {
        (symbol >> 4) + 1
    }
}

/// Sign-extends the `s`-bit coefficient `v` (JPEG's EXTEND).
#[inline(always)]
pub(super) fn extend(v: i32, s: u32) -> i32 {
    if v < 1 << (s - 1) {
        v - (1 << s) + 1
    } else {
        v
    }
}
