//! Motion-JPEG video files as a frame source: an MJPEG AVI (RIFF, `00dc`
//! chunks, OpenDML `AVIX` extensions included) or a raw `.mjpeg` stream of
//! concatenated JPEGs, the format `homing record` is to write. Both are read
//! as a stream, one frame at a time, into buffers reused across frames.

use std::fs::File;
use std::io::{BufRead, BufReader, ErrorKind, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::decode::Decoder;
use crate::error::Corruption;
use crate::{CaptureError, Captured, FrameInfo, FrameSource};

/// What is wrong with a video file's container.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum VideoError {
    /// A chunk, list or `avih` header is cut short.
    Header(Header),
    /// A chunk to skip is longer than what the file has left.
    Chunk {
        /// Bytes the chunk claims.
        needed: u64,
        /// Bytes the file had.
        got: u64,
    },
    /// A frame chunk is longer than what the file has left.
    Frame {
        /// Bytes the chunk claims.
        needed: u64,
        /// Bytes the file had.
        got: u64,
    },
    /// A byte where a JPEG marker should be.
    Marker(u8),
    /// A JPEG segment length below 2.
    SegmentLength(u16),
    /// The file ends inside a JPEG.
    Truncated,
    /// A frame chunk claims more than [`MAX_FRAME_BYTES`].
    TooLarge {
        /// Bytes the chunk claims.
        claimed: u64,
    },
    /// The AVI's index (`idx1`), after the frames, is cut short.
    Index {
        /// Bytes the index claims.
        needed: u64,
        /// Bytes the file had.
        got: u64,
    },
    /// Bytes that are not a JPEG stood between two frames of a raw stream.
    Junk {
        /// How many were skipped.
        skipped: u64,
    },
}

/// The largest frame chunk read, bytes (an 8192×8192 JPEG at high quality
/// fits); a larger claim is an error before anything is allocated, and a
/// chunk's buffer grows only as its bytes really arrive from the file.
pub const MAX_FRAME_BYTES: u64 = 64 << 20;

/// An AVI header that can be cut short.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Header {
    /// A chunk's id and size.
    Chunk,
    /// A list's form type.
    List,
    /// The main AVI header.
    Avih,
}

impl std::fmt::Display for VideoError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            VideoError::Header(Header::Chunk) => f.write_str("truncated chunk header"),
            VideoError::Header(Header::List) => f.write_str("truncated list header"),
            VideoError::Header(Header::Avih) => f.write_str("truncated avih"),
            VideoError::Chunk { needed, got } => write!(
                f,
                "truncated: a chunk needs {needed} bytes, the file has {got}"
            ),
            VideoError::Frame { needed, got } => write!(
                f,
                "truncated: the frame chunk needs {needed} bytes, the file has {got}"
            ),
            VideoError::Marker(b) => write!(f, "bad JPEG marker byte {b:02X}"),
            VideoError::SegmentLength(len) => write!(f, "bad JPEG segment length {len}"),
            VideoError::Truncated => f.write_str("truncated JPEG at the end of the file"),
            VideoError::TooLarge { claimed } => write!(
                f,
                "a frame chunk claims {claimed} bytes, more than the {} MiB a frame may have",
                MAX_FRAME_BYTES >> 20
            ),
            VideoError::Index { needed, got } => write!(
                f,
                "the AVI's index (idx1) is cut short: {got} of {needed} bytes; the frames before it were read"
            ),
            VideoError::Junk { skipped } => {
                write!(f, "{skipped} bytes that are not a JPEG skipped before the next frame")
            }
        }
    }
}

impl std::error::Error for VideoError {}

/// Why reading a frame's bytes failed.
enum Fault {
    /// The file could not be read.
    Io(std::io::Error),
    /// The container is damaged.
    Damaged(VideoError),
}

impl From<VideoError> for Fault {
    fn from(e: VideoError) -> Self {
        Fault::Damaged(e)
    }
}

/// How the file holds its frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Container {
    /// RIFF AVI; the frame period from `avih`, if it gave one.
    Avi { period: Option<Duration> },
    /// JPEGs back to back.
    Raw,
}

/// Frames from a Motion-JPEG AVI or raw MJPEG file.
pub struct Video {
    path: PathBuf,
    reader: BufReader<File>,
    container: Container,
    sequence: u64,
    start: Instant,
    decoder: Decoder,
    jpeg: Vec<u8>,
    /// Where the raw stream's current frame starts (its SOI), for resynchronising.
    frame_start: u64,
}

