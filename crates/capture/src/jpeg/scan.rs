//! The scan: the entropy-coded MCUs, the luma blocks decoded and transformed
//! into the plane, the chroma blocks only stepped over.

use super::bits::Bits;
use super::error::{Data, JpegError, Scan, Segment, Table, Unsupported};
use super::huffman::{Huffman, EOB};
use super::idct::{block, Idct, Transform};
use super::markers::Header;
use super::tables::ZIGZAG;
use super::Jpeg;

/// How the scan's MCUs are laid out.
#[derive(Clone, Copy)]
struct Layout<'m> {
    /// (frame component, DC table, AC table) of each scan component.
    members: &'m [(usize, usize, usize)],
    /// MCUs across and down.
    mcus: (usize, usize),
    /// Luma blocks across and down in an MCU.
    blocks: (usize, usize),
    /// Whether the scan holds one component alone (coded block by block).
    single: bool,
    /// MCUs between restart markers; 0 for none.
    restart: usize,
}

impl Jpeg {
    /// Decodes the first scan, which must hold the luma.
    pub(super) fn scan(
        &mut self,
        b: &[u8],
        body: &[u8],
        data: usize,
        f: &Header,
        restart: usize,
        out: &mut Vec<u8>,
    ) -> Result<(usize, usize), JpegError> {
        let short = JpegError::ShortSegment(Segment::Sos);
        let n = *body.first().ok_or(short)?;
        if n == 0 || usize::from(n) > f.count {
            return Err(Scan::Components(n).into());
        }
        let n = usize::from(n);
        let spec = body.get(1..1 + 2 * n + 3).ok_or(short)?;
        if spec[2 * n..] != [0, 63, 0] {
            return Err(Scan::NotBaseline.into());
        }
        let mut members = [(0usize, 0usize, 0usize); 4];
        for (j, m) in members.iter_mut().enumerate().take(n) {
            let id = spec[2 * j];
            let c = f.components[..f.count]
                .iter()
                .position(|c| c.id == id)
                .ok_or(Scan::UnknownComponent(id))?;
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
                return Err(Table::UndefinedHuffman {
                    dc: dc as u8,
                    ac: ac as u8,
                }
                .into());
            }
            *m = (c, dc, ac);
        }
        let members = &members[..n];
        if !members.iter().any(|m| m.0 == 0) {
            return Err(Scan::NoLuma.into());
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
            return Err(Unsupported::SubsampledLuma.into());
        }
        if !self.quant_defined[luma.quant] {
            return Err(Table::UndefinedQuantisation(luma.quant as u8).into());
        }
        if out.len() < w * h {
            out.resize(w * h, 0);
        }
        let plane = &mut out[..w * h];
        let layout = Layout {
            members,
            mcus: if n == 1 {
                (w.div_ceil(8), h.div_ceil(8))
            } else {
                (w.div_ceil(8 * hmax), h.div_ceil(8 * vmax))
            },
            blocks: if n == 1 { (1, 1) } else { (hmax, vmax) },
            single: n == 1,
            restart,
        };
        // Dispatched once per frame; the MCU loop is compiled for each build.
        match self.idct {
            Idct::Scalar(idct) => self.mcus(idct, b, data, f, &layout, plane)?,
            #[cfg(target_arch = "x86_64")]
            Idct::Avx2(idct) => self.mcus(idct, b, data, f, &layout, plane)?,
        }
        Ok((w, h))
    }

    /// Decodes every MCU of the scan, whose entropy-coded data starts at
    /// `b[data..]`, into the `plane` of the frame `f` with the IDCT build `idct`.
    fn mcus<T: Transform>(
        &self,
        idct: T,
        b: &[u8],
        data: usize,
        f: &Header,
        layout: &Layout<'_>,
        plane: &mut [u8],
    ) -> Result<(), JpegError> {
        let (w, h) = (f.width, f.height);
        let Layout {
            members,
            mcus: (mcus_x, mcus_y),
            blocks,
            single,
            restart,
        } = *layout;
        let quant = self.quant[f.components[0].quant];
        // Made here, not passed in: a `Bits` argument stays in memory, which
        // cost 8 % more instructions on the noisy bench frame.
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
                    let (bh, bv) = if single { (1, 1) } else { (comp.h, comp.v) };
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
                                store(&block(idct, &coef, last), plane, w, h, x, y);
                            }
                        }
                    }
                }
            }
            if bits.overrun() {
                return Err(JpegError::Truncated {
                    rows: my as u32,
                    of: mcus_y as u32,
                });
            }
        }
        Ok(())
    }
}

/// Decodes one luma block into dequantised natural-order `coef`; returns the
/// zigzag index of its last coefficient (0: only DC).
#[inline(always)]
pub(super) fn luma_block(
    bits: &mut Bits<'_>,
    dc: &Huffman,
    ac: &Huffman,
    pred: &mut i32,
    quant: &[u16; 64],
    coef: &mut [i32; 64],
) -> Result<usize, Data> {
    *coef = [0; 64];
    bits.refill();
    let s = bits.symbol(dc)?;
    if s > 11 {
        return Err(Data::DcBits(s));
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
                return Err(Data::PastBlock);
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
            return Err(Data::PastBlock);
        }
        coef[usize::from(ZIGZAG[k])] = bits.value(size).wrapping_mul(i32::from(quant[k]));
        last = k;
        k += 1;
    }
    Ok(last)
}

/// Steps over one chroma block's bits.
#[inline(always)]
fn skip_block(bits: &mut Bits<'_>, dc: &Huffman, ac: &Huffman) -> Result<(), Data> {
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

#[inline]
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
