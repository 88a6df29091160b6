//! Constants and small codecs of the SSL log file format (version 1).
//!
//! Layout (all integers big-endian): a 16-byte file header (`SSL_LOG_FILE` + int32 version 1),
//! then records of {int64 receive time in ns, int32 type, int32 payload size, payload}. The
//! optional index is the last record (type 6): the int64 offsets of every earlier record
//! header, an int64 back-offset (length of the whole index record) and the marker `INDEXED`.
//! Source: the format description on ssl.robocup.org/game-logs and
//! `../shared/reference/ssl-protocols.md` §1.

/// The file magic.
pub const MAGIC: &[u8; 12] = b"SSL_LOG_FILE";
/// The only format version in use.
pub const VERSION: i32 = 1;
/// Length of the file header.
pub const FILE_HEADER_LEN: u64 = 16;
/// Length of every record header.
pub const RECORD_HEADER_LEN: u64 = 16;
/// The marker that ends an indexed file.
pub const INDEX_MARKER: &[u8; 7] = b"INDEXED";
/// Bytes after the offsets in the index payload: back-offset (8) + marker (7).
pub const INDEX_TRAILER_LEN: u64 = 15;
/// Default cap on one payload. UDP datagrams are below 64 KiB; the index of a long log is the
/// only large record (8 bytes per message), so 256 MiB leaves room for 33 million messages.
pub const DEFAULT_MAX_PAYLOAD: u32 = 256 << 20;

/// Message type ids (`../shared/reference/ssl-protocols.md` §1.2).
pub mod type_id {
    pub const BLANK: i32 = 0;
    pub const UNKNOWN: i32 = 1;
    pub const VISION_2010: i32 = 2;
    pub const REFEREE: i32 = 3;
    pub const VISION_2014: i32 = 4;
    pub const TRACKER: i32 = 5;
    pub const INDEX: i32 = 6;
}

/// One record header.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RecordHeader {
    pub receive_ns: i64,
    pub type_id: i32,
    pub size: i32,
}

impl RecordHeader {
    pub fn decode(bytes: &[u8; 16]) -> Self {
        let [
            t0,
            t1,
            t2,
            t3,
            t4,
            t5,
            t6,
            t7,
            y0,
            y1,
            y2,
            y3,
            s0,
            s1,
            s2,
            s3,
        ] = *bytes;
        RecordHeader {
            receive_ns: i64::from_be_bytes([t0, t1, t2, t3, t4, t5, t6, t7]),
            type_id: i32::from_be_bytes([y0, y1, y2, y3]),
            size: i32::from_be_bytes([s0, s1, s2, s3]),
        }
    }

    pub fn encode(&self) -> [u8; 16] {
        let mut out = [0u8; 16];
        out[..8].copy_from_slice(&self.receive_ns.to_be_bytes());
        out[8..12].copy_from_slice(&self.type_id.to_be_bytes());
        out[12..].copy_from_slice(&self.size.to_be_bytes());
        out
    }
}

/// The file header for version 1.
pub fn file_header() -> [u8; 16] {
    let mut out = [0u8; 16];
    out[..12].copy_from_slice(MAGIC);
    out[12..].copy_from_slice(&VERSION.to_be_bytes());
    out
}

/// The payload of an index record for records at `offsets`.
pub fn index_payload(offsets: &[u64]) -> Vec<u8> {
    let mut out = Vec::with_capacity(offsets.len() * 8 + INDEX_TRAILER_LEN as usize);
    for offset in offsets {
        out.extend_from_slice(&offset.to_be_bytes());
    }
    let total = RECORD_HEADER_LEN + out.len() as u64 + INDEX_TRAILER_LEN;
    out.extend_from_slice(&total.to_be_bytes());
    out.extend_from_slice(INDEX_MARKER);
    out
}

/// Decodes the offsets of an index payload; `None` when its layout is not that of an index.
pub fn parse_index_payload(payload: &[u8]) -> Option<Vec<u64>> {
    let len = payload.len() as u64;
    if len < INDEX_TRAILER_LEN || !(len - INDEX_TRAILER_LEN).is_multiple_of(8) {
        return None;
    }
    let (offsets, trailer) = payload.split_at(payload.len() - INDEX_TRAILER_LEN as usize);
    let (back, marker) = trailer.split_at(8);
    if marker != INDEX_MARKER {
        return None;
    }
    let back = u64::from_be_bytes(back.try_into().ok()?);
    if back != RECORD_HEADER_LEN + len {
        return None;
    }
    Some(
        offsets
            .chunks_exact(8)
            .map(|c| u64::from_be_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
            .collect(),
    )
}
