//! What can be wrong with a JPEG, as values: which kind it is, where it ends,
//! which table or marker is bad.

use core::fmt;

/// Why a JPEG did not decode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum JpegError {
    /// A kind of JPEG this decoder leaves out; another decoder may read it.
    Unsupported(Unsupported),
    /// The bytes do not start with an SOI marker.
    NotJpeg,
    /// The data ends inside the marker segments.
    TruncatedHeaders,
    /// The entropy-coded data ends after `rows` of the image's `of` MCU rows.
    Truncated {
        /// MCU rows decoded whole.
        rows: u32,
        /// MCU rows the frame has.
        of: u32,
    },
    /// No 0xFF where a marker should start.
    BadMarker {
        /// Byte offset in the JPEG.
        at: u32,
    },
    /// A marker segment is shorter than what it holds.
    ShortSegment(Segment),
    /// The frame header asks for more than [`MAX_SIDE`](super::MAX_SIDE) pixels a side, or none.
    BadSize {
        /// Width in the header.
        width: u16,
        /// Height in the header.
        height: u16,
    },
    /// A component of the frame header has sampling factors outside 1..=4 or a table id above 3.
    BadComponent,
    /// A Huffman or quantisation table is malformed or missing.
    BadTable(Table),
    /// The scan header does not fit the frame.
    BadScan(Scan),
    /// The entropy-coded data decodes to something impossible.
    BadData(Data),
}

/// A kind of JPEG the decoder leaves out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Unsupported {
    /// Progressive (SOF2, SOF6, SOF10, SOF14).
    Progressive,
    /// Lossless (SOF3, SOF7, SOF11, SOF15).
    Lossless,
    /// Arithmetic coding (SOF9, SOF13).
    Arithmetic,
    /// Sample precision other than 8 bits (the bits).
    Precision(u8),
    /// A component count other than 1 or 3 (CMYK has 4).
    Components(u8),
    /// The luma has fewer samples than a chroma component.
    SubsampledLuma,
}

/// A marker segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Segment {
    /// SOF0/SOF1, the frame header.
    Frame,
    /// DHT, Huffman tables.
    Dht,
    /// DQT, quantisation tables.
    Dqt,
    /// DRI, the restart interval.
    Dri,
    /// SOS, the scan header.
    Sos,
}

/// What is wrong with a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Table {
    /// A Huffman table counts more than 256 codes, or more than its segment holds.
    HuffmanCodes(u16),
    /// A Huffman table has more codes of some length than that length allows.
    HuffmanOverfull,
    /// A Huffman table's class is not 0 or 1, or its id not 0 to 3.
    HuffmanId {
        /// 0 for DC, 1 for AC.
        class: u8,
        /// Table id.
        id: u8,
    },
    /// A quantisation table's id is not 0 to 3.
    QuantisationId(u8),
    /// The scan uses Huffman tables (DC, AC) that were not defined.
    UndefinedHuffman {
        /// DC table id.
        dc: u8,
        /// AC table id.
        ac: u8,
    },
    /// The luma uses a quantisation table that was not defined.
    UndefinedQuantisation(u8),
}

/// What is wrong with the scan header.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scan {
    /// SOS comes before the frame header.
    BeforeFrame,
    /// The image ends (EOI) before any scan.
    Missing,
    /// The scan names 0 or more components than the frame has.
    Components(u8),
    /// The spectral selection or successive approximation is not baseline's.
    NotBaseline,
    /// The scan names a component id the frame does not have.
    UnknownComponent(u8),
    /// The first scan does not hold the luma.
    NoLuma,
}

/// What is wrong in the entropy-coded data.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Data {
    /// A bit pattern that is no code of the Huffman table.
    BadCode,
    /// A DC difference of more than 11 bits.
    DcBits(u8),
    /// A run of zeros past a block's 64 coefficients.
    PastBlock,
    /// The data of a restart interval runs past its restart marker.
    PastRestart,
    /// The restart marker RSTn expected next is not there.
    MissingRestart(u8),
}

