//! Writing gray images as binary PGM (P5), the format every PGM reader takes.

use std::io::{self, Write};

/// Writes `width`×`height` packed gray `pixels` to `out` as a binary PGM:
/// the header `P5\n<width> <height>\n255\n`, then the bytes.
pub fn write_pgm(
    out: &mut impl Write,
    width: usize,
    height: usize,
    pixels: &[u8],
) -> io::Result<()> {
    let body = width
        .checked_mul(height)
        .and_then(|n| pixels.get(..n))
        .filter(|_| width > 0 && height > 0)
        .ok_or_else(|| {
            io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("{} bytes for a {width}x{height} image", pixels.len()),
            )
        })?;
    write!(out, "P5\n{width} {height}\n255\n")?;
    out.write_all(body)
}
