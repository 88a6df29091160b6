//! The optional index at the end of uncompressed SSL logs: detection, validation, and seeking by
//! receive time.
//!
//! Detection reads the last 15 bytes (back-offset + `INDEXED`). Validation checks the layout
//! (first offset 16, offsets increasing and before the index) and samples record headers: at
//! each sampled offset the header must be readable, its size non-negative and the next offset
//! must follow it exactly. A streaming scan cross-checks every offset as well
//! ([`IndexCheck`]). A wrong index is a warning; the reader then scans.

use std::io::{self, Read, Seek, SeekFrom};

use super::log_format::{
    FILE_HEADER_LEN, INDEX_MARKER, INDEX_TRAILER_LEN, RECORD_HEADER_LEN, RecordHeader,
    parse_index_payload,
};

/// How many record headers validation reads (evenly spaced, plus first and last).
const VALIDATION_SAMPLES: usize = 64;

/// A validated index.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogIndex {
    /// Offsets of every record header before the index.
    pub offsets: Vec<u64>,
    /// Offset of the index record itself.
    pub index_offset: u64,
}

/// What looking for an index found.
#[derive(Debug)]
pub enum IndexStatus {
    /// No `INDEXED` marker at the end.
    Absent,
    /// A marker, but the index is wrong (the reason says how).
    Invalid(String),
    Valid(LogIndex),
}

fn read_u64_at(file: &mut (impl Read + Seek), offset: u64) -> io::Result<u64> {
    let mut buf = [0u8; 8];
    file.seek(SeekFrom::Start(offset))?;
    file.read_exact(&mut buf)?;
    Ok(u64::from_be_bytes(buf))
}

fn read_header_at(file: &mut (impl Read + Seek), offset: u64) -> io::Result<RecordHeader> {
    let mut buf = [0u8; 16];
    file.seek(SeekFrom::Start(offset))?;
    file.read_exact(&mut buf)?;
    Ok(RecordHeader::decode(&buf))
}

/// Looks for, reads and validates the index of a seekable uncompressed log.
pub fn read_index(file: &mut (impl Read + Seek)) -> io::Result<IndexStatus> {
    let len = file.seek(SeekFrom::End(0))?;
    if len < FILE_HEADER_LEN + RECORD_HEADER_LEN + INDEX_TRAILER_LEN {
        return Ok(IndexStatus::Absent);
    }
    let mut marker = [0u8; 7];
    file.seek(SeekFrom::Start(len - 7))?;
    file.read_exact(&mut marker)?;
    if &marker != INDEX_MARKER {
        return Ok(IndexStatus::Absent);
    }
    let back = read_u64_at(file, len - INDEX_TRAILER_LEN)?;
    if back < RECORD_HEADER_LEN + INDEX_TRAILER_LEN || back > len - FILE_HEADER_LEN {
        return Ok(IndexStatus::Invalid(format!(
            "back-offset {back} does not fit a {len}-byte file"
        )));
    }
    let index_offset = len - back;
    // The payload length is bounded by the real file length checked above.
    let mut record = vec![0u8; back as usize];
    file.seek(SeekFrom::Start(index_offset))?;
    file.read_exact(&mut record)?;
    let mut header = [0u8; 16];
    header.copy_from_slice(&record[..16]);
    let header = RecordHeader::decode(&header);
    if header.type_id != super::log_format::type_id::INDEX
        || header.size < 0
        || header.size as u64 != back - RECORD_HEADER_LEN
    {
        return Ok(IndexStatus::Invalid(format!(
            "the record at byte {index_offset} is not an index record (type {}, size {})",
            header.type_id, header.size
        )));
    }
    let Some(offsets) = parse_index_payload(&record[16..]) else {
        return Ok(IndexStatus::Invalid(
            "the index payload is malformed".into(),
        ));
    };
    let index = LogIndex {
        offsets,
        index_offset,
    };
    match validate(file, &index)? {
        Some(reason) => Ok(IndexStatus::Invalid(reason)),
        None => Ok(IndexStatus::Valid(index)),
    }
}

fn validate(file: &mut (impl Read + Seek), index: &LogIndex) -> io::Result<Option<String>> {
    let offsets = &index.offsets;
    if let Some(&first) = offsets.first()
        && first != FILE_HEADER_LEN
    {
        return Ok(Some(format!(
            "the first offset is {first}, but the first record starts at byte {FILE_HEADER_LEN}"
        )));
    }
    if let Some(w) = offsets.windows(2).position(|w| w[1] <= w[0]) {
        return Ok(Some(format!(
            "offsets are not increasing at entry {}",
            w + 1
        )));
    }
    if offsets
        .last()
        .is_some_and(|&last| last + RECORD_HEADER_LEN > index.index_offset)
    {
        return Ok(Some("an offset points into the index itself".into()));
    }
    let n = offsets.len();
    let step = (n / VALIDATION_SAMPLES).max(1);
    let samples = (0..n).step_by(step).chain(n.checked_sub(1));
    for i in samples {
        let offset = offsets[i];
        let header = read_header_at(file, offset)?;
        let next = offsets.get(i + 1).copied().unwrap_or(index.index_offset);
        if header.size < 0 || offset + RECORD_HEADER_LEN + header.size as u64 != next {
            return Ok(Some(format!(
                "entry {i} (byte {offset}) does not point at a record that ends where the next one starts"
            )));
        }
    }
    Ok(None)
}

impl LogIndex {
    /// The index of the first record with receive time ≥ `receive_ns` (records are in receive
    /// order), found by binary search over the headers.
    pub fn first_at_or_after(
        &self,
        file: &mut (impl Read + Seek),
        receive_ns: i64,
    ) -> io::Result<usize> {
        let (mut lo, mut hi) = (0usize, self.offsets.len());
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if read_header_at(file, self.offsets[mid])?.receive_ns < receive_ns {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        Ok(lo)
    }
}

/// Cross-checks a streaming scan against an index, record by record.
#[derive(Debug)]
pub struct IndexCheck {
    offsets: Vec<u64>,
    mismatch: Option<String>,
}

impl IndexCheck {
    pub fn new(offsets: Vec<u64>) -> Self {
        IndexCheck {
            offsets,
            mismatch: None,
        }
    }

    /// Checks that record `message` starts at `byte`; the first mismatch is kept.
    pub fn check(&mut self, message: u64, byte: u64) {
        if self.mismatch.is_some() {
            return;
        }
        match self.offsets.get(message as usize) {
            Some(&expected) if expected == byte => {}
            Some(&expected) => {
                self.mismatch = Some(format!(
                    "index entry {message} says byte {expected}, but the record starts at byte {byte}"
                ));
            }
            None => {
                self.mismatch = Some(format!(
                    "the index lists {} records, but record {message} exists",
                    self.offsets.len()
                ));
            }
        }
    }

    /// Checks that the index lists exactly `records` records (called at the index record).
    pub fn expect_count(&mut self, records: u64) {
        if self.mismatch.is_none() && self.offsets.len() as u64 != records {
            self.mismatch = Some(format!(
                "the index lists {} records, but {records} precede it",
                self.offsets.len()
            ));
        }
    }

    /// The first mismatch, if any.
    pub fn mismatch(&self) -> Option<&str> {
        self.mismatch.as_deref()
    }
}
