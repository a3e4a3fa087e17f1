//! Marker segments: finding each one, and reading the frame header.

use super::error::{JpegError, Segment, Unsupported};
use super::MAX_SIDE;

/// A frame component: its sampling factors and quantisation table.
#[derive(Clone, Copy, Default)]
pub(super) struct Component {
    pub(super) id: u8,
    pub(super) h: usize,
    pub(super) v: usize,
    pub(super) quant: usize,
}

/// The frame header's facts the scan needs.
pub(super) struct Header {
    pub(super) width: usize,
    pub(super) height: usize,
    pub(super) components: [Component; 4],
    pub(super) count: usize,
}

/// The marker at `b[i..]`, its segment body and where the next marker starts
/// (for SOS, where its entropy-coded data starts).
pub(super) fn segment(b: &[u8], mut i: usize) -> Result<(u8, &[u8], usize), JpegError> {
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
                .ok_or(JpegError::TruncatedHeaders)?;
            let body = b
                .get(i + 4..i + 2 + len.max(2))
                .ok_or(JpegError::TruncatedHeaders)?;
            Ok((m, body, i + 2 + len.max(2)))
        }
        (None, _) | (_, None) => Err(JpegError::TruncatedHeaders),
        _ => Err(JpegError::BadMarker {
            at: u32::try_from(i).unwrap_or(u32::MAX),
        }),
    }
}

/// Reads an SOF0/SOF1 frame header.
pub(super) fn parse_frame(body: &[u8]) -> Result<Header, JpegError> {
    let short = JpegError::ShortSegment(Segment::Frame);
    let head = body.get(..6).ok_or(short)?;
    if head[0] != 8 {
        return Err(Unsupported::Precision(head[0]).into());
    }
    let height = u16::from_be_bytes([head[1], head[2]]);
    let width = u16::from_be_bytes([head[3], head[4]]);
    let count = head[5];
    let side = |s: u16| s == 0 || usize::from(s) > MAX_SIDE;
    if side(width) || side(height) {
        return Err(JpegError::BadSize { width, height });
    }
    if count != 1 && count != 3 {
        return Err(Unsupported::Components(count).into());
    }
    let count = usize::from(count);
    let spec = body.get(6..6 + 3 * count).ok_or(short)?;
    let mut components = [Component::default(); 4];
    for (c, s) in components.iter_mut().zip(spec.chunks_exact(3)) {
        let (h, v) = (usize::from(s[1] >> 4), usize::from(s[1] & 15));
        if !(1..=4).contains(&h) || !(1..=4).contains(&v) || s[2] > 3 {
            return Err(JpegError::BadComponent);
        }
        *c = Component {
            id: s[0],
            h,
            v,
            quant: usize::from(s[2]),
        };
    }
    Ok(Header {
        width: usize::from(width),
        height: usize::from(height),
        components,
        count,
    })
}