impl From<Unsupported> for JpegError {
    fn from(kind: Unsupported) -> Self {
        JpegError::Unsupported(kind)
    }
}

impl From<Table> for JpegError {
    fn from(t: Table) -> Self {
        JpegError::BadTable(t)
    }
}

impl From<Scan> for JpegError {
    fn from(s: Scan) -> Self {
        JpegError::BadScan(s)
    }
}

impl From<Data> for JpegError {
    fn from(d: Data) -> Self {
        JpegError::BadData(d)
    }
}

impl fmt::Display for JpegError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            JpegError::Unsupported(kind) => write!(f, "JPEG: {kind}, not supported"),
            JpegError::NotJpeg => f.write_str("not a JPEG (no SOI marker)"),
            JpegError::TruncatedHeaders => f.write_str("JPEG: truncated in the headers"),
            JpegError::Truncated { rows, of } => {
                write!(f, "JPEG: data ends after {rows} of {of} MCU rows")
            }
            JpegError::BadMarker { at } => write!(f, "JPEG: bad marker at byte {at}"),
            JpegError::ShortSegment(Segment::Frame) => f.write_str("JPEG: short frame header"),
            JpegError::ShortSegment(s) => write!(f, "JPEG: short {s} segment"),
            JpegError::BadSize { width, height } => write!(
                f,
                "JPEG: frame of {width}x{height} (at most {} pixels a side)",
                super::MAX_SIDE
            ),
            JpegError::BadComponent => f.write_str("JPEG: bad component in the frame header"),
            JpegError::BadTable(t) => write!(f, "JPEG: {t}"),
            JpegError::BadScan(s) => write!(f, "JPEG: {s}"),
            JpegError::BadData(d) => write!(f, "JPEG: {d}"),
        }
    }
}

impl fmt::Display for Unsupported {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Unsupported::Progressive => f.write_str("progressive"),
            Unsupported::Lossless => f.write_str("lossless"),
            Unsupported::Arithmetic => f.write_str("arithmetic coding"),
            Unsupported::Precision(bits) => write!(f, "{bits}-bit samples"),
            Unsupported::Components(n) => write!(f, "{n} components (only 1 or 3)"),
            Unsupported::SubsampledLuma => f.write_str("luma sampled below a chroma component"),
        }
    }
}

impl fmt::Display for Segment {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Segment::Frame => "SOF",
            Segment::Dht => "DHT",
            Segment::Dqt => "DQT",
            Segment::Dri => "DRI",
            Segment::Sos => "SOS",
        })
    }
}

impl fmt::Display for Table {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Table::HuffmanCodes(n) => write!(f, "Huffman table of {n} codes"),
            Table::HuffmanOverfull => f.write_str("Huffman table with too many short codes"),
            Table::HuffmanId { class, id } => write!(f, "Huffman table class {class} id {id}"),
            Table::QuantisationId(id) => write!(f, "quantisation table id {id}"),
            Table::UndefinedHuffman { dc, ac } => {
                write!(f, "scan uses undefined Huffman tables {dc}/{ac}")
            }
            Table::UndefinedQuantisation(id) => write!(f, "undefined quantisation table {id}"),
        }
    }
}

impl fmt::Display for Scan {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Scan::BeforeFrame => f.write_str("scan before the frame header"),
            Scan::Missing => f.write_str("no scan before the end of the image"),
            Scan::Components(n) => write!(f, "scan of {n} components"),
            Scan::NotBaseline => f.write_str("not a baseline scan"),
            Scan::UnknownComponent(id) => write!(f, "scan names component {id}"),
            Scan::NoLuma => f.write_str("the first scan does not hold the luma"),
        }
    }
}

impl fmt::Display for Data {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Data::BadCode => f.write_str("bad Huffman code"),
            Data::DcBits(bits) => write!(f, "DC difference of {bits} bits"),
            Data::PastBlock => f.write_str("coefficient past the end of a block"),
            Data::PastRestart => f.write_str("entropy data runs past a restart marker"),
            Data::MissingRestart(n) => write!(f, "missing restart marker RST{n}"),
        }
    }
}

impl std::error::Error for JpegError {}