impl Video {
    /// Opens `path`, telling AVI from raw MJPEG by its first bytes.
    pub fn open(path: &Path) -> Result<Self, CaptureError> {
        let file = File::open(path).map_err(|e| CaptureError::io(path, e))?;
        let mut reader = BufReader::new(file);
        let head = reader.fill_buf().map_err(|e| CaptureError::io(path, e))?;
        let container = if head.starts_with(b"RIFF") && head.get(8..12) == Some(b"AVI ") {
            Container::Avi { period: None }
        } else if head.starts_with(&[0xFF, 0xD8]) {
            Container::Raw
        } else {
            return Err(CaptureError::NotVideo {
                path: path.to_path_buf(),
            });
        };
        Ok(Video {
            path: path.to_path_buf(),
            reader,
            container,
            sequence: 0,
            start: Instant::now(),
            decoder: Decoder::new(),
            jpeg: Vec::new(),
            frame_start: 0,
        })
    }

    /// The next frame's JPEG bytes into `self.jpeg`; false at the end of the file.
    fn read_frame(&mut self) -> Result<bool, Fault> {
        self.jpeg.clear();
        match self.container {
            Container::Raw => self.read_raw(),
            Container::Avi { ref mut period } => {
                read_avi_frame(&mut self.reader, &mut self.jpeg, period)
            }
        }
    }

    /// The raw stream's next JPEG: from the next SOI to its EOI. Bytes before
    /// the SOI are reported once (the next call reads the frame); a damaged
    /// frame is reported and the next call looks for an SOI just after its
    /// own, so every intact frame before and after it comes out.
    fn read_raw(&mut self) -> Result<bool, Fault> {
        let from = self.reader.stream_position().map_err(Fault::Io)?;
        let Some(junk) = next_soi(&mut self.reader)? else {
            return Ok(false);
        };
        self.frame_start = from + junk;
        if junk > 0 {
            self.back_to(self.frame_start)?;
            return Err(VideoError::Junk { skipped: junk }.into());
        }
        let read = read_raw_jpeg(&mut self.reader, &mut self.jpeg);
        if let Err(Fault::Damaged(_)) = read {
            self.back_to(self.frame_start + 2)?;
        }
        read.map(|()| true)
    }

    /// Moves the raw stream to byte `at` of the file.
    fn back_to(&mut self, at: u64) -> Result<(), Fault> {
        self.reader
            .seek(SeekFrom::Start(at))
            .map(drop)
            .map_err(Fault::Io)
    }
}

impl FrameSource for Video {
    fn next_frame<'b>(&mut self, buf: &'b mut Vec<u8>) -> Result<Captured<'b>, CaptureError> {
        let sequence = self.sequence;
        let corrupt = |path: &Path, cause| CaptureError::Corrupt {
            path: path.to_path_buf(),
            frame: Some(sequence),
            cause,
        };
        match self.read_frame() {
            Ok(true) => {}
            Ok(false) => return Err(CaptureError::End),
            Err(Fault::Damaged(e)) => return Err(corrupt(&self.path, Corruption::Video(e))),
            Err(Fault::Io(e)) => return Err(CaptureError::io(&self.path, e)),
        }
        self.sequence += 1;
        let timestamp = match self.container {
            Container::Avi { period: Some(p) } => p * sequence as u32,
            _ => self.start.elapsed(),
        };
        let decoded = self.decoder.jpeg(&self.jpeg, buf);
        if decoded.is_err() && self.container == Container::Raw {
            // A length that lies may have swallowed the frames after it: look
            // for the next frame just after this one's start.
            self.back_to(self.frame_start + 2)
                .map_err(|_| corrupt(&self.path, Corruption::Video(VideoError::Truncated)))?;
        }
        let (width, height) = decoded.map_err(|e| corrupt(&self.path, Corruption::Jpeg(e)))?;
        let info = FrameInfo {
            sequence,
            timestamp,
            dropped: 0,
            width,
            height,
        };
        Captured::new(buf, info).map_err(|e| corrupt(&self.path, Corruption::Pixels(e)))
    }
}

fn read_u32(r: &mut impl Read) -> std::io::Result<u32> {
    let mut b = [0u8; 4];
    r.read_exact(&mut b)?;
    Ok(u32::from_le_bytes(b))
}

fn skip(r: &mut impl Read, n: u64) -> Result<(), Fault> {
    let skipped = std::io::copy(&mut r.take(n), &mut std::io::sink()).map_err(Fault::Io)?;
    if skipped < n {
        return Err(VideoError::Chunk {
            needed: n,
            got: skipped,
        }
        .into());
    }
    Ok(())
}

/// Walks RIFF chunks to the next `##dc`/`##db` chunk and reads it into `out`.
/// Lists that hold frames (`AVI `, `AVIX`, `movi`, `rec `) and the header list
/// are entered; every other chunk is skipped.
fn read_avi_frame(
    r: &mut impl Read,
    out: &mut Vec<u8>,
    period: &mut Option<Duration>,
) -> Result<bool, Fault> {
    loop {
        let mut id = [0u8; 4];
        match r.read_exact(&mut id) {
            Ok(()) => {}
            Err(e) if e.kind() == ErrorKind::UnexpectedEof => return Ok(false),
            Err(e) => return Err(Fault::Io(e)),
        }
        let size = read_u32(r).map_err(|_| VideoError::Header(Header::Chunk))? as u64;
        match &id {
            b"RIFF" | b"LIST" => {
                let mut form = [0u8; 4];
                r.read_exact(&mut form)
                    .map_err(|_| VideoError::Header(Header::List))?;
                if !matches!(&form, b"AVI " | b"AVIX" | b"movi" | b"rec " | b"hdrl") {
                    skip(r, size.saturating_sub(4) + (size & 1))?;
                }
            }
            b"avih" => {
                let us = read_u32(r).map_err(|_| VideoError::Header(Header::Avih))?;
                *period = (us > 0).then(|| Duration::from_micros(us as u64));
                skip(r, size.saturating_sub(4) + (size & 1))?;
            }
            [_, _, b'd', b'c'] | [_, _, b'd', b'b'] => {
                if size > MAX_FRAME_BYTES {
                    return Err(VideoError::TooLarge { claimed: size }.into());
                }
                // Grows only as the bytes arrive: a size that lies costs nothing.
                let got = r.by_ref().take(size).read_to_end(out).map_err(Fault::Io)? as u64;
                if got < size {
                    return Err(VideoError::Frame { needed: size, got }.into());
                }
                if size & 1 == 1 {
                    let _ = skip(r, 1);
                }
                return Ok(true);
            }
            b"idx1" => match skip(r, size + (size & 1)) {
                Err(Fault::Damaged(VideoError::Chunk { needed, got })) => {
                    return Err(VideoError::Index { needed, got }.into());
                }
                result => result?,
            },
            _ => skip(r, size + (size & 1))?,
        }
    }
}

/// Consumes bytes up to and including the next SOI (FF D8); the number of
/// bytes before it, or `None` at the end of the file.
fn next_soi(r: &mut impl Read) -> Result<Option<u64>, Fault> {
    let (mut previous, mut n) = (0u8, 0u64);
    let mut byte = [0u8; 1];
    loop {
        match r.read_exact(&mut byte) {
            Ok(()) => {}
            Err(e) if e.kind() == ErrorKind::UnexpectedEof => return Ok(None),
            Err(e) => return Err(Fault::Io(e)),
        }
        if previous == 0xFF && byte[0] == 0xD8 {
            return Ok(Some(n - 1));
        }
        previous = byte[0];
        n += 1;
    }
}

/// Reads the rest of one JPEG, whose SOI was just consumed, to its EOI into `out`.
fn read_raw_jpeg(r: &mut impl BufRead, out: &mut Vec<u8>) -> Result<(), Fault> {
    let mut byte = [0u8; 1];
    out.extend_from_slice(&[0xFF, 0xD8]);
    let mut next = |out: &mut Vec<u8>| -> Result<u8, Fault> {
        r.read_exact(&mut byte).map_err(|_| VideoError::Truncated)?;
        out.push(byte[0]);
        Ok(byte[0])
    };
    // Marker segments up to the scan; then entropy-coded data, where FF 00 is a
    // stuffed byte and FF D0..D7 are restart markers, up to the next marker.
    let mut in_scan = false;
    loop {
        let b = next(out)?;
        if b != 0xFF {
            if in_scan {
                continue;
            }
            return Err(VideoError::Marker(b).into());
        }
        let mut marker = next(out)?;
        while marker == 0xFF {
            marker = next(out)?;
        }
        match marker {
            0x00 | 0xD0..=0xD7 if in_scan => continue,
            0xD9 => return Ok(()),
            0x01 | 0xD0..=0xD7 => continue,
            _ => {
                let hi = next(out)?;
                let lo = next(out)?;
                let len = u16::from_be_bytes([hi, lo]);
                if len < 2 {
                    return Err(VideoError::SegmentLength(len).into());
                }
                for _ in 0..len - 2 {
                    next(out)?;
                }
                in_scan = marker == 0xDA;
            }
        }
    }
}
